//! The kinematic state every friction model advances, and its contact at the end of a period.

/// Contact state at the end of a period.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Contact {
    /// Held by static friction: `ω = 0` exactly (LuGre: `|ω| < DV`, presliding).
    Stuck,
    /// Moving (sliding, or breaking away inside the band).
    Sliding,
}

/// Position and velocity of the worm wheel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Angle `θ`, rad (multi-turn).
    pub theta: f64,
    /// Velocity `ω`, rad/s.
    pub omega: f64,
}
