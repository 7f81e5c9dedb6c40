//! The wavelength domain: continuous spectra, the per-path hero wavelengths and their values,
//! RGB → spectrum uplifting and the radiance carriers of the two render modes.
//!
//! Wavelengths are in nm over [`LAMBDA_MIN_NM`]–[`LAMBDA_MAX_NM`] (360–830 nm). A [`Spectrum`] is
//! the continuous description (tabulated, constant, blackbody, daylight, uplifted RGB, products);
//! [`SampledWavelengths`] and [`SampledSpectrum`] are what a path carries (pbrt-v4's split,
//! Pharr, Jakob & Humphreys 2023 §4.5).
//!
//! Spectrum references (glTF `UNWEAVE_spectral`, `unweave color`) are resolved by
//! [`Spectrum::from_reference`]: a built-in name (see [`builtin`]), or a CSV path.

pub mod blackbody;
pub mod builtin;
pub mod carrier;
pub mod csv;
pub mod daylight;
mod sampled;
mod tabulated;
pub mod uplift;
mod wavelength_pdf;

pub use sampled::{
    sample_visible_wavelength, visible_wavelength_pdf, SampledSpectrum, SampledWavelengths,
    LAMBDA_MAX_NM, LAMBDA_MIN_NM, N_SAMPLES,
};
pub use tabulated::Tabulated;
pub use wavelength_pdf::WavelengthPdf;

use glam::Vec4;
use std::path::Path;
use std::sync::Arc;

/// The wavelengths a tabulated spectrum may be given at, nm: far wider than the 360–830 nm
/// rendered, narrow enough to catch values in µm or m.
pub const WAVELENGTH_RANGE_NM: std::ops::RangeInclusive<f32> = 1.0..=100_000.0;

/// The largest magnitude of a spectrum's values: beyond it, interpolating between two values of
/// opposite sign (or integrating against the CMFs) could overflow 32-bit floats to ±∞. No
/// physical quantity unweave reads comes near it.
pub const MAX_SPECTRUM_VALUE: f32 = 1.0e30;

/// Errors from building or loading a spectrum.
#[derive(Debug, thiserror::Error)]
pub enum SpectrumError {
    /// A malformed spectral CSV (file and 1-based line; no line when it concerns the whole file).
    #[error("{file}{}: {message}", line_suffix(*.line))]
    Csv {
        /// The file, as given.
        file: String,
        /// 1-based line (0 when the problem concerns the whole file).
        line: usize,
        /// What was expected.
        message: String,
    },
    /// A spectrum file that could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        message: String,
    },
    /// A name that is neither a built-in spectrum nor a file.
    #[error("unknown spectrum `{name}`; nearest built-in names: {}", nearest.join(", "))]
    UnknownName {
        /// The name given.
        name: String,
        /// Closest built-in names by edit distance.
        nearest: Vec<String>,
    },
    /// A CSV with several value columns where one was expected.
    #[error(
        "{file}: has {count} value columns ({names}); expected one `wavelength_nm,value` column"
    )]
    Ambiguous {
        /// The file.
        file: String,
        /// How many value columns.
        count: usize,
        /// Their names.
        names: String,
    },
    /// A parameter outside its valid range.
    #[error("{0}")]
    OutOfRange(String),
    /// Inconsistent tabulated data.
    #[error("{0}")]
    Invalid(String),
}

/// `:<line>` for a CSV error on a line, nothing for one about the whole file (line 0).
fn line_suffix(line: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(":{line}")
    }
}

/// Smallest and largest peak of an emission spectrum's shape (see
/// [`Spectrum::check_emission_shape`]).
const EMISSION_PEAK_MIN: f32 = 1e-30;
const EMISSION_PEAK_MAX: f32 = 1e30;

/// A continuous spectral function of wavelength (nm).
///
/// Cheap to clone: tabulated data are shared behind an `Arc`.
#[derive(Clone, Debug, PartialEq)]
pub enum Spectrum {
    /// The same value at every wavelength.
    Constant(f32),
    /// Samples with linear interpolation, end values held.
    Tabulated(Arc<Tabulated>),
    /// Planck's law at `temperature_k`, relative to its value at `reference_nm` (see
    /// [`Spectrum::blackbody`]).
    Blackbody {
        /// Temperature, K.
        temperature_k: f32,
        /// Wavelength where the spectrum is 1, nm.
        reference_nm: f32,
    },
    /// A product of two spectra (e.g. an uplifted RGB shape times an illuminant).
    Product(Arc<Spectrum>, Arc<Spectrum>),
    /// A spectrum multiplied by a constant.
    Scaled(f32, Arc<Spectrum>),
}

impl Spectrum {
    /// A table from wavelengths (nm) and values.
    ///
    /// # Errors
    /// As [`Tabulated::new`].
    pub fn tabulated(wavelengths_nm: Vec<f32>, values: Vec<f32>) -> Result<Self, SpectrumError> {
        Ok(Self::Tabulated(Arc::new(Tabulated::new(
            wavelengths_nm,
            values,
        )?)))
    }

    /// A blackbody normalised to 1 at its peak (or at 830 nm/360 nm when the peak is outside
    /// the domain), the usual convention for a light's *shape*.
    #[must_use]
    pub fn blackbody(temperature_k: f32) -> Self {
        let peak_nm = blackbody::wien_peak_nm(temperature_k as f64)
            .clamp(LAMBDA_MIN_NM as f64, LAMBDA_MAX_NM as f64);
        Self::Blackbody {
            temperature_k,
            reference_nm: peak_nm as f32,
        }
    }

    /// Value at `lambda_nm`.
    #[inline]
    #[must_use]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        match self {
            Self::Constant(c) => *c,
            Self::Tabulated(t) => t.eval(lambda_nm),
            Self::Blackbody {
                temperature_k,
                reference_nm,
            } => blackbody::planck_relative(
                lambda_nm as f64,
                *reference_nm as f64,
                *temperature_k as f64,
            ) as f32,
            Self::Product(a, b) => a.eval(lambda_nm) * b.eval(lambda_nm),
            Self::Scaled(s, a) => s * a.eval(lambda_nm),
        }
    }

    /// Values at the four wavelengths of a path.
    #[inline]
    #[must_use]
    pub fn sample(&self, wavelengths: &SampledWavelengths) -> SampledSpectrum {
        let l = wavelengths.lambda_nm;
        match self {
            Self::Constant(c) => SampledSpectrum::splat(*c),
            _ => SampledSpectrum(Vec4::new(
                self.eval(l.x),
                self.eval(l.y),
                self.eval(l.z),
                self.eval(l.w),
            )),
        }
    }

    /// This spectrum times `factor`.
    #[must_use]
    pub fn scaled(self, factor: f32) -> Self {
        match self {
            Self::Constant(c) => Self::Constant(c * factor),
            Self::Scaled(s, a) => Self::Scaled(s * factor, a),
            other => Self::Scaled(factor, Arc::new(other)),
        }
    }

    /// The product of two spectra.
    #[must_use]
    pub fn product(a: Spectrum, b: Spectrum) -> Self {
        match (a, b) {
            (Self::Constant(x), other) | (other, Self::Constant(x)) => other.scaled(x),
            (a, b) => Self::Product(Arc::new(a), Arc::new(b)),
        }
    }

    /// Wavelengths (nm) where the spectrum's tabulated parts have knots, unsorted (empty for
    /// analytic spectra): with the integer nm, the breakpoints between which it is linear.
    #[must_use]
    pub fn knots_nm(&self) -> Vec<f32> {
        match self {
            Self::Tabulated(t) => t.wavelengths_nm().to_vec(),
            Self::Product(a, b) => {
                let mut k = a.knots_nm();
                k.extend(b.knots_nm());
                k
            }
            Self::Scaled(_, a) => a.knots_nm(),
            Self::Constant(_) | Self::Blackbody { .. } => Vec::new(),
        }
    }

    /// When every tabulated sample lies below 360 nm or above 830 nm, so that the spectrum is
    /// its end value held over the whole domain: a sentence saying so (None otherwise).
    #[must_use]
    pub fn samples_outside_domain(&self) -> Option<String> {
        let knots = self.knots_nm();
        let lo = knots.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = knots.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        (!knots.is_empty() && (hi < LAMBDA_MIN_NM || lo > LAMBDA_MAX_NM)).then(|| {
            format!(
                "its samples lie at {lo}–{hi} nm, outside {LAMBDA_MIN_NM}–{LAMBDA_MAX_NM} nm, so it is one end value held over the whole domain"
            )
        })
    }

    /// Smallest and largest value over 360–830 nm (sampled at 1 nm and at table knots).
    #[must_use]
    pub fn range_on_domain(&self) -> (f32, f32) {
        let mut lo = f32::MAX;
        let mut hi = f32::MIN;
        let mut visit = |l: f32| {
            let v = self.eval(l);
            lo = lo.min(v);
            hi = hi.max(v);
        };
        for i in 0..=((LAMBDA_MAX_NM - LAMBDA_MIN_NM) as usize) {
            visit(LAMBDA_MIN_NM + i as f32);
        }
        if let Self::Tabulated(t) = self {
            for &l in t.wavelengths_nm() {
                if (LAMBDA_MIN_NM..=LAMBDA_MAX_NM).contains(&l) {
                    visit(l);
                }
            }
        }
        (lo, hi)
    }

    /// Checks that this spectrum can give the shape of an emission (a light's SPD, an
    /// illuminant, an environment), which is then scaled to carry a luminance in cd/m², an
    /// intensity in cd or an illuminance in lux: non-negative over 360–830 nm (a negative
    /// spectrum would be scaled to a positive luminance) and not zero there (a zero one cannot be
    /// scaled at all). Sampled as [`Spectrum::range_on_domain`].
    ///
    /// # Errors
    /// [`SpectrumError::Invalid`] saying which rule fails, with the smallest value found.
    pub fn check_emission_shape(&self) -> Result<(), SpectrumError> {
        let (lo, hi) = self.range_on_domain();
        if lo.is_nan() || lo < 0.0 {
            return Err(SpectrumError::Invalid(format!(
                "an emission spectrum must be non-negative over {LAMBDA_MIN_NM}–{LAMBDA_MAX_NM} nm (min {lo})"
            )));
        }
        if hi <= 0.0 {
            return Err(SpectrumError::Invalid(format!(
                "the emission spectrum is zero over {LAMBDA_MIN_NM}–{LAMBDA_MAX_NM} nm, so it cannot carry a luminance"
            )));
        }
        if let Some(outside) = self.samples_outside_domain() {
            return Err(SpectrumError::Invalid(outside));
        }
        // The shape is scaled to the photometric quantity in f32: its integral against the CMFs
        // (≈ 100 × its peak) must neither overflow nor lose its digits to subnormals.
        if !(EMISSION_PEAK_MIN..=EMISSION_PEAK_MAX).contains(&hi) {
            return Err(SpectrumError::Invalid(format!(
                "the emission spectrum's largest value over {LAMBDA_MIN_NM}–{LAMBDA_MAX_NM} nm is {hi:e}, outside {EMISSION_PEAK_MIN:e}–{EMISSION_PEAK_MAX:e}; it sets only the shape (the photometric quantity sets the scale), so rescale its values"
            )));
        }
        Ok(())
    }

    /// Resolves a spectrum reference: a built-in name (`D65`, `F11`, `blackbody:3200`,
    /// `daylight:5000`, `colorchecker:dark_skin`, … — see [`builtin::names`]) or a path to a
    /// one-column spectral CSV, relative to `base_dir`.
    ///
    /// # Errors
    /// [`SpectrumError::UnknownName`] (with the nearest built-in names) when `reference` is
    /// neither; CSV errors with file and line; [`SpectrumError::Ambiguous`] for a multi-column CSV.
    pub fn from_reference(reference: &str, base_dir: &Path) -> Result<Self, SpectrumError> {
        if let Some(s) = builtin::lookup(reference)? {
            return Ok(s);
        }
        let looks_like_path = reference.contains('/')
            || reference.contains('\\')
            || reference.to_ascii_lowercase().ends_with(".csv");
        // Relative to the working directory: the path as the user gave it, without a `./`.
        let path = if base_dir == Path::new(".") {
            Path::new(reference).to_path_buf()
        } else {
            base_dir.join(reference)
        };
        // A directory is read as a file, so the error says it is one.
        if looks_like_path || path.is_file() || path.is_dir() {
            return Self::from_csv_file(&path);
        }
        Err(SpectrumError::UnknownName {
            name: reference.to_owned(),
            nearest: builtin::nearest_names(reference, 5),
        })
    }

    /// Loads a one-column spectral CSV (`wavelength_nm,value`).
    ///
    /// # Errors
    /// I/O errors naming the file, CSV errors with file and line, several value columns.
    pub fn from_csv_file(path: &Path) -> Result<Self, SpectrumError> {
        let text = crate::io::bounded::read_text_bounded(path, crate::io::bounded::MAX_TEXT_BYTES)
            .map_err(|e| SpectrumError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        Self::from_csv_text(&text, &path.display().to_string())
    }

    /// Parses a one-column spectral CSV held in memory; `source` names it in errors.
    ///
    /// # Errors
    /// As [`Spectrum::from_csv_file`].
    pub fn from_csv_text(text: &str, source: &str) -> Result<Self, SpectrumError> {
        let table = csv::parse_spectral_csv(text, source)?;
        if table.columns.len() != 1 {
            return Err(SpectrumError::Ambiguous {
                file: source.to_owned(),
                count: table.columns.len(),
                names: table
                    .columns
                    .iter()
                    .map(|(n, _)| n.as_str())
                    .collect::<Vec<_>>()
                    .join(","),
            });
        }
        let (_, values) = table.columns.into_iter().next().expect("one column");
        Self::tabulated(table.wavelengths_nm, values).map_err(|e| SpectrumError::Csv {
            file: source.to_owned(),
            line: 0,
            message: e.to_string(),
        })
    }

    /// This spectrum with values below `lo` raised to `lo` (tabulated and constant spectra; the
    /// analytic ones are non-negative already).
    #[must_use]
    pub fn clamped_below(self, lo: f32) -> Self {
        match self {
            Self::Constant(c) => Self::Constant(c.max(lo)),
            Self::Tabulated(t) if t.min_value() < lo => {
                let values = t.values().iter().map(|v| v.max(lo)).collect();
                Self::Tabulated(Arc::new(
                    Tabulated::new(t.wavelengths_nm().to_vec(), values).expect("same wavelengths"),
                ))
            }
            other => other,
        }
    }

    /// Warnings for a spectrum used as a reflectance: values below 0 or above 1 on 360–830 nm.
    #[must_use]
    pub fn reflectance_warnings(&self, what: &str) -> Vec<String> {
        let (lo, hi) = self.range_on_domain();
        let mut w = Vec::new();
        if let Some(outside) = self.samples_outside_domain() {
            w.push(format!("{what}: {outside}"));
        }
        if lo < 0.0 {
            w.push(format!(
                "{what}: reflectance has negative values (min {lo}); they are clamped to 0"
            ));
        }
        if hi > 1.0 {
            w.push(format!(
                "{what}: reflectance exceeds 1 (max {hi}); the surface would create energy"
            ));
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The emission rules (non-negative over 360–830 nm, not zero there), on cases whose
    /// answer is known without computation: D65 (CIE 015:2018 Table 5, positive over the
    /// domain), a table dipping to −0.5, a zero table and one that is non-zero only below 360 nm.
    #[test]
    fn emission_shape_rules() {
        assert!(Spectrum::from_reference("D65", Path::new("."))
            .unwrap()
            .check_emission_shape()
            .is_ok());
        let table = |w: Vec<f32>, v: Vec<f32>| Spectrum::tabulated(w, v).unwrap();
        let e = table(vec![400.0, 500.0, 600.0], vec![1.0, -0.5, 1.0])
            .check_emission_shape()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("must be non-negative") && e.contains("min -0.5"),
            "{e}"
        );
        for zero in [
            table(vec![400.0, 500.0], vec![0.0, 0.0]),
            table(vec![300.0, 340.0, 350.0], vec![1.0, 1.0, 0.0]),
        ] {
            let e = zero.check_emission_shape().unwrap_err().to_string();
            assert!(e.contains("is zero over 360–830 nm"), "{e}");
        }
        // A narrow line inside the domain is an emission.
        assert!(table(vec![531.0, 532.0, 533.0], vec![0.0, 1.0, 0.0])
            .check_emission_shape()
            .is_ok());
        // A table wholly outside the domain is one value held over it: refused as an emission,
        // warned about as a reflectance; one that reaches into the domain is neither.
        let infrared = table(vec![1000.0, 1100.0], vec![0.5, 0.3]);
        let e = infrared.check_emission_shape().unwrap_err().to_string();
        assert!(
            e.contains("its samples lie at 1000–1100 nm, outside 360–830 nm"),
            "{e}"
        );
        assert_eq!(infrared.reflectance_warnings("ir.csv").len(), 1);
        let reaching = table(vec![800.0, 1100.0], vec![0.5, 0.3]);
        assert!(reaching.check_emission_shape().is_ok());
        assert!(reaching.reflectance_warnings("r.csv").is_empty());
        // Peaks beyond what the f32 scaling to a photometric quantity can carry: too small
        // for the emission check, too large for a table at all.
        let e = table(vec![400.0, 700.0], vec![1e-35, 1e-35])
            .check_emission_shape()
            .unwrap_err()
            .to_string();
        assert!(e.contains("rescale its values"), "{e}");
        let e = Spectrum::tabulated(vec![400.0, 700.0], vec![1e35, 1e35])
            .unwrap_err()
            .to_string();
        assert!(e.contains("beyond ±1e30"), "{e}");
    }

    #[test]
    fn blackbody_reference_radiance() {
        // reference_values.json /blackbody/spectral_radiance_W_sr-1_m-3/6500/555, computed by
        // colour-science with the rounded c1 = 3.741771e-16, c2 = 0.014388 (we use CODATA 2018
        // exact h, c, k: c2 = 0.01438777), which moves L by 6.5e-5 here.
        let l = blackbody::planck_radiance(555.0, 6500.0);
        assert!((l / 42_703_527_303_812.33 - 1.0).abs() < 1e-4, "{l}");
        // With colour-science's constants substituted, the formula reproduces it to 1e-9.
        let lm = 555e-9f64;
        let colour = 3.741771e-16
            / std::f64::consts::PI
            / lm.powi(5)
            / ((0.014388 / (lm * 6500.0)).exp() - 1.0);
        assert!(
            (colour / 42_703_527_303_812.33 - 1.0).abs() < 1e-9,
            "{colour}"
        );
        let s = Spectrum::blackbody(6500.0);
        let peak = blackbody::wien_peak_nm(6500.0) as f32;
        assert!((s.eval(peak) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn products_and_scales_evaluate_pointwise() {
        let a = Spectrum::tabulated(vec![400.0, 600.0], vec![0.0, 2.0]).unwrap();
        let p = Spectrum::product(a.clone(), Spectrum::Constant(3.0));
        assert_eq!(p.eval(500.0), 3.0);
        let q = Spectrum::product(a.clone(), a).scaled(0.5);
        assert_eq!(q.eval(500.0), 0.5);
    }

    #[test]
    fn clamping_raises_only_the_values_below() {
        let s = Spectrum::tabulated(vec![400.0, 500.0, 600.0], vec![-0.2, 0.5, 1.2]).unwrap();
        let c = s.clamped_below(0.0);
        assert_eq!(
            (c.eval(400.0), c.eval(500.0), c.eval(600.0)),
            (0.0, 0.5, 1.2)
        );
        assert_eq!(
            Spectrum::Constant(-1.0).clamped_below(0.0),
            Spectrum::Constant(0.0)
        );
    }

    #[test]
    fn csv_with_two_columns_is_ambiguous() {
        let e = Spectrum::from_csv_text("wavelength_nm,a,b\n400,1,2\n", "x.csv").unwrap_err();
        assert!(e.to_string().contains("2 value columns"), "{e}");
    }
}
