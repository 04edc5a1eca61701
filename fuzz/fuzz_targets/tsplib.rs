//! Any text given to the TSPLIB reader (`sortie tsp FILE`) gives an instance or a
//! `TsplibError`; never a panic. An instance is within the reader's documented limits, and its
//! distance matrix is finite and, for coordinate types, symmetric with a zero diagonal.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sortie_planner::tours::tsplib::{EdgeWeightType, MAX_DIMENSION, MAX_MAGNITUDE, parse};

/// Matrices are built only for instances up to this size: a 5,000-node matrix per input would
/// turn the fuzzer into a matrix benchmark.
const MATRIX_CHECK_MAX: usize = 64;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(inst) = parse(text) else { return };
    let n = inst.dimension();
    assert!((1..=MAX_DIMENSION).contains(&n), "dimension {n}");
    match (&inst.coords, &inst.weights) {
        (Some(c), _) => {
            assert_eq!(c.len(), n);
            assert!(
                c.iter()
                    .flatten()
                    .all(|v| v.is_finite() && v.abs() <= MAX_MAGNITUDE),
                "coordinate out of range"
            );
        }
        (None, Some(w)) => assert_eq!(w.len(), n),
        (None, None) => panic!("an instance with neither coordinates nor weights"),
    }
    assert_eq!(
        inst.weights.is_some(),
        inst.weight_type == EdgeWeightType::Explicit,
        "weights iff EXPLICIT"
    );
    if n <= MATRIX_CHECK_MAX {
        for m in [inst.tsplib_matrix(), inst.euclidean_matrix()] {
            assert_eq!(m.len(), n);
            for i in 0..n {
                for j in 0..n {
                    assert!(m.get(i, j).is_finite(), "d({i}, {j}) = {}", m.get(i, j));
                }
            }
            if inst.weights.is_none() {
                for i in 0..n {
                    assert_eq!(m.get(i, i), 0.0, "d({i}, {i})");
                    for j in 0..i {
                        assert_eq!(m.get(i, j), m.get(j, i), "d({i}, {j}) != d({j}, {i})");
                    }
                }
            }
        }
    }
});
