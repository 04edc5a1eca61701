//! Seed derivation: every random stream of a run comes from one `u64` seed, so a run is replayed
//! by its seed alone.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// SplitMix64 finaliser: spreads nearby integers over the whole `u64` range.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Seed of run `index` of a Monte Carlo campaign with base seed `base`.
pub fn run_seed(base: u64, index: u64) -> u64 {
    mix(base ^ mix(index))
}

/// The RNG of vehicle `vehicle` in a run with seed `seed`: ChaCha8, one stream per vehicle.
pub fn vehicle_rng(seed: u64, vehicle: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(vehicle as u64);
    rng
}
