//! The vocabulary of the experiments: which controller, which simulator, which friction law
//! and which compliance filter, each with its name on the command line and in files.

/// The controllers compared in Table 1.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Fixed-gain PD with real-axis poles.
    Pd,
    /// One-variable fuzzy adjustable PD.
    Fuzzy1,
    /// Two-variable fuzzy adjustable PD (the paper's "Fuzzy").
    Fuzzy2,
    /// PDF, tuned at one friction-increase position.
    Pdf,
}

impl ControllerKind {
    /// All four, in table order.
    pub const ALL: [Self; 4] = [Self::Pd, Self::Fuzzy1, Self::Fuzzy2, Self::Pdf];

    /// Short name for tables and the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pd => "pd",
            Self::Fuzzy1 => "fuzzy1",
            Self::Fuzzy2 => "fuzzy2",
            Self::Pdf => "pdf",
        }
    }
}

impl core::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name on the command line or in a file that names nothing known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    /// What was asked for: `controller`, `friction model`.
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// The names that exist, as a sentence (`pd, fuzzy1, fuzzy2 or pdf`).
    pub expected: &'static str,
}

impl core::fmt::Display for UnknownName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "unknown {} `{}` (expected {})",
            self.what, self.name, self.expected
        )
    }
}

impl std::error::Error for UnknownName {}

impl core::str::FromStr for ControllerKind {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownName {
                what: "controller",
                name: s.to_string(),
                expected: "pd, fuzzy1, fuzzy2 or pdf",
            })
    }
}

/// Which filter [`Controllers::with_compliance_filter`](super::Controllers::with_compliance_filter)
/// puts on the torque command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ComplianceFilter {
    /// None: the paper's law.
    #[default]
    None,
    /// A notch at the chain's first mode.
    Notch,
    /// A lag whose corners sit below the chain's first mode.
    Lag,
}

/// Which friction law the simulated plant runs (all share the position-dependent profiles).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum FrictionModel {
    /// Karnopp stick-slip with Coulomb sliding friction: the paper's simulation model.
    #[default]
    Karnopp,
    /// Karnopp sticking with a Stribeck curve while sliding (friction falls with speed).
    Stribeck,
    /// LuGre (Canudas de Wit 1995): bristle presliding, Stribeck, frictional memory.
    LuGre,
}

impl FrictionModel {
    /// Name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Karnopp => "karnopp",
            Self::Stribeck => "stribeck",
            Self::LuGre => "lugre",
        }
    }
}

impl core::str::FromStr for FrictionModel {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        [Self::Karnopp, Self::Stribeck, Self::LuGre]
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownName {
                what: "friction model",
                name: s.to_string(),
                expected: "karnopp, stribeck or lugre",
            })
    }
}

/// The simulator a move runs on.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantModel {
    /// The rigid wheel `J·θ'' = T_in − T_fric` (`twinworm_plant::Plant`).
    #[default]
    Rigid,
    /// The three-body compliant drive (`twinworm_plant::compliant::Plant`) with these drive
    /// parameters on top of the rigid plant's; Karnopp friction.
    Compliant(twinworm_plant::compliant::Drive),
}

impl PlantModel {
    /// The compliant drive with its documented defaults.
    pub const COMPLIANT: Self = Self::Compliant(twinworm_plant::compliant::Drive::DEFAULT);

    /// Whether this is the rigid wheel.
    pub fn is_rigid(&self) -> bool {
        matches!(self, Self::Rigid)
    }

    /// Name on the command line and in tables: `rigid` or `compliant`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Rigid => "rigid",
            Self::Compliant(_) => "compliant",
        }
    }
}
