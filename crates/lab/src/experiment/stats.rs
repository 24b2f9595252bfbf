//! Statistics of final errors, as Table 1 reports them.

/// Per class and controller: the figures of Table 1 and a few more.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Moves.
    pub moves: usize,
    /// "Average": mean signed final error, counts.
    pub mean: f64,
    /// "Avg Deviation": mean `|e − mean|`, counts (repeatability).
    pub average_deviation: f64,
    /// Mean `|e|`, counts.
    pub mean_abs: f64,
    /// Largest `|e|`, counts.
    pub max_abs: i64,
    /// Share of moves ending within ±1 count, in `[0, 1]`.
    pub within_one: f64,
    /// Moves in which the limit cycle rule fired.
    pub limit_cycles: usize,
    /// Mean settling time of the moves that settled within ±1 count, s (`None` if none did).
    pub mean_settling: Option<f64>,
    /// Moves that ended with a latched fault.
    pub faults: usize,
}

impl Stats {
    /// Statistics of final errors alone (counts).
    pub fn from_errors(errors: &[i64]) -> Self {
        let n = errors.len();
        if n == 0 {
            return Self::default();
        }
        let nf = n as f64;
        let mean = errors.iter().map(|&e| e as f64).sum::<f64>() / nf;
        Self {
            moves: n,
            mean,
            average_deviation: errors.iter().map(|&e| (e as f64 - mean).abs()).sum::<f64>() / nf,
            mean_abs: errors.iter().map(|&e| (e as f64).abs()).sum::<f64>() / nf,
            max_abs: errors.iter().map(|e| e.abs()).max().unwrap_or(0),
            within_one: errors.iter().filter(|e| e.abs() <= 1).count() as f64 / nf,
            ..Self::default()
        }
    }

    /// Statistics of whole moves; `period` (s) converts settling ticks to seconds.
    pub fn from_moves(moves: &[twinworm_control::run::MoveResult<f64>], period: f64) -> Self {
        let errors: Vec<i64> = moves.iter().map(|m| m.final_error).collect();
        let settled: Vec<f64> = moves
            .iter()
            .filter_map(|m| m.settling_tick)
            .map(|t| f64::from(t) * period)
            .collect();
        Self {
            limit_cycles: moves.iter().filter(|m| m.limit_cycle).count(),
            faults: moves.iter().filter(|m| m.fault.is_some()).count(),
            mean_settling: (!settled.is_empty())
                .then(|| settled.iter().sum::<f64>() / settled.len() as f64),
            ..Self::from_errors(&errors)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_of_a_hand_example() {
        let s = Stats::from_errors(&[2, -2, 0, 4]);
        assert_eq!(s.mean, 1.0);
        assert_eq!(s.average_deviation, (1.0 + 3.0 + 1.0 + 3.0) / 4.0);
        assert_eq!(s.mean_abs, 2.0);
        assert_eq!(s.max_abs, 4);
        assert_eq!(s.within_one, 0.25);
    }

    #[test]
    fn no_moves_gives_zeros_not_nan() {
        let s = Stats::from_errors(&[]);
        assert_eq!((s.moves, s.mean), (0, 0.0));
    }
}
