//! The error of parameter validation.

use core::fmt;

/// An invalid parameter, naming the field (dotted path from [`Params`](crate::Params)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamError {
    /// NaN or infinite.
    NotFinite(&'static str),
    /// Zero or negative where a positive value is needed (inertia, period, gains, band...).
    NotPositive(&'static str),
    /// Negative where zero is allowed (drag, viscous coefficient, noise...).
    Negative(&'static str),
    /// Outside its documented range (DAC bits, harmonic order, variation...).
    OutOfRange(&'static str),
    /// A `min`/`max` pair in the wrong order (the DAC voltage range).
    InvertedLimits(&'static str),
    /// A friction profile that can become negative (`m < Σ|aᵢ|`).
    NegativeFriction(&'static str),
    /// A worm whose dynamic friction may exceed its static friction (plus `B·DV`) somewhere.
    DynamicAboveStatic(&'static str),
    /// An integration sub-step too long for the stiffness it must resolve (LuGre).
    StepTooLarge(&'static str),
}

impl ParamError {
    /// The offending field.
    pub const fn field(&self) -> &'static str {
        match *self {
            Self::NotFinite(f)
            | Self::NotPositive(f)
            | Self::Negative(f)
            | Self::OutOfRange(f)
            | Self::InvertedLimits(f)
            | Self::NegativeFriction(f)
            | Self::DynamicAboveStatic(f)
            | Self::StepTooLarge(f) => f,
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self {
            Self::NotFinite(_) => "must be finite",
            Self::NotPositive(_) => "must be positive",
            Self::Negative(_) => "must not be negative",
            Self::OutOfRange(_) => "is out of range",
            Self::InvertedLimits(_) => "has its lower limit at or above its upper limit",
            Self::NegativeFriction(_) => "can become negative (mean below the sum of amplitudes)",
            Self::DynamicAboveStatic(_) => "has dynamic friction that may exceed static friction",
            Self::StepTooLarge(_) => "is too long for the stiffness it integrates",
        };
        write!(f, "{} {what}", self.field())
    }
}

impl core::error::Error for ParamError {}

/// A profile with more harmonics than it holds is out of range.
impl From<twinworm_profile::TooManyHarmonics> for ParamError {
    fn from(_: twinworm_profile::TooManyHarmonics) -> Self {
        Self::OutOfRange("profile.harmonics")
    }
}

/// `Ok` if `x` is finite, else the error naming `field`.
pub(crate) fn finite(x: f64, field: &'static str) -> Result<(), ParamError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ParamError::NotFinite(field))
    }
}

/// `Ok` if `x` is finite and positive, else the error naming `field`.
pub(crate) fn positive(x: f64, field: &'static str) -> Result<(), ParamError> {
    finite(x, field)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(ParamError::NotPositive(field))
    }
}

/// `Ok` if `x` is finite and not negative, else the error naming `field`.
pub(crate) fn non_negative(x: f64, field: &'static str) -> Result<(), ParamError> {
    finite(x, field)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::Negative(field))
    }
}
