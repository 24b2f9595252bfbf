//! The identified model: the part of the plant parameters that the controllers and the
//! experiments are designed from, as a TOML file.
//!
//! The paper designs its controller "by using system parameters obtained from
//! identification". An [`IdentifiedModel`] holds exactly those: the inertia `J` (for
//! `Kd = 2ζ·sqrt(J·Kp)` and the PDF gains) and, per worm, the static and dynamic friction profiles
//! `T(θ) = m + Σ aᵢ·cos(kᵢθ − φᵢ)` (for the position classes of Table 1 and the friction
//! levels). Profiles include the load worm's preload drag: a model has no separate `T_pre`.
//! Everything else (period, encoder, actuator) is hardware data, not identified, and comes
//! from a base [`Params`] in [`IdentifiedModel::to_params`].
//!
//! ```toml
//! format = 1
//! inertia = 1.6203          # kg·m² at the worm wheel
//! teeth = 90                # teeth of the wheel (hardware data, not identified)
//!
//! [worm_a.static_friction]  # N·m; worm A carries positive torque
//! mean = 9.5
//! harmonics = [
//!     { order = 1, amplitude = 1.35, phase = 0.5 },    # amplitude N·m, phase rad
//!     { order = 90, amplitude = 0.9, phase = 1.2 },
//! ]
//! # ... worm_a.dynamic_friction, worm_b.static_friction, worm_b.dynamic_friction
//! ```
//!
//! A missing field, a NaN, a harmonic of order 0, or a profile that can become negative is an
//! error naming the field, e.g. `worm_b.static_friction.harmonics[1].amplitude is not finite`.

use crate::limits;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::path::Path;
use twinworm_plant::compliant::{self, Drive};
use twinworm_plant::{Harmonic, MAX_HARMONICS, ParamError, Params, Profile, WormFriction};

/// Version of the model file format this crate writes and reads.
pub const FORMAT: u32 = 1;

/// Checks a profile of the file, naming `field`: finite values within
/// [`limits::FRICTION_TORQUE`], orders ≥ 1, never negative.
fn validate_profile(p: &Profile, field: &str) -> Result<(), ModelError> {
    finite(p.mean(), &format!("{field}.mean"))?;
    within_friction(p.mean(), &format!("{field}.mean"))?;
    for (i, h) in p.harmonics().iter().enumerate() {
        let at = format!("{field}.harmonics[{i}]");
        if h.order == 0 {
            return Err(ModelError::Invalid {
                field: format!("{at}.order"),
                problem: "must be at least 1",
            });
        }
        finite(h.amplitude, &format!("{at}.amplitude"))?;
        within_friction(h.amplitude, &format!("{at}.amplitude"))?;
        finite(h.phase, &format!("{at}.phase"))?;
    }
    if p.lower_bound() < 0.0 {
        return Err(ModelError::Invalid {
            field: field.to_string(),
            problem: "can become negative (mean below the sum of amplitudes)",
        });
    }
    Ok(())
}

/// A profile in the file: `mean` and a list `harmonics` of at most [`MAX_HARMONICS`]
/// `{ order, amplitude, phase }` (the plant's [`Harmonic`] terms), which may be left out for a
/// flat profile; other keys are ignored. Written as the profile's own serde form.
mod file_profile {
    use super::{
        Deserialize, Deserializer, Harmonic, MAX_HARMONICS, Profile, Serialize, Serializer,
    };
    use serde::de::Error as _;

    #[derive(Deserialize)]
    struct InFile {
        mean: f64,
        #[serde(default)]
        harmonics: Vec<Harmonic>,
    }

    pub fn serialize<S: Serializer>(p: &Profile, s: S) -> Result<S::Ok, S::Error> {
        p.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Profile, D::Error> {
        let p = InFile::deserialize(d)?;
        Profile::from_slice(p.mean, &p.harmonics).map_err(|_| {
            D::Error::custom(format!(
                "{} harmonics: a profile holds at most {MAX_HARMONICS}",
                p.harmonics.len()
            ))
        })
    }
}

/// Static and dynamic friction of one worm, when it is the control worm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WormModel {
    /// Breakaway friction `T_s(θ)`.
    #[serde(with = "file_profile")]
    pub static_friction: Profile,
    /// Sliding (Coulomb) friction `T_d(θ)`.
    #[serde(with = "file_profile")]
    pub dynamic_friction: Profile,
}

/// Goodness of fit of one profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// Samples fitted.
    pub samples: usize,
    /// Orders chosen from the data, strongest first.
    pub orders: Vec<u16>,
    /// RMS of the residuals, N·m.
    pub rms_residual: f64,
    /// Coefficient of determination `1 − SS_res/SS_tot`.
    pub r_squared: f64,
    /// Median single-order amplitude of the last residual scan, N·m: the noise floor the
    /// chosen harmonics stood out of.
    pub noise_floor: f64,
}

/// How well the identification went (informational; not needed to use the model).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Pulse pairs behind the inertia.
    pub inertia_pairs: usize,
    /// Standard error of the inertia, kg·m².
    pub inertia_std_error: f64,
    /// Why the identification cannot be trusted, one sentence per failed check of
    /// [`crate::identify::trust`] (its own residuals and standard errors against the accuracy
    /// it states); empty when every check holds. A model with any is not to be designed
    /// from. Absent in files written before the checks: read as empty.
    #[serde(default)]
    pub untrusted: Vec<String>,
    /// Static friction of worm A.
    pub worm_a_static: FitReport,
    /// Dynamic friction of worm A.
    pub worm_a_dynamic: FitReport,
    /// Static friction of worm B.
    pub worm_b_static: FitReport,
    /// Dynamic friction of worm B.
    pub worm_b_dynamic: FitReport,
}

/// The identified model (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifiedModel {
    /// File format version ([`FORMAT`]).
    pub format: u32,
    /// Inertia `J` at the worm wheel, kg·m².
    pub inertia: f64,
    /// Teeth `Z` of the wheel (hardware data: the meshing period of the position classes).
    pub teeth: u16,
    /// Worm A: the control worm for positive torque.
    pub worm_a: WormModel,
    /// Worm B: the control worm for negative torque.
    pub worm_b: WormModel,
    /// Goodness of fit, when the model came from an identification.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub report: Option<Report>,
    /// The compliant drive, when it was identified (hardware with a motor encoder): the
    /// fields of [`IDENTIFIED_DRIVE`] are the identification's, the others the drive's
    /// defaults (not identified, not written: the design takes them from its base drive,
    /// [`IdentifiedModel::to_compliant_params`]).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "drive_section::serialize",
        deserialize_with = "drive_section::deserialize"
    )]
    pub drive: Option<Drive>,
}

/// The parameters of the compliant drive (`twinworm_plant::compliant::Drive`) that the drive
/// identification measures ([`crate::identify::compliance`]), by their names in the drive's
/// serde form: the model file's `[drive]` section holds exactly these (SI at the wheel; the
/// wheel inertia is `inertia − rotor_inertia − worm_inertia`).
///
/// ```toml
/// [drive]
/// rotor_inertia = 0.80      # kg·m², J_r
/// worm_inertia = 0.50       # kg·m², J_k
/// shaft_stiffness = 5.0e6   # N·m/rad, k₁
/// mesh_stiffness = 1.0e6    # N·m/rad, k₂
/// damping_ratio = 0.05      # ζ of each coupling
/// dead_band = 9.4e-5        # rad, the full width 2b
/// ```
pub const IDENTIFIED_DRIVE: [&str; 6] = [
    "rotor_inertia",
    "worm_inertia",
    "shaft_stiffness",
    "mesh_stiffness",
    "damping_ratio",
    "dead_band",
];

/// `onto` with the fields of [`IDENTIFIED_DRIVE`] taken from `from`, through the drive's serde
/// form (so the list of names is the only thing written here).
///
/// # Errors
/// The drive's serde form cannot be built (not for a `Drive`: every field is a number).
pub fn with_identified(onto: &Drive, from: &Drive) -> Result<Drive, ModelError> {
    let encode = |e: toml::ser::Error| ModelError::Encode(std::sync::Arc::new(e));
    let from = toml::Table::try_from(from).map_err(encode)?;
    let mut table = toml::Table::try_from(onto).map_err(encode)?;
    for key in IDENTIFIED_DRIVE {
        if let Some(v) = from.get(key) {
            table.insert(key.to_string(), v.clone());
        }
    }
    toml::Value::Table(table)
        .try_into()
        .map_err(|e| ModelError::Parse(std::sync::Arc::new(e)))
}

/// The fields of [`IDENTIFIED_DRIVE`] of `drive`, by name, in that order.
///
/// # Errors
/// The drive's serde form cannot be built (not for a `Drive`: every field is a number).
pub fn identified_fields(drive: &Drive) -> Result<Vec<(&'static str, f64)>, ModelError> {
    let table =
        toml::Table::try_from(drive).map_err(|e| ModelError::Encode(std::sync::Arc::new(e)))?;
    Ok(IDENTIFIED_DRIVE
        .into_iter()
        .map(|key| {
            let value = table.get(key).and_then(toml::Value::as_float);
            (key, value.unwrap_or(f64::NAN))
        })
        .collect())
}

/// The model file's `[drive]` section: the drive's serde form, restricted to
/// [`IDENTIFIED_DRIVE`] in that order; every one of them must be present and no other key.
mod drive_section {
    use super::{Deserialize, Deserializer, Drive, IDENTIFIED_DRIVE, Serializer};
    use serde::de::Error as _;
    use serde::ser::{Error as _, SerializeMap as _};

    pub fn serialize<S: Serializer>(drive: &Option<Drive>, s: S) -> Result<S::Ok, S::Error> {
        let Some(drive) = drive else {
            return s.serialize_none();
        };
        let table = toml::Table::try_from(drive).map_err(S::Error::custom)?;
        let mut map = s.serialize_map(Some(IDENTIFIED_DRIVE.len()))?;
        for key in IDENTIFIED_DRIVE {
            let value = table
                .get(key)
                .ok_or_else(|| S::Error::custom(format!("the drive has no field `{key}`")))?;
            map.serialize_entry(key, value)?;
        }
        map.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Drive>, D::Error> {
        let given = toml::Table::deserialize(d)?;
        if let Some(key) = given
            .keys()
            .find(|k| !IDENTIFIED_DRIVE.contains(&k.as_str()))
        {
            return Err(D::Error::unknown_field(key, &IDENTIFIED_DRIVE));
        }
        let mut table = toml::Table::try_from(Drive::DEFAULT).map_err(D::Error::custom)?;
        for key in IDENTIFIED_DRIVE {
            let value = given.get(key).ok_or_else(|| D::Error::missing_field(key))?;
            table.insert(key.to_string(), value.clone());
        }
        toml::Value::Table(table)
            .try_into()
            .map(Some)
            .map_err(D::Error::custom)
    }
}

/// A model file that cannot be used.
#[derive(Debug, Clone)]
pub enum ModelError {
    /// The file could not be read or written.
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// Reading or writing: `read` or `write`.
        action: &'static str,
        /// The cause (shared, so the error stays cheap to clone).
        source: std::sync::Arc<std::io::Error>,
    },
    /// Not valid TOML, or a field missing or of the wrong type (the parser's message names
    /// it).
    Parse(std::sync::Arc<toml::de::Error>),
    /// The model could not be written as TOML.
    Encode(std::sync::Arc<toml::ser::Error>),
    /// A field is NaN or infinite.
    NotFinite(String),
    /// A field outside its [`limits`] range.
    OutOfRange {
        /// Dotted path of the field.
        field: String,
        /// The value in the file.
        value: f64,
        /// The valid range, as text.
        range: String,
    },
    /// The file is longer than a model file can be.
    TooLarge {
        /// The file.
        path: std::path::PathBuf,
        /// The limit, bytes.
        limit: u64,
    },
    /// A field is out of its domain.
    Invalid {
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        problem: &'static str,
    },
}

impl core::fmt::Display for ModelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Io {
                path,
                action,
                source,
            } => write!(
                f,
                "model file: cannot {action} {}: {source}",
                path.display()
            ),
            Self::Parse(e) => write!(f, "model file: {}", e.to_string().trim_end()),
            Self::Encode(e) => write!(f, "model file: {e}"),
            Self::NotFinite(field) => write!(f, "model file: `{field}` is not finite"),
            Self::Invalid { field, problem } => write!(f, "model file: `{field}` {problem}"),
            Self::OutOfRange {
                field,
                value,
                range,
            } => write!(
                f,
                "model file: `{field}` = {} is out of range (valid: {range})",
                limits::shown(*value)
            ),
            Self::TooLarge { path, limit } => write!(
                f,
                "model file: {} is longer than {limit} bytes: not a model file",
                path.display()
            ),
        }
    }
}

impl std::error::Error for ModelError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(&**source),
            Self::Parse(e) => Some(&**e),
            Self::Encode(e) => Some(&**e),
            Self::NotFinite(_)
            | Self::Invalid { .. }
            | Self::OutOfRange { .. }
            | Self::TooLarge { .. } => None,
        }
    }
}

/// Checks that the friction coefficient `x` (N·m) is within [`limits::FRICTION_TORQUE`] in
/// magnitude, naming `field`.
fn within_friction(x: f64, field: &str) -> Result<(), ModelError> {
    within(&limits::FRICTION_TORQUE, x.abs(), x, field)
}

/// Checks `checked` against `limit`, reporting `value` at `field`.
fn within(
    limit: &limits::Limit<f64>,
    checked: f64,
    value: f64,
    field: &str,
) -> Result<(), ModelError> {
    limit
        .check(checked)
        .map(drop)
        .map_err(|e| ModelError::OutOfRange {
            field: field.to_string(),
            value,
            range: e.range,
        })
}

fn finite(x: f64, field: &str) -> Result<(), ModelError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ModelError::NotFinite(field.to_string()))
    }
}

impl IdentifiedModel {
    /// The model of known plant parameters (the "true model"): `J` and the four profiles with
    /// the preload drag folded into their means.
    pub fn of_params(params: &Params) -> Self {
        let pre = params.friction.preload_drag;
        let with_preload = |p: &Profile| p.with_mean(p.mean() + pre);
        let worm = |w: &WormFriction| WormModel {
            static_friction: with_preload(&w.static_friction),
            dynamic_friction: with_preload(&w.dynamic_friction),
        };
        Self {
            format: FORMAT,
            inertia: params.inertia,
            teeth: params.teeth,
            worm_a: worm(&params.friction.worm_a),
            worm_b: worm(&params.friction.worm_b),
            report: None,
            drive: None,
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.format != FORMAT {
            return Err(ModelError::Invalid {
                field: "format".into(),
                problem: "is not a model format this version reads (1)",
            });
        }
        finite(self.inertia, "inertia")?;
        if self.inertia <= 0.0 {
            return Err(ModelError::Invalid {
                field: "inertia".into(),
                problem: "must be positive",
            });
        }
        within(&limits::INERTIA, self.inertia, self.inertia, "inertia")?;
        if self.teeth == 0 {
            return Err(ModelError::Invalid {
                field: "teeth".into(),
                problem: "must be at least 1",
            });
        }
        for (name, w) in [("worm_a", &self.worm_a), ("worm_b", &self.worm_b)] {
            validate_profile(&w.static_friction, &format!("{name}.static_friction"))?;
            validate_profile(&w.dynamic_friction, &format!("{name}.dynamic_friction"))?;
        }
        if let Some(d) = &self.drive {
            for (key, v) in identified_fields(d)? {
                finite(v, &format!("drive.{key}"))?;
            }
            let mut params = compliant::Params::DEFAULT;
            params.rigid.inertia = self.inertia;
            params.drive = with_identified(&params.drive, d)?;
            params.validate().map_err(|e| ModelError::Invalid {
                field: e.field().to_string(),
                problem: match e {
                    ParamError::NotPositive(_) => "must be positive",
                    _ => {
                        "is out of range (the rotor and the worms must leave the wheel a \
                          positive share of `inertia`)"
                    }
                },
            })?;
        }
        Ok(())
    }

    /// The design parameters: `base` (period, encoder, actuator, friction model options) with
    /// this model's inertia, teeth and profiles, and no separate preload drag.
    ///
    /// # Errors
    /// The first invalid field of the model, or of the resulting parameters (for instance
    /// dynamic friction above static friction somewhere), named as in the model file.
    pub fn to_params(&self, base: &Params) -> Result<Params, ModelError> {
        self.validate()?;
        let worm = |w: &WormModel| WormFriction {
            static_friction: w.static_friction,
            dynamic_friction: w.dynamic_friction,
        };
        let mut p = *base;
        p.inertia = self.inertia;
        p.teeth = self.teeth;
        p.friction.worm_a = worm(&self.worm_a);
        p.friction.worm_b = worm(&self.worm_b);
        p.friction.preload_drag = 0.0;
        p.validate().map_err(|e| ModelError::Invalid {
            field: e.field().trim_start_matches("friction.").to_string(),
            problem: match e {
                ParamError::DynamicAboveStatic(_) => {
                    "has dynamic friction above static friction somewhere"
                }
                ParamError::NegativeFriction(_) => "can become negative",
                _ => "is out of range",
            },
        })?;
        Ok(p)
    }

    /// The compliant design parameters: `base` with [`IdentifiedModel::to_params`] of its rigid part and
    /// this model's drive.
    ///
    /// # Errors
    /// As [`IdentifiedModel::to_params`]; [`ModelError::Invalid`] at `drive` when the model has no
    /// drive section (it was identified without a motor encoder).
    pub fn to_compliant_params(
        &self,
        base: &compliant::Params,
    ) -> Result<compliant::Params, ModelError> {
        let rigid = self.to_params(&base.rigid)?;
        let drive = self.drive.ok_or(ModelError::Invalid {
            field: "drive".into(),
            problem: "is missing: the model was identified without a motor encoder",
        })?;
        let params = compliant::Params {
            rigid,
            drive: with_identified(&base.drive, &drive)?,
        };
        params.validate().map_err(|e| ModelError::Invalid {
            field: e.field().to_string(),
            problem: "is out of range",
        })?;
        Ok(params)
    }

    /// Parses and validates a model from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, ModelError> {
        let model: Self =
            toml::from_str(text).map_err(|e| ModelError::Parse(std::sync::Arc::new(e)))?;
        model.validate()?;
        Ok(model)
    }

    /// The model as TOML text.
    pub fn to_toml_string(&self) -> Result<String, ModelError> {
        let body = toml::to_string(self).map_err(|e| ModelError::Encode(std::sync::Arc::new(e)))?;
        Ok(format!(
            "# twinworm identified model (twinworm-lab {}).\n\
             # Units: inertia kg*m^2 at the worm wheel; friction N*m; phases rad.\n\
             # Profiles: T(theta) = mean + sum amplitude*cos(order*theta - phase), preload included.\n\
             # Worm A carries positive torque, worm B negative.\n{body}",
            env!("CARGO_PKG_VERSION")
        ))
    }

    /// Reads and validates the model file at `path`; a file (or stream, such as a device)
    /// longer than [`limits::MODEL_FILE_BYTES`] is refused without being read whole.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        use std::io::Read as _;
        let io = |e: std::io::Error| ModelError::Io {
            path: path.to_path_buf(),
            action: "read",
            source: std::sync::Arc::new(e),
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let mut bytes = Vec::new();
        file.take(limits::MODEL_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.len() as u64 > limits::MODEL_FILE_BYTES {
            return Err(ModelError::TooLarge {
                path: path.to_path_buf(),
                limit: limits::MODEL_FILE_BYTES,
            });
        }
        let text = String::from_utf8(bytes).map_err(|_| ModelError::Invalid {
            field: "(file)".into(),
            problem: "is not UTF-8 text",
        })?;
        Self::from_toml_str(&text)
    }

    /// Writes the model file at `path`, replacing an existing one only once the new one is
    /// complete ([`twinworm_mcap::output::write`]).
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        twinworm_mcap::output::write(path, self.to_toml_string()?).map_err(|e| ModelError::Io {
            path: path.to_path_buf(),
            action: "write",
            source: std::sync::Arc::new(e),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_physical_values_are_refused_by_name_and_range() {
        let text = IdentifiedModel::of_params(&Params::default())
            .to_toml_string()
            .unwrap();
        let e = IdentifiedModel::from_toml_str(&text.replace("inertia = 1.62", "inertia = 1e300"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("`inertia` = 1e300"), "{e}");
        assert!(e.contains("0.0001 to 10000 kg·m²"), "{e}");
        let e = IdentifiedModel::from_toml_str(&text.replacen("mean = ", "mean = 1e200 + ", 1))
            .map(drop)
            .unwrap_err();
        // TOML has no `+`: a parse error; a plain huge mean is out of range.
        assert!(matches!(e, ModelError::Parse(_)), "{e}");
        let mean_line = text.lines().find(|l| l.starts_with("mean = ")).unwrap();
        let e = IdentifiedModel::from_toml_str(&text.replacen(mean_line, "mean = 1e200", 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("static_friction.mean` = 1e200"), "{e}");
    }

    #[test]
    fn an_endless_or_huge_file_is_refused_before_it_is_read() {
        let e = IdentifiedModel::load(Path::new("/dev/zero")).unwrap_err();
        assert!(matches!(e, ModelError::TooLarge { .. }), "{e}");
        assert!(e.to_string().contains("/dev/zero"), "{e}");
    }

    #[test]
    fn the_true_model_round_trips_through_toml() {
        let m = IdentifiedModel::of_params(&Params::default());
        let text = m.to_toml_string().unwrap();
        assert_eq!(IdentifiedModel::from_toml_str(&text).unwrap(), m);
        assert!(text.contains("inertia = 1.62"), "{text}");
    }

    fn with_drive() -> IdentifiedModel {
        let d = compliant::Drive::DEFAULT;
        IdentifiedModel {
            drive: Some(Drive {
                rotor_inertia: 0.81,
                worm_inertia: 0.49,
                shaft_stiffness: 4.9e6,
                mesh_stiffness: 1.02e6,
                damping_ratio: 0.051,
                dead_band: d.dead_band * 1.01,
                ..d
            }),
            ..IdentifiedModel::of_params(&Params::default())
        }
    }

    #[test]
    fn the_drive_section_round_trips_and_reaches_the_compliant_design() {
        let m = with_drive();
        let text = m.to_toml_string().unwrap();
        assert!(text.contains("[drive]"), "{text}");
        let back = IdentifiedModel::from_toml_str(&text).unwrap();
        assert_eq!(back, m);
        let base = compliant::Params::DEFAULT;
        let p = back.to_compliant_params(&base).unwrap();
        let d = m.drive.unwrap();
        assert_eq!(p.drive.rotor_inertia, d.rotor_inertia);
        assert_eq!(p.drive.mesh_stiffness, d.mesh_stiffness);
        assert_eq!(p.drive.dead_band, d.dead_band);
        // What the identification does not measure comes from the base.
        assert_eq!(p.drive.rotor_friction, base.drive.rotor_friction);
        assert_eq!(p.rigid.inertia, m.inertia);
        // Without the section the compliant design is refused, by name.
        let e = IdentifiedModel::of_params(&Params::default())
            .to_compliant_params(&base)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`drive` is missing"), "{e}");
    }

    /// The section is the drive's serde form cut to the identified fields: the same six
    /// lines, in the same order, as the file format has always had.
    #[test]
    fn the_drive_section_holds_the_identified_fields_in_order() {
        let text = with_drive().to_toml_string().unwrap();
        let section: Vec<&str> = text
            .lines()
            .skip_while(|l| *l != "[drive]")
            .skip(1)
            .take_while(|l| !l.is_empty() && !l.starts_with('['))
            .collect();
        let keys: Vec<&str> = section
            .iter()
            .map(|l| l.split(" = ").next().unwrap_or(""))
            .collect();
        assert_eq!(keys, IDENTIFIED_DRIVE);
        assert!(section.contains(&"shaft_stiffness = 4900000.0"), "{text}");
        assert!(section.contains(&"damping_ratio = 0.051"), "{text}");
        // A missing field is named, as the former struct's parser named it.
        let e = IdentifiedModel::from_toml_str(&text.replace("damping_ratio = 0.051\n", ""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing field `damping_ratio`"), "{e}");
    }

    #[test]
    fn a_bad_drive_section_is_refused_by_name() {
        let text = with_drive().to_toml_string().unwrap();
        let cases = [
            (
                "rotor_inertia = 0.81",
                "rotor_inertia = -0.81",
                "drive.rotor_inertia",
            ),
            (
                "worm_inertia = 0.49",
                "worm_inertia = 0.9",
                "drive.worm_inertia",
            ),
            (
                "shaft_stiffness = 4900000.0",
                "shaft_stiffness = nan",
                "drive.shaft_stiffness",
            ),
            (
                "damping_ratio = 0.051",
                "damping_ratio = 7.0",
                "drive.damping_ratio",
            ),
            (
                "damping_ratio = 0.051",
                "damping_ratio = 0.051\nbacklash = 1.0",
                "backlash",
            ),
        ];
        for (from, to, field) in cases {
            assert!(text.contains(from), "{from} not in {text}");
            let e = IdentifiedModel::from_toml_str(&text.replace(from, to))
                .unwrap_err()
                .to_string();
            assert!(e.contains(field), "{to}: {e}");
        }
    }

    #[test]
    fn design_params_reproduce_the_nominal_friction() {
        let truth = Params::default();
        let p = IdentifiedModel::of_params(&truth)
            .to_params(&Params::default())
            .unwrap();
        for i in 0..200 {
            let th = 0.031 * f64::from(i);
            let (a, b) = (
                p.nominal_static_friction(th),
                truth.nominal_static_friction(th),
            );
            assert!((a - b).abs() < 1e-12, "{a} {b}");
        }
        assert_eq!(p.friction.preload_drag, 0.0);
    }

    fn without(text: &str, line_start: &str) -> String {
        text.lines()
            .filter(|l| !l.starts_with(line_start))
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn a_missing_field_is_named() {
        let text = IdentifiedModel::of_params(&Params::default())
            .to_toml_string()
            .unwrap();
        let err = IdentifiedModel::from_toml_str(&without(&text, "inertia")).unwrap_err();
        assert!(matches!(err, ModelError::Parse(_)));
        assert!(err.to_string().contains("missing field `inertia`"), "{err}");
    }

    #[test]
    fn a_nan_field_is_named() {
        let text = IdentifiedModel::of_params(&Params::default())
            .to_toml_string()
            .unwrap();
        let err = IdentifiedModel::from_toml_str(&text.replace("inertia = 1.62", "inertia = nan"))
            .unwrap_err();
        assert!(
            matches!(&err, ModelError::NotFinite(f) if f == "inertia"),
            "{err}"
        );
        let mut m = IdentifiedModel::of_params(&Params::default());
        m.worm_b.static_friction.harmonics_mut()[1].amplitude = f64::NAN;
        let text = m.to_toml_string().unwrap();
        let err = IdentifiedModel::from_toml_str(&text).unwrap_err();
        assert_eq!(
            err.to_string(),
            "model file: `worm_b.static_friction.harmonics[1].amplitude` is not finite"
        );
    }

    #[test]
    fn dynamic_above_static_is_refused_by_worm() {
        let mut m = IdentifiedModel::of_params(&Params::default());
        m.worm_a.dynamic_friction = m
            .worm_a
            .dynamic_friction
            .with_mean(m.worm_a.static_friction.mean() * 1.5);
        let err = m.to_params(&Params::default()).unwrap_err();
        assert!(err.to_string().contains("`worm_a`"), "{err}");
    }

    #[test]
    fn garbage_is_a_parse_error_not_a_panic() {
        for text in [
            "",
            "inertia = ",
            "[worm_a",
            "format = 1\ninertia = \"heavy\"",
        ] {
            assert!(
                matches!(
                    IdentifiedModel::from_toml_str(text),
                    Err(ModelError::Parse(_))
                ),
                "{text}"
            );
        }
    }
}
