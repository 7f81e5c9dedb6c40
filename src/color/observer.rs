//! Colour-matching functions of the CIE standard observers (CIE 015:2018 §7.1, ISO/CIE 11664-1)
//! and the Stiles & Burch (1955) 2° r̄ḡb̄ functions.
//!
//! Tables are embedded from `data/cmfs/` (exported from CIE publications via colour-science
//! 0.4.7; see `../shared/data/README.md`): CIE 1931 2° and CIE 1964 10° at 1 nm over
//! 360–830 nm; CIE 2015 (CIE 170-2:2015) 2° and 10° at 1 nm over 390–830 nm; Judd–Vos 1978
//! (Vos 1978, CVRL) at 5 nm over 380–825 nm, resampled here to 1 nm by linear interpolation.
//! x̄ȳz̄ are interpolated linearly between the 1 nm samples and are **zero outside** each
//! table's range (a CMF is a property of the eye, not a curve to extend).
//!
//! Tristimulus integrals are plain Riemann sums at Δλ = 1 nm over the table's samples (which lie
//! inside 360–830 nm), as CIE 015:2018 §7.2 eq. 7.1–7.3 with Δλ = 1 nm.

use std::sync::OnceLock;

use glam::{DVec3, Vec3};

use super::{table, ColorError};

/// Names accepted by [`Observer::by_name`], canonical spellings.
pub const OBSERVER_NAMES: [&str; 5] = [
    "cie1931-2",
    "cie1964-10",
    "cie2015-2",
    "cie2015-10",
    "judd-vos-1978",
];

/// A standard colorimetric observer: x̄(λ), ȳ(λ), z̄(λ) sampled every 1 nm.
#[derive(Debug, Clone)]
pub struct Observer {
    name: &'static str,
    description: &'static str,
    /// Wavelength of `xyz_bar[0]`, in nm (an integer).
    first_nm: f64,
    xyz_bar: Vec<DVec3>,
    xyz_bar_f32: Vec<Vec3>,
    y_integral: f64,
}

impl Observer {
    /// Builds an observer from 1 nm samples starting at `first_nm`.
    fn from_samples(
        name: &'static str,
        description: &'static str,
        first_nm: f64,
        xyz_bar: Vec<DVec3>,
    ) -> Observer {
        let xyz_bar_f32 = xyz_bar.iter().map(|v| v.as_vec3()).collect();
        let y_integral = xyz_bar.iter().map(|v| v.y).sum();
        Observer {
            name,
            description,
            first_nm,
            xyz_bar,
            xyz_bar_f32,
            y_integral,
        }
    }

    /// Parses an embedded table that must be at 1 nm (or, with `resample`, any uniform step,
    /// linearly resampled to 1 nm).
    fn from_table(
        name: &'static str,
        description: &'static str,
        csv: &str,
        resample: bool,
    ) -> Observer {
        let rows = table::parse::<3>(name, csv);
        let first_nm = rows[0].0;
        let samples: Vec<DVec3> = if resample {
            let last_nm = rows[rows.len() - 1].0;
            let n = (last_nm - first_nm).round() as usize + 1;
            (0..n)
                .map(|i| {
                    let lambda_nm = first_nm + i as f64;
                    let k = rows
                        .partition_point(|r| r.0 <= lambda_nm)
                        .clamp(1, rows.len() - 1);
                    let (l0, v0) = rows[k - 1];
                    let (l1, v1) = rows[k];
                    let t = ((lambda_nm - l0) / (l1 - l0)).clamp(0.0, 1.0);
                    DVec3::from(v0).lerp(DVec3::from(v1), t)
                })
                .collect()
        } else {
            for (i, r) in rows.iter().enumerate() {
                assert_eq!(
                    r.0,
                    first_nm + i as f64,
                    "embedded table {name} must be at 1 nm"
                );
            }
            rows.iter().map(|r| DVec3::from(r.1)).collect()
        };
        Observer::from_samples(name, description, first_nm, samples)
    }

    /// CIE 1931 2° standard colorimetric observer, 360–830 nm (its ȳ is V(λ)).
    #[must_use]
    pub fn cie1931_2() -> &'static Observer {
        static CELL: OnceLock<Observer> = OnceLock::new();
        CELL.get_or_init(|| {
            Observer::from_table(
                "cie1931-2",
                "CIE 1931 2° standard colorimetric observer (CIE 015:2018), 360–830 nm",
                include_str!("../../data/cmfs/cie1931_2deg_xyz.csv"),
                false,
            )
        })
    }

    /// CIE 1964 10° supplementary standard colorimetric observer, 360–830 nm.
    #[must_use]
    pub fn cie1964_10() -> &'static Observer {
        static CELL: OnceLock<Observer> = OnceLock::new();
        CELL.get_or_init(|| {
            Observer::from_table(
                "cie1964-10",
                "CIE 1964 10° supplementary standard colorimetric observer, 360–830 nm",
                include_str!("../../data/cmfs/cie1964_10deg_xyz.csv"),
                false,
            )
        })
    }

    /// CIE 2015 2° cone-fundamental-based observer (CIE 170-2:2015), 390–830 nm.
    #[must_use]
    pub fn cie2015_2() -> &'static Observer {
        static CELL: OnceLock<Observer> = OnceLock::new();
        CELL.get_or_init(|| {
            Observer::from_table(
                "cie2015-2",
                "CIE 2015 2° cone-fundamental-based observer (CIE 170-2:2015), 390–830 nm",
                include_str!("../../data/cmfs/cie2015_2deg_xyz.csv"),
                false,
            )
        })
    }

    /// CIE 2015 10° cone-fundamental-based observer (CIE 170-2:2015), 390–830 nm.
    #[must_use]
    pub fn cie2015_10() -> &'static Observer {
        static CELL: OnceLock<Observer> = OnceLock::new();
        CELL.get_or_init(|| {
            Observer::from_table(
                "cie2015-10",
                "CIE 2015 10° cone-fundamental-based observer (CIE 170-2:2015), 390–830 nm",
                include_str!("../../data/cmfs/cie2015_10deg_xyz.csv"),
                false,
            )
        })
    }

    /// Judd–Vos modified CIE 1931 2° observer (Vos 1978), 380–825 nm, 5 nm table resampled
    /// linearly to 1 nm.
    #[must_use]
    pub fn judd_vos_1978() -> &'static Observer {
        static CELL: OnceLock<Observer> = OnceLock::new();
        CELL.get_or_init(|| {
            Observer::from_table(
                "judd-vos-1978",
                "Judd–Vos modified 2° observer (Vos 1978), 380–825 nm (5 nm, resampled linearly)",
                include_str!("../../data/cmfs/judd_vos_1978_2deg_xyz.csv"),
                true,
            )
        })
    }

    /// Looks an observer up by name: `cie1931-2`, `cie1964-10`, `cie2015-2`, `cie2015-10`,
    /// `judd-vos-1978` (case-insensitive; `_` and spaces may replace `-`).
    ///
    /// # Errors
    /// [`ColorError::UnknownName`] with the nearest known names.
    pub fn by_name(name: &str) -> Result<&'static Observer, ColorError> {
        let key = name.trim().to_ascii_lowercase().replace(['_', ' '], "-");
        match key.as_str() {
            "cie1931-2" | "cie1931" | "cie-1931-2" | "2deg" => Ok(Observer::cie1931_2()),
            "cie1964-10" | "cie1964" | "cie-1964-10" | "10deg" => Ok(Observer::cie1964_10()),
            "cie2015-2" | "cie-2015-2" | "cie2012-2" => Ok(Observer::cie2015_2()),
            "cie2015-10" | "cie-2015-10" | "cie2012-10" => Ok(Observer::cie2015_10()),
            "judd-vos-1978" | "judd-vos" | "juddvos" => Ok(Observer::judd_vos_1978()),
            _ => Err(ColorError::unknown("observer", name, &OBSERVER_NAMES)),
        }
    }

    /// Canonical name, as accepted by [`Observer::by_name`].
    #[must_use]
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// One-line description with the source.
    #[must_use]
    pub fn description(&self) -> &'static str {
        self.description
    }

    /// Wavelengths covered by the table, in nm (inclusive).
    #[must_use]
    pub fn range_nm(&self) -> (f64, f64) {
        (
            self.first_nm,
            self.first_nm + (self.xyz_bar.len() - 1) as f64,
        )
    }

    /// The 1 nm samples: wavelength in nm and x̄ȳz̄.
    pub fn samples(&self) -> impl Iterator<Item = (f64, DVec3)> + '_ {
        self.xyz_bar
            .iter()
            .enumerate()
            .map(|(i, v)| (self.first_nm + i as f64, *v))
    }

    /// x̄ȳz̄ at `lambda_nm`, f32, linearly interpolated; zero outside the table. No allocation:
    /// meant for the render hot loop.
    #[inline]
    #[must_use]
    pub fn xyz_bar_f32(&self, lambda_nm: f32) -> Vec3 {
        let t = lambda_nm - self.first_nm as f32;
        let last = (self.xyz_bar_f32.len() - 1) as f32;
        if t.is_nan() || t < 0.0 || t > last {
            return Vec3::ZERO;
        }
        let i = (t as usize).min(self.xyz_bar_f32.len() - 2);
        let frac = t - i as f32;
        self.xyz_bar_f32[i].lerp(self.xyz_bar_f32[i + 1], frac)
    }

    /// x̄ȳz̄ at `lambda_nm`, linearly interpolated; zero outside the table.
    #[inline]
    #[must_use]
    pub fn xyz_bar(&self, lambda_nm: f64) -> DVec3 {
        let t = lambda_nm - self.first_nm;
        let last = (self.xyz_bar.len() - 1) as f64;
        if t.is_nan() || t < 0.0 || t > last {
            return DVec3::ZERO;
        }
        let i = (t as usize).min(self.xyz_bar.len() - 2);
        let frac = t - i as f64;
        self.xyz_bar[i].lerp(self.xyz_bar[i + 1], frac)
    }

    /// ∫ ȳ(λ) dλ in nm (Riemann sum at 1 nm). For CIE 1931 2° this is 106.857.
    #[must_use]
    pub fn y_integral(&self) -> f64 {
        self.y_integral
    }

    /// Σ f(λ) x̄ȳz̄(λ) Δλ at every integer λ of the table (all within 360–830 nm), Δλ = 1 nm.
    /// Unnormalised: the result has the units of `f` times nm.
    pub fn spectrum_to_xyz(&self, f: impl Fn(f64) -> f64) -> DVec3 {
        self.samples().fold(DVec3::ZERO, |acc, (lambda_nm, bar)| {
            acc + f(lambda_nm) * bar
        })
    }

    /// XYZ of a reflectance (or transmittance) factor `reflectance` under `illuminant`,
    /// normalised so that the perfect diffuser has Y = 100 (CIE 015:2018 §7.2, eq. 7.4–7.5).
    pub fn reflectance_to_xyz(
        &self,
        reflectance: impl Fn(f64) -> f64,
        illuminant: impl Fn(f64) -> f64,
    ) -> DVec3 {
        let mut xyz = DVec3::ZERO;
        let mut white_y = 0.0;
        for (lambda_nm, bar) in self.samples() {
            let s = illuminant(lambda_nm);
            xyz += reflectance(lambda_nm) * s * bar;
            white_y += s * bar.y;
        }
        if white_y == 0.0 {
            return DVec3::ZERO;
        }
        xyz * (100.0 / white_y)
    }

    /// White point of `illuminant`: XYZ of the perfect diffuser, Y = 100.
    pub fn white_point_xyz(&self, illuminant: impl Fn(f64) -> f64) -> DVec3 {
        self.reflectance_to_xyz(|_| 1.0, illuminant)
    }
}

/// A tabulated set of r̄ḡb̄ colour-matching functions.
#[derive(Debug, Clone)]
pub struct RgbCmfs {
    /// Sample wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// r̄, ḡ, b̄ at each wavelength.
    pub rgb_bar: Vec<DVec3>,
    /// Wavelengths of the matching primaries R, G, B, nm.
    pub primaries_nm: [f64; 3],
}

/// Stiles & Burch (1955) 2° r̄ḡb̄ colour-matching functions, 390–730 nm at 5 nm, primaries
/// 645.16, 526.32 and 444.44 nm (via CVRL). Not interpolated: these are the measured samples.
#[must_use]
pub fn stiles_burch_1955() -> &'static RgbCmfs {
    static CELL: OnceLock<RgbCmfs> = OnceLock::new();
    CELL.get_or_init(|| {
        let rows = table::parse::<3>(
            "stiles_burch_1955_2deg_rgb.csv",
            include_str!("../../data/cmfs/stiles_burch_1955_2deg_rgb.csv"),
        );
        RgbCmfs {
            wavelengths_nm: rows.iter().map(|r| r.0).collect(),
            rgb_bar: rows.iter().map(|r| DVec3::from(r.1)).collect(),
            primaries_nm: [645.16, 526.32, 444.44],
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cie1931_y_integral() {
        // ∫ȳ dλ of the CIE 1931 2° observer at 1 nm over 360–830 nm is 106.857 (CIE 015:2018
        // §7.2 note; the table here sums to 106.856917, the 1 nm CIE table to 106.856895).
        assert!((Observer::cie1931_2().y_integral() - 106.857).abs() < 1e-4);
    }

    #[test]
    fn cie1931_tabulated_values() {
        // CIE 015:2018 Table T.4 (via colour): 555 nm x̄=0.5121, ȳ=1.0, z̄=0.005749999.
        let o = Observer::cie1931_2();
        let v = o.xyz_bar(555.0);
        assert!(
            (v - DVec3::new(0.5121, 1.0, 0.00575)).abs().max_element() < 1e-4,
            "{v}"
        );
        let f = o.xyz_bar_f32(555.0);
        assert!((f.as_dvec3() - v).abs().max_element() < 1e-6);
        // Linear interpolation halfway between 360 and 361 nm.
        let mid = o.xyz_bar(360.5).x;
        assert!((mid - 0.5 * (0.0001299 + 0.000145847)).abs() < 1e-12);
        assert!((f64::from(o.xyz_bar_f32(360.5).x) - mid).abs() < 1e-9);
        // Zero outside, exact end value at 830.
        assert_eq!(o.xyz_bar(359.9), DVec3::ZERO);
        assert_eq!(o.xyz_bar_f32(830.5), Vec3::ZERO);
        assert_eq!(o.xyz_bar_f32(f32::NAN), Vec3::ZERO);
        assert!((o.xyz_bar(830.0).x - 1.251141e-6).abs() < 1e-15);
    }

    #[test]
    fn judd_vos_resampled_linearly() {
        let o = Observer::judd_vos_1978();
        assert_eq!(o.range_nm(), (380.0, 825.0));
        // Table values at 380 and 385 nm (Vos 1978 / CVRL ciexyzjv).
        assert!((o.xyz_bar(380.0).x - 0.0026899).abs() < 1e-12);
        assert!((o.xyz_bar(382.0).x - (0.0026899 + 0.4 * (0.0053105 - 0.0026899))).abs() < 1e-12);
    }

    #[test]
    fn by_name_and_errors() {
        for name in OBSERVER_NAMES {
            assert_eq!(Observer::by_name(name).unwrap().name(), name);
        }
        assert_eq!(Observer::by_name("CIE1931_2").unwrap().name(), "cie1931-2");
        let err = Observer::by_name("cie1931-3").unwrap_err().to_string();
        assert!(err.contains("nearest: cie1931-2"), "{err}");
    }

    #[test]
    fn equal_energy_white_is_at_one_third() {
        // For illuminant E, x = y = 1/3 holds to the precision of the CIE 1931 table's
        // normalisation (∫x̄ = ∫ȳ = ∫z̄ within ~1e-4 relative).
        let xyz = Observer::cie1931_2().white_point_xyz(|_| 1.0);
        let xy = xyz.truncate() / xyz.element_sum();
        assert!(
            (xy - glam::DVec2::splat(1.0 / 3.0)).abs().max_element() < 1e-4,
            "{xy}"
        );
        assert!((xyz.y - 100.0).abs() < 1e-12);
    }

    #[test]
    fn stiles_burch_table() {
        let sb = stiles_burch_1955();
        assert_eq!(sb.wavelengths_nm.first(), Some(&390.0));
        assert_eq!(sb.wavelengths_nm.last(), Some(&730.0));
        // r̄ḡb̄ are normalised so that each is 1 at its own primary (within the 5 nm
        // sampling): ḡ at 525 nm and r̄ at 645 nm are close to 1.
        let at = |nm: f64| sb.rgb_bar[sb.wavelengths_nm.iter().position(|l| *l == nm).unwrap()];
        assert!((at(645.0).x - 1.0).abs() < 0.02, "{}", at(645.0));
        assert!((at(525.0).y - 1.0).abs() < 0.03, "{}", at(525.0));
        assert!(at(500.0).x < 0.0, "r̄ is negative in the blue-green");
    }
}
