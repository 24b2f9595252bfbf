//! The configuration message: every parameter a run depends on, as JSON.
//!
//! The plant and controller parameters are written by their own serde derives (the `serde`
//! features of `twinworm-plant` and `twinworm-control`), so the record has the field names of
//! the Rust structs and a new parameter appears in it without an edit here.

use crate::experiment::{Controllers, Protocol};
use serde_json::{Value, json};
use twinworm_control::Axis;
use twinworm_plant::Params;

/// What a log records about its run (`/twinworm/config`).
///
/// ```
/// use twinworm_lab::log::RunConfig;
/// let config = RunConfig::new("simulate").with_seed(7);
/// let json = config.to_json();
/// assert_eq!(json["kind"], "simulate");
/// assert_eq!(json["seed"], 7);
/// assert_eq!(json["crate_version"], env!("CARGO_PKG_VERSION"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// What produced the log (`simulate`, `reproduce`, `identify`, ...).
    pub kind: String,
    /// Seed of the run.
    pub seed: Option<u64>,
    /// Control period, s. Default 1 ms.
    pub period: f64,
    /// Encoder resolution, rad per count. Default `2π/200 000`.
    pub rad_per_count: f64,
    /// The true plant (the simulator's parameters).
    pub plant: Option<Params>,
    /// The design model the controllers and position classes were built from.
    pub design: Option<Params>,
    /// Controller configurations.
    pub controllers: Option<Controllers>,
    /// Table 1 protocol.
    pub protocol: Option<Protocol>,
    /// Anything else, as JSON (merged in under `extra`).
    pub extra: Option<Value>,
}

impl RunConfig {
    /// A configuration of kind `kind` with the default axis and nothing else.
    pub fn new(kind: &str) -> Self {
        let axis = Axis::<f64>::default();
        Self {
            kind: kind.to_string(),
            seed: None,
            period: axis.period,
            rad_per_count: axis.rad_per_count,
            plant: None,
            design: None,
            controllers: None,
            protocol: None,
            extra: None,
        }
    }

    /// Sets the seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = Some(seed);
        self
    }

    /// Sets the true plant, and the period and resolution from it.
    pub fn with_plant(mut self, plant: &Params) -> Self {
        self.period = plant.period;
        self.rad_per_count =
            core::f64::consts::TAU / f64::from(plant.encoder.counts_per_rev.max(1));
        self.plant = Some(*plant);
        self
    }

    /// Sets the design model.
    pub fn with_design(mut self, design: &Params) -> Self {
        self.design = Some(*design);
        self
    }

    /// Sets the controller configurations.
    pub fn with_controllers(mut self, controllers: &Controllers) -> Self {
        self.controllers = Some(*controllers);
        self
    }

    /// Sets the protocol.
    pub fn with_protocol(mut self, protocol: &Protocol) -> Self {
        self.protocol = Some(*protocol);
        self
    }

    /// The JSON object written to `/twinworm/config`.
    pub fn to_json(&self) -> Value {
        json!({
            "crate_version": env!("CARGO_PKG_VERSION"),
            "kind": self.kind,
            "seed": self.seed,
            "period": self.period,
            "rad_per_count": self.rad_per_count,
            "plant": self.plant.as_ref().map(params_json),
            "design": self.design.as_ref().map(params_json),
            "controllers": self.controllers.as_ref().map(controllers_json),
            "protocol": self.protocol.as_ref().and_then(|p| serde_json::to_value(p).ok()),
            "extra": self.extra,
        })
    }
}

impl twinworm_mcap::RunRecord for RunConfig {
    fn period(&self) -> f64 {
        self.period
    }
    fn rad_per_count(&self) -> f64 {
        self.rad_per_count
    }
    fn to_json(&self) -> Value {
        RunConfig::to_json(self)
    }
    fn friction(&self) -> Option<twinworm_plant::FrictionParams> {
        self.plant.map(|p| p.friction)
    }
}

/// Every plant parameter, with the field names of [`Params`] (its serde form).
pub fn params_json(p: &Params) -> Value {
    serde_json::to_value(p).unwrap_or(Value::Null)
}

/// The four controller configurations, with the field names of their `Config` structs (the
/// rule bases are the paper's and are not listed).
pub fn controllers_json(c: &Controllers) -> Value {
    serde_json::to_value(c).unwrap_or(Value::Null)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_json_names_every_profile_term() {
        let v = params_json(&Params::default());
        let a = &v["friction"]["worm_a"]["static_friction"];
        assert_eq!(a["mean"], 9.0);
        assert_eq!(a["harmonics"][1]["order"], 90);
        assert_eq!(v["inertia"], 1.62);
        assert_eq!(v["actuator"]["dac"]["bits"], 12);
        // The record reads back as the same parameters.
        let back: Params = serde_json::from_value(v).unwrap();
        assert_eq!(back, Params::default());
    }

    #[test]
    fn controllers_json_has_the_gains_that_matter() {
        let v = controllers_json(&Controllers::default().with_inertia(2.0));
        assert_eq!(v["pd"]["inertia"], 2.0);
        assert_eq!(v["fuzzy2"]["pd"]["inertia"], 2.0);
        assert_eq!(v["pdf"]["pole"], 60.0);
    }
}
