//! TSPLIB reader: `EUC_2D`, `CEIL_2D`, `GEO`, `ATT` coordinates and `EXPLICIT` weights
//! (`FULL_MATRIX`, `UPPER_ROW`, `LOWER_ROW`, `UPPER_DIAG_ROW`, `LOWER_DIAG_ROW`).

use super::Matrix;

/// How the instance defines its distances.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeWeightType {
    /// Euclidean, rounded to the nearest integer.
    Euc2d,
    /// Euclidean, rounded up.
    Ceil2d,
    /// Geographical (latitude/longitude in DDD.MM), kilometres on the TSPLIB sphere.
    Geo,
    /// Pseudo-Euclidean (the `att` instances).
    Att,
    /// Weights given in `EDGE_WEIGHT_SECTION`.
    Explicit,
}

/// A parsed TSPLIB instance.
#[derive(Debug, Clone)]
pub struct Instance {
    /// `NAME`.
    pub name: String,
    /// `EDGE_WEIGHT_TYPE`.
    pub weight_type: EdgeWeightType,
    /// Node coordinates (for coordinate types; 0-based index = TSPLIB id − 1).
    pub coords: Option<Vec<[f64; 2]>>,
    /// The explicit weights, when `weight_type` is `Explicit`.
    pub weights: Option<Matrix>,
}

/// A TSPLIB parse error, naming the 1-based line where it happened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct TsplibError {
    /// 1-based line number (0 when the error is about the file as a whole).
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// The largest `DIMENSION` read: the solvers hold dense `n × n` matrices of `f64`, 200 MB at
/// 5,000 nodes. A larger `DIMENSION` is refused on its line, before anything is allocated.
pub const MAX_DIMENSION: usize = 5_000;
/// The largest TSPLIB file read, bytes (a full 5,000-node matrix written with 9 characters per
/// weight fits).
pub const MAX_FILE_BYTES: usize = 256 << 20;
/// The largest coordinate or explicit weight magnitude: distances up to ~3·10⁹ summed over
/// [`MAX_DIMENSION`] legs stay below 2⁵³, so every TSPLIB distance and tour length is exact in
/// `f64` (±1e308 would make them infinite).
pub const MAX_MAGNITUDE: f64 = 1e9;

fn err(line: usize, message: impl Into<String>) -> TsplibError {
    TsplibError {
        line,
        message: message.into(),
    }
}

/// Parses the text of a TSPLIB file.
pub fn parse(text: &str) -> Result<Instance, TsplibError> {
    let mut name = String::new();
    let mut dim: Option<usize> = None;
    let mut weight_type: Option<EdgeWeightType> = None;
    let mut format: Option<String> = None;
    let mut coords: Option<Vec<Option<[f64; 2]>>> = None;
    let mut weights: Vec<(usize, f64)> = Vec::new();
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .peekable();
    let mut weight_line = 0;
    // The last data section read (name, line, entries): a data line after it has one too many.
    let mut last_section: Option<(&str, usize, usize)> = None;
    while let Some((ln, line)) = lines.next() {
        if line.is_empty() {
            continue;
        }
        if line == "EOF" {
            break;
        }
        let (key, value) = match line.split_once(':') {
            Some((k, v)) => (k.trim(), v.trim()),
            None => (line, ""),
        };
        match key {
            "NAME" => name = value.to_string(),
            "COMMENT" | "CAPACITY" => {}
            "TYPE" => {
                if !matches!(value, "TSP" | "ATSP") {
                    return Err(err(
                        ln,
                        format!("unsupported TYPE `{value}` (expected TSP or ATSP)"),
                    ));
                }
            }
            "DIMENSION" => {
                // A second DIMENSION would leave the sections read before it at the old size
                // (coordinates for 4 nodes, weights for 7: found by fuzzing).
                if let Some(d) = dim {
                    return Err(err(ln, format!("DIMENSION given twice (first {d})")));
                }
                let d: usize = value
                    .parse()
                    .map_err(|_| err(ln, format!("DIMENSION `{value}` is not a whole number")))?;
                if d == 0 {
                    return Err(err(ln, "DIMENSION must be at least 1"));
                }
                if d > MAX_DIMENSION {
                    return Err(err(
                        ln,
                        format!(
                            "DIMENSION {d} is more than the {MAX_DIMENSION} nodes sortie solves \
                             (its distance matrix alone would take {:.1e} bytes)",
                            (d as f64) * (d as f64) * 8.0
                        ),
                    ));
                }
                dim = Some(d);
            }
            "EDGE_WEIGHT_TYPE" => {
                weight_type = Some(match value {
                    "EUC_2D" => EdgeWeightType::Euc2d,
                    "CEIL_2D" => EdgeWeightType::Ceil2d,
                    "GEO" => EdgeWeightType::Geo,
                    "ATT" => EdgeWeightType::Att,
                    "EXPLICIT" => EdgeWeightType::Explicit,
                    other => {
                        return Err(err(ln, format!("unsupported EDGE_WEIGHT_TYPE `{other}`")));
                    }
                })
            }
            "EDGE_WEIGHT_FORMAT" => format = Some(value.to_string()),
            "DISPLAY_DATA_TYPE" | "NODE_COORD_TYPE" => {}
            "NODE_COORD_SECTION" => {
                let d = dim.ok_or_else(|| err(ln, "NODE_COORD_SECTION before DIMENSION"))?;
                // Grown as coordinates arrive: a DIMENSION with few coordinates costs nothing.
                let mut c: Vec<Option<[f64; 2]>> = Vec::new();
                for _ in 0..d {
                    let (ln, l) = next_data_line(&mut lines, ln, "NODE_COORD_SECTION")?;
                    let f: Vec<&str> = l.split_whitespace().collect();
                    if f.len() < 3 {
                        return Err(err(ln, format!("expected `id x y`, found `{l}`")));
                    }
                    let id: usize = f[0].parse().map_err(|_| {
                        err(ln, format!("node id `{}` is not a whole number", f[0]))
                    })?;
                    if id == 0 || id > d {
                        return Err(err(ln, format!("node id {id} outside 1..={d}")));
                    }
                    let x = bounded(f[1], ln)?;
                    let y = bounded(f[2], ln)?;
                    if c.len() < id {
                        c.resize(id, None);
                    }
                    if c[id - 1].replace([x, y]).is_some() {
                        return Err(err(ln, format!("node id {id} given twice")));
                    }
                }
                c.resize(d, None);
                coords = Some(c);
                last_section = Some(("NODE_COORD_SECTION", ln, d));
            }
            "DISPLAY_DATA_SECTION" => {
                let d = dim.ok_or_else(|| err(ln, "DISPLAY_DATA_SECTION before DIMENSION"))?;
                for _ in 0..d {
                    next_data_line(&mut lines, ln, "DISPLAY_DATA_SECTION")?;
                }
                last_section = Some(("DISPLAY_DATA_SECTION", ln, d));
            }
            "EDGE_WEIGHT_SECTION" => {
                weight_line = ln;
                let d = dim.ok_or_else(|| err(ln, "EDGE_WEIGHT_SECTION before DIMENSION"))?;
                let fmt = format
                    .as_deref()
                    .ok_or_else(|| err(ln, "EDGE_WEIGHT_SECTION before EDGE_WEIGHT_FORMAT"))?;
                let want = weight_count(fmt, d)
                    .ok_or_else(|| err(ln, format!("unsupported EDGE_WEIGHT_FORMAT `{fmt}`")))?;
                while weights.len() < want {
                    let (ln, l) = next_data_line(&mut lines, ln, "EDGE_WEIGHT_SECTION")?;
                    for tok in l.split_whitespace() {
                        weights.push((ln, bounded(tok, ln)?));
                    }
                }
                if weights.len() > want {
                    return Err(err(
                        weights[want].0,
                        format!("EDGE_WEIGHT_SECTION has more than {want} values"),
                    ));
                }
                last_section = Some(("EDGE_WEIGHT_SECTION", ln, want));
            }
            other => {
                let data = other
                    .split_whitespace()
                    .next()
                    .is_some_and(|t| t.parse::<f64>().is_ok());
                return Err(match last_section {
                    Some((section, at, n)) if data => err(
                        ln,
                        format!(
                            "`{line}`: more entries than the {n} of {section} (line {at}, \
                             DIMENSION {}); fix DIMENSION or remove the extra lines",
                            dim.unwrap_or(0)
                        ),
                    ),
                    _ => err(ln, format!("unknown keyword `{other}`")),
                });
            }
        }
    }
    let dim = dim.ok_or_else(|| err(0, "missing DIMENSION"))?;
    let weight_type = weight_type.ok_or_else(|| err(0, "missing EDGE_WEIGHT_TYPE"))?;
    let coords = match coords {
        Some(c) => Some(
            c.into_iter()
                .enumerate()
                .map(|(i, p)| p.ok_or_else(|| err(0, format!("node {} has no coordinates", i + 1))))
                .collect::<Result<Vec<_>, _>>()?,
        ),
        None => None,
    };
    let weights = if weight_type == EdgeWeightType::Explicit {
        if weights.is_empty() {
            return Err(err(0, "EXPLICIT weights but no EDGE_WEIGHT_SECTION"));
        }
        let fmt = format.as_deref().unwrap_or("FULL_MATRIX");
        Some(explicit_matrix(fmt, dim, &weights, weight_line)?)
    } else {
        if coords.is_none() {
            return Err(err(
                0,
                "coordinate EDGE_WEIGHT_TYPE but no NODE_COORD_SECTION",
            ));
        }
        None
    };
    Ok(Instance {
        name,
        weight_type,
        coords,
        weights,
    })
}

fn next_data_line<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    section_line: usize,
    section: &str,
) -> Result<(usize, &'a str), TsplibError> {
    for (ln, l) in lines.by_ref() {
        if l == "EOF" {
            return Err(err(
                ln,
                format!("{section} (line {section_line}) ends early at EOF"),
            ));
        }
        if !l.is_empty() {
            return Ok((ln, l));
        }
    }
    Err(err(
        section_line,
        format!("{section} ends early at the end of the file"),
    ))
}

fn number(tok: &str, ln: usize) -> Result<f64, TsplibError> {
    tok.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| err(ln, format!("`{tok}` is not a number")))
}

/// A number within ±[`MAX_MAGNITUDE`].
fn bounded(tok: &str, ln: usize) -> Result<f64, TsplibError> {
    let v = number(tok, ln)?;
    if v.abs() > MAX_MAGNITUDE {
        return Err(err(
            ln,
            format!(
                "`{tok}` is beyond ±{MAX_MAGNITUDE:e}: distances and tour lengths would overflow \
                 or lose precision"
            ),
        ));
    }
    Ok(v)
}

fn weight_count(fmt: &str, d: usize) -> Option<usize> {
    Some(match fmt {
        "FULL_MATRIX" => d * d,
        "UPPER_ROW" | "LOWER_ROW" => d * (d - 1) / 2,
        "UPPER_DIAG_ROW" | "LOWER_DIAG_ROW" => d * (d + 1) / 2,
        _ => return None,
    })
}

fn explicit_matrix(
    fmt: &str,
    d: usize,
    w: &[(usize, f64)],
    line: usize,
) -> Result<Matrix, TsplibError> {
    let mut data = vec![0.0; d * d];
    let mut it = w.iter().map(|&(_, v)| v);
    let mut set = |i: usize, j: usize, v: f64| {
        data[i * d + j] = v;
        data[j * d + i] = v;
    };
    match fmt {
        "FULL_MATRIX" => {
            let m = w.iter().map(|&(_, v)| v).collect();
            return Matrix::from_row_major(d, m).map_err(|e| err(line, e.to_string()));
        }
        "UPPER_ROW" => {
            (0..d).for_each(|i| (i + 1..d).for_each(|j| set(i, j, it.next().unwrap_or(0.0))))
        }
        "LOWER_ROW" => {
            (0..d).for_each(|i| (0..i).for_each(|j| set(i, j, it.next().unwrap_or(0.0))))
        }
        "UPPER_DIAG_ROW" => {
            (0..d).for_each(|i| (i..d).for_each(|j| set(i, j, it.next().unwrap_or(0.0))))
        }
        _ => (0..d).for_each(|i| (0..=i).for_each(|j| set(i, j, it.next().unwrap_or(0.0)))),
    }
    (0..d).for_each(|i| data[i * d + i] = 0.0);
    Matrix::from_row_major(d, data).map_err(|e| err(line, e.to_string()))
}

fn nint(x: f64) -> f64 {
    (x + 0.5).floor()
}

fn geo_radians(x: f64) -> f64 {
    let deg = x.trunc();
    let min = x - deg;
    std::f64::consts::PI * (deg + 5.0 * min / 3.0) / 180.0
}

impl Instance {
    /// Number of nodes.
    pub fn dimension(&self) -> usize {
        self.weights
            .as_ref()
            .map_or_else(|| self.coords.as_ref().map_or(0, Vec::len), Matrix::len)
    }

    /// The distance matrix exactly as TSPLIB defines it for this instance (integer-valued).
    pub fn tsplib_matrix(&self) -> Matrix {
        if let Some(w) = &self.weights {
            return w.clone();
        }
        let c = self.coords.as_deref().unwrap_or(&[]);
        let t = self.weight_type;
        Matrix::from_fn(c.len(), |i, j| {
            let (a, b) = (c[i], c[j]);
            let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
            match t {
                EdgeWeightType::Euc2d | EdgeWeightType::Explicit => nint(dx.hypot(dy)),
                EdgeWeightType::Ceil2d => dx.hypot(dy).ceil(),
                EdgeWeightType::Att => {
                    let r = ((dx * dx + dy * dy) / 10.0).sqrt();
                    let t = nint(r);
                    if t < r { t + 1.0 } else { t }
                }
                EdgeWeightType::Geo => {
                    const RRR: f64 = 6378.388;
                    let (lat_i, lon_i) = (geo_radians(a[0]), geo_radians(a[1]));
                    let (lat_j, lon_j) = (geo_radians(b[0]), geo_radians(b[1]));
                    let q1 = (lon_i - lon_j).cos();
                    let q2 = (lat_i - lat_j).cos();
                    let q3 = (lat_i + lat_j).cos();
                    (RRR * (0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3))
                        .clamp(-1.0, 1.0)
                        .acos()
                        + 1.0)
                        .trunc()
                }
            }
        })
    }

    /// Unrounded Euclidean distances between the coordinates (the mTSPLIB min-max convention);
    /// explicit instances return their weights.
    pub fn euclidean_matrix(&self) -> Matrix {
        match (&self.weights, &self.coords) {
            (Some(w), _) => w.clone(),
            (None, Some(c)) => Matrix::euclidean(c),
            (None, None) => Matrix::from_fn(0, |_, _| 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found by the `tsplib` fuzz target: a coordinate section for DIMENSION 4, then DIMENSION 7
    /// and an explicit 7 × 7 matrix, made an instance whose coordinates and weights disagree on
    /// the number of nodes.
    #[test]
    fn a_second_dimension_is_refused() {
        let t = "NAME : s4\nTYPE : TSP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : GEO\n\
                 NODE_COORD_SECTION\n1 38.24 20.42\n2 39.57 26.15\n3 40.56 25.32\n4 -36.26 -23.12\n\
                 DIMENSION : 2\nEDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\n\
                 EDGE_WEIGHT_SECTION\n0 3\n3 0\nEOF\n";
        let e = parse(t).unwrap_err();
        assert_eq!(e.line, 10, "{e}");
        assert!(e.message.contains("DIMENSION given twice"), "{e}");
    }

    #[test]
    fn euc_2d_rounds() {
        let t = "NAME : x\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 1.6 0\n3 0 2.4\nEOF\n";
        let i = parse(t).unwrap();
        let m = i.tsplib_matrix();
        assert_eq!(m.get(0, 1), 2.0);
        assert_eq!(m.get(0, 2), 2.0);
        assert!((i.euclidean_matrix().get(0, 1) - 1.6).abs() < 1e-12);
    }

    #[test]
    fn explicit_full_matrix_and_errors_name_the_line() {
        let t = "NAME : a\nTYPE : ATSP\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 3\n5 0\nEOF\n";
        let m = parse(t).unwrap().tsplib_matrix();
        assert_eq!((m.get(0, 1), m.get(1, 0)), (3.0, 5.0));
        let bad = t.replace("5 0", "5 x");
        assert_eq!(parse(&bad).unwrap_err().line, 8);
        let bad = "NAME : a\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n3 1 1\n";
        let e = parse(bad).unwrap_err();
        assert_eq!(e.line, 6, "{e}");
        assert!(
            parse("DIMENSION : two\n")
                .unwrap_err()
                .to_string()
                .starts_with("line 1:")
        );
    }

    #[test]
    fn geo_and_att_match_tsplib_formulas() {
        // ulysses-style GEO coordinates: 38.24 20.42 and 39.57 26.15 (TSPLIB distance 509).
        let t = "NAME : g\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : GEO\nNODE_COORD_SECTION\n1 38.24 20.42\n2 39.57 26.15\nEOF\n";
        assert_eq!(parse(t).unwrap().tsplib_matrix().get(0, 1), 509.0);
        let t = "NAME : a\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : ATT\nNODE_COORD_SECTION\n1 0 0\n2 30 40\nEOF\n";
        // sqrt(2500 / 10) = 15.81 → 16.
        assert_eq!(parse(t).unwrap().tsplib_matrix().get(0, 1), 16.0);
    }
}
