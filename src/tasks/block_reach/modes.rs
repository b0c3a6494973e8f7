//! The path modes of block reach's demonstrator, and how one is drawn.

use rand::Rng;
use rand::distr::Distribution;
use rand::distr::weighted::WeightedIndex;

use crate::settings::{DemoModes, ModeSettings};

/// The path modes of the demonstrator's mixture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Mode {
    /// Straight to the target.
    Direct,
    /// Swinging wide, away from the other block: legible.
    Wide,
    /// Swinging toward the other block first: misleading.
    Toward,
    /// Arcing high over the straight line.
    HighArc,
}

impl Mode {
    pub const ALL: [Mode; 4] = [Mode::Direct, Mode::Wide, Mode::Toward, Mode::HighArc];

    /// The key of the mode in `[demos.modes]`, stored as the demo's `mode` attribute.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Direct => "direct",
            Mode::Wide => "wide",
            Mode::Toward => "toward",
            Mode::HighArc => "high_arc",
        }
    }

    /// Its settings.
    pub fn settings(self, modes: &DemoModes) -> &ModeSettings {
        match self {
            Mode::Direct => &modes.direct,
            Mode::Wide => &modes.wide,
            Mode::Toward => &modes.toward,
            Mode::HighArc => &modes.high_arc,
        }
    }

    /// A mode drawn with probability proportional to its weight.
    ///
    /// # Panics
    /// If no weight is positive (validated settings have one).
    pub fn draw(modes: &DemoModes, rng: &mut impl Rng) -> Self {
        let weights = Self::ALL.map(|mode| mode.settings(modes).weight);
        let index = WeightedIndex::new(weights).expect("validated mode weights");
        Self::ALL[index.sample(rng)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn modes_are_drawn_in_proportion_to_their_weights() {
        let mut modes = DemoModes::default();
        (modes.direct.weight, modes.wide.weight) = (3.0, 1.0);
        (modes.toward.weight, modes.high_arc.weight) = (0.0, 0.0);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let draws: Vec<Mode> = (0..4000).map(|_| Mode::draw(&modes, &mut rng)).collect();
        let direct = draws.iter().filter(|&&mode| mode == Mode::Direct).count();
        // 3 / (3 + 1) = 0.75; binomial std √(4000 · 0.75 · 0.25) ≈ 27, so ±120 is > 4 std.
        assert!((direct as i64 - 3000).abs() < 120, "{direct}");
        assert!(
            draws
                .iter()
                .all(|mode| matches!(mode, Mode::Direct | Mode::Wide))
        );
    }
}
