//! The two worms of the twin-worm drive and which of them carries the torque.

/// One of the two worms (twin-worm power flow).
///
/// Worm A drives the wheel while the wheel torque `T_in` is positive, worm B while it is
/// negative ([`Worm::carrying`]); at `T_in = 0` the last control worm stays in mesh. The control
/// worm's profiles set the friction; the load worm's slipping torque clutch adds a constant
/// drag `T_pre`. With the move factor `s` (per-move variation × injected jump):
///
/// ```text
/// T_s,eff(θ) = s·(T_s,w(θ) + T_pre)      T_d,eff(θ) = s·(T_d,w(θ) + T_pre)      w = control worm
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Worm {
    /// Control worm for positive wheel torque.
    A,
    /// Control worm for negative wheel torque.
    B,
}

impl Worm {
    /// The control worm for the wheel torque `torque`: A if positive, B if negative,
    /// `previous` at zero (or NaN).
    ///
    /// ```
    /// use twinworm_plant::Worm;
    /// assert_eq!(Worm::carrying(1.0, Worm::B), Worm::A);
    /// assert_eq!(Worm::carrying(-1.0, Worm::A), Worm::B);
    /// assert_eq!(Worm::carrying(0.0, Worm::B), Worm::B);
    /// ```
    pub fn carrying(torque: f64, previous: Self) -> Self {
        if torque > 0.0 {
            Self::A
        } else if torque < 0.0 {
            Self::B
        } else {
            previous
        }
    }

    pub(crate) const fn index(self) -> usize {
        match self {
            Self::A => 0,
            Self::B => 1,
        }
    }
}
