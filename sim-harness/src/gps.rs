//! GPS position error calibrated to a circular error probable (CEP).
//!
//! For a circular Gaussian horizontal error with per-axis standard deviation `σ`, half of the
//! fixes fall within `CEP = σ·√(2 ln 2) ≈ 1.1774 σ`; so `σ = CEP / 1.1774`. The error is the sum
//! of a constant bias per flight (drawn once, `N(0, σ_b²)` per axis) and a first-order
//! Gauss–Markov process (`n(k+1) = φ n(k) + √(1−φ²) σ_n w(k)`, `φ = exp(−T/τ)`, `w ~ N(0,1)`)
//! started from its stationary distribution, with `σ_b² + σ_n² = σ²`. At every instant the error
//! is therefore `N(0, σ²)` per horizontal axis and its radial median is the CEP; consecutive
//! fixes are correlated over `τ`, as a real receiver's are. The vertical axis uses
//! `σ_z = vertical_ratio · σ`.
//!
//! The receiver delivers a fix every `fix_period` (10 Hz by default); the error is held between
//! fixes. The estimate the core receives is `truth + error`.

use rand::Rng;
use rand_distr::StandardNormal;

use crate::math::V3;

/// `√(2 ln 2)`: CEP of a unit circular Gaussian.
pub const CEP_PER_SIGMA: f64 = 1.177_410_022_515_474_6;

/// Configuration of the GPS error model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GpsConfig {
    /// Horizontal circular error probable, metres (the paper: 2 m). Zero (or less) disables the
    /// error.
    pub cep: f64,
    /// Fraction of the per-axis variance that is constant bias (the rest is correlated noise).
    pub bias_fraction: f64,
    /// Correlation time `τ` of the Gauss–Markov part, seconds.
    pub correlation_time: f64,
    /// Vertical standard deviation as a multiple of the horizontal per-axis one.
    pub vertical_ratio: f64,
    /// Time between fixes, s: the error is held between fixes (a receiver's 5–10 Hz rate);
    /// zero or less updates it every control period.
    pub fix_period: f64,
}

impl Default for GpsConfig {
    /// The paper's CEP of 2 m; half the variance as bias, 30 s correlation, vertical 1.5× worse,
    /// fixes at 10 Hz.
    fn default() -> Self {
        Self {
            cep: 2.0,
            bias_fraction: 0.5,
            correlation_time: 30.0,
            vertical_ratio: 1.5,
            fix_period: 0.1,
        }
    }
}

impl GpsConfig {
    /// No GPS error at all (the estimate is the truth).
    pub const PERFECT: Self = Self {
        cep: 0.0,
        bias_fraction: 0.5,
        correlation_time: 30.0,
        vertical_ratio: 1.5,
        fix_period: 0.1,
    };

    /// Horizontal per-axis standard deviation `σ = CEP / 1.1774`.
    pub fn sigma(&self) -> f64 {
        self.cep / CEP_PER_SIGMA
    }
}

/// The running error of one receiver.
#[derive(Debug, Clone, Copy)]
pub struct GpsError {
    bias: V3,
    /// Per-axis standard deviations of the bias.
    bias_sigma: V3,
    noise: V3,
    /// `φ = exp(−T/τ)`.
    phi: f64,
    /// Per-axis innovation standard deviations `√(1−φ²) σ_n`.
    drive: V3,
    /// Control periods per fix, and periods left until the next one.
    steps_per_fix: u32,
    countdown: u32,
    enabled: bool,
}

impl GpsError {
    /// Draws the bias and the initial (stationary) correlated noise for a flight stepped at `dt`.
    pub fn new<R: Rng>(config: &GpsConfig, dt: f64, rng: &mut R) -> Self {
        let sigma = config.sigma();
        let enabled = sigma > 0.0;
        let frac = config.bias_fraction.clamp(0.0, 1.0);
        let axis = [sigma, sigma, sigma * config.vertical_ratio];
        let mut bias = [0.0; 3];
        let mut bias_sigma = [0.0; 3];
        let mut noise = [0.0; 3];
        let mut drive = [0.0; 3];
        let steps_per_fix = if config.fix_period > dt {
            (config.fix_period / dt).round().max(1.0) as u32
        } else {
            1
        };
        let fix_dt = dt * f64::from(steps_per_fix);
        let phi = if config.correlation_time > 0.0 {
            (-fix_dt / config.correlation_time).exp()
        } else {
            0.0
        };
        if enabled {
            for i in 0..3 {
                let sb = axis[i] * frac.sqrt();
                bias_sigma[i] = sb;
                let sn = axis[i] * (1.0 - frac).sqrt();
                bias[i] = sb * rng.sample::<f64, _>(StandardNormal);
                noise[i] = sn * rng.sample::<f64, _>(StandardNormal);
                drive[i] = sn * (1.0 - phi * phi).sqrt();
            }
        }
        Self {
            bias,
            bias_sigma,
            noise,
            phi,
            drive,
            steps_per_fix,
            countdown: steps_per_fix,
            enabled,
        }
    }

    /// The current error (bias + correlated noise), metres.
    #[inline]
    pub fn error(&self) -> V3 {
        [
            self.bias[0] + self.noise[0],
            self.bias[1] + self.noise[1],
            self.bias[2] + self.noise[2],
        ]
    }

    /// A jump: the bias is drawn again from its distribution, at once (as when the receiver
    /// changes the satellites of its solution). The error stays `N(0, σ²)` per axis.
    pub fn redraw_bias<R: Rng>(&mut self, rng: &mut R) {
        for i in 0..3 {
            self.bias[i] = self.bias_sigma[i] * rng.sample::<f64, _>(StandardNormal);
        }
    }

    /// Advances by one control period (a new fix every `steps_per_fix` periods).
    #[inline]
    pub fn step<R: Rng>(&mut self, rng: &mut R) {
        if !self.enabled {
            return;
        }
        self.countdown -= 1;
        if self.countdown > 0 {
            return;
        }
        self.countdown = self.steps_per_fix;
        for i in 0..3 {
            let w: f64 = rng.sample(StandardNormal);
            self.noise[i] = self.phi * self.noise[i] + self.drive[i] * w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn perfect_gps_has_no_error() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut g = GpsError::new(&GpsConfig::PERFECT, 0.01, &mut rng);
        g.step(&mut rng);
        assert_eq!(g.error(), [0.0; 3]);
    }

    #[test]
    fn noise_is_correlated_over_tau() {
        let cfg = GpsConfig {
            bias_fraction: 0.0,
            ..GpsConfig::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut g = GpsError::new(&cfg, 0.01, &mut rng);
        let e0 = g.error();
        g.step(&mut rng);
        let e1 = g.error();
        // One 10 ms step of a 30 s process moves the error by ~σ·√(2T/τ) ≈ 0.04 σ.
        let d = (e1[0] - e0[0]).abs();
        assert!(d < 0.2 * cfg.sigma(), "{d}");
    }
}
