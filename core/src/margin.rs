//! The margin monitor: cross-track error plus position uncertainty against the current leg's
//! corridor half-width, graded with hysteresis.
//!
//! With `xte` the estimated horizontal distance from the leg's centreline, `σ` the position
//! uncertainty (the budget's `e_pos`) and `w` the leg's half-width, the true position may be
//! outside the corridor once `xte + σ ≥ w`: a breach. The monitor grades the *usage* of the
//! tracking allowance, `u = xte/(w − σ)` (breach at `u ≥ 1`, the same condition), so that a
//! vehicle on the centreline is always `Normal` and caution/warning fire at the configured
//! fractions of the room actually left for tracking. A level is left only when the usage falls
//! below its threshold minus the hysteresis, one level at a time, so alarms do not chatter.

use crate::autopilot::MarginLevel;
use crate::mission::FailsafeConfig;

/// Result of one margin update.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MarginReading {
    /// Level after hysteresis.
    pub level: MarginLevel,
    /// Fraction of the tracking allowance `w − σ` used by the cross-track error (≥ 1 = breach).
    pub usage: f32,
    /// Metres left before a breach: `w − σ − xte` (negative once breached).
    pub margin: f32,
}

/// Margin monitor state (the current level).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MarginMonitor {
    level: MarginLevel,
}

fn threshold(level: MarginLevel, cfg: &FailsafeConfig) -> f32 {
    match level {
        MarginLevel::Normal => 0.0,
        MarginLevel::Caution => cfg.caution,
        MarginLevel::Warning => cfg.warning,
        MarginLevel::Breach => 1.0,
    }
}

fn raw_level(usage: f32, cfg: &FailsafeConfig) -> MarginLevel {
    if usage >= 1.0 || usage.is_nan() {
        MarginLevel::Breach
    } else if usage >= cfg.warning {
        MarginLevel::Warning
    } else if usage >= cfg.caution {
        MarginLevel::Caution
    } else {
        MarginLevel::Normal
    }
}

impl MarginMonitor {
    /// A monitor at `Normal`.
    pub const fn new() -> Self {
        Self {
            level: MarginLevel::Normal,
        }
    }

    /// The current level.
    pub fn level(&self) -> MarginLevel {
        self.level
    }

    /// Updates with the cross-track error `xte`, uncertainty `sigma` and half-width `w`.
    pub fn update(&mut self, xte: f32, sigma: f32, w: f32, cfg: &FailsafeConfig) -> MarginReading {
        let allowance = w - sigma;
        let usage = if allowance > 0.0 {
            xte / allowance
        } else {
            f32::INFINITY
        };
        let raw = raw_level(usage, cfg);
        if raw > self.level {
            self.level = raw;
        } else {
            // Step down one level at a time, each only past its hysteresis band.
            while self.level > raw && usage < threshold(self.level, cfg) - cfg.hysteresis {
                self.level = match self.level {
                    MarginLevel::Breach => MarginLevel::Warning,
                    MarginLevel::Warning => MarginLevel::Caution,
                    _ => MarginLevel::Normal,
                };
            }
        }
        MarginReading {
            level: self.level,
            usage,
            margin: allowance - xte,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rises_immediately_and_falls_with_hysteresis() {
        let cfg = FailsafeConfig::default(); // caution 0.5, warning 0.75, hysteresis 0.1
        let mut m = MarginMonitor::new();
        // w = 7.75, σ = 4 → allowance 3.75 m.
        let at = |u: f32| u * 3.75;
        assert_eq!(
            m.update(at(0.2), 4.0, 7.75, &cfg).level,
            MarginLevel::Normal
        );
        assert_eq!(
            m.update(at(0.55), 4.0, 7.75, &cfg).level,
            MarginLevel::Caution
        );
        assert_eq!(
            m.update(at(0.45), 4.0, 7.75, &cfg).level,
            MarginLevel::Caution
        );
        assert_eq!(
            m.update(at(0.39), 4.0, 7.75, &cfg).level,
            MarginLevel::Normal
        );
        assert_eq!(
            m.update(at(1.01), 4.0, 7.75, &cfg).level,
            MarginLevel::Breach
        );
        assert_eq!(
            m.update(at(0.95), 4.0, 7.75, &cfg).level,
            MarginLevel::Breach
        );
        assert_eq!(
            m.update(at(0.85), 4.0, 7.75, &cfg).level,
            MarginLevel::Warning
        );
        assert_eq!(
            m.update(at(0.1), 4.0, 7.75, &cfg).level,
            MarginLevel::Normal
        );
        // No allowance at all is a breach.
        assert_eq!(m.update(0.0, 4.0, 3.0, &cfg).level, MarginLevel::Breach);
        let r = m.update(f32::NAN, 4.0, 7.75, &cfg);
        assert_eq!(r.level, MarginLevel::Breach);
    }
}
