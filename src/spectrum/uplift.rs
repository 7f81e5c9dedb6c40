//! RGB → spectrum uplifting with sigmoid polynomials (Jakob & Hanika 2019, "A Low-Dimensional
//! Function Space for Efficient Spectral Upsampling", Computer Graphics Forum 38(2)).
//!
//! A reflectance is s(λ) = S(c0 λ² + c1 λ + c2) with S(x) = ½ + x / (2√(1 + x²)) (the paper's
//! eq. 3–4), λ in nm. S maps ℝ to (0, 1), so every uplifted reflectance is physically
//! plausible by construction. For each colour space a precomputed 3-D table (paper §4) maps a
//! linear RGB in [0, 1]³ to (c0, c1, c2); the coefficients were found by Gauss–Newton on the
//! CIELAB error under the space's illuminant and the CIE 1931 2° observer ([`fit`]).
//!
//! Table layout (the paper's, and pbrt-v4's): for the channel m holding the maximum z =
//! max(r, g, b), the other two channels divided by z give x, y ∈ [0, 1]; z is sampled at
//! smoothstep(smoothstep(k / (res − 1))) and x, y uniformly, giving `3 × res³` nodes. A lookup is
//! a trilinear interpolation of the coefficients, then one sigmoid per wavelength. Unlike the
//! paper's and pbrt-v4's lookups, the weight along z is taken in S⁻¹(z), the coordinate in which
//! the coefficients grow (`sigmoid_weight`): neutral colours are then exact between the nodes
//! and dark colours keep their luminance (linear in z, a grey of 0.01 reflected 2 % too little).
//!
//! Shipped tables (`data/uplift/*.bin`), each with the illuminant it was fitted under:
//!
//! | name | primaries | illuminant |
//! | --- | --- | --- |
//! | `srgb` | ITU-R BT.709 / IEC 61966-2-1 (linear) | CIE D65 (CIE 015:2018 Table 5, 5 nm, held beyond 780 nm) |
//! | `acescg` | ACES AP1 (ACES S-2014-004) | CIE daylight at the ACES white xy (0.32168, 0.33767) (CIE 015:2018 §4.1 S0/S1/S2 basis) |
//! | `rec2020` | ITU-R BT.2020 | CIE D65 |
//! | `display_p3` | SMPTE EG 432-1 P3 primaries, D65 white | CIE D65 |
//!
//! The tables are 64³ × 3 (pbrt-v4's resolution), f32, coefficients for λ in nm (the fit works
//! in normalised wavelength and converts, [`fit::coeffs_t_to_nm`]). Regenerate one with
//!
//! ```text
//! cargo run --release --example gen_uplift -- <space> data/uplift/<space>.bin
//! ```
//!
//! (`examples/gen_uplift.rs`, documented in `data/uplift/README.md`; 10–35 s per space on 2 cores).
//!
//! Accuracy (`tests/uplift_roundtrip.rs`, RGB → lookup → spectrum → XYZ → RGB on a 32³ grid):
//! the whole sRGB cube round-trips within 1e-3. Not every RGB of a wide-gamut space is the colour
//! of a reflectance in [0, 1]: the saturated corners of Rec.2020, ACEScg and Display P3 lie
//! outside the object-colour solid of their illuminant, and near its boundary a sigmoid needs
//! unbounded coefficients. There the table holds the closest fit in CIELAB, and the round-trip
//! bound (2e-3) is asserted for the colours inside the solid shrunk by 10 % toward its centre.

pub mod fit;

use glam::Vec4;
use std::sync::OnceLock;

/// Shortest wavelength of the stored illuminant, nm.
const ILLUMINANT_MIN_NM: f32 = 360.0;

/// A reflectance s(λ) = S(c0 λ² + c1 λ + c2), λ in nm, with S the sigmoid ½ + x / (2√(1 + x²)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SigmoidPolynomial {
    /// Coefficient of λ² (nm⁻²).
    pub c0: f32,
    /// Coefficient of λ (nm⁻¹).
    pub c1: f32,
    /// Constant term.
    pub c2: f32,
}

/// The sigmoid S(x) = ½ + x / (2√(1 + x²)); S(±∞) = 1 or 0.
#[inline]
#[must_use]
pub fn sigmoid(x: f32) -> f32 {
    if x.is_infinite() {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 + x / (2.0 * (1.0 + x * x).sqrt())
}

impl SigmoidPolynomial {
    /// The all-zero reflectance (c2 = −∞).
    pub const BLACK: Self = Self {
        c0: 0.0,
        c1: 0.0,
        c2: f32::NEG_INFINITY,
    };

    /// The reflectance at `lambda_nm`, in [0, 1].
    #[inline]
    #[must_use]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        sigmoid((self.c0 * lambda_nm + self.c1) * lambda_nm + self.c2)
    }

    /// The reflectance at four wavelengths (nm) at once.
    #[inline(always)]
    #[must_use]
    pub fn eval4(&self, lambda_nm: Vec4) -> Vec4 {
        if self.c2.is_infinite() {
            return Vec4::splat(sigmoid(self.c2));
        }
        let x = (Vec4::splat(self.c0) * lambda_nm + Vec4::splat(self.c1)) * lambda_nm
            + Vec4::splat(self.c2);
        Vec4::splat(0.5) + x / (2.0 * sqrt4(Vec4::ONE + x * x))
    }

    /// The largest value over 360–830 nm (at an end, or at the vertex of the parabola).
    #[must_use]
    pub fn max_value(&self) -> f32 {
        let mut m = self.eval(360.0).max(self.eval(830.0));
        if self.c0 != 0.0 {
            let vertex_nm = -self.c1 / (2.0 * self.c0);
            if (360.0..=830.0).contains(&vertex_nm) {
                m = m.max(self.eval(vertex_nm));
            }
        }
        m
    }
}

/// The inverse of [`sigmoid`]: S⁻¹(v) = (v − ½) / √(v (1 − v)), for v in (0, 1).
fn sigmoid_inverse(v: f64) -> f64 {
    (v - 0.5) / (v * (1.0 - v)).sqrt()
}

/// [`sigmoid_inverse`] of a brightness, held just inside (0, 1): the end nodes 0 and 1 have
/// S⁻¹ = ∓∞, and held there they keep the weights finite and monotonic (a brightness this close
/// to 0 or 1 takes the end node's coefficients).
fn held_sigmoid_inverse(z: f32) -> f64 {
    const EPS: f64 = 1e-9;
    sigmoid_inverse(f64::from(z).clamp(EPS, 1.0 - EPS))
}

/// The interpolation weight of brightness `z` between the table nodes whose
/// [`held_sigmoid_inverse`] are `s_lo` ≤ `s_hi`, taken in the sigmoid's own coordinate S⁻¹(z)
/// rather than in z.
///
/// Along the brightness axis the coefficients grow like S⁻¹(z) — for a neutral colour c2 is
/// exactly S⁻¹(z) and c0 = c1 = 0 — which is far from linear in z near 0 and 1: interpolating
/// linearly in z made a grey of 0.0027 reflect 6 % too little, 0.01 2 % and 0.18 0.3 %, and dark
/// colours up to 9 %. Weighted by S⁻¹ the neutral axis is exact between its nodes, and the dark
/// colours follow the same law closely (`tests/uplift_roundtrip.rs`, relative errors).
#[inline]
fn sigmoid_weight(z: f32, s_lo: f64, s_hi: f64) -> f32 {
    if s_hi <= s_lo {
        return 0.0;
    }
    (((held_sigmoid_inverse(z) - s_lo) / (s_hi - s_lo)) as f32).clamp(0.0, 1.0)
}

/// Lane-wise square root (one instruction on x86-64; glam's `Vec4` has none).
#[inline]
fn sqrt4(v: Vec4) -> Vec4 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
    {
        use std::arch::x86_64::{__m128, _mm_sqrt_ps};
        // SAFETY: SSE is part of the x86-64 baseline.
        Vec4::from(unsafe { _mm_sqrt_ps(__m128::from(v)) })
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse")))]
    {
        v.map(f32::sqrt)
    }
}

/// A coefficient table for one RGB colour space.
#[derive(Debug)]
pub struct UpliftTable {
    name: &'static str,
    res: usize,
    /// The space's illuminant at 1 nm over 360–830 nm, scaled so Σ I ȳ = Σ ȳ.
    illuminant_1nm: Vec<f32>,
    /// Brightness nodes.
    scale: Vec<f32>,
    /// S⁻¹ of each brightness node (held inside (0, 1)), the coordinate of the interpolation
    /// along brightness ([`sigmoid_weight`]).
    scale_sigmoid_inverse: Vec<f64>,
    /// `[max channel][z][y][x][c0, c1, c2]`, λ in nm.
    coeffs: Vec<f32>,
}

/// A table file that does not have the layout [`fit::encode`] writes.
#[derive(Debug, thiserror::Error)]
pub enum UpliftTableError {
    /// The text header line is missing.
    #[error("uplift table {0}: missing '#' header line")]
    MissingHeader(String),
    /// The file ends early or has trailing bytes.
    #[error("uplift table {name}: expected {expected} bytes after the header, found {found}")]
    WrongSize {
        /// Table name.
        name: String,
        /// Bytes the layout requires.
        expected: usize,
        /// Bytes present.
        found: usize,
    },
}

struct Embedded {
    name: &'static str,
    aliases: &'static [&'static str],
    bytes: &'static [u8],
    table: OnceLock<UpliftTable>,
}

static TABLES: [Embedded; 4] = [
    Embedded {
        name: "srgb",
        aliases: &[
            "srgb",
            "srgb-linear",
            "srgb_linear",
            "linear-srgb",
            "rec709",
            "bt709",
        ],
        bytes: include_bytes!("../../data/uplift/srgb.bin"),
        table: OnceLock::new(),
    },
    Embedded {
        name: "acescg",
        aliases: &["acescg", "aces-ap1", "ap1"],
        bytes: include_bytes!("../../data/uplift/acescg.bin"),
        table: OnceLock::new(),
    },
    Embedded {
        name: "rec2020",
        aliases: &["rec2020", "bt2020", "rec.2020"],
        bytes: include_bytes!("../../data/uplift/rec2020.bin"),
        table: OnceLock::new(),
    },
    Embedded {
        name: "display_p3",
        aliases: &["display_p3", "display-p3", "displayp3", "p3-d65", "p3d65"],
        bytes: include_bytes!("../../data/uplift/display_p3.bin"),
        table: OnceLock::new(),
    },
];

impl UpliftTable {
    /// Canonical names of the embedded tables.
    #[must_use]
    pub fn names() -> Vec<&'static str> {
        TABLES.iter().map(|t| t.name).collect()
    }

    /// The embedded table for a colour space (`srgb`, `acescg`, `rec2020`, `display_p3`, or an
    /// alias such as `rec709`, `bt2020`, `display-p3`; case-insensitive), parsed on first use.
    /// `None` for a space without a table.
    #[must_use]
    pub fn for_space(name: &str) -> Option<&'static UpliftTable> {
        let lower = name.to_ascii_lowercase();
        let e = TABLES
            .iter()
            .find(|t| t.aliases.contains(&lower.as_str()))?;
        Some(e.table.get_or_init(|| {
            Self::parse(e.name, e.bytes).expect("embedded uplift tables are generated valid")
        }))
    }

    /// Parses a table in the layout of [`fit::encode`].
    ///
    /// # Errors
    /// [`UpliftTableError`] if the header line is missing or the size does not match.
    pub fn parse(name: &'static str, bytes: &[u8]) -> Result<Self, UpliftTableError> {
        let missing = || UpliftTableError::MissingHeader(name.to_owned());
        if !bytes.starts_with(b"#") {
            return Err(missing());
        }
        let nl = bytes.iter().position(|&b| b == b'\n').ok_or_else(missing)?;
        let body = &bytes[nl + 1..];
        let word = |i: usize| -> Option<u32> {
            body.get(4 * i..4 * i + 4)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        };
        let (res, n_illum) = match (word(0), word(1)) {
            (Some(r), Some(n)) => (r as usize, n as usize),
            _ => {
                return Err(UpliftTableError::WrongSize {
                    name: name.into(),
                    expected: 8,
                    found: body.len(),
                })
            }
        };
        let n_floats = n_illum + res + 3 * res * res * res * 3;
        let expected = 8 + 4 * n_floats;
        if body.len() != expected || res < 2 || n_illum != fit::FIT_SAMPLES {
            return Err(UpliftTableError::WrongSize {
                name: name.into(),
                expected,
                found: body.len(),
            });
        }
        let floats: Vec<f32> = body[8..]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        let (illuminant, rest) = floats.split_at(n_illum);
        let (scale, coeffs) = rest.split_at(res);
        Ok(Self {
            name,
            res,
            illuminant_1nm: illuminant.to_vec(),
            scale_sigmoid_inverse: scale.iter().map(|&z| held_sigmoid_inverse(z)).collect(),
            scale: scale.to_vec(),
            coeffs: coeffs.to_vec(),
        })
    }

    /// The canonical name of the space.
    #[must_use]
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// The table resolution per axis.
    #[must_use]
    pub fn resolution(&self) -> usize {
        self.res
    }

    /// The space's illuminant at `lambda_nm` (linear between the 1 nm samples, held at the ends),
    /// scaled so that its luminance equals that of the constant spectrum 1.
    #[inline]
    #[must_use]
    pub fn illuminant(&self, lambda_nm: f32) -> f32 {
        let last = self.illuminant_1nm.len() - 1;
        let u = (lambda_nm - ILLUMINANT_MIN_NM).clamp(0.0, last as f32);
        let i = (u as usize).min(last - 1);
        let f = u - i as f32;
        self.illuminant_1nm[i] * (1.0 - f) + self.illuminant_1nm[i + 1] * f
    }

    /// The sigmoid polynomial of a linear RGB (each channel clamped to [0, 1]).
    #[must_use]
    pub fn lookup(&self, rgb: [f32; 3]) -> SigmoidPolynomial {
        let rgb = rgb.map(|v| if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) });
        let m = if rgb[0] >= rgb[1] && rgb[0] >= rgb[2] {
            0
        } else if rgb[1] >= rgb[2] {
            1
        } else {
            2
        };
        let z = rgb[m];
        if z == 0.0 {
            return SigmoidPolynomial::BLACK;
        }
        let n = self.res - 1;
        let x = rgb[(m + 1) % 3] / z * n as f32;
        let y = rgb[(m + 2) % 3] / z * n as f32;
        let xi = (x as usize).min(n - 1);
        let yi = (y as usize).min(n - 1);
        // Largest node with scale[zi] <= z, clamped so zi + 1 exists.
        let zi = self
            .scale
            .partition_point(|&s| s <= z)
            .saturating_sub(1)
            .min(n - 1);
        let (dx, dy) = (x - xi as f32, y - yi as f32);
        let dz = sigmoid_weight(
            z,
            self.scale_sigmoid_inverse[zi],
            self.scale_sigmoid_inverse[zi + 1],
        );
        let res = self.res;
        let node = |zk: usize, yk: usize, xk: usize| -> [f32; 3] {
            let o = 3 * (((m * res + zk) * res + yk) * res + xk);
            [self.coeffs[o], self.coeffs[o + 1], self.coeffs[o + 2]]
        };
        let mut c = [0.0f32; 3];
        for (kz, wz) in [(zi, 1.0 - dz), (zi + 1, dz)] {
            for (ky, wy) in [(yi, 1.0 - dy), (yi + 1, dy)] {
                for (kx, wx) in [(xi, 1.0 - dx), (xi + 1, dx)] {
                    let w = wz * wy * wx;
                    if w != 0.0 {
                        let v = node(kz, ky, kx);
                        for j in 0..3 {
                            c[j] += w * v[j];
                        }
                    }
                }
            }
        }
        SigmoidPolynomial {
            c0: c[0],
            c1: c[1],
            c2: c[2],
        }
    }

    /// Uplifts an RGB in the role of a bounded reflectance (pbrt-v4's `RGBAlbedoSpectrum`).
    #[must_use]
    pub fn albedo(&self, rgb: [f32; 3]) -> UpliftedRgb {
        UpliftedRgb::Albedo(self.lookup(rgb))
    }

    /// Uplifts a non-negative RGB of any magnitude (pbrt-v4's `RGBUnboundedSpectrum`): scale =
    /// 2 · max(r, g, b), then the bounded lookup of rgb / scale, whose maximum is ½ — the middle
    /// of the table, where the fits are smooth.
    #[must_use]
    pub fn unbounded(&self, rgb: [f32; 3]) -> UpliftedRgb {
        let (poly, scale) = self.scaled(rgb);
        UpliftedRgb::Unbounded { poly, scale }
    }

    /// Uplifts an emission RGB (pbrt-v4's `RGBIlluminantSpectrum`): [`Self::unbounded`] times the
    /// space's illuminant, so RGB (1, 1, 1) is the space's white.
    #[must_use]
    pub fn illuminant_rgb(&'static self, rgb: [f32; 3]) -> UpliftedRgb {
        let (poly, scale) = self.scaled(rgb);
        UpliftedRgb::Illuminant {
            poly,
            scale,
            table: self,
        }
    }

    fn scaled(&self, rgb: [f32; 3]) -> (SigmoidPolynomial, f32) {
        let rgb = rgb.map(|v| if v.is_nan() { 0.0 } else { v.max(0.0) });
        let scale = 2.0 * rgb[0].max(rgb[1]).max(rgb[2]);
        if scale == 0.0 {
            return (SigmoidPolynomial::BLACK, 0.0);
        }
        (self.lookup(rgb.map(|v| v / scale)), scale)
    }
}

/// An RGB value turned into a spectrum, in one of pbrt-v4's three roles.
#[derive(Clone, Copy, Debug)]
pub enum UpliftedRgb {
    /// A reflectance in [0, 1] (RGB in [0, 1]).
    Albedo(SigmoidPolynomial),
    /// `scale · poly(λ)`, for RGB above 1 (e.g. scattering coefficients).
    Unbounded {
        /// Shape, with maximum ≤ ½ over the table's domain.
        poly: SigmoidPolynomial,
        /// 2 · max(r, g, b).
        scale: f32,
    },
    /// `scale · poly(λ) · illuminant(λ)`: an emission spectrum whose colour is the RGB.
    Illuminant {
        /// Shape.
        poly: SigmoidPolynomial,
        /// 2 · max(r, g, b).
        scale: f32,
        /// The table (and so the illuminant) of the space.
        table: &'static UpliftTable,
    },
}

impl UpliftedRgb {
    /// The spectrum at `lambda_nm`.
    #[inline]
    #[must_use]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        match self {
            Self::Albedo(p) => p.eval(lambda_nm),
            Self::Unbounded { poly, scale } => scale * poly.eval(lambda_nm),
            Self::Illuminant { poly, scale, table } => {
                scale * poly.eval(lambda_nm) * table.illuminant(lambda_nm)
            }
        }
    }

    /// The spectrum at four wavelengths (nm).
    #[inline]
    #[must_use]
    pub fn eval4(&self, lambda_nm: Vec4) -> Vec4 {
        match self {
            Self::Albedo(p) => p.eval4(lambda_nm),
            Self::Unbounded { poly, scale } => *scale * poly.eval4(lambda_nm),
            Self::Illuminant { poly, scale, table } => {
                let i = Vec4::new(
                    table.illuminant(lambda_nm.x),
                    table.illuminant(lambda_nm.y),
                    table.illuminant(lambda_nm.z),
                    table.illuminant(lambda_nm.w),
                );
                *scale * poly.eval4(lambda_nm) * i
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmoid_is_the_papers_s() {
        // Jakob & Hanika 2019 eq. 4: S(x) = ½ + x / (2√(1 + x²)).
        assert_eq!(sigmoid(0.0), 0.5);
        assert!((sigmoid(1.0) - (0.5 + 0.5 / 2f32.sqrt())).abs() < 1e-7);
        assert!((sigmoid(-3.0) + sigmoid(3.0) - 1.0).abs() < 1e-7);
        assert_eq!(sigmoid(f32::INFINITY), 1.0);
        assert_eq!(sigmoid(f32::NEG_INFINITY), 0.0);
        assert!(sigmoid(1e30) <= 1.0 && sigmoid(-1e30) >= 0.0);
    }

    #[test]
    fn eval4_agrees_with_eval_and_max_value_with_dense_sampling() {
        // A bump peaking at 550 nm: x = −1e-3 (λ − 550)² + 0.8.
        let p = SigmoidPolynomial {
            c0: -1e-3,
            c1: 1.1,
            c2: -1e-3 * 550.0 * 550.0 + 0.8,
        };
        let l = Vec4::new(380.0, 500.0, 550.0, 700.0);
        let v = p.eval4(l);
        for i in 0..4 {
            assert!((v[i] - p.eval(l[i])).abs() < 1e-6);
        }
        let dense = (0..=4700)
            .map(|i| p.eval(360.0 + i as f32 * 0.1))
            .fold(0.0f32, f32::max);
        assert!(
            (p.max_value() - dense).abs() < 1e-5,
            "{} vs {dense}",
            p.max_value()
        );
        assert!((p.max_value() - sigmoid(0.8)).abs() < 1e-4);
        assert_eq!(SigmoidPolynomial::BLACK.eval4(l), Vec4::ZERO);
    }

    #[test]
    fn grey_uplifts_to_a_flat_spectrum() {
        // A neutral RGB g is the constant reflectance g (c0 = c1 = 0 is in the function space).
        // The fit may tilt the far tails, where the observer is blind, to absorb the tiny
        // difference between the illuminant's chromaticity and the space's nominal white.
        for name in UpliftTable::names() {
            let t = UpliftTable::for_space(name).expect("embedded");
            // Between the table's nodes too (interpolated in S⁻¹ of the brightness), and
            // relative to g: dark greys were 2–6 % too dark with linear interpolation.
            for g in [0.0027f32, 0.01, 0.05, 0.18, 0.5, 0.8, 0.95] {
                let p = t.lookup([g; 3]);
                for l in (360..=830).step_by(10) {
                    let v = p.eval(l as f32);
                    let tol = if (400..=700).contains(&l) { 3e-3 } else { 2e-2 };
                    assert!((v / g - 1.0).abs() < tol, "{name} grey {g}: {v} at {l} nm");
                }
            }
        }
    }

    #[test]
    fn lookup_clamps_and_handles_black() {
        let t = UpliftTable::for_space("srgb").expect("embedded");
        assert_eq!(t.lookup([2.0, -1.0, 0.5]), t.lookup([1.0, 0.0, 0.5]));
        assert_eq!(t.lookup([0.0; 3]).eval(550.0), 0.0);
        assert_eq!(t.lookup([f32::NAN, 0.0, 0.0]).eval(550.0), 0.0);
        // A red reflects more at 650 nm than at 450 nm.
        let red = t.lookup([0.8, 0.1, 0.1]);
        assert!(red.eval(650.0) > 0.5 && red.eval(450.0) < 0.2);
    }

    #[test]
    fn unbounded_scale_is_twice_the_maximum() {
        let t = UpliftTable::for_space("srgb").expect("embedded");
        match t.unbounded([4.0, 1.0, 2.0]) {
            UpliftedRgb::Unbounded { poly, scale } => {
                assert_eq!(scale, 8.0);
                assert_eq!(poly, t.lookup([0.5, 0.125, 0.25]));
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(t.unbounded([0.0; 3]).eval(500.0), 0.0);
    }

    #[test]
    fn names_and_aliases_resolve() {
        for (alias, canonical) in [
            ("sRGB", "srgb"),
            ("rec709", "srgb"),
            ("ACEScg", "acescg"),
            ("bt2020", "rec2020"),
            ("display-p3", "display_p3"),
        ] {
            assert_eq!(
                UpliftTable::for_space(alias).map(UpliftTable::name),
                Some(canonical)
            );
        }
        assert!(UpliftTable::for_space("adobe-rgb").is_none());
        let t = UpliftTable::for_space("srgb").expect("embedded");
        assert_eq!(t.resolution(), 64);
        // The stored D65 is normalised to the luminance of the constant 1; its shape is CIE's
        // (D65 is 100 at 560 nm and 117.812 at 460 nm, CIE 015:2018 Table 5).
        assert!((t.illuminant(460.0) / t.illuminant(560.0) - 1.17812).abs() < 1e-4);
    }

    #[test]
    fn malformed_tables_are_refused() {
        assert!(matches!(
            UpliftTable::parse("x", b"\x01\x02"),
            Err(UpliftTableError::MissingHeader(_))
        ));
        let mut bytes = b"# test\n".to_vec();
        bytes.extend_from_slice(&2u32.to_le_bytes());
        bytes.extend_from_slice(&471u32.to_le_bytes());
        bytes.extend_from_slice(&[0u8; 12]);
        let e = UpliftTable::parse("x", &bytes).unwrap_err();
        assert!(e.to_string().contains("uplift table x: expected"), "{e}");
    }
}
