//! Writes hand-built mission blobs for trying `sortie simulate` / `sortie inspect`: two
//! fixed-wing vehicles flying the 50 m square of issue 2 (vehicle 1 ten metres higher, starting
//! five seconds later).
//!
//! `cargo run -p sortie-sim --example square_blobs -- OUT_DIR`

use sortie_core::mission::VehicleProfile;
use sortie_sim::fleet::encode_blob;
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, timed_route};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .ok_or("usage: square_blobs OUT_DIR")?;
    std::fs::create_dir_all(&dir)?;
    let p = VehicleProfile::paper_fixed_wing();
    for (id, z, t0) in [(0u8, 30.0f32, 0.0f32), (1, 40.0, 5.0)] {
        let c = [
            [0.0, 0.0, z],
            [50.0, 0.0, z],
            [50.0, 50.0, z],
            [0.0, 50.0, z],
            [0.0, 0.0, z],
        ];
        let route = timed_route(&c, &p, OPEN_FIELD_HALF_WIDTH, t0);
        let mut m = mission(id, 2, p, &route)?;
        m.origin.lat_e7 = 401_100_000; // Champaign, IL (the paper's test area)
        m.origin.lon_e7 = -882_400_000;
        m.layers.layers.clear();
        for l in [30.0, 40.0] {
            m.layers.layers.push(l).map_err(|_| "layers")?;
        }
        m.layers.nominal = u8::from(id == 1);
        m.layers.fallback = u8::from(id == 0);
        let path = format!("{dir}/vehicle{id}.blob");
        std::fs::write(&path, encode_blob(&m).map_err(|e| e.to_string())?)?;
        println!("{path}");
    }
    Ok(())
}
