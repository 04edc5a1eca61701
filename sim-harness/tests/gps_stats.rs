//! The GPS error matches its CEP: half the horizontal fixes within the CEP, per-axis σ =
//! CEP/1.1774, and the stated correlation over time. Sample tests with tolerant bounds (thousands
//! of independent receivers).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sortie_sim::GpsConfig;
use sortie_sim::gps::{CEP_PER_SIGMA, GpsError};

const DT: f64 = 0.01;
const N: u64 = 4000;

/// Errors of `N` receivers at step 0 and after `steps` more periods.
fn samples(cfg: &GpsConfig, steps: usize) -> Vec<([f64; 3], [f64; 3])> {
    (0..N)
        .map(|seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut g = GpsError::new(cfg, DT, &mut rng);
            let e0 = g.error();
            for _ in 0..steps {
                g.step(&mut rng);
            }
            (e0, g.error())
        })
        .collect()
}

#[test]
fn half_the_fixes_fall_within_the_cep() {
    for cep in [2.0, 5.0] {
        let cfg = GpsConfig {
            cep,
            ..GpsConfig::default()
        };
        for (label, pick) in [("start", 0usize), ("after 60 s", 1)] {
            let s = samples(&cfg, 6000);
            let errs: Vec<[f64; 3]> = s
                .iter()
                .map(|p| if pick == 0 { p.0 } else { p.1 })
                .collect();
            let within = errs.iter().filter(|e| e[0].hypot(e[1]) <= cep).count() as f64 / N as f64;
            assert!(
                (within - 0.5).abs() < 0.035,
                "CEP {cep} {label}: {within} within"
            );
            let sigma = cep / CEP_PER_SIGMA;
            for axis in 0..2 {
                let var = errs.iter().map(|e| e[axis] * e[axis]).sum::<f64>() / N as f64;
                let sd = var.sqrt();
                assert!(
                    (sd / sigma - 1.0).abs() < 0.05,
                    "CEP {cep} {label} axis {axis}: σ {sd} vs {sigma}"
                );
                let mean = errs.iter().map(|e| e[axis]).sum::<f64>() / N as f64;
                assert!(
                    mean.abs() < 4.0 * sigma / (N as f64).sqrt(),
                    "biased mean {mean}"
                );
            }
            let vz = (errs.iter().map(|e| e[2] * e[2]).sum::<f64>() / N as f64).sqrt();
            assert!((vz / (1.5 * sigma) - 1.0).abs() < 0.05, "vertical σ {vz}");
        }
    }
}

#[test]
fn correlation_follows_bias_plus_gauss_markov() {
    let cfg = GpsConfig::default(); // half bias, τ = 30 s
    let s = samples(&cfg, 3000); // 30 s = one correlation time
    let (mut c, mut v0, mut v1) = (0.0, 0.0, 0.0);
    for (a, b) in &s {
        c += a[0] * b[0];
        v0 += a[0] * a[0];
        v1 += b[0] * b[0];
    }
    let rho = c / (v0 * v1).sqrt();
    let want = 0.5 + 0.5 * (-1.0f64).exp();
    assert!((rho - want).abs() < 0.04, "ρ(30 s) = {rho}, want {want}");
}

#[test]
fn fixes_are_held_between_updates() {
    let cfg = GpsConfig::default(); // 10 Hz fixes at T = 10 ms
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut g = GpsError::new(&cfg, DT, &mut rng);
    let e0 = g.error();
    for _ in 0..9 {
        g.step(&mut rng);
        assert_eq!(g.error(), e0);
    }
    g.step(&mut rng);
    assert_ne!(g.error(), e0);
}
