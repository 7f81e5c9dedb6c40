//! 3D (and 1D) lookup tables in the Adobe/Resolve `.cube` format, their interpolation, shapers
//! for scene-referred grading, Selan's identity-strip baking workflow, and LUT baking.
//!
//! **Format** (Adobe *Cube LUT Specification* 1.0, 2013): `TITLE "text"`, `LUT_1D_SIZE N`
//! (2–65 536), `LUT_3D_SIZE N` (2–256), `DOMAIN_MIN r g b`, `DOMAIN_MAX r g b` (default 0 and 1),
//! `#` comments, then one `r g b` line per entry, red varying fastest in 3D tables. DaVinci
//! Resolve's extension is also read: a 1D shaper and a 3D table in one file (1D entries first),
//! with `LUT_1D_INPUT_RANGE min max` / `LUT_3D_INPUT_RANGE min max`. Numbers are written in the
//! shortest form that parses back to the same `f32`, so write → read is exact.
//!
//! **Interpolation**: trilinear, and tetrahedral (the six-tetrahedron split of the lattice cube
//! along its neutral diagonal; Kasson, Nin, Plouffe & Hafner 1995, *Performing color space
//! conversions with three-dimensional linear interpolation*, J. Electronic Imaging 4(3)). Both
//! are exact for affine tables; tetrahedral keeps the neutral axis on the neutral diagonal.
//! Inputs outside the domain are clamped to it.
//!
//! **Shapers** (scene-referred grading: scene value → [0, 1] before the table): `log2` over a
//! range of stops around 0.18, `pq` (SMPTE ST 2084 of the value in cd/m² at `scale` cd/m² per
//! unit), `sqrt` and `sqrt2` (square root, and square root applied twice, of `x / max`).
//!
//! **Identity strip** (Selan 2005, *Using Lookup Tables to Accelerate Color Transformations*,
//! GPU Gems 2 ch. 24): an N³ table as an N²×N image of N slices side by side; slice `b` occupies
//! columns `b·N … b·N + N − 1`, within it column = red index, row = green index (top row 0).
//! Code values are `round(v · (2^bits − 1))`; when reading back, a code that is the rounding of
//! a lattice value `k/(N−1)` decodes to exactly that value (the code carries no more precision,
//! and this makes an unedited strip give back the identity exactly).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use glam::DVec3;

use super::options::{parse_params, split_name};
use super::DisplayError;
use crate::display::transfer::{pq_eotf, pq_inverse_eotf};
use crate::io::{write_atomically, IoError};

/// Largest 3D table size accepted (Adobe Cube spec).
pub const MAX_3D_SIZE: usize = 256;
/// Largest 1D table size accepted (Adobe Cube spec).
pub const MAX_1D_SIZE: usize = 65_536;

/// An error in a `.cube` file or a LUT operation; names the file and, where known, the line.
#[derive(Debug, thiserror::Error)]
pub enum LutError {
    /// A syntax or content error at a line.
    #[error("{}:{line}: {message}", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// A whole-file error (entry count, missing size, unreadable).
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// Reading or writing failed.
    #[error(transparent)]
    Io(#[from] IoError),
}

/// How a 3D table is interpolated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Trilinear (8 lattice points).
    Trilinear,
    /// Tetrahedral (4 lattice points).
    #[default]
    Tetrahedral,
}

impl FromStr for Interpolation {
    type Err = DisplayError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "trilinear" => Ok(Interpolation::Trilinear),
            "tetrahedral" => Ok(Interpolation::Tetrahedral),
            _ => Err(DisplayError::option(
                "--lut-interpolation",
                s,
                "expected trilinear or tetrahedral",
            )),
        }
    }
}

/// A per-channel 1D table.
#[derive(Debug, Clone, PartialEq)]
pub struct Lut1d {
    /// Input value of the first entry, per channel.
    pub domain_min: [f32; 3],
    /// Input value of the last entry, per channel.
    pub domain_max: [f32; 3],
    /// The entries (at least 2).
    pub data: Vec<[f32; 3]>,
}

/// A 3D table of `size³` RGB entries, red index fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct Lut3d {
    /// Lattice points per axis (2–256).
    pub size: usize,
    /// Input value of lattice index 0, per channel.
    pub domain_min: [f32; 3],
    /// Input value of lattice index `size − 1`, per channel.
    pub domain_max: [f32; 3],
    /// Entries, index `r + size·(g + size·b)`.
    pub data: Vec<[f32; 3]>,
}

/// The content of a `.cube` file: an optional title, 1D table and 3D table (at least one).
#[derive(Debug, Clone, PartialEq)]
pub struct CubeFile {
    /// `TITLE`.
    pub title: Option<String>,
    /// The 1D table (applied first when both are present).
    pub lut1d: Option<Lut1d>,
    /// The 3D table.
    pub lut3d: Option<Lut3d>,
}

fn normalise(x: f64, min: f32, max: f32) -> f64 {
    ((x - f64::from(min)) / (f64::from(max) - f64::from(min))).clamp(0.0, 1.0)
}

impl Lut1d {
    /// Applies the table per channel (linear interpolation; clamped to the domain).
    #[must_use]
    pub fn apply(&self, rgb: DVec3) -> DVec3 {
        let n = self.data.len();
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let t = normalise(rgb[c], self.domain_min[c], self.domain_max[c]) * (n - 1) as f64;
            let i = (t.floor() as usize).min(n - 2);
            let f = t - i as f64;
            *o = f64::from(self.data[i][c]) * (1.0 - f) + f64::from(self.data[i + 1][c]) * f;
        }
        DVec3::from_array(out)
    }
}

impl Lut3d {
    /// The identity table of `size` on [0, 1].
    #[must_use]
    pub fn identity(size: usize) -> Self {
        Self::from_fn(size, |rgb| rgb)
    }

    /// A table on [0, 1] sampling `f` at the lattice points `(i, j, k) / (size − 1)`.
    #[must_use]
    pub fn from_fn(size: usize, f: impl Fn(DVec3) -> DVec3) -> Self {
        let step = 1.0 / (size - 1) as f64;
        let mut data = Vec::with_capacity(size * size * size);
        for b in 0..size {
            for g in 0..size {
                for r in 0..size {
                    let v = f(DVec3::new(
                        r as f64 * step,
                        g as f64 * step,
                        b as f64 * step,
                    ));
                    data.push([v.x as f32, v.y as f32, v.z as f32]);
                }
            }
        }
        Lut3d {
            size,
            domain_min: [0.0; 3],
            domain_max: [1.0; 3],
            data,
        }
    }

    #[inline]
    fn at(&self, r: usize, g: usize, b: usize) -> DVec3 {
        let v = self.data[r + self.size * (g + self.size * b)];
        DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
    }

    /// Looks `rgb` up (clamped to the domain) with the chosen interpolation.
    #[must_use]
    pub fn apply(&self, rgb: DVec3, interpolation: Interpolation) -> DVec3 {
        let n = self.size;
        let mut idx = [0usize; 3];
        let mut frac = [0.0f64; 3];
        for c in 0..3 {
            let t = normalise(rgb[c], self.domain_min[c], self.domain_max[c]) * (n - 1) as f64;
            let i = (t.floor() as usize).min(n - 2);
            idx[c] = i;
            frac[c] = t - i as f64;
        }
        let [r, g, b] = idx;
        let [fr, fg, fb] = frac;
        let c000 = self.at(r, g, b);
        let c111 = self.at(r + 1, g + 1, b + 1);
        match interpolation {
            Interpolation::Trilinear => {
                let c100 = self.at(r + 1, g, b);
                let c010 = self.at(r, g + 1, b);
                let c110 = self.at(r + 1, g + 1, b);
                let c001 = self.at(r, g, b + 1);
                let c101 = self.at(r + 1, g, b + 1);
                let c011 = self.at(r, g + 1, b + 1);
                let c00 = c000.lerp(c100, fr);
                let c10 = c010.lerp(c110, fr);
                let c01 = c001.lerp(c101, fr);
                let c11 = c011.lerp(c111, fr);
                c00.lerp(c10, fg).lerp(c01.lerp(c11, fg), fb)
            }
            Interpolation::Tetrahedral => {
                if fr > fg {
                    if fg > fb {
                        let (c100, c110) = (self.at(r + 1, g, b), self.at(r + 1, g + 1, b));
                        c000 + fr * (c100 - c000) + fg * (c110 - c100) + fb * (c111 - c110)
                    } else if fr > fb {
                        let (c100, c101) = (self.at(r + 1, g, b), self.at(r + 1, g, b + 1));
                        c000 + fr * (c100 - c000) + fb * (c101 - c100) + fg * (c111 - c101)
                    } else {
                        let (c001, c101) = (self.at(r, g, b + 1), self.at(r + 1, g, b + 1));
                        c000 + fb * (c001 - c000) + fr * (c101 - c001) + fg * (c111 - c101)
                    }
                } else if fb > fg {
                    let (c001, c011) = (self.at(r, g, b + 1), self.at(r, g + 1, b + 1));
                    c000 + fb * (c001 - c000) + fg * (c011 - c001) + fr * (c111 - c011)
                } else if fb > fr {
                    let (c010, c011) = (self.at(r, g + 1, b), self.at(r, g + 1, b + 1));
                    c000 + fg * (c010 - c000) + fb * (c011 - c010) + fr * (c111 - c011)
                } else {
                    let (c010, c110) = (self.at(r, g + 1, b), self.at(r + 1, g + 1, b));
                    c000 + fg * (c010 - c000) + fr * (c110 - c010) + fb * (c111 - c110)
                }
            }
        }
    }
}

impl CubeFile {
    /// Applies the 1D table (if any), then the 3D table (if any).
    #[must_use]
    pub fn apply(&self, rgb: DVec3, interpolation: Interpolation) -> DVec3 {
        let rgb = self.lut1d.as_ref().map_or(rgb, |l| l.apply(rgb));
        self.lut3d
            .as_ref()
            .map_or(rgb, |l| l.apply(rgb, interpolation))
    }

    /// Parses `.cube` text; `path` is used in error messages only.
    ///
    /// # Errors
    /// [`LutError::Line`] for a malformed line (unknown keyword, wrong number count, bad number,
    /// size out of range, keyword after data); [`LutError::File`] for a missing size or a wrong
    /// number of entries.
    pub fn parse(text: &str, path: &Path) -> Result<CubeFile, LutError> {
        let at = |line: usize, message: String| LutError::Line {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut title = None;
        let mut size1d: Option<(usize, usize)> = None;
        let mut size3d: Option<(usize, usize)> = None;
        let mut domain_min: Option<[f32; 3]> = None;
        let mut domain_max: Option<[f32; 3]> = None;
        let mut range1d: Option<(f32, f32)> = None;
        let mut range3d: Option<(f32, f32)> = None;
        let mut data: Vec<[f32; 3]> = Vec::new();
        let mut first_data_line = 0;
        let numbers = |line: usize,
                       fields: &[&str],
                       count: usize,
                       what: &str|
         -> Result<Vec<f32>, LutError> {
            if fields.len() != count {
                return Err(at(
                    line,
                    format!("{what} needs {count} numbers, found {}", fields.len()),
                ));
            }
            fields
                .iter()
                .map(|f| {
                    f.parse::<f32>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| at(line, format!("{what}: {f:?} is not a finite number")))
                })
                .collect()
        };
        // A UTF-8 byte-order mark (some Windows editors write one) is not part of the first line.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split_whitespace().collect();
            let keyword = fields[0];
            // `nan`, `inf` and `infinity` parse as numbers: a table entry, refused as not finite.
            let starts_numeric = keyword
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_digit() || c == '-' || c == '+' || c == '.')
                || keyword.parse::<f64>().is_ok();
            if starts_numeric {
                let v = numbers(line_no, &fields, 3, "a table entry")?;
                if data.is_empty() {
                    first_data_line = line_no;
                }
                data.push([v[0], v[1], v[2]]);
                continue;
            }
            if !data.is_empty() {
                return Err(at(
                    line_no,
                    format!(
                        "keyword {keyword} after the table data began (line {first_data_line})"
                    ),
                ));
            }
            let rest = &fields[1..];
            match keyword {
                "TITLE" => {
                    let t = line["TITLE".len()..].trim();
                    title = Some(t.trim_matches('"').to_string());
                }
                "LUT_1D_SIZE" | "LUT_3D_SIZE" => {
                    let (max, slot) = if keyword == "LUT_1D_SIZE" { (MAX_1D_SIZE, &mut size1d) } else { (MAX_3D_SIZE, &mut size3d) };
                    if rest.len() != 1 {
                        return Err(at(line_no, format!("{keyword} needs one integer")));
                    }
                    let n: usize = rest[0]
                        .parse()
                        .map_err(|_| at(line_no, format!("{keyword} {:?} is not an integer", rest[0])))?;
                    if !(2..=max).contains(&n) {
                        return Err(at(line_no, format!("{keyword} {n} is outside 2..={max}")));
                    }
                    if slot.is_some() {
                        return Err(at(line_no, format!("{keyword} is given twice")));
                    }
                    *slot = Some((n, line_no));
                }
                "DOMAIN_MIN" | "DOMAIN_MAX" => {
                    let v = numbers(line_no, rest, 3, keyword)?;
                    let v = [v[0], v[1], v[2]];
                    if keyword == "DOMAIN_MIN" { domain_min = Some(v) } else { domain_max = Some(v) }
                }
                "LUT_1D_INPUT_RANGE" | "LUT_3D_INPUT_RANGE" => {
                    let v = numbers(line_no, rest, 2, keyword)?;
                    if v[0] >= v[1] {
                        return Err(at(line_no, format!("{keyword}: min {} is not below max {}", v[0], v[1])));
                    }
                    if keyword == "LUT_1D_INPUT_RANGE" { range1d = Some((v[0], v[1])) } else { range3d = Some((v[0], v[1])) }
                }
                _ => {
                    return Err(at(
                        line_no,
                        format!("unknown keyword {keyword:?}; expected TITLE, LUT_1D_SIZE, LUT_3D_SIZE, DOMAIN_MIN, DOMAIN_MAX, LUT_1D_INPUT_RANGE, LUT_3D_INPUT_RANGE, '#' comments or r g b entries"),
                    ))
                }
            }
        }
        let file_err = |message: String| LutError::File {
            path: path.to_path_buf(),
            message,
        };
        if size1d.is_none() && size3d.is_none() {
            return Err(file_err("no LUT_1D_SIZE or LUT_3D_SIZE line".into()));
        }
        let min = domain_min.unwrap_or([0.0; 3]);
        let max = domain_max.unwrap_or([1.0; 3]);
        for c in 0..3 {
            if min[c] >= max[c] {
                return Err(file_err(format!(
                    "DOMAIN_MIN {:?} is not below DOMAIN_MAX {:?} in every channel",
                    min, max
                )));
            }
        }
        let n1 = size1d.map_or(0, |(n, _)| n);
        let n3 = size3d.map_or(0, |(n, _)| n * n * n);
        if data.len() != n1 + n3 {
            let mut parts = Vec::new();
            if let Some((n, l)) = size1d {
                parts.push(format!("LUT_1D_SIZE {n} (line {l}) needs {n} entries"));
            }
            if let Some((n, l)) = size3d {
                parts.push(format!(
                    "LUT_3D_SIZE {n} (line {l}) needs {n}³ = {} entries",
                    n * n * n
                ));
            }
            return Err(file_err(format!(
                "{}; found {}",
                parts.join(" plus "),
                data.len()
            )));
        }
        let domain =
            |range: Option<(f32, f32)>| range.map_or((min, max), |(a, b)| ([a; 3], [b; 3]));
        let lut1d = size1d.map(|_| {
            let (domain_min, domain_max) = domain(range1d);
            Lut1d {
                domain_min,
                domain_max,
                data: data[..n1].to_vec(),
            }
        });
        let lut3d = size3d.map(|(n, _)| {
            let (domain_min, domain_max) = domain(range3d);
            Lut3d {
                size: n,
                domain_min,
                domain_max,
                data: data[n1..].to_vec(),
            }
        });
        Ok(CubeFile {
            title,
            lut1d,
            lut3d,
        })
    }

    /// Reads and parses a `.cube` file.
    ///
    /// # Errors
    /// As [`CubeFile::parse`], or [`LutError::Io`] if the file cannot be read.
    pub fn read(path: &Path) -> Result<CubeFile, LutError> {
        let text = crate::io::bounded::read_text_bounded(path, crate::io::bounded::MAX_TEXT_BYTES)
            .map_err(|source| IoError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        Self::parse(&text, path)
    }

    /// The `.cube` text of this table.
    ///
    /// # Errors
    /// [`LutError::File`] if both tables are present with per-channel domains that the
    /// Resolve `*_INPUT_RANGE` lines cannot express, or the table is empty.
    pub fn to_text(&self, path: &Path) -> Result<String, LutError> {
        let err = |message: &str| LutError::File {
            path: path.to_path_buf(),
            message: message.into(),
        };
        let mut s = String::new();
        if let Some(t) = &self.title {
            let _ = writeln!(s, "TITLE \"{}\"", t.replace('"', "'"));
        }
        let uniform = |min: [f32; 3], max: [f32; 3]| {
            min.iter().all(|&v| v == min[0]) && max.iter().all(|&v| v == max[0])
        };
        match (&self.lut1d, &self.lut3d) {
            (None, None) => return Err(err("nothing to write: no 1D or 3D table")),
            (Some(l1), Some(l3)) => {
                if !uniform(l1.domain_min, l1.domain_max) || !uniform(l3.domain_min, l3.domain_max)
                {
                    return Err(err(
                        "a 1D + 3D .cube needs the same domain in every channel",
                    ));
                }
                let _ = writeln!(s, "LUT_1D_SIZE {}", l1.data.len());
                let _ = writeln!(
                    s,
                    "LUT_1D_INPUT_RANGE {} {}",
                    l1.domain_min[0], l1.domain_max[0]
                );
                let _ = writeln!(s, "LUT_3D_SIZE {}", l3.size);
                let _ = writeln!(
                    s,
                    "LUT_3D_INPUT_RANGE {} {}",
                    l3.domain_min[0], l3.domain_max[0]
                );
            }
            (Some(l1), None) => {
                let _ = writeln!(s, "LUT_1D_SIZE {}", l1.data.len());
                let _ = writeln!(
                    s,
                    "DOMAIN_MIN {} {} {}",
                    l1.domain_min[0], l1.domain_min[1], l1.domain_min[2]
                );
                let _ = writeln!(
                    s,
                    "DOMAIN_MAX {} {} {}",
                    l1.domain_max[0], l1.domain_max[1], l1.domain_max[2]
                );
            }
            (None, Some(l3)) => {
                let _ = writeln!(s, "LUT_3D_SIZE {}", l3.size);
                let _ = writeln!(
                    s,
                    "DOMAIN_MIN {} {} {}",
                    l3.domain_min[0], l3.domain_min[1], l3.domain_min[2]
                );
                let _ = writeln!(
                    s,
                    "DOMAIN_MAX {} {} {}",
                    l3.domain_max[0], l3.domain_max[1], l3.domain_max[2]
                );
            }
        }
        let tables = self
            .lut1d
            .iter()
            .map(|l| &l.data)
            .chain(self.lut3d.iter().map(|l| &l.data));
        for table in tables {
            for v in table {
                let _ = writeln!(s, "{} {} {}", v[0], v[1], v[2]);
            }
        }
        Ok(s)
    }

    /// Writes the `.cube` file atomically.
    ///
    /// # Errors
    /// As [`CubeFile::to_text`], or [`LutError::Io`].
    pub fn write(&self, path: &Path) -> Result<(), LutError> {
        let text = self.to_text(path)?;
        write_atomically(path, |w| std::io::Write::write_all(w, text.as_bytes()))?;
        Ok(())
    }
}

/// A shaper: scene value ↔ [0, 1], for scene-referred LUTs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shaper {
    /// `(log2(x / 0.18) − min) / (max − min)`, stops around middle grey.
    Log2 {
        /// Stops below 0.18 at 0.
        min_stops: f64,
        /// Stops above 0.18 at 1.
        max_stops: f64,
    },
    /// SMPTE ST 2084 of `x · scale` cd/m².
    Pq {
        /// cd/m² per scene unit.
        scale_cd_m2: f64,
    },
    /// `sqrt(x / max)`.
    Sqrt {
        /// Scene value at 1.
        max: f64,
    },
    /// `sqrt(sqrt(x / max))`.
    Sqrt2 {
        /// Scene value at 1.
        max: f64,
    },
}

/// The shaper as `--shaper` spells it (`log2:min=-10,max=6.5`), so that a baked LUT's title
/// says which shaper to apply it with.
impl std::fmt::Display for Shaper {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Log2 {
                min_stops,
                max_stops,
            } => write!(f, "log2:min={min_stops},max={max_stops}"),
            Self::Pq { scale_cd_m2 } => write!(f, "pq:scale={scale_cd_m2}"),
            Self::Sqrt { max } => write!(f, "sqrt:max={max}"),
            Self::Sqrt2 { max } => write!(f, "sqrt2:max={max}"),
        }
    }
}

/// Names accepted by `--shaper`.
pub const SHAPER_NAMES: [&str; 4] = ["log2", "pq", "sqrt", "sqrt2"];

impl FromStr for Shaper {
    type Err = DisplayError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, rest) = split_name(s);
        let mut p = parse_params("--shaper", s, rest)?;
        let shaper = match name.as_str() {
            "log2" => {
                let min_stops = p.in_range("min", -10.0, -64.0..=0.0)?;
                let max_stops = p.in_range("max", 6.5, 0.0..=64.0)?;
                if max_stops <= min_stops {
                    return Err(DisplayError::option("--shaper", s, "max must be above min"));
                }
                Shaper::Log2 {
                    min_stops,
                    max_stops,
                }
            }
            "pq" => Shaper::Pq {
                scale_cd_m2: p.in_range("scale", 100.0, 1e-6..=1e6)?,
            },
            "sqrt" => Shaper::Sqrt {
                max: p.in_range("max", 16.0, 1e-6..=1e9)?,
            },
            "sqrt2" => Shaper::Sqrt2 {
                max: p.in_range("max", 16.0, 1e-6..=1e9)?,
            },
            _ => {
                return Err(DisplayError::UnknownName {
                    what: "shaper (--shaper)",
                    given: s.to_string(),
                    valid: SHAPER_NAMES.join(", "),
                })
            }
        };
        p.finish()?;
        Ok(shaper)
    }
}

impl Shaper {
    /// Scene value → shaper value in [0, 1] (clamped).
    #[must_use]
    pub fn encode(&self, x: f64) -> f64 {
        let x = x.max(0.0);
        match *self {
            Shaper::Log2 {
                min_stops,
                max_stops,
            } => {
                if x <= 0.0 {
                    0.0
                } else {
                    (((x / 0.18).log2() - min_stops) / (max_stops - min_stops)).clamp(0.0, 1.0)
                }
            }
            Shaper::Pq { scale_cd_m2 } => pq_inverse_eotf(x * scale_cd_m2),
            Shaper::Sqrt { max } => (x / max).min(1.0).sqrt(),
            Shaper::Sqrt2 { max } => (x / max).min(1.0).sqrt().sqrt(),
        }
    }

    /// Shaper value in [0, 1] → scene value (the inverse of [`Shaper::encode`] inside its range).
    #[must_use]
    pub fn decode(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        match *self {
            Shaper::Log2 {
                min_stops,
                max_stops,
            } => 0.18 * (min_stops + s * (max_stops - min_stops)).exp2(),
            Shaper::Pq { scale_cd_m2 } => pq_eotf(s) / scale_cd_m2,
            Shaper::Sqrt { max } => s * s * max,
            Shaper::Sqrt2 { max } => s.powi(4) * max,
        }
    }

    /// Applies the shaper to each channel.
    #[must_use]
    pub fn encode_rgb(&self, rgb: DVec3) -> DVec3 {
        DVec3::new(self.encode(rgb.x), self.encode(rgb.y), self.encode(rgb.z))
    }

    /// Inverts the shaper on each channel.
    #[must_use]
    pub fn decode_rgb(&self, rgb: DVec3) -> DVec3 {
        DVec3::new(self.decode(rgb.x), self.decode(rgb.y), self.decode(rgb.z))
    }
}

/// The identity strip image (see the module docs) for a `size³` table: width `size²`, height
/// `size`, interleaved RGB code values at `bits` (8 or 16).
#[must_use]
pub fn identity_strip(size: usize, bits: u8) -> (usize, usize, Vec<u16>) {
    let max = f64::from((1u32 << bits) - 1);
    let (w, h) = (size * size, size);
    let mut rgb = Vec::with_capacity(w * h * 3);
    let code = |i: usize| (i as f64 / (size - 1) as f64 * max).round() as u16;
    for g in 0..size {
        for b in 0..size {
            for r in 0..size {
                rgb.extend_from_slice(&[code(r), code(g), code(b)]);
            }
        }
    }
    (w, h, rgb)
}

/// Packs an (edited) identity strip back into a 3D table.
///
/// # Errors
/// [`LutError::File`] naming `path` if the image is not `N²×N` for some N in 2..=256 or the
/// buffer length is wrong.
pub fn lut_from_strip(
    path: &Path,
    width: usize,
    height: usize,
    rgb: &[u16],
    bits: u8,
) -> Result<Lut3d, LutError> {
    let err = |message: String| LutError::File {
        path: path.to_path_buf(),
        message,
    };
    let n = height;
    if !(2..=MAX_3D_SIZE).contains(&n) || width != n * n {
        return Err(err(format!(
            "a LUT strip must be N²×N pixels with N in 2..=256 (e.g. 1024×32); this image is {width}×{height}"
        )));
    }
    if rgb.len() != width * height * 3 {
        return Err(err(format!(
            "expected {} samples, found {}",
            width * height * 3,
            rgb.len()
        )));
    }
    let max = f64::from((1u32 << bits) - 1);
    let decode = |c: u16| -> f32 {
        let k = (f64::from(c) / max * (n - 1) as f64).round();
        if ((k / (n - 1) as f64) * max).round() == f64::from(c) {
            (k / (n - 1) as f64) as f32
        } else {
            (f64::from(c) / max) as f32
        }
    };
    let mut data = vec![[0.0f32; 3]; n * n * n];
    for g in 0..n {
        for b in 0..n {
            for r in 0..n {
                let px = (g * width + b * n + r) * 3;
                data[r + n * (g + n * b)] =
                    [decode(rgb[px]), decode(rgb[px + 1]), decode(rgb[px + 2])];
            }
        }
    }
    Ok(Lut3d {
        size: n,
        domain_min: [0.0; 3],
        domain_max: [1.0; 3],
        data,
    })
}

#[cfg(test)]
mod tests {

    #[test]
    fn shaper_is_written_as_the_command_line_spells_it() {
        for text in [
            "log2:min=-10,max=6.5",
            "pq:scale=100",
            "sqrt:max=16",
            "sqrt2:max=4",
        ] {
            let shaper: Shaper = text.parse().unwrap();
            assert_eq!(shaper.to_string(), text);
            assert_eq!(shaper.to_string().parse::<Shaper>().unwrap(), shaper);
        }
    }

    use super::*;

    fn p() -> &'static Path {
        Path::new("look.cube")
    }

    fn affine(rgb: DVec3) -> DVec3 {
        DVec3::new(
            0.1 + 0.7 * rgb.x + 0.2 * rgb.y - 0.05 * rgb.z,
            0.3 * rgb.x + 0.5 * rgb.y + 0.1,
            0.9 * rgb.z - 0.2 * rgb.x + 0.05,
        )
    }

    #[test]
    fn write_read_round_trip_is_exact() {
        let mut lut = Lut3d::from_fn(9, |c| {
            DVec3::new(c.x.powf(1.7), (c.y * 3.1).sin(), c.z * c.x + 1e-7)
        });
        lut.domain_min = [-0.125, 0.0, 0.001];
        lut.domain_max = [1.5, 2.0, 1.0];
        let file = CubeFile {
            title: Some("round \"trip\"".into()),
            lut1d: None,
            lut3d: Some(lut),
        };
        let text = file.to_text(p()).unwrap();
        let back = CubeFile::parse(&text, p()).unwrap();
        assert_eq!(back.lut3d, file.lut3d, "bit-exact entries and domain");
        assert_eq!(back.title.as_deref(), Some("round 'trip'"));
        // 1D + 3D (Resolve style).
        let shaper = Lut1d {
            domain_min: [0.0; 3],
            domain_max: [4.0; 3],
            data: (0..17).map(|i| [(i as f32 / 16.0).sqrt(); 3]).collect(),
        };
        let both = CubeFile {
            title: None,
            lut1d: Some(shaper),
            lut3d: Some(Lut3d::identity(5)),
        };
        assert_eq!(
            CubeFile::parse(&both.to_text(p()).unwrap(), p()).unwrap(),
            both
        );
        // The same file after an editor added a UTF-8 byte-order mark.
        let with_bom = format!("\u{feff}{}", both.to_text(p()).unwrap());
        assert_eq!(CubeFile::parse(&with_bom, p()).unwrap(), both);
    }

    #[test]
    fn identity_33_changes_no_16_bit_code() {
        let lut = Lut3d::identity(33);
        for interp in [Interpolation::Trilinear, Interpolation::Tetrahedral] {
            // Every 16-bit code on the neutral axis and on each channel, and a scatter of triples.
            let mut triples: Vec<[u16; 3]> = (0..=65535u16).map(|v| [v, v, v]).collect();
            triples.extend((0..=65535u16).step_by(7).map(|v| [v, 0, 65535 - v]));
            triples.extend((0..20000u32).map(|i| {
                let h = i.wrapping_mul(2_654_435_761);
                [
                    (h & 0xffff) as u16,
                    (h >> 16) as u16,
                    (h.wrapping_mul(40503) >> 8) as u16,
                ]
            }));
            for t in triples {
                let rgb = DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2])) / 65535.0;
                let out = lut.apply(rgb, interp) * 65535.0;
                let back = [
                    out.x.round() as u16,
                    out.y.round() as u16,
                    out.z.round() as u16,
                ];
                assert_eq!(back, t, "{interp:?}");
            }
        }
    }

    #[test]
    fn trilinear_and_tetrahedral_agree_on_affine_lut() {
        let lut = Lut3d::from_fn(17, affine);
        for i in 0..5000u32 {
            let h = i.wrapping_mul(2_654_435_761);
            let rgb = DVec3::new(
                f64::from(h & 1023),
                f64::from((h >> 10) & 1023),
                f64::from((h >> 20) & 1023),
            ) / 1023.0;
            let tri = lut.apply(rgb, Interpolation::Trilinear);
            let tet = lut.apply(rgb, Interpolation::Tetrahedral);
            assert!(
                (tri - tet).abs().max_element() < 1e-6,
                "{rgb}: {tri} vs {tet}"
            );
            assert!(
                (tri - affine(rgb)).abs().max_element() < 1e-6,
                "not exact on affine"
            );
        }
        // They differ on a curved table (tests are not vacuous).
        let curved = Lut3d::from_fn(3, |c| DVec3::splat(c.x * c.y * c.z));
        let rgb = DVec3::new(0.25, 0.6, 0.9);
        assert!(
            (curved.apply(rgb, Interpolation::Trilinear)
                - curved.apply(rgb, Interpolation::Tetrahedral))
            .length()
                > 1e-3
        );
    }

    #[test]
    fn identity_strip_round_trip_is_exact() {
        for (size, bits) in [(33, 16), (17, 8), (2, 16)] {
            let (w, h, rgb) = identity_strip(size, bits);
            assert_eq!((w, h), (size * size, size));
            let lut = lut_from_strip(Path::new("strip.png"), w, h, &rgb, bits).unwrap();
            assert_eq!(lut, Lut3d::identity(size), "size {size}, {bits} bit");
        }
        let err = lut_from_strip(Path::new("edited.png"), 100, 9, &[0; 2700], 8)
            .unwrap_err()
            .to_string();
        assert!(err.contains("edited.png") && err.contains("N²×N"), "{err}");
    }

    #[test]
    fn malformed_files_report_the_line() {
        let cases: &[(&str, &str)] = &[
            (
                "LUT_3D_SIZE 2\n0 0 0\n1 0 0\n0 1\n",
                "look.cube:4: a table entry needs 3 numbers, found 2",
            ),
            (
                "LUT_3D_SIZE 2\n0 0 0\nnan 1 1\n",
                "look.cube:3: a table entry: \"nan\" is not a finite number",
            ),
            (
                "LUT_3D_SIZE 2\n0 0 0\n1 inf 1\n",
                "look.cube:3: a table entry: \"inf\" is not a finite number",
            ),
            (
                "# c\nLUT_3D_SIZE 300\n",
                "look.cube:2: LUT_3D_SIZE 300 is outside 2..=256",
            ),
            (
                "LUT_3D_SIZE two\n",
                "look.cube:1: LUT_3D_SIZE \"two\" is not an integer",
            ),
            (
                "LUT_3D_SIZE 2\nFOO 1\n",
                "look.cube:2: unknown keyword \"FOO\"",
            ),
            (
                "LUT_3D_SIZE 2\n0 0 0\nDOMAIN_MIN 0 0 0\n",
                "look.cube:3: keyword DOMAIN_MIN after the table data began (line 2)",
            ),
            (
                "LUT_3D_SIZE 2\n0 0 zero\n",
                "look.cube:2: a table entry: \"zero\" is not a finite number",
            ),
            (
                "LUT_3D_SIZE 2\n0 0 0\n",
                "look.cube: LUT_3D_SIZE 2 (line 1) needs 2³ = 8 entries; found 1",
            ),
            (
                "TITLE \"x\"\n",
                "look.cube: no LUT_1D_SIZE or LUT_3D_SIZE line",
            ),
            (
                "LUT_1D_SIZE 2\nDOMAIN_MIN 1 0 0\nDOMAIN_MAX 1 1 1\n0 0 0\n1 1 1\n",
                "is not below DOMAIN_MAX",
            ),
        ];
        for (text, expected) in cases {
            let err = CubeFile::parse(text, p()).unwrap_err().to_string();
            assert!(
                err.starts_with(expected) || err.contains(expected),
                "{text:?}:\n  got      {err}\n  expected {expected}"
            );
        }
    }

    #[test]
    fn shapers_invert() {
        for s in [
            "log2",
            "log2:min=-8,max=8",
            "pq",
            "pq:scale=203",
            "sqrt",
            "sqrt2:max=4",
        ] {
            let shaper: Shaper = s.parse().unwrap();
            for i in 1..100 {
                let v = i as f64 / 100.0;
                let back = shaper.encode(shaper.decode(v));
                assert!((back - v).abs() < 1e-9, "{s}: {v} → {back}");
            }
        }
        // log2: 0.18 sits at −min/(max−min).
        let l: Shaper = "log2:min=-10,max=6".parse().unwrap();
        assert!((l.encode(0.18) - 10.0 / 16.0).abs() < 1e-12);
        assert!("gamma"
            .parse::<Shaper>()
            .unwrap_err()
            .to_string()
            .contains("log2, pq, sqrt, sqrt2"));
    }
}
