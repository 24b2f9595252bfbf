//! The plant's string options: its friction model (`Plant(model=...)`), a worm and a Table 1
//! position class, each read by [`choice`] as every string option is.

use crate::convert::choice;
use pyo3::prelude::*;
use twinworm_control::sim::PositionClass;
use twinworm_lab::experiment::FrictionModel;
use twinworm_plant::Worm;

/// The friction model of a simulation: one of the laboratory's [`FrictionModel`]s, or no
/// friction at all.
///
/// Only [`Frictionless`](Self::Frictionless) is pytwinworm's own: the Table 1 experiment
/// needs friction, so the laboratory's enum has no such variant, while `simulate` can run
/// the ideal mechanism ([`twinworm_plant::Frictionless`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// A friction law of the laboratory (Karnopp, the paper's, by default).
    Friction(FrictionModel),
    /// No friction at all.
    Frictionless,
}

impl Default for Model {
    fn default() -> Self {
        Self::Friction(FrictionModel::default())
    }
}

impl Model {
    /// Every model, in the order the messages list them.
    pub const ALL: [Self; 4] = [
        Self::Friction(FrictionModel::Karnopp),
        Self::Friction(FrictionModel::Stribeck),
        Self::Friction(FrictionModel::LuGre),
        Self::Frictionless,
    ];

    /// The Python name: [`FrictionModel::name`], or `"frictionless"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Friction(m) => m.name(),
            Self::Frictionless => "frictionless",
        }
    }

    /// The model a Python value names (`model=`).
    ///
    /// # Errors
    /// A `ValueError` naming `model` and the models.
    pub fn from_py(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let names = Self::ALL.map(Self::name);
        Ok(Self::ALL[choice("model", obj, &names)?])
    }
}

/// The worm a Python value names (`"A"`, positive torque, or `"B"`, negative torque).
///
/// # Errors
/// A `ValueError` naming `worm` and the worms.
pub fn worm(obj: &Bound<'_, PyAny>) -> PyResult<Worm> {
    const WORMS: [Worm; 2] = [Worm::A, Worm::B];
    Ok(WORMS[choice("worm", obj, &["A", "B"])?])
}

/// The position class a Python value names: [`PositionClass::name`] (`friction-increase`).
///
/// # Errors
/// A `ValueError` naming `position_class` and the classes.
pub fn position_class(obj: &Bound<'_, PyAny>) -> PyResult<PositionClass> {
    let names = PositionClass::ALL.map(PositionClass::name);
    Ok(PositionClass::ALL[choice("position_class", obj, &names)?])
}
