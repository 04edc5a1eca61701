//! Region division (docs/method.md, Step 9-1: region division): URD (equal-area strips) and KVRD
//! (K-means, regions = the Voronoi cells of the centroids, i.e. every node goes to its nearest
//! centroid).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// Uniform region division: the area `[west, south, east, north]` is cut across its longer
/// side into `m` strips of equal area; each node goes to the strip it lies in (nodes outside the
/// area go to the nearest strip). Returns the node indices of each region, ascending.
pub fn urd(positions: &[[f64; 2]], area: [f64; 4], m: usize) -> Vec<Vec<usize>> {
    let mut regions = vec![Vec::new(); m];
    if m == 0 {
        return regions;
    }
    let [w, s, e, n] = area;
    let along_x = (e - w).abs() >= (n - s).abs();
    let (lo, hi) = if along_x { (w, e) } else { (s, n) };
    let width = (hi - lo) / m as f64;
    for (i, p) in positions.iter().enumerate() {
        let x = if along_x { p[0] } else { p[1] };
        let k = if width > 0.0 {
            ((x - lo) / width).floor()
        } else {
            0.0
        };
        let k = if k.is_finite() {
            k.clamp(0.0, (m - 1) as f64) as usize
        } else {
            0
        };
        regions[k].push(i);
    }
    regions
}

/// Pairs of neighbouring URD strips, `(k, k + 1)`.
pub fn strip_adjacency(m: usize) -> Vec<(usize, usize)> {
    (1..m).map(|k| (k - 1, k)).collect()
}

/// Index of the nearest centroid (lowest index on ties).
pub fn nearest_centroid(p: [f64; 2], centroids: &[[f64; 2]]) -> usize {
    let mut best = (0, f64::INFINITY);
    for (k, &c) in centroids.iter().enumerate() {
        let d = dist2(p, c);
        if d < best.1 {
            best = (k, d);
        }
    }
    best.0
}

/// K-means Voronoi region division with `k = m`: k-means++ seeding from a ChaCha8 stream of
/// `seed`, Lloyd iterations until the assignment is stable (at most 300), an empty cluster taking
/// the node farthest from its centroid. Returns the regions (nearest-centroid cells of the
/// returned centroids, indices ascending) and the centroids.
pub fn kvrd(positions: &[[f64; 2]], m: usize, seed: u64) -> (Vec<Vec<usize>>, Vec<[f64; 2]>) {
    let n = positions.len();
    if m == 0 || n == 0 {
        return (vec![Vec::new(); m], vec![[0.0, 0.0]; m]);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // k-means++ seeding.
    let mut cent = vec![positions[rng.random_range(0..n)]];
    while cent.len() < m {
        let d: Vec<f64> = positions
            .iter()
            .map(|&p| {
                cent.iter()
                    .map(|&c| dist2(p, c))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let total: f64 = d.iter().sum();
        let pick = if total > 0.0 {
            let mut r = rng.random_range(0.0..total);
            d.iter()
                .position(|&x| {
                    r -= x;
                    r < 0.0
                })
                .unwrap_or(n - 1)
        } else {
            rng.random_range(0..n)
        };
        cent.push(positions[pick]);
    }
    let mut assign: Vec<usize> = positions
        .iter()
        .map(|&p| nearest_centroid(p, &cent))
        .collect();
    for _ in 0..300 {
        let mut sum = vec![[0.0, 0.0]; m];
        let mut count = vec![0usize; m];
        for (i, &k) in assign.iter().enumerate() {
            sum[k][0] += positions[i][0];
            sum[k][1] += positions[i][1];
            count[k] += 1;
        }
        for k in 0..m {
            if count[k] > 0 {
                cent[k] = [sum[k][0] / count[k] as f64, sum[k][1] / count[k] as f64];
            } else if n >= m {
                // Empty cluster: take the node farthest from its own centroid.
                let far = (0..n)
                    .max_by(|&a, &b| {
                        dist2(positions[a], cent[assign[a]])
                            .total_cmp(&dist2(positions[b], cent[assign[b]]))
                            .then(b.cmp(&a))
                    })
                    .unwrap_or(0);
                cent[k] = positions[far];
            }
        }
        let next: Vec<usize> = positions
            .iter()
            .map(|&p| nearest_centroid(p, &cent))
            .collect();
        if next == assign {
            break;
        }
        assign = next;
    }
    let mut regions = vec![Vec::new(); m];
    for (i, &p) in positions.iter().enumerate() {
        regions[nearest_centroid(p, &cent)].push(i);
    }
    (regions, cent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urd_strips_split_the_long_side_evenly() {
        let pts = [[0.5, 0.5], [1.5, 0.2], [3.9, 0.9], [2.0, 0.1], [-1.0, 0.0]];
        let r = urd(&pts, [0.0, 0.0, 4.0, 1.0], 4);
        assert_eq!(r, vec![vec![0, 4], vec![1], vec![3], vec![2]]);
        assert_eq!(strip_adjacency(3), vec![(0, 1), (1, 2)]);
    }

    #[test]
    fn kvrd_finds_two_clusters() {
        let pts: Vec<[f64; 2]> = (0..20)
            .map(|i| {
                if i < 10 {
                    [i as f64 * 0.1, 0.0]
                } else {
                    [100.0 + i as f64 * 0.1, 5.0]
                }
            })
            .collect();
        let (r, c) = kvrd(&pts, 2, 7);
        let mut sizes: Vec<usize> = r.iter().map(Vec::len).collect();
        sizes.sort_unstable();
        assert_eq!(sizes, vec![10, 10]);
        assert_eq!(c.len(), 2);
    }
}
