//! Wind felt by one vehicle: a steady wind, the paper's persistent perpendicular gust, and an
//! optional Dryden-like turbulence.
//!
//! **Gust** (docs/method.md, Error budget, `e_wind`): the paper's worst case is a disturbance
//! acceleration `a_w = 0.1 m/s²` perpendicular to the track, sustained while the vehicle flies
//! `d = 50 m` at `vmax = 10 m/s`, i.e. for `D = d / vmax = 5 s`; uncorrected it displaces the
//! vehicle by `½ a_w D² = 1.25 m`. Here the gust is a wind velocity `w_g` that, from each onset,
//! grows at `a_w` perpendicular to the vehicle's *current* horizontal ground track (so it stays
//! perpendicular through turns) for `D` seconds, then decays back to zero at the same rate (a
//! gust leaves no steady wind behind). Onsets start at `first_onset` and repeat every `period`;
//! a period shorter than `2·D` lets gusts pile up into a growing wind.
//!
//! **Turbulence**: each axis is a first-order Gauss–Markov process with the Dryden longitudinal
//! spectrum's correlation `φ = exp(−V T / L)` (the lateral and vertical Dryden filters are second
//! order; the first-order form keeps their intensity and length scale). Intensities and scales
//! follow MIL-F-8785C low altitude from the wind speed at 20 ft.

use rand::Rng;
use rand_distr::StandardNormal;

use crate::math::{V3, norm_xy};

/// Which side of the track a gust pushes towards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum GustSide {
    /// Always to the left of the track.
    Left,
    /// Always to the right.
    Right,
    /// Left, right, left, … from one onset to the next.
    Alternate,
    /// Drawn from the vehicle's seeded RNG at each onset.
    Random,
}

/// The persistent perpendicular gust.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GustConfig {
    /// Disturbance acceleration `a_w`, m/s².
    pub accel: f64,
    /// How long the acceleration is sustained per gust, s.
    pub duration: f64,
    /// Time of the first onset, mission seconds.
    pub first_onset: f64,
    /// Time between onsets, s (0 or negative: a single gust).
    pub period: f64,
    /// Direction of each gust relative to the track.
    pub side: GustSide,
}

impl GustConfig {
    /// The paper's gust: 0.1 m/s² over 50 m at 10 m/s (5 s), from t = 10 s, repeated every 20 s,
    /// alternating sides.
    pub const PAPER: Self = Self {
        accel: 0.1,
        duration: 5.0,
        first_onset: 10.0,
        period: 20.0,
        side: GustSide::Alternate,
    };

    /// Uncorrected displacement of one gust, `½ a_w D²` (the paper's 1.25 m).
    pub fn open_loop_displacement(&self) -> f64 {
        0.5 * self.accel * self.duration * self.duration
    }
}

/// Dryden-like turbulence intensities and length scales.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TurbulenceConfig {
    /// Horizontal intensity `σ_u`, m/s (both horizontal axes).
    pub sigma_horizontal: f64,
    /// Vertical intensity `σ_w`, m/s.
    pub sigma_vertical: f64,
    /// Horizontal length scale `L_u`, m.
    pub length_horizontal: f64,
    /// Vertical length scale `L_w`, m.
    pub length_vertical: f64,
    /// Airspeed used for the spatial-to-temporal conversion, m/s.
    pub airspeed: f64,
}

impl TurbulenceConfig {
    /// MIL-F-8785C low-altitude model: wind `w20` m/s at 20 ft, altitude `h` m (clamped to
    /// ≥ 3 m), flown at `airspeed`.
    pub fn low_altitude(w20: f64, altitude: f64, airspeed: f64) -> Self {
        let h_ft = altitude.max(3.0) / 0.3048;
        let k = 0.177 + 0.000_823 * h_ft;
        let sigma_w = 0.1 * w20;
        Self {
            sigma_horizontal: sigma_w / k.powf(0.4),
            sigma_vertical: sigma_w,
            length_horizontal: h_ft / k.powf(1.2) * 0.3048,
            length_vertical: altitude.max(3.0),
            airspeed,
        }
    }
}

/// Everything that makes the wind of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct WindConfig {
    /// Steady wind velocity, ENU m/s (the direction the air moves *to*).
    pub steady: V3,
    /// The persistent perpendicular gust, if any.
    pub gust: Option<GustConfig>,
    /// Turbulence, if any.
    pub turbulence: Option<TurbulenceConfig>,
}

impl WindConfig {
    /// Steady horizontal wind of `speed` m/s blowing *from* `from_deg` degrees (meteorological:
    /// clockwise from north, 270 = from the west, so the air moves east).
    pub fn from_speed_direction(speed: f64, from_deg: f64) -> Self {
        let r = from_deg.to_radians();
        Self {
            steady: [-speed * r.sin(), -speed * r.cos(), 0.0],
            gust: None,
            turbulence: None,
        }
    }
}

/// Per-vehicle wind state.
#[derive(Debug, Clone, Copy)]
pub struct WindState {
    gust_wind: V3,
    gust_until: f64,
    next_onset: f64,
    gust_sign: f64,
    onsets: u32,
    turb: V3,
    turb_phi: [f64; 2],
    turb_drive: [f64; 2],
    /// Last non-degenerate horizontal track direction (unit), for perpendicular gusts.
    track: [f64; 2],
}

impl WindState {
    /// Starts the wind of one vehicle; the turbulence is drawn from its stationary distribution.
    pub fn new<R: Rng>(config: &WindConfig, dt: f64, rng: &mut R) -> Self {
        let mut turb = [0.0; 3];
        let mut turb_phi = [0.0; 2];
        let mut turb_drive = [0.0; 2];
        if let Some(tc) = &config.turbulence {
            let v = tc.airspeed.max(1.0);
            let sig = [tc.sigma_horizontal, tc.sigma_vertical];
            let len = [tc.length_horizontal.max(1.0), tc.length_vertical.max(1.0)];
            for i in 0..2 {
                turb_phi[i] = (-v * dt / len[i]).exp();
                turb_drive[i] = sig[i] * (1.0 - turb_phi[i] * turb_phi[i]).sqrt();
            }
            for (i, t) in turb.iter_mut().enumerate() {
                let s = if i < 2 { sig[0] } else { sig[1] };
                *t = s * rng.sample::<f64, _>(StandardNormal);
            }
        }
        let next_onset = config.gust.map_or(f64::INFINITY, |g| g.first_onset);
        Self {
            gust_wind: [0.0; 3],
            gust_until: f64::NEG_INFINITY,
            next_onset,
            gust_sign: 1.0,
            onsets: 0,
            turb,
            turb_phi,
            turb_drive,
            track: [1.0, 0.0],
        }
    }

    /// Wind at this instant: steady + gust + turbulence.
    #[inline]
    pub fn wind(&self, config: &WindConfig) -> V3 {
        [
            config.steady[0] + self.gust_wind[0] + self.turb[0],
            config.steady[1] + self.gust_wind[1] + self.turb[1],
            config.steady[2] + self.gust_wind[2] + self.turb[2],
        ]
    }

    /// The gust component alone (for metrics and tests).
    pub fn gust_wind(&self) -> V3 {
        self.gust_wind
    }

    /// Advances the wind by one period ending at `t`, given the vehicle's ground velocity.
    #[inline]
    pub fn step<R: Rng>(
        &mut self,
        config: &WindConfig,
        t: f64,
        dt: f64,
        ground_velocity: V3,
        rng: &mut R,
    ) {
        if let Some(g) = &config.gust {
            self.step_gust(g, t, dt, ground_velocity, rng);
        }
        if config.turbulence.is_some() {
            for i in 0..3 {
                let k = usize::from(i == 2);
                let w: f64 = rng.sample(StandardNormal);
                self.turb[i] = self.turb_phi[k] * self.turb[i] + self.turb_drive[k] * w;
            }
        }
    }

    fn step_gust<R: Rng>(
        &mut self,
        g: &GustConfig,
        t: f64,
        dt: f64,
        ground_velocity: V3,
        rng: &mut R,
    ) {
        if t >= self.next_onset {
            self.gust_sign = match g.side {
                GustSide::Left => 1.0,
                GustSide::Right => -1.0,
                GustSide::Alternate => {
                    if self.onsets.is_multiple_of(2) {
                        1.0
                    } else {
                        -1.0
                    }
                }
                GustSide::Random => {
                    if rng.random::<bool>() {
                        1.0
                    } else {
                        -1.0
                    }
                }
            };
            self.onsets += 1;
            self.gust_until = self.next_onset + g.duration;
            self.next_onset = if g.period > 0.0 {
                self.next_onset + g.period
            } else {
                f64::INFINITY
            };
        }
        if t <= self.gust_until {
            let h = norm_xy(ground_velocity);
            if h > 1e-6 {
                self.track = [ground_velocity[0] / h, ground_velocity[1] / h];
            }
            // Left normal of the track, (−y, x).
            let k = g.accel * dt * self.gust_sign;
            self.gust_wind[0] -= k * self.track[1];
            self.gust_wind[1] += k * self.track[0];
        } else if self.gust_wind[0] != 0.0 || self.gust_wind[1] != 0.0 {
            let m = norm_xy(self.gust_wind);
            {
                let f = (m - g.accel * dt).max(0.0) / m;
                self.gust_wind[0] *= f;
                self.gust_wind[1] *= f;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::norm;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn meteorological_direction() {
        let w = WindConfig::from_speed_direction(3.0, 270.0);
        assert!((w.steady[0] - 3.0).abs() < 1e-12 && w.steady[1].abs() < 1e-12);
    }

    #[test]
    fn gust_ramps_perpendicular_then_decays() {
        let cfg = WindConfig {
            gust: Some(GustConfig {
                first_onset: 1.0,
                period: 0.0,
                side: GustSide::Left,
                ..GustConfig::PAPER
            }),
            ..WindConfig::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut s = WindState::new(&cfg, 0.01, &mut rng);
        let mut peak: f64 = 0.0;
        for k in 1..=1500 {
            let t = f64::from(k) * 0.01;
            s.step(&cfg, t, 0.01, [10.0, 0.0, 0.0], &mut rng);
            let w = s.wind(&cfg);
            assert!(
                w[0].abs() < 1e-12,
                "gust must be perpendicular to an eastward track"
            );
            peak = peak.max(w[1]);
        }
        assert!((peak - 0.5).abs() < 0.002, "a_w·D = 0.5 m/s, got {peak}");
        assert!(norm(s.wind(&cfg)) < 1e-9, "gust gone after decay");
    }

    #[test]
    fn turbulence_has_the_stated_intensity() {
        let tc = TurbulenceConfig::low_altitude(7.5, 30.0, 10.0);
        let cfg = WindConfig {
            turbulence: Some(tc),
            ..WindConfig::default()
        };
        let mut sum2 = 0.0;
        let n = 400;
        for seed in 0..n {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut s = WindState::new(&cfg, 0.01, &mut rng);
            for _ in 0..10 {
                s.step(&cfg, 0.0, 0.01, [10.0, 0.0, 0.0], &mut rng);
            }
            sum2 += s.wind(&cfg)[2].powi(2);
        }
        let sd = (sum2 / n as f64).sqrt();
        assert!(
            (sd / tc.sigma_vertical - 1.0).abs() < 0.15,
            "{sd} vs {}",
            tc.sigma_vertical
        );
    }
}
