//! A uniform grid of precomputed segment buckets for fast exact distance queries: the distance
//! from a point to a set of segments (obstacle boundaries, or a route polyline) and, for closed
//! rings, whether the point is inside.
//!
//! For each cell with centre `c` and half-diagonal `h`, let `D` be the distance from `c` to the
//! nearest segment. Any point `p` of the cell has its nearest segment within `D + h` of `p`, so
//! within `D + 2h` of `c`: the cell keeps exactly the segments with `dist(c, s) ≤ min(D + 2h,
//! cap + h)` and a query scans only those. Distances beyond `cap` are reported as `cap` (the grid
//! covers the segments' bounding box grown by `cap`, so a point outside it is farther than `cap`
//! from everything).
//!
//! Inside tests (closed rings, even–odd per owner, so holes work): each cell also stores the
//! owners whose rings contain its *anchor* (scanline fill at build time). A point `p` is inside
//! owner `o` iff the anchor is, XOR the segment `anchor → p` crosses an odd number of `o`'s edges;
//! the edges that can cross it intersect the cell, so they are all in the cell's list. The anchor
//! is the centre nudged by an irrational-looking fraction of the cell, so it does not sit on the
//! edges of rectilinear data snapped to round coordinates (an anchor on an edge would make the
//! scanline and the crossing test disagree).
//!
//! Building costs one pass per segment over the cells within `cap` of it; a query is a scan of a
//! short list with no allocation.

use crate::math::{dist2_point_segment, segments_cross};

/// One segment and the ring (owner) it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// First end, metres.
    pub a: [f64; 2],
    /// Second end, metres.
    pub b: [f64; 2],
    /// Owner index (obstacle index for closed rings, 0 for a polyline).
    pub owner: u32,
}

/// Upper bound on the number of cells (≈ 8 MiB of offsets for closed rings, 4 MiB for a
/// polyline); the cell size grows to respect it, which lengthens the lists but keeps the
/// distances exact.
pub const MAX_CELLS: usize = 1 << 20;

/// Offset of a cell's anchor from its centre, as fractions of the cell size.
const ANCHOR: [f64; 2] = [0.137_281_828_459, 0.089_141_421_356];

/// Segment buckets on a uniform grid.
#[derive(Debug, Clone)]
pub struct SegmentGrid {
    origin: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    cap: f64,
    /// How far each owner may be moved (displaced plus grown) by [`Self::signed_distance_shifted`]
    /// and still be answered exactly, metres (0 for a plain grid).
    slack: f64,
    closed: bool,
    /// CSR offsets into `items`, one per cell plus one.
    offsets: Vec<u32>,
    items: Vec<Segment>,
    /// CSR offsets into `inside`, one per cell plus one (closed rings only).
    inside_offsets: Vec<u32>,
    inside: Vec<u32>,
}

impl SegmentGrid {
    /// Builds the grid. `segments` should be sorted by owner (the constructor sorts a copy if
    /// not); `closed` says whether owners are closed rings (enables inside tests); `cell` is the
    /// requested cell size and `cap` the largest distance of interest, both metres.
    pub fn new(segments: &[Segment], closed: bool, cell: f64, cap: f64) -> Self {
        Self::with_slack(segments, closed, cell, cap, 0.0)
    }

    /// Like [`Self::new`], but each cell also keeps the segments that could become the nearest
    /// once every owner is displaced by `d` and grown by `g` with `|d| + g ≤ slack`: the cell's
    /// lists keep every segment within `D + 2h + 2·slack` of its centre, so
    /// [`Self::signed_distance_shifted`] is exact for such moves.
    pub fn with_slack(segments: &[Segment], closed: bool, cell: f64, cap: f64, slack: f64) -> Self {
        let slack = if slack.is_finite() {
            slack.max(0.0)
        } else {
            0.0
        };
        let mut segs = segments.to_vec();
        segs.sort_by_key(|s| s.owner); // stable: keeps the input order within an owner
        let cap = cap.max(0.0);
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for s in &segs {
            for p in [s.a, s.b] {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        if segs.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let mut cell = cell.max(1e-3);
        let margin = cap + 2.0 * slack + cell;
        let extent = [hi[0] - lo[0] + 2.0 * margin, hi[1] - lo[1] + 2.0 * margin];
        let area = extent[0] * extent[1];
        if area / (cell * cell) > MAX_CELLS as f64 {
            cell = (area / MAX_CELLS as f64).sqrt() * 1.01;
        }
        let margin = cap + 2.0 * slack + cell;
        let origin = [lo[0] - margin, lo[1] - margin];
        let nx = (((hi[0] - lo[0] + 2.0 * margin) / cell).ceil() as usize).max(1);
        let ny = (((hi[1] - lo[1] + 2.0 * margin) / cell).ceil() as usize).max(1);
        let mut grid = Self {
            origin,
            cell,
            nx,
            ny,
            cap,
            slack,
            closed,
            offsets: vec![0; nx * ny + 1],
            items: Vec::new(),
            inside_offsets: if closed {
                vec![0; nx * ny + 1]
            } else {
                Vec::new()
            },
            inside: Vec::new(),
        };
        if !segs.is_empty() {
            grid.fill_segments(&segs);
            if closed {
                grid.fill_inside(&segs);
            }
        }
        grid
    }

    /// The cell size actually used (grown if the area needed more than [`MAX_CELLS`]).
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// The distance cap.
    pub fn cap(&self) -> f64 {
        self.cap
    }

    fn center(&self, ix: usize, iy: usize) -> [f64; 2] {
        [
            self.origin[0] + (ix as f64 + 0.5) * self.cell,
            self.origin[1] + (iy as f64 + 0.5) * self.cell,
        ]
    }

    fn anchor(&self, ix: usize, iy: usize) -> [f64; 2] {
        let c = self.center(ix, iy);
        [c[0] + ANCHOR[0] * self.cell, c[1] + ANCHOR[1] * self.cell]
    }

    /// Inclusive cell index ranges whose centres lie within `r` of the segment's bounding box.
    fn cell_range(&self, s: &Segment, r: f64) -> (usize, usize, usize, usize) {
        let f = |v: f64, o: f64, n: usize| -> usize {
            let i = ((v - o) / self.cell - 0.5).floor();
            i.clamp(0.0, (n - 1) as f64) as usize
        };
        let g = |v: f64, o: f64, n: usize| -> usize {
            let i = ((v - o) / self.cell - 0.5).ceil();
            i.clamp(0.0, (n - 1) as f64) as usize
        };
        (
            f(s.a[0].min(s.b[0]) - r, self.origin[0], self.nx),
            g(s.a[0].max(s.b[0]) + r, self.origin[0], self.nx),
            f(s.a[1].min(s.b[1]) - r, self.origin[1], self.ny),
            g(s.a[1].max(s.b[1]) + r, self.origin[1], self.ny),
        )
    }

    fn fill_segments(&mut self, segs: &[Segment]) {
        let h = self.cell * std::f64::consts::FRAC_1_SQRT_2;
        let reach = self.cap + h + self.slack;
        let extra = 2.0 * self.slack;
        let ncell = self.nx * self.ny;
        // Pass 1: distance from each centre to its nearest segment (within reach).
        let mut nearest = vec![f64::INFINITY; ncell];
        for s in segs {
            let (x0, x1, y0, y1) = self.cell_range(s, reach);
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let d = dist2_point_segment(self.center(ix, iy), s.a, s.b).sqrt();
                    let n = &mut nearest[iy * self.nx + ix];
                    if d < *n {
                        *n = d;
                    }
                }
            }
        }
        let keep = |d: f64, dn: f64| d <= (dn + 2.0 * h + extra).min(reach);
        // Pass 2: count; pass 3: fill, in owner order so each cell's list is sorted by owner.
        let mut count = vec![0u32; ncell + 1];
        for s in segs {
            let (x0, x1, y0, y1) = self.cell_range(s, reach);
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let c = iy * self.nx + ix;
                    let d = dist2_point_segment(self.center(ix, iy), s.a, s.b).sqrt();
                    if keep(d, nearest[c]) {
                        count[c + 1] += 1;
                    }
                }
            }
        }
        for c in 0..ncell {
            count[c + 1] += count[c];
        }
        self.offsets.copy_from_slice(&count);
        let mut cursor: Vec<u32> = count[..ncell].to_vec();
        let placeholder = Segment {
            a: [0.0; 2],
            b: [0.0; 2],
            owner: 0,
        };
        self.items = vec![placeholder; count[ncell] as usize];
        for s in segs {
            let (x0, x1, y0, y1) = self.cell_range(s, reach);
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let c = iy * self.nx + ix;
                    let d = dist2_point_segment(self.center(ix, iy), s.a, s.b).sqrt();
                    if keep(d, nearest[c]) {
                        self.items[cursor[c] as usize] = *s;
                        cursor[c] += 1;
                    }
                }
            }
        }
    }

    /// Scanline fill: for every row of centres, the even–odd intervals of each owner.
    fn fill_inside(&mut self, segs: &[Segment]) {
        let ncell = self.nx * self.ny;
        // (cell, owner) pairs, pushed in owner order; a stable sort by cell keeps each cell's
        // owners sorted.
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        let mut xs: Vec<f64> = Vec::new();
        let mut start = 0;
        while start < segs.len() {
            let owner = segs[start].owner;
            let mut end = start;
            let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
            while end < segs.len() && segs[end].owner == owner {
                ylo = ylo.min(segs[end].a[1].min(segs[end].b[1]));
                yhi = yhi.max(segs[end].a[1].max(segs[end].b[1]));
                end += 1;
            }
            let ring = &segs[start..end];
            let yshift = 0.5 + ANCHOR[1];
            let iy0 = (((ylo - self.origin[1]) / self.cell - yshift)
                .floor()
                .max(0.0)) as usize;
            let iy1 =
                ((((yhi - self.origin[1]) / self.cell - yshift).ceil()) as usize).min(self.ny - 1);
            for iy in iy0..=iy1 {
                let y = self.anchor(0, iy)[1];
                xs.clear();
                for s in ring {
                    if (s.a[1] > y) != (s.b[1] > y) {
                        let t = (y - s.a[1]) / (s.b[1] - s.a[1]);
                        xs.push(s.a[0] + t * (s.b[0] - s.a[0]));
                    }
                }
                xs.sort_by(f64::total_cmp);
                let xshift = 0.5 + ANCHOR[0];
                for pair in xs.chunks_exact(2) {
                    // Anchors with x in [x0, x1) are inside.
                    let ix0 = ((pair[0] - self.origin[0]) / self.cell - xshift)
                        .ceil()
                        .max(0.0) as usize;
                    let ix1 = ((pair[1] - self.origin[0]) / self.cell - xshift).ceil();
                    let ix1 = (ix1.max(0.0) as usize).min(self.nx);
                    for ix in ix0..ix1 {
                        pairs.push(((iy * self.nx + ix) as u32, owner));
                    }
                }
            }
            start = end;
        }
        pairs.sort_by_key(|&(c, _)| c);
        let mut next = 0usize;
        for c in 0..ncell {
            self.inside_offsets[c] = next as u32;
            while next < pairs.len() && pairs[next].0 as usize == c {
                next += 1;
            }
        }
        self.inside_offsets[ncell] = pairs.len() as u32;
        self.inside = pairs.into_iter().map(|(_, o)| o).collect();
    }

    /// The cell holding `p` (column, row, index), or `None` outside the grid (farther than the
    /// cap from everything).
    #[inline]
    fn cell_of(&self, p: [f64; 2]) -> Option<(usize, usize, usize)> {
        let fx = (p[0] - self.origin[0]) / self.cell;
        let fy = (p[1] - self.origin[1]) / self.cell;
        if !(fx >= 0.0 && fy >= 0.0 && fx < self.nx as f64 && fy < self.ny as f64) {
            return None;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        Some((ix, iy, iy * self.nx + ix))
    }

    /// Signed distance from `p` to the segments, clamped to `[−cap, cap]`: positive outside,
    /// negative inside a closed ring (for polylines always ≥ 0).
    #[inline]
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        let Some((ix, iy, c)) = self.cell_of(p) else {
            return self.cap;
        };
        let items = &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize];
        let mut best = self.cap * self.cap;
        if !self.closed {
            for s in items {
                best = best.min(dist2_point_segment(p, s.a, s.b));
            }
            return best.sqrt();
        }
        let anchor = self.anchor(ix, iy);
        let ins =
            &self.inside[self.inside_offsets[c] as usize..self.inside_offsets[c + 1] as usize];
        let mut inside = false;
        let mut j = 0;
        let mut i = 0;
        while i < items.len() {
            let owner = items[i].owner;
            let mut parity = false;
            while i < items.len() && items[i].owner == owner {
                let s = &items[i];
                best = best.min(dist2_point_segment(p, s.a, s.b));
                parity ^= segments_cross(anchor, p, s.a, s.b);
                i += 1;
            }
            while j < ins.len() && ins[j] < owner {
                inside = true; // anchor inside an owner with no edge near: p is inside too
                j += 1;
            }
            let anchor_in = j < ins.len() && ins[j] == owner;
            if anchor_in {
                j += 1;
            }
            inside |= parity != anchor_in;
        }
        inside |= j < ins.len();
        let d = best.sqrt();
        if inside { -d } else { d }
    }

    /// Signed distance from `p` to the owners moved by `shifts` (`shifts[owner] = [dx, dy, g]`:
    /// owner displaced by `(dx, dy)` and grown by `g`; owners beyond the slice stay put), clamped
    /// to `[−cap, cap]`. Exact when every `|d| + g` is at most the grid's slack
    /// ([`Self::with_slack`]). Each owner is signed on its own (inside: minus the distance to its
    /// edge) and lowered by its growth; the smallest wins.
    pub fn signed_distance_shifted(&self, p: [f64; 2], shifts: &[[f64; 3]]) -> f64 {
        let Some((ix, iy, c)) = self.cell_of(p) else {
            return self.cap;
        };
        let items = &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize];
        let anchor = self.anchor(ix, iy);
        let ins: &[u32] = if self.closed {
            &self.inside[self.inside_offsets[c] as usize..self.inside_offsets[c + 1] as usize]
        } else {
            &[]
        };
        let mut best = self.cap;
        let mut nearest = self.cap;
        let mut deep_inside = false;
        let (mut i, mut j) = (0, 0);
        while i < items.len() {
            let owner = items[i].owner;
            let [dx, dy, g] = shifts.get(owner as usize).copied().unwrap_or([0.0; 3]);
            let q = [p[0] - dx, p[1] - dy];
            let mut d2 = f64::INFINITY;
            let mut parity = false;
            while i < items.len() && items[i].owner == owner {
                let s = &items[i];
                d2 = d2.min(dist2_point_segment(q, s.a, s.b));
                if self.closed {
                    parity ^= segments_cross(anchor, q, s.a, s.b);
                }
                i += 1;
            }
            while j < ins.len() && ins[j] < owner {
                deep_inside = true; // anchor inside an owner with no edge near: so is q
                j += 1;
            }
            let anchor_in = j < ins.len() && ins[j] == owner;
            if anchor_in {
                j += 1;
            }
            let d = d2.sqrt();
            nearest = nearest.min(d);
            let signed = if self.closed && parity != anchor_in {
                -d
            } else {
                d
            };
            best = best.min(signed - g);
        }
        deep_inside |= j < ins.len();
        if deep_inside {
            best = best.min(-nearest);
        }
        best.clamp(-self.cap, self.cap)
    }
}

/// Brute-force signed distance (reference for tests): even–odd per owner over all segments.
pub fn brute_signed_distance(segs: &[Segment], closed: bool, p: [f64; 2]) -> f64 {
    let mut best = f64::INFINITY;
    for s in segs {
        best = best.min(dist2_point_segment(p, s.a, s.b));
    }
    let d = best.sqrt();
    if !closed {
        return d;
    }
    let mut owners: Vec<u32> = segs.iter().map(|s| s.owner).collect();
    owners.sort_unstable();
    owners.dedup();
    let far = [p[0] + 1e7, p[1] + 1.234e6];
    let inside = owners.iter().any(|&o| {
        segs.iter()
            .filter(|s| s.owner == o && segments_cross(p, far, s.a, s.b))
            .count()
            % 2
            == 1
    });
    if inside { -d } else { d }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn ring(points: &[[f64; 2]], owner: u32) -> Vec<Segment> {
        (0..points.len())
            .map(|i| Segment {
                a: points[i],
                b: points[(i + 1) % points.len()],
                owner,
            })
            .collect()
    }

    fn world() -> Vec<Segment> {
        let mut s = ring(&[[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], [0.0, 10.0]], 0);
        // A hole in obstacle 0.
        s.extend(ring(&[[5.0, 3.0], [8.0, 3.0], [8.0, 6.0], [5.0, 6.0]], 0));
        // A triangle, and a square overlapping the first rectangle (two owners).
        s.extend(ring(&[[40.0, 5.0], [55.0, 0.0], [47.0, 17.0]], 1));
        s.extend(ring(
            &[[15.0, 8.0], [25.0, 8.0], [25.0, 18.0], [15.0, 18.0]],
            2,
        ));
        s
    }

    #[test]
    fn matches_brute_force_everywhere() {
        let segs = world();
        let grid = SegmentGrid::new(&segs, true, 2.5, 15.0);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..20_000 {
            let p = [rng.random_range(-25.0..80.0), rng.random_range(-25.0..45.0)];
            let want = brute_signed_distance(&segs, true, p).clamp(-15.0, 15.0);
            let got = grid.signed_distance(p);
            assert!(
                (want - got).abs() < 1e-9,
                "at {p:?}: grid {got}, brute {want}"
            );
        }
    }

    #[test]
    fn shifted_owners_match_brute_force() {
        let segs = world();
        let slack = 6.0;
        let grid = SegmentGrid::with_slack(&segs, true, 2.5, 15.0, slack);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..200 {
            // Each owner moved by |d| + g = slack in a random direction.
            let shifts: Vec<[f64; 3]> = (0..3)
                .map(|_| {
                    let u: f64 = rng.random_range(0.0..1.0);
                    let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                    let d = slack * (1.0 - u);
                    [d * a.cos(), d * a.sin(), slack * u]
                })
                .collect();
            for _ in 0..100 {
                let p = [rng.random_range(-25.0..80.0), rng.random_range(-25.0..45.0)];
                let want = (0..3u32)
                    .map(|o| {
                        let [dx, dy, g] = shifts[o as usize];
                        let moved: Vec<Segment> = segs
                            .iter()
                            .filter(|s| s.owner == o)
                            .map(|s| Segment {
                                a: [s.a[0] + dx, s.a[1] + dy],
                                b: [s.b[0] + dx, s.b[1] + dy],
                                owner: o,
                            })
                            .collect();
                        brute_signed_distance(&moved, true, p) - g
                    })
                    .fold(f64::INFINITY, f64::min)
                    .clamp(-15.0, 15.0);
                let got = grid.signed_distance_shifted(p, &shifts);
                assert!(
                    (want - got).abs() < 1e-9,
                    "at {p:?} shifts {shifts:?}: grid {got}, brute {want}"
                );
            }
        }
        // No shifts: the plain distance wherever the owners do not overlap.
        for p in [[30.0, 12.0], [2.0, 2.0], [6.5, 4.5], [60.0, -20.0]] {
            assert!((grid.signed_distance_shifted(p, &[]) - grid.signed_distance(p)).abs() < 1e-12);
        }
    }

    #[test]
    fn hole_and_overlap() {
        let grid = SegmentGrid::new(&world(), true, 2.5, 15.0);
        assert!(grid.signed_distance([2.0, 2.0]) < 0.0);
        assert!(
            grid.signed_distance([6.5, 4.5]) > 0.0,
            "inside the hole is outside"
        );
        assert!(
            grid.signed_distance([18.0, 9.0]) < 0.0,
            "overlap of two owners is inside"
        );
        assert!((grid.signed_distance([30.0, 12.0]) - 5.0).abs() < 1e-9);
    }

    #[test]
    fn polyline_distance() {
        let segs = vec![
            Segment {
                a: [0.0, 0.0],
                b: [50.0, 0.0],
                owner: 0,
            },
            Segment {
                a: [50.0, 0.0],
                b: [50.0, 50.0],
                owner: 0,
            },
        ];
        let grid = SegmentGrid::new(&segs, false, 4.0, 30.0);
        assert!((grid.signed_distance([25.0, 3.0]) - 3.0).abs() < 1e-12);
        assert!((grid.signed_distance([53.0, 25.0]) - 3.0).abs() < 1e-12);
        assert_eq!(grid.signed_distance([25.0, 40.0]), 25.0);
        assert_eq!(grid.signed_distance([-500.0, 0.0]), 30.0);
    }

    /// Regression: cell centres falling exactly on a rectangle's edge (round coordinates, 4 m
    /// cells) made the inside test disagree with the crossing count.
    #[test]
    fn centres_on_edges_do_not_flip_the_sign() {
        let segs = ring(&[[20.0, 45.0], [30.0, 45.0], [30.0, 55.0], [20.0, 55.0]], 0);
        let grid = SegmentGrid::new(&segs, true, 4.0, 50.0);
        for i in 0..=1000 {
            let x = 15.0 + f64::from(i) * 0.02;
            for y in [44.0, 45.0, 48.0, 50.0, 53.0, 56.0] {
                let want = brute_signed_distance(&segs, true, [x, y]);
                let got = grid.signed_distance([x, y]);
                assert!(
                    (want - got).abs() < 1e-9,
                    "at ({x}, {y}): grid {got}, brute {want}"
                );
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

        /// Random worlds of integer-cornered rectangles (edges on round coordinates, the case
        /// that broke the centre anchor) and arbitrary triangles, at random cell sizes.
        #[test]
        fn random_worlds_match_brute_force(
            rects in proptest::collection::vec((0i32..40, 0i32..40, 1i32..12, 1i32..12), 1..6),
            tris in proptest::collection::vec(proptest::array::uniform6(-10.0f64..50.0), 0..3),
            cell in 1.0f64..6.0,
            seed in 0u64..1000,
        ) {
            let mut segs = Vec::new();
            for (k, (x, y, w, h)) in rects.iter().enumerate() {
                let (x0, y0) = (f64::from(*x), f64::from(*y));
                let (x1, y1) = (x0 + f64::from(*w), y0 + f64::from(*h));
                segs.extend(ring(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]], k as u32));
            }
            for (k, t) in tris.iter().enumerate() {
                segs.extend(ring(&[[t[0], t[1]], [t[2], t[3]], [t[4], t[5]]], (rects.len() + k) as u32));
            }
            let grid = SegmentGrid::new(&segs, true, cell, 20.0);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            for i in 0..400 {
                // Half the probes on round coordinates (on edges and corners), half anywhere.
                let p = if i % 2 == 0 {
                    [f64::from(rng.random_range(-5i32..60)), f64::from(rng.random_range(-5i32..60))]
                } else {
                    [rng.random_range(-20.0..70.0), rng.random_range(-20.0..70.0)]
                };
                let want = brute_signed_distance(&segs, true, p).clamp(-20.0, 20.0);
                let got = grid.signed_distance(p);
                // On a boundary the sign is arbitrary (the distance is 0 either way).
                proptest::prop_assert!((want - got).abs() < 1e-9 || (want.abs() < 1e-9 && got.abs() < 1e-9),
                    "at {:?}: grid {}, brute {}", p, got, want);
            }
        }
    }

    #[test]
    fn empty_grid_is_far() {
        let grid = SegmentGrid::new(&[], true, 4.0, 30.0);
        assert_eq!(grid.signed_distance([0.0, 0.0]), 30.0);
    }
}
