//! Seeded generator of city maps, for testing the planner on many street layouts.
//!
//! [`generate`] turns a seed into a [`City`]: building footprints in local east/north metres,
//! the streets they were cut by, and a summary of what was drawn. The same seed always gives
//! the same city. [`City::to_geojson`] writes it as a GeoJSON FeatureCollection of WGS84
//! polygons, the input `sortie plan --map` reads.
//!
//! Every parameter is drawn from the seed:
//!
//! * the size (a few hundred metres to about 1.5 km on a side) and a geographic origin;
//! * up to two avenues that cut the city into districts, each with its own street pattern: a
//!   grid at any angle (optionally jittered, so blocks are irregular quadrilaterals) or an
//!   irregular arrangement of streets at random angles;
//! * every street's width, from 12 to 60 m;
//! * curved streets (annular strips along a circular arc) cut across the districts;
//! * dead ends (short streets that leave a street and stop inside a block);
//! * open squares (blocks left empty);
//! * courtyards (a block built around an inner yard: a polygon with a hole), U- and L-shaped
//!   blocks, and blocks split into several buildings by narrow alleys.
//!
//! A block is what is left of a district once every street strip is cut out of it, so the
//! buildings on either side of a street are at least its width apart, and buildings never
//! overlap: buildings of one block are separated by alleys of a few metres.

use std::f64::consts::PI;

use geo::{
    Area, BooleanOps, BoundingRect, Buffer, Contains, Coord, Euclidean, Length, LineString,
    MultiPolygon, Orient, Polygon, orient::Direction,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

use super::Frame;

/// Narrowest street, m.
pub const MIN_STREET_WIDTH_M: f64 = 12.0;
/// Widest street, m.
pub const MAX_STREET_WIDTH_M: f64 = 60.0;
/// Most buildings in one city.
pub const MAX_BUILDINGS: usize = 400;
/// Largest sagitta of a chord approximating a curved street's edge, m.
const ARC_SAGITTA_M: f64 = 0.02;
/// Smallest area of a building, m².
const MIN_BUILDING_AREA_M2: f64 = 120.0;
/// Smallest mean thickness of a building (twice the area over the perimeter), m.
const MIN_BUILDING_THICKNESS_M: f64 = 5.0;

/// What kind of street a [`Street`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StreetKind {
    /// An avenue between two districts.
    Avenue,
    /// A street of a district's grid.
    Grid,
    /// A street of an irregular district.
    Irregular,
    /// A curved street along a circular arc.
    Arc,
    /// A short street that stops inside a block.
    DeadEnd,
}

/// One street: its kind, width and the area that it keeps free of buildings.
#[derive(Debug, Clone)]
pub struct Street {
    /// What kind of street.
    pub kind: StreetKind,
    /// Width, m.
    pub width_m: f64,
    /// Centre line, ENU metres (the part inside the district it belongs to may be shorter).
    pub centreline: LineString<f64>,
    /// The strip of the street's full width inside the district it belongs to, ENU metres: no
    /// building may intersect it.
    pub clear: MultiPolygon<f64>,
}

/// How a building was shaped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BuildingShape {
    /// The whole block.
    Block,
    /// One of several buildings of a block split by alleys.
    Part,
    /// A block built around a closed courtyard (a polygon with a hole).
    Courtyard,
    /// A block built around a courtyard open on one side.
    U,
    /// A block built along two adjacent sides.
    L,
}

/// One building footprint.
#[derive(Debug, Clone)]
pub struct Building {
    /// The footprint, ENU metres, exterior counter-clockwise and holes clockwise.
    pub polygon: Polygon<f64>,
    /// Index of the block it stands in (buildings of different blocks stand across a street).
    pub block: usize,
    /// How it was shaped.
    pub shape: BuildingShape,
}

/// Street pattern of a district.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DistrictKind {
    /// Two families of parallel streets.
    Grid,
    /// A grid whose streets are shifted and turned a little each.
    JitteredGrid,
    /// Streets at random angles.
    Irregular,
}

/// A district as drawn.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DistrictSummary {
    /// Street pattern.
    pub kind: DistrictKind,
    /// Angle of the grid's first street family, degrees counter-clockwise from east (0 for an
    /// irregular district).
    pub angle_deg: f64,
}

/// What a city was drawn with, for messages and tests.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CitySummary {
    /// The seed.
    pub seed: u64,
    /// East-west and north-south size of the drawn area, m.
    pub size_m: [f64; 2],
    /// Geographic origin (centre), `[lon, lat]` degrees.
    pub origin: [f64; 2],
    /// The districts.
    pub districts: Vec<DistrictSummary>,
    /// Number of buildings.
    pub buildings: usize,
    /// Number of blocks left empty as squares.
    pub squares: usize,
    /// Number of buildings with a closed courtyard.
    pub courtyards: usize,
    /// Number of U- and L-shaped buildings.
    pub open_courtyards: usize,
    /// Number of curved streets.
    pub arcs: usize,
    /// Number of dead ends.
    pub dead_ends: usize,
    /// Narrowest and widest street drawn, m.
    pub street_width_m: [f64; 2],
}

/// A generated city.
#[derive(Debug, Clone)]
pub struct City {
    /// The buildings.
    pub buildings: Vec<Building>,
    /// The streets.
    pub streets: Vec<Street>,
    /// What was drawn.
    pub summary: CitySummary,
}

/// A convex district outline and the strips cut out of it.
struct District {
    outline: Polygon<f64>,
    strips: Vec<Polygon<f64>>,
    /// Indices into the city's streets of this district's straight streets.
    straight: Vec<usize>,
}

/// Draws the city of `seed`.
pub fn generate(seed: u64) -> City {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Typical block size and street width set the scale; the number of blocks sets the size.
    let block_m = rng.random_range(45.0..150.0);
    let blocks_across = rng.random_range(5.0_f64..17.0);
    let side = (blocks_across * (block_m + 25.0)).clamp(300.0, 1500.0);
    let aspect = rng.random_range(0.65..1.0);
    let (w, h) = if rng.random_bool(0.5) {
        (side, side * aspect)
    } else {
        (side * aspect, side)
    };
    let origin = [
        rng.random_range(-170.0..170.0),
        rng.random_range(-55.0..60.0),
    ];
    let region = rect(-w / 2.0, -h / 2.0, w / 2.0, h / 2.0);

    let mut streets: Vec<Street> = Vec::new();
    let mut global_strips: Vec<Polygon<f64>> = Vec::new();
    let cells = avenues(&mut rng, [w, h], &region, &mut streets, &mut global_strips);
    let (mut districts, district_summaries) =
        district_streets(&mut rng, cells, block_m, &mut streets);
    let arcs = arcs(&mut rng, [w, h], &region, &mut streets, &mut global_strips);
    let dead_ends = dead_ends(&mut rng, &mut districts, &mut streets);
    let (buildings, squares) = blocks(&mut rng, &districts, &global_strips);

    let widths = streets.iter().map(|s| s.width_m);
    let street_width_m = [
        widths.clone().fold(f64::INFINITY, f64::min),
        widths.fold(0.0, f64::max),
    ];
    let summary = CitySummary {
        seed,
        size_m: [w, h],
        origin,
        districts: district_summaries,
        buildings: buildings.len(),
        squares,
        courtyards: count(&buildings, BuildingShape::Courtyard),
        open_courtyards: count(&buildings, BuildingShape::U) + count(&buildings, BuildingShape::L),
        arcs,
        dead_ends,
        street_width_m,
    };
    City {
        buildings,
        streets,
        summary,
    }
}

/// Avenues cut the city into districts: returns the districts' outlines and adds each avenue to
/// `streets` and its strip to `global_strips`.
fn avenues(
    rng: &mut ChaCha8Rng,
    [w, h]: [f64; 2],
    region: &Polygon<f64>,
    streets: &mut Vec<Street>,
    global_strips: &mut Vec<Polygon<f64>>,
) -> Vec<Polygon<f64>> {
    let region_mp = MultiPolygon::new(vec![region.clone()]);
    let avenues = match rng.random_range(0..20) {
        0..7 => 0,
        7..15 => 1,
        _ => 2,
    };
    let mut cells = vec![region.clone()];
    for _ in 0..avenues {
        let p = [
            rng.random_range(-w / 4.0..w / 4.0),
            rng.random_range(-h / 4.0..h / 4.0),
        ];
        let a = rng.random_range(0.0..PI);
        let width = rng.random_range(20.0..MAX_STREET_WIDTH_M);
        let d = [a.cos(), a.sin()];
        let reach = w + h;
        let line = [
            [p[0] - d[0] * reach, p[1] - d[1] * reach],
            [p[0] + d[0] * reach, p[1] + d[1] * reach],
        ];
        let strip = segment_strip(line[0], line[1], width);
        streets.push(Street {
            kind: StreetKind::Avenue,
            width_m: width,
            centreline: LineString::from(vec![line[0], line[1]]),
            clear: region_mp.intersection(&MultiPolygon::new(vec![strip.clone()])),
        });
        global_strips.push(strip);
        let n = [-d[1], d[0]];
        let off = n[0] * p[0] + n[1] * p[1];
        let mut next = Vec::new();
        for c in &cells {
            for side in [1.0, -1.0] {
                let part = clip_half_plane(c, [n[0] * side, n[1] * side], off * side);
                if part.unsigned_area() > 1.0 {
                    next.push(part);
                }
            }
        }
        cells = next;
    }

    cells
}

/// Each district's own streets (grid, jittered grid or irregular), added to `streets`.
fn district_streets(
    rng: &mut ChaCha8Rng,
    cells: Vec<Polygon<f64>>,
    block_m: f64,
    streets: &mut Vec<Street>,
) -> (Vec<District>, Vec<DistrictSummary>) {
    let mut districts: Vec<District> = Vec::new();
    let mut district_summaries = Vec::new();
    for outline in cells {
        let kind = match rng.random_range(0..10) {
            0..4 => DistrictKind::Grid,
            4..7 => DistrictKind::JitteredGrid,
            _ => DistrictKind::Irregular,
        };
        let district_block = block_m * rng.random_range(0.7..1.3);
        let mut d = District {
            outline,
            strips: Vec::new(),
            straight: Vec::new(),
        };
        let angle = match kind {
            DistrictKind::Irregular => {
                irregular_streets(rng, &mut d, streets, district_block);
                0.0
            }
            _ => {
                let angle = rng.random_range(0.0..PI);
                let jitter = kind == DistrictKind::JitteredGrid;
                let along = district_block * rng.random_range(1.0..2.2);
                grid_streets(rng, &mut d, streets, angle, district_block, jitter);
                grid_streets(rng, &mut d, streets, angle + PI / 2.0, along, jitter);
                angle
            }
        };
        district_summaries.push(DistrictSummary {
            kind,
            angle_deg: angle.to_degrees(),
        });
        districts.push(d);
    }

    (districts, district_summaries)
}

/// Curved streets across the whole city; returns how many.
fn arcs(
    rng: &mut ChaCha8Rng,
    [w, h]: [f64; 2],
    region: &Polygon<f64>,
    streets: &mut Vec<Street>,
    global_strips: &mut Vec<Polygon<f64>>,
) -> usize {
    let region_mp = MultiPolygon::new(vec![region.clone()]);
    let arcs = match rng.random_range(0..20) {
        0..9 => 0,
        9..17 => 1,
        _ => 2,
    };
    for _ in 0..arcs {
        let p = [
            rng.random_range(-w / 3.0..w / 3.0),
            rng.random_range(-h / 3.0..h / 3.0),
        ];
        let r = rng.random_range(120.0..1500.0_f64);
        let phi = rng.random_range(0.0..2.0 * PI);
        let c = [p[0] - r * phi.cos(), p[1] - r * phi.sin()];
        let span = (1.2 * (w + h) / 2.0 / r).min(1.5 * PI);
        let width = street_width(rng);
        let (strip, centre) = arc_strip(c, r, width, phi - span / 2.0, phi + span / 2.0);
        streets.push(Street {
            kind: StreetKind::Arc,
            width_m: width,
            centreline: centre,
            clear: region_mp.intersection(&MultiPolygon::new(vec![strip.clone()])),
        });
        global_strips.push(strip);
    }

    arcs
}

/// Dead ends: leave a straight street at right angles and stop inside the block; returns how
/// many were laid.
fn dead_ends(rng: &mut ChaCha8Rng, districts: &mut [District], streets: &mut Vec<Street>) -> usize {
    let dead_end_target = rng.random_range(0..5);
    let mut dead_ends = 0;
    for _ in 0..dead_end_target {
        let k = rng.random_range(0..districts.len());
        let d = &mut districts[k];
        if d.straight.is_empty() {
            continue;
        }
        let from = &streets[d.straight[rng.random_range(0..d.straight.len())]];
        let (a, b) = (from.centreline.0[0], from.centreline.0[1]);
        let t = rng.random_range(0.25..0.75);
        let p = [a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t];
        let len = (b.x - a.x).hypot(b.y - a.y);
        if len < 1.0 {
            continue;
        }
        let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let n = [-(b.y - a.y) / len * side, (b.x - a.x) / len * side];
        let reach = from.width_m / 2.0 + rng.random_range(25.0..70.0);
        let end = [p[0] + n[0] * reach, p[1] + n[1] * reach];
        let width = rng.random_range(MIN_STREET_WIDTH_M..22.0);
        let strip = segment_strip(p, end, width);
        // A dead end stops inside its district, not at the edge of the map.
        if !d.outline.contains(&strip) {
            continue;
        }
        let outline = MultiPolygon::new(vec![d.outline.clone()]);
        d.strips.push(strip.clone());
        streets.push(Street {
            kind: StreetKind::DeadEnd,
            width_m: width,
            centreline: LineString::from(vec![p, end]),
            clear: outline.intersection(&MultiPolygon::new(vec![strip])),
        });
        dead_ends += 1;
    }

    dead_ends
}

/// Blocks: each district minus every strip that crosses it, shaped into buildings (at most
/// [`MAX_BUILDINGS`], the ones nearest the centre); returns them and the number of squares.
fn blocks(
    rng: &mut ChaCha8Rng,
    districts: &[District],
    global_strips: &[Polygon<f64>],
) -> (Vec<Building>, usize) {
    let square_p = rng.random_range(0.03..0.15);
    let courtyard_p = rng.random_range(0.0..0.4);
    let open_p = rng.random_range(0.0..0.3);
    let split_p = rng.random_range(0.2..0.9);
    let mut buildings = Vec::new();
    let mut squares = 0;
    let mut block_index = 0;
    for d in districts {
        let cut: Vec<&Polygon<f64>> = d.strips.iter().chain(global_strips.iter()).collect();
        let streets_union = geo::unary_union(cut);
        let blocks = MultiPolygon::new(vec![d.outline.clone()]).difference(&streets_union);
        for block in blocks {
            if !solid(&block) {
                continue;
            }
            block_index += 1;
            if rng.random_bool(square_p) {
                squares += 1;
                continue;
            }
            for (polygon, shape) in shape_block(rng, &block, courtyard_p, open_p, split_p) {
                buildings.push(Building {
                    polygon: without_spikes(&polygon).orient(Direction::Default),
                    block: block_index,
                    shape,
                });
            }
        }
    }
    // At most MAX_BUILDINGS: the ones nearest the centre are kept, the rest is open land.
    if buildings.len() > MAX_BUILDINGS {
        buildings
            .sort_by(|a, b| centre_distance(&a.polygon).total_cmp(&centre_distance(&b.polygon)));
        buildings.truncate(MAX_BUILDINGS);
    }

    (buildings, squares)
}

impl City {
    /// The buildings as a GeoJSON FeatureCollection of WGS84 `[lon, lat]` polygons around the
    /// city's origin, each feature with an `id` and the properties `building` and `shape`; the
    /// summary is a foreign member `sortie_city`.
    pub fn to_geojson(&self) -> String {
        let frame = Frame::new(self.summary.origin[0], self.summary.origin[1]);
        let ring = |ls: &LineString<f64>| -> Value {
            Value::Array(
                ls.0.iter()
                    .map(|c| {
                        let [lon, lat] = frame.lonlat_array([c.x, c.y]);
                        json!([lon, lat])
                    })
                    .collect(),
            )
        };
        let features: Vec<Value> = self
            .buildings
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let rings: Vec<Value> = std::iter::once(b.polygon.exterior())
                    .chain(b.polygon.interiors())
                    .map(ring)
                    .collect();
                json!({
                    "type": "Feature",
                    "id": format!("b{i}"),
                    "properties": {"building": "yes", "shape": b.shape, "block": b.block},
                    "geometry": {"type": "Polygon", "coordinates": rings},
                })
            })
            .collect();
        let doc = json!({
            "type": "FeatureCollection",
            "sortie_city": self.summary,
            "features": features,
        });
        let mut text = serde_json::to_string(&doc).unwrap_or_default();
        text.push('\n');
        text
    }
}

fn count(buildings: &[Building], shape: BuildingShape) -> usize {
    buildings.iter().filter(|b| b.shape == shape).count()
}

fn centre_distance(p: &Polygon<f64>) -> f64 {
    p.bounding_rect()
        .map(|r| r.center().x.hypot(r.center().y))
        .unwrap_or(0.0)
}

/// A street width from 12 to 60 m, narrow streets more often than wide ones.
fn street_width(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random_range(0.0..1.0);
    MIN_STREET_WIDTH_M + (MAX_STREET_WIDTH_M - MIN_STREET_WIDTH_M) * u.powf(1.8)
}

/// Streets of one family of a grid: parallel lines at `angle` (plus a small turn each when
/// `jitter`), `spacing` apart between their edges (varied when `jitter`), across the district.
fn grid_streets(
    rng: &mut ChaCha8Rng,
    d: &mut District,
    streets: &mut Vec<Street>,
    angle: f64,
    spacing: f64,
    jitter: bool,
) {
    let dir = [angle.cos(), angle.sin()];
    let n = [-dir[1], dir[0]];
    let (lo, hi) = projection_range(&d.outline, n);
    let (lo_t, hi_t) = projection_range(&d.outline, dir);
    let reach = (hi_t - lo_t) + 100.0;
    let mid_t = (lo_t + hi_t) / 2.0;
    let mut pos = lo - rng.random_range(0.0..spacing);
    while pos < hi + MAX_STREET_WIDTH_M {
        let width = street_width(rng);
        let centre = pos + width / 2.0;
        let (turn, gap) = if jitter {
            (
                rng.random_range(-4.0_f64..4.0).to_radians(),
                spacing * rng.random_range(0.7..1.3),
            )
        } else {
            (0.0, spacing)
        };
        let (c, s) = (turn.cos(), turn.sin());
        let dd = [dir[0] * c - dir[1] * s, dir[0] * s + dir[1] * c];
        let mid = [
            n[0] * centre + dir[0] * mid_t,
            n[1] * centre + dir[1] * mid_t,
        ];
        let a = [mid[0] - dd[0] * reach, mid[1] - dd[1] * reach];
        let b = [mid[0] + dd[0] * reach, mid[1] + dd[1] * reach];
        add_straight(d, streets, StreetKind::Grid, a, b, width);
        pos += width + gap;
    }
}

/// Streets at random angles through random points of the district, about one per `block_m`
/// of its size.
fn irregular_streets(
    rng: &mut ChaCha8Rng,
    d: &mut District,
    streets: &mut Vec<Street>,
    block_m: f64,
) {
    let Some(bb) = d.outline.bounding_rect() else {
        return;
    };
    let size = bb.width() + bb.height();
    let lines = ((size / block_m) * 1.3).round().clamp(3.0, 40.0) as usize;
    let reach = size + 100.0;
    for _ in 0..lines {
        let p = [
            rng.random_range(bb.min().x..bb.max().x),
            rng.random_range(bb.min().y..bb.max().y),
        ];
        let a = rng.random_range(0.0..PI);
        let width = street_width(rng);
        let (a, b) = (
            [p[0] - a.cos() * reach, p[1] - a.sin() * reach],
            [p[0] + a.cos() * reach, p[1] + a.sin() * reach],
        );
        add_straight(d, streets, StreetKind::Irregular, a, b, width);
    }
}

/// Adds a straight street from `a` to `b` to the district when it crosses it.
fn add_straight(
    d: &mut District,
    streets: &mut Vec<Street>,
    kind: StreetKind,
    a: [f64; 2],
    b: [f64; 2],
    width: f64,
) {
    let strip = segment_strip(a, b, width);
    let clear = MultiPolygon::new(vec![d.outline.clone()])
        .intersection(&MultiPolygon::new(vec![strip.clone()]));
    if clear.unsigned_area() < 1.0 {
        return;
    }
    // The centre line inside the district (the district is convex).
    let Some((a, b)) = clip_segment(&d.outline, a, b) else {
        return;
    };
    d.straight.push(streets.len());
    d.strips.push(strip);
    streets.push(Street {
        kind,
        width_m: width,
        centreline: LineString::from(vec![a, b]),
        clear,
    });
}

/// `p` with every spike of its outer ring removed (a vertex where the ring runs out and straight
/// back: the difference of a block and its yard leaves them where the two share an edge line).
/// The map reader would keep each as a wall and warn; a generated city has none.
fn without_spikes(p: &Polygon<f64>) -> Polygon<f64> {
    let mut ring: Vec<[f64; 2]> = p.exterior().0.iter().map(|c| [c.x, c.y]).collect();
    if ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    while ring.len() > 3 {
        let Some(&(i, ..)) = super::repair::spikes(&ring).first() else {
            break;
        };
        ring.remove(i);
        ring.dedup();
    }
    let mut closed: Vec<Coord<f64>> = ring.iter().map(|q| Coord { x: q[0], y: q[1] }).collect();
    if let Some(&first) = closed.first() {
        closed.push(first);
    }
    Polygon::new(LineString::new(closed), p.interiors().to_vec())
}

/// Whether a block is big and thick enough to build on.
fn solid(p: &Polygon<f64>) -> bool {
    let area = p.unsigned_area();
    let perimeter: f64 = std::iter::once(p.exterior())
        .chain(p.interiors())
        .map(|r| Euclidean.length(r))
        .sum();
    area >= MIN_BUILDING_AREA_M2 && 2.0 * area / perimeter >= MIN_BUILDING_THICKNESS_M
}

/// The buildings of one block: a courtyard block, a U or L, several parts split by alleys,
/// or the whole block.
fn shape_block(
    rng: &mut ChaCha8Rng,
    block: &Polygon<f64>,
    courtyard_p: f64,
    open_p: f64,
    split_p: f64,
) -> Vec<(Polygon<f64>, BuildingShape)> {
    let area = block.unsigned_area();
    let perimeter = Euclidean.length(block.exterior());
    let thickness = 2.0 * area / perimeter;
    let convex = block.interiors().is_empty() && is_convex(block.exterior());
    if area > 2500.0 && thickness > 24.0 && rng.random_bool(courtyard_p) {
        let depth = rng.random_range(8.0..(thickness * 0.45).min(20.0));
        let yard = block.buffer(-depth);
        if !yard.0.is_empty() && yard.0.iter().all(solid) {
            let built = MultiPolygon::new(vec![block.clone()]).difference(&yard);
            if built.0.len() == 1 && solid(&built.0[0]) {
                return vec![(built.0[0].clone(), BuildingShape::Courtyard)];
            }
        }
    }
    if convex && area > 2500.0 && thickness > 24.0 && rng.random_bool(open_p) {
        let depth = rng.random_range(8.0..(thickness * 0.45).min(20.0));
        let edges = block.exterior().0.len() - 1;
        let first = rng.random_range(0..edges);
        let shape = if rng.random_bool(0.5) {
            BuildingShape::U
        } else {
            BuildingShape::L
        };
        let open: Vec<usize> = match shape {
            BuildingShape::U => vec![first],
            _ => vec![first, (first + 1) % edges],
        };
        let yard = inset(block, depth, &open);
        if yard.unsigned_area() > MIN_BUILDING_AREA_M2 {
            let built =
                MultiPolygon::new(vec![block.clone()]).difference(&MultiPolygon::new(vec![yard]));
            let parts: Vec<Polygon<f64>> = built.0.into_iter().filter(solid).collect();
            if parts.len() == 1 {
                return parts.into_iter().map(|p| (p, shape)).collect();
            }
        }
    }
    if area > 1500.0 && rng.random_bool(split_p) {
        let alleys = rng.random_range(1..5);
        let gap = rng.random_range(2.0..5.0);
        let (dir, lo, hi) = long_axis(block);
        let n = [-dir[1], dir[0]];
        let (nlo, nhi) = projection_range(block, n);
        let mut cuts = Vec::new();
        for k in 1..=alleys {
            let t = lo
                + (hi - lo) * (k as f64 / (alleys + 1) as f64)
                + rng.random_range(-0.05..0.05) * (hi - lo);
            let a = [
                dir[0] * t + n[0] * (nlo - 10.0),
                dir[1] * t + n[1] * (nlo - 10.0),
            ];
            let b = [
                dir[0] * t + n[0] * (nhi + 10.0),
                dir[1] * t + n[1] * (nhi + 10.0),
            ];
            cuts.push(segment_strip(a, b, gap));
        }
        let parts = MultiPolygon::new(vec![block.clone()]).difference(&MultiPolygon::new(cuts));
        let parts: Vec<Polygon<f64>> = parts.0.into_iter().filter(solid).collect();
        if parts.len() > 1 {
            return parts
                .into_iter()
                .map(|p| (p, BuildingShape::Part))
                .collect();
        }
    }
    vec![(block.clone(), BuildingShape::Block)]
}

/// The direction of a polygon's longest edge and the range of the polygon along it.
fn long_axis(p: &Polygon<f64>) -> ([f64; 2], f64, f64) {
    let mut best = (0.0, [1.0, 0.0]);
    for w in p.exterior().0.windows(2) {
        let (dx, dy) = (w[1].x - w[0].x, w[1].y - w[0].y);
        let l = dx.hypot(dy);
        if l > best.0 {
            best = (l, [dx / l, dy / l]);
        }
    }
    let (lo, hi) = projection_range(p, best.1);
    (best.1, lo, hi)
}

/// Whether a closed ring is convex (no turn of the opposite sign).
fn is_convex(ring: &LineString<f64>) -> bool {
    let pts = &ring.0[..ring.0.len().saturating_sub(1)];
    let n = pts.len();
    if n < 3 {
        return false;
    }
    let (mut pos, mut neg) = (false, false);
    for i in 0..n {
        let (a, b, c) = (pts[i], pts[(i + 1) % n], pts[(i + 2) % n]);
        let z = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
        if z > 1e-9 {
            pos = true;
        } else if z < -1e-9 {
            neg = true;
        }
    }
    !(pos && neg)
}

/// A convex polygon with every edge moved inwards by `depth`, except the edges `open`, which
/// are moved outwards by 5 m (so the result reaches past them).
fn inset(p: &Polygon<f64>, depth: f64, open: &[usize]) -> Polygon<f64> {
    let p = p.orient(Direction::Default);
    let pts = &p.exterior().0;
    let mut out = p.clone();
    for (k, w) in pts.windows(2).enumerate() {
        let (dx, dy) = (w[1].x - w[0].x, w[1].y - w[0].y);
        let l = dx.hypot(dy);
        if l < 1e-9 {
            continue;
        }
        // Inward normal of a counter-clockwise ring.
        let n = [-dy / l, dx / l];
        let shift = if open.contains(&k) { -5.0 } else { depth };
        let off = n[0] * w[0].x + n[1] * w[0].y + shift;
        out = clip_half_plane(&out, n, off);
    }
    out
}

/// The part of a convex polygon where `n · x ≥ off` (Sutherland–Hodgman).
fn clip_half_plane(p: &Polygon<f64>, n: [f64; 2], off: f64) -> Polygon<f64> {
    let pts = &p.exterior().0;
    let side = |c: &Coord<f64>| n[0] * c.x + n[1] * c.y - off;
    let mut out: Vec<Coord<f64>> = Vec::new();
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (sa, sb) = (side(&a), side(&b));
        if sa >= 0.0 {
            out.push(a);
        }
        if (sa >= 0.0) != (sb >= 0.0) {
            let t = sa / (sa - sb);
            out.push(Coord {
                x: a.x + (b.x - a.x) * t,
                y: a.y + (b.y - a.y) * t,
            });
        }
    }
    if out.len() < 3 {
        return Polygon::new(LineString::new(Vec::new()), Vec::new());
    }
    Polygon::new(LineString::new(out), Vec::new())
}

/// The part of segment `a`–`b` inside a convex polygon (Cyrus–Beck), if any.
fn clip_segment(p: &Polygon<f64>, a: [f64; 2], b: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    let p = p.orient(Direction::Default);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    let d = [b[0] - a[0], b[1] - a[1]];
    for w in p.exterior().0.windows(2) {
        let n = [-(w[1].y - w[0].y), w[1].x - w[0].x];
        let num = n[0] * (a[0] - w[0].x) + n[1] * (a[1] - w[0].y);
        let den = n[0] * d[0] + n[1] * d[1];
        if den.abs() < 1e-12 {
            if num < 0.0 {
                return None;
            }
            continue;
        }
        let t = -num / den;
        if den > 0.0 {
            t0 = t0.max(t);
        } else {
            t1 = t1.min(t);
        }
    }
    (t1 > t0).then(|| {
        (
            [a[0] + d[0] * t0, a[1] + d[1] * t0],
            [a[0] + d[0] * t1, a[1] + d[1] * t1],
        )
    })
}

/// Smallest and largest `n · x` over the polygon's vertices.
fn projection_range(p: &Polygon<f64>, n: [f64; 2]) -> (f64, f64) {
    p.exterior()
        .0
        .iter()
        .map(|c| n[0] * c.x + n[1] * c.y)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// Axis-aligned rectangle.
fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon<f64> {
    Polygon::new(
        LineString::from(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]),
        Vec::new(),
    )
}

/// The rectangle `width` wide around segment `a`–`b` (square ends, no caps), counter-clockwise
/// like every strip (a union of strips needs one winding order).
fn segment_strip(a: [f64; 2], b: [f64; 2], width: f64) -> Polygon<f64> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy).max(1e-9);
    let h = width / 2.0;
    let n = [-dy / l * h, dx / l * h];
    Polygon::new(
        LineString::from(vec![
            [a[0] + n[0], a[1] + n[1]],
            [b[0] + n[0], b[1] + n[1]],
            [b[0] - n[0], b[1] - n[1]],
            [a[0] - n[0], a[1] - n[1]],
            [a[0] + n[0], a[1] + n[1]],
        ]),
        Vec::new(),
    )
    .orient(Direction::Default)
}

/// The strip `width` wide along the arc of radius `r` around `c` from angle `a0` to `a1`, and
/// its centre line. The outer edge's chords cut into the strip by at most [`ARC_SAGITTA_M`].
fn arc_strip(c: [f64; 2], r: f64, width: f64, a0: f64, a1: f64) -> (Polygon<f64>, LineString<f64>) {
    let outer = r + width / 2.0;
    let inner = (r - width / 2.0).max(1.0);
    let step = 2.0 * (1.0 - ARC_SAGITTA_M / outer).acos();
    let n = (((a1 - a0) / step).ceil() as usize).max(2);
    let at = |radius: f64, k: usize| {
        let a = a0 + (a1 - a0) * k as f64 / n as f64;
        [c[0] + radius * a.cos(), c[1] + radius * a.sin()]
    };
    let mut ring: Vec<[f64; 2]> = (0..=n).map(|k| at(outer, k)).collect();
    ring.extend((0..=n).rev().map(|k| at(inner, k)));
    ring.push(ring[0]);
    let centre: Vec<[f64; 2]> = (0..=n).map(|k| at(r, k)).collect();
    (
        Polygon::new(LineString::from(ring), Vec::new()).orient(Direction::Default),
        LineString::from(centre),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo::{Distance, Intersects, Validation};

    fn seeds() -> std::ops::Range<u64> {
        0..40
    }

    #[test]
    fn the_same_seed_gives_the_same_city() {
        for seed in [0, 7, 123] {
            assert_eq!(generate(seed).to_geojson(), generate(seed).to_geojson());
        }
        assert_ne!(generate(1).to_geojson(), generate(2).to_geojson());
    }

    #[test]
    fn buildings_are_valid_disjoint_and_a_street_apart_across_blocks() {
        for seed in seeds() {
            let city = generate(seed);
            let b = &city.buildings;
            assert!(
                (30..=MAX_BUILDINGS).contains(&b.len()),
                "seed {seed}: {} buildings",
                b.len()
            );
            for (i, x) in b.iter().enumerate() {
                assert!(x.polygon.is_valid(), "seed {seed}: building {i} invalid");
                assert!(x.polygon.unsigned_area() >= MIN_BUILDING_AREA_M2);
            }
            let rects: Vec<_> = b
                .iter()
                .map(|x| x.polygon.bounding_rect().unwrap())
                .collect();
            for i in 0..b.len() {
                for j in i + 1..b.len() {
                    let (ri, rj) = (rects[i], rects[j]);
                    let gap_x = (rj.min().x - ri.max().x).max(ri.min().x - rj.max().x);
                    let gap_y = (rj.min().y - ri.max().y).max(ri.min().y - rj.max().y);
                    if gap_x.max(gap_y) > MIN_STREET_WIDTH_M {
                        continue;
                    }
                    assert!(
                        !b[i].polygon.intersects(&b[j].polygon),
                        "seed {seed}: buildings {i} and {j} overlap"
                    );
                    if b[i].block != b[j].block {
                        let d = Euclidean.distance(&b[i].polygon, &b[j].polygon);
                        assert!(
                            d >= MIN_STREET_WIDTH_M - 0.05,
                            "seed {seed}: buildings {i} and {j} of different blocks are {d:.2} m apart"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn every_street_is_clear_at_its_drawn_width() {
        for seed in seeds() {
            let city = generate(seed);
            for (k, s) in city.streets.iter().enumerate() {
                assert!(
                    (MIN_STREET_WIDTH_M..=MAX_STREET_WIDTH_M).contains(&s.width_m),
                    "seed {seed}: street {k} is {} m wide",
                    s.width_m
                );
                // The strip shrunk by 5 cm on each side must touch no building.
                let core = s.clear.buffer(-0.05);
                for (i, b) in city.buildings.iter().enumerate() {
                    assert!(
                        !core.intersects(&b.polygon),
                        "seed {seed}: building {i} stands in {:?} street {k} ({:.1} m wide)",
                        s.kind,
                        s.width_m
                    );
                }
            }
        }
    }

    #[test]
    fn the_geojson_loads_without_repairs() {
        for seed in [0, 3, 11] {
            let city = generate(seed);
            let dir = std::env::temp_dir().join(format!("sortie-citygen-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join(format!("city-{seed}.geojson"));
            std::fs::write(&path, city.to_geojson()).unwrap();
            let map = crate::map::load(&path).unwrap();
            assert!(map.warnings.is_empty(), "seed {seed}: {:?}", map.warnings);
            assert_eq!(map.obstacles.len(), city.buildings.len(), "seed {seed}");
            let _ = std::fs::remove_file(&path);
        }
    }

    #[test]
    fn seeds_give_varied_cities() {
        let cities: Vec<CitySummary> = (0..60).map(|s| generate(s).summary).collect();
        let any = |f: &dyn Fn(&CitySummary) -> bool| cities.iter().filter(|c| f(c)).count();
        assert!(any(&|c| c.arcs > 0) >= 10, "curved streets");
        assert!(any(&|c| c.dead_ends > 0) >= 10, "dead ends");
        assert!(any(&|c| c.squares > 0) >= 20, "squares");
        assert!(any(&|c| c.courtyards > 0) >= 10, "courtyards");
        assert!(any(&|c| c.open_courtyards > 0) >= 10, "U and L blocks");
        assert!(any(&|c| c.districts.len() > 1) >= 15, "several districts");
        let kinds = |k: DistrictKind| {
            cities
                .iter()
                .filter(|c| c.districts.iter().any(|d| d.kind == k))
                .count()
        };
        assert!(kinds(DistrictKind::Grid) >= 10);
        assert!(kinds(DistrictKind::JitteredGrid) >= 10);
        assert!(kinds(DistrictKind::Irregular) >= 10);
        assert!(any(&|c| c.street_width_m[0] < 15.0) >= 30, "narrow streets");
        assert!(any(&|c| c.street_width_m[1] > 45.0) >= 30, "wide streets");
        assert!(
            any(&|c| c.size_m[0].max(c.size_m[1]) > 1000.0) >= 5,
            "large cities"
        );
        assert!(
            any(&|c| c.size_m[0].max(c.size_m[1]) < 800.0) >= 5,
            "small cities"
        );
        assert!(any(&|c| c.buildings < 100) >= 5, "few buildings");
        assert!(any(&|c| c.buildings > 200) >= 5, "many buildings");
        let mut angles: Vec<i64> = cities
            .iter()
            .flat_map(|c| c.districts.iter().map(|d| (d.angle_deg / 10.0) as i64))
            .collect();
        angles.sort_unstable();
        angles.dedup();
        assert!(angles.len() >= 15, "street angles: {angles:?}");
    }
}
