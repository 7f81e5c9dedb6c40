//! Tabulated spectra: samples at increasing wavelengths, linear interpolation between them and
//! the end values held outside (the convention of `DESIGN.md`).

use super::SpectrumError;

/// A spectrum given by samples at strictly increasing wavelengths (nm).
///
/// Evaluation interpolates linearly and holds the first/last value outside the range. Regularly
/// spaced tables (the CIE ones) are evaluated by direct indexing, irregular ones by binary search.
#[derive(Clone, Debug, PartialEq)]
pub struct Tabulated {
    wavelengths_nm: Vec<f32>,
    values: Vec<f32>,
    /// `Some((first_nm, step_nm))` when the wavelengths are evenly spaced.
    regular: Option<(f32, f32)>,
}

impl Tabulated {
    /// A table from wavelengths (nm, strictly increasing) and values of the same length.
    ///
    /// # Errors
    /// [`SpectrumError::Invalid`] when the lengths differ, the table is empty, a value is not
    /// finite or the wavelengths do not increase.
    pub fn new(wavelengths_nm: Vec<f32>, values: Vec<f32>) -> Result<Self, SpectrumError> {
        if wavelengths_nm.len() != values.len() {
            return Err(SpectrumError::Invalid(format!(
                "{} wavelengths but {} values",
                wavelengths_nm.len(),
                values.len()
            )));
        }
        if wavelengths_nm.is_empty() {
            return Err(SpectrumError::Invalid("an empty spectrum".into()));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(SpectrumError::Invalid(format!(
                "value {i} is not a finite number"
            )));
        }
        if let Some(i) = values
            .iter()
            .position(|v| v.abs() > super::MAX_SPECTRUM_VALUE)
        {
            return Err(SpectrumError::Invalid(format!(
                "value {i} ({}) is beyond ±{:e}, where interpolating and integrating it would overflow 32-bit floats",
                values[i],
                super::MAX_SPECTRUM_VALUE
            )));
        }
        if let Some(&l) = wavelengths_nm
            .iter()
            .find(|l| !super::WAVELENGTH_RANGE_NM.contains(*l))
        {
            return Err(SpectrumError::Invalid(format!(
                "wavelength {l} nm is outside {}–{} nm (wavelengths must be in nm)",
                super::WAVELENGTH_RANGE_NM.start(),
                super::WAVELENGTH_RANGE_NM.end()
            )));
        }
        if let Some(w) = wavelengths_nm
            .windows(2)
            .find(|w| w[1] <= w[0] || !w[1].is_finite())
        {
            return Err(SpectrumError::Invalid(format!(
                "wavelengths must increase: {} nm follows {} nm",
                w[1], w[0]
            )));
        }
        let regular = if wavelengths_nm.len() >= 2 {
            let first = wavelengths_nm[0];
            let step = (wavelengths_nm[wavelengths_nm.len() - 1] - first)
                / (wavelengths_nm.len() - 1) as f32;
            let even = wavelengths_nm
                .iter()
                .enumerate()
                .all(|(i, &l)| (l - (first + i as f32 * step)).abs() < 1e-4 * step.max(1.0));
            even.then_some((first, step))
        } else {
            None
        };
        Ok(Self {
            wavelengths_nm,
            values,
            regular,
        })
    }

    /// The sample wavelengths, in nm.
    #[must_use]
    pub fn wavelengths_nm(&self) -> &[f32] {
        &self.wavelengths_nm
    }

    /// The sample values.
    #[must_use]
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// Multiplies every value by `factor`.
    #[must_use]
    pub fn scaled(mut self, factor: f32) -> Self {
        for v in &mut self.values {
            *v *= factor;
        }
        self
    }

    /// The value at `lambda_nm`: linear interpolation, end values held outside.
    #[inline]
    #[must_use]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        let n = self.values.len();
        let first = self.wavelengths_nm[0];
        if n == 1 || lambda_nm <= first {
            return self.values[0];
        }
        if lambda_nm >= self.wavelengths_nm[n - 1] {
            return self.values[n - 1];
        }
        let i = match self.regular {
            Some((start, step)) => (((lambda_nm - start) / step) as usize).min(n - 2),
            None => self.wavelengths_nm.partition_point(|&l| l <= lambda_nm) - 1,
        };
        let (l0, l1) = (self.wavelengths_nm[i], self.wavelengths_nm[i + 1]);
        let t = ((lambda_nm - l0) / (l1 - l0)).clamp(0.0, 1.0);
        self.values[i] + t * (self.values[i + 1] - self.values[i])
    }

    /// Largest value in the table.
    #[must_use]
    pub fn max_value(&self) -> f32 {
        self.values.iter().copied().fold(f32::MIN, f32::max)
    }

    /// Smallest value in the table.
    #[must_use]
    pub fn min_value(&self) -> f32 {
        self.values.iter().copied().fold(f32::MAX, f32::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_holds_ends() {
        let t = Tabulated::new(vec![400.0, 500.0, 700.0], vec![1.0, 3.0, 0.0]).unwrap();
        assert_eq!(t.eval(300.0), 1.0);
        assert_eq!(t.eval(450.0), 2.0);
        assert_eq!(t.eval(600.0), 1.5);
        assert_eq!(t.eval(900.0), 0.0);
        let r = Tabulated::new(vec![400.0, 500.0, 600.0], vec![0.0, 1.0, 0.0]).unwrap();
        assert!(r.regular.is_some());
        assert_eq!(r.eval(550.0), 0.5);
        assert_eq!(r.eval(600.0), 0.0);
    }

    #[test]
    fn rejects_bad_tables() {
        assert!(Tabulated::new(vec![], vec![]).is_err());
        assert!(Tabulated::new(vec![400.0, 400.0], vec![1.0, 1.0]).is_err());
        assert!(Tabulated::new(vec![400.0], vec![f32::NAN]).is_err());
        assert!(Tabulated::new(vec![400.0, 500.0], vec![1.0]).is_err());
    }
}
