//! Spectral-versus-RGB comparison: per-pixel CIEDE2000 maps, image and per-material statistics,
//! and the `report.json` / `report.md` of `unweave compare`.
//!
//! How to use: render the scene with both carriers, turn each [`RenderOutput`] into absolute
//! CIE XYZ (cd/m²) with [`xyz_image`], choose one [`ReferenceWhite`] from the shared exposure,
//! then [`delta_e_map`], [`Summary::of`] and [`material_stats`].
//!
//! **ΔE.** CIELAB (CIE 015:2018 §8.2.1) of both XYZ images relative to one white, then CIEDE2000
//! (CIE 142-2001, Sharma, Wu & Dalal 2005) per pixel. Both images are divided by the same white,
//! so an exposure error would affect both alike; only their difference is measured.
//!
//! **The reference white** is D65's chromaticity (x, y = 0.3127, 0.3290, the white of the
//! sRGB/Rec.709 display the comparison is viewed on and the neutral of the film's XYZ) at the
//! luminance Y_n that the shared exposure maps to scene value 1.0 — the luminance of a perfect
//! white diffuser in a scene exposed so that 18 % grey lands on 0.18. It is *not* adapted to the
//! scene illuminant: a viewer looking at both renders side by side is adapted to the display, and
//! von Kries-adapting each image to the illuminant would partly remove the very colour shifts
//! (e.g. a laser-lit screen that looks cyan) that the comparison is meant to show.
//!
//! **Statistics** are over pixels whose centre ray hits a surface (`material_id ≥ 0`); the black
//! background would otherwise dilute the mean with exact zeros. Per material: mean luminance of
//! each render (cd/m²), their ratio (spectral / RGB) and the mean ΔE00, over the pixels whose
//! first hit (centre ray, the material-id AOV) is that material.

pub mod figure;
pub mod font;

use crate::color::delta_e::delta_e_2000;
use crate::color::lab::xyz_to_lab;
use crate::integrator::RenderOutput;
use crate::spectrum::carrier::ColorContext;
use glam::{DVec2, DVec3};
use serde::Serialize;

/// Chromaticity of the ΔE reference white: CIE D65 (CIE 015:2018 Table T.3, 2° observer).
pub const D65_XY: DVec2 = DVec2::new(0.3127, 0.3290);

/// Errors of a comparison.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// The scene emits no light: both renders would be black.
    #[error("{scene}: the scene has no lights (no KHR_lights_punctual light, no emissive material and no environment), so both renders would be black; add a light, or light it with --environment CD_M2 or --environment-map FILE (--lights only recolours existing lights)")]
    NoLights {
        /// The scene file.
        scene: String,
    },
    /// Two renders of different sizes.
    #[error("cannot compare a {a} image with a {b} image")]
    SizeMismatch {
        /// First size, `WxH`.
        a: String,
        /// Second size.
        b: String,
    },
    /// The exposure left no usable white.
    #[error("the shared exposure gives no usable reference white (scale {0}); is the spectral render black?")]
    NoWhite(f64),
}

/// Absolute CIE XYZ (cd/m²) of each pixel of a render made with `ctx`.
///
/// The film stores working-space RGB = `xyz_to_working` · XYZ for both carriers, so its inverse
/// recovers the D65-anchored XYZ in either mode.
#[must_use]
pub fn xyz_image(out: &RenderOutput, ctx: &ColorContext) -> Vec<DVec3> {
    let m = ctx.working_to_xyz.as_dmat3();
    out.rgb.iter().map(|c| m * c.as_dvec3()).collect()
}

/// The white that both images are divided by before CIELAB.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReferenceWhite {
    /// XYZ of the white, cd/m².
    pub xyz_cd_m2: [f64; 3],
    /// Its chromaticity.
    pub xy: [f64; 2],
    /// Its luminance Y_n, cd/m².
    pub luminance_cd_m2: f64,
}

impl ReferenceWhite {
    /// D65 chromaticity at the luminance that an exposure of `scale` (scene value per cd/m²)
    /// maps to 1.0.
    ///
    /// # Errors
    /// [`CompareError::NoWhite`] when `scale` is not a positive finite number.
    pub fn from_exposure_scale(scale: f64) -> Result<Self, CompareError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(CompareError::NoWhite(scale));
        }
        let y = 1.0 / scale;
        let xyz = DVec3::new(
            D65_XY.x / D65_XY.y,
            1.0,
            (1.0 - D65_XY.x - D65_XY.y) / D65_XY.y,
        ) * y;
        Ok(Self {
            xyz_cd_m2: xyz.to_array(),
            xy: D65_XY.to_array(),
            luminance_cd_m2: y,
        })
    }

    /// XYZ as a vector.
    #[must_use]
    pub fn xyz(&self) -> DVec3 {
        DVec3::from_array(self.xyz_cd_m2)
    }
}

/// CIEDE2000 between corresponding pixels of two XYZ images, both relative to `white`.
///
/// # Errors
/// [`CompareError::SizeMismatch`] when the images differ in length.
pub fn delta_e_map(
    reference: &[DVec3],
    test: &[DVec3],
    white: &ReferenceWhite,
) -> Result<Vec<f64>, CompareError> {
    if reference.len() != test.len() {
        return Err(CompareError::SizeMismatch {
            a: format!("{} px", reference.len()),
            b: format!("{} px", test.len()),
        });
    }
    let w = white.xyz();
    Ok(reference
        .iter()
        .zip(test)
        .map(|(a, b)| {
            let (a, b) = (a.max(DVec3::ZERO), b.max(DVec3::ZERO));
            let d = delta_e_2000(xyz_to_lab(a, w), xyz_to_lab(b, w));
            if d.is_finite() {
                d
            } else {
                0.0
            }
        })
        .collect())
}

/// Mean, median, 95th percentile and maximum of a set of values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// Number of values.
    pub count: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Median (linear interpolation between order statistics).
    pub median: f64,
    /// 95th percentile (same interpolation).
    pub p95: f64,
    /// Maximum.
    pub max: f64,
}

/// `q`-quantile (0–1) of sorted data, linear interpolation between order statistics
/// (Hyndman & Fan 1996, definition 7 — numpy's default).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    let t = pos - i as f64;
    sorted[i] * (1.0 - t) + sorted[j] * t
}

impl Summary {
    /// Statistics of `values` (all zero for an empty set).
    #[must_use]
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Self::default();
        }
        v.sort_by(f64::total_cmp);
        Self {
            count: v.len(),
            mean: v.iter().sum::<f64>() / v.len() as f64,
            median: quantile(&v, 0.5),
            p95: quantile(&v, 0.95),
            max: v[v.len() - 1],
        }
    }
}

/// Statistics of one material.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MaterialStats {
    /// Material index in the scene.
    pub id: usize,
    /// Material name.
    pub name: String,
    /// Pixels whose centre ray first hits it.
    pub pixels: usize,
    /// Mean luminance of the spectral render over those pixels, cd/m².
    pub luminance_spectral_cd_m2: f64,
    /// Mean luminance of the RGB render, cd/m².
    pub luminance_rgb_cd_m2: f64,
    /// `luminance_spectral / luminance_rgb` (0 when the RGB mean is 0).
    pub ratio_spectral_over_rgb: f64,
    /// Mean CIEDE2000 over those pixels (includes Monte Carlo noise of both renders).
    pub delta_e_2000_mean: f64,
    /// CIEDE2000 between the two renders' mean XYZ over those pixels (noise averages out).
    pub delta_e_2000_of_means: f64,
}

/// Per-material statistics from the material-id AOV (`−1` = no hit), ΔE of the means relative
/// to `white`. Materials that cover no pixel are left out.
#[must_use]
pub fn material_stats(
    material_id: &[f32],
    names: &[String],
    spectral_xyz: &[DVec3],
    rgb_xyz: &[DVec3],
    delta_e: &[f64],
    white: &ReferenceWhite,
) -> Vec<MaterialStats> {
    let n = names.len();
    let mut acc = vec![(0usize, DVec3::ZERO, DVec3::ZERO, 0.0f64); n];
    for (i, &id) in material_id.iter().enumerate() {
        if id < 0.0 || !id.is_finite() {
            continue;
        }
        let k = id.round() as usize;
        if k >= n {
            continue;
        }
        let a = &mut acc[k];
        a.0 += 1;
        a.1 += spectral_xyz[i];
        a.2 += rgb_xyz[i];
        a.3 += delta_e[i];
    }
    acc.iter()
        .enumerate()
        .filter(|(_, a)| a.0 > 0)
        .map(|(k, a)| {
            let c = a.0 as f64;
            let (ms, mr) = (a.1 / c, a.2 / c);
            let (ls, lr) = (ms.y, mr.y);
            let w = white.xyz();
            let of_means = delta_e_2000(
                xyz_to_lab(ms.max(DVec3::ZERO), w),
                xyz_to_lab(mr.max(DVec3::ZERO), w),
            );
            MaterialStats {
                id: k,
                name: names[k].clone(),
                pixels: a.0,
                luminance_spectral_cd_m2: ls,
                luminance_rgb_cd_m2: lr,
                ratio_spectral_over_rgb: if lr != 0.0 { ls / lr } else { 0.0 },
                delta_e_2000_mean: a.3 / c,
                delta_e_2000_of_means: of_means,
            }
        })
        .collect()
}

/// The comparison of the spectral render with one RGB render.
#[derive(Clone, Debug, Serialize)]
pub struct RgbComparison {
    /// Working space of the RGB render.
    pub working_space: String,
    /// Its EXR file (relative to the output directory).
    pub file: String,
    /// Render time, s.
    pub render_seconds: f64,
    /// CIEDE2000 over the pixels that see a surface.
    pub delta_e_2000: Summary,
    /// Per-material statistics.
    pub materials: Vec<MaterialStats>,
}

/// Everything `report.json` holds.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The scene file.
    pub scene: String,
    /// Image size.
    pub width: usize,
    /// Image size.
    pub height: usize,
    /// Samples per pixel (the same for every render).
    pub spp: u64,
    /// Sampler seed (the same for every render).
    pub seed: u64,
    /// Longest path (Mitsuba counting).
    pub max_depth: u32,
    /// Depth from which Russian roulette may stop paths (Mitsuba counting).
    pub rr_depth: u32,
    /// Sample sequence (`sobol` or `independent`, the `--sampler` names).
    pub sampler: String,
    /// Sampling of emissive triangles (`area` or `solid-angle`, the `--light-sampling` names).
    pub light_sampling: String,
    /// Choice of light (`bvh` or `power`, the `--light-selection` names).
    pub light_selection: String,
    /// Observer of the spectral render.
    pub observer: String,
    /// Light SPD override (`--lights`), if any.
    pub lights_override: Option<String>,
    /// The scene's lights: name and spectrum description.
    pub lights: Vec<String>,
    /// The shared exposure: method, scale per cd/m² and EV100.
    pub exposure: ExposureReport,
    /// The ΔE reference white.
    pub reference_white: ReferenceWhite,
    /// Why that white (one sentence, repeated in every report).
    pub reference_white_note: String,
    /// The spectral render's EXR file.
    pub spectral_file: String,
    /// Spectral render time, s.
    pub spectral_render_seconds: f64,
    /// One entry per working space.
    pub rgb: Vec<RgbComparison>,
}

/// The shared exposure as reported.
#[derive(Clone, Debug, Serialize)]
pub struct ExposureReport {
    /// The method as given (e.g. `auto:log-average`).
    pub method: String,
    /// Resolved scale: scene value per cd/m².
    pub scale_per_cd_m2: f64,
    /// The equivalent EV100.
    pub ev100: f64,
}

/// The sentence stored in `reference_white_note`.
pub const REFERENCE_WHITE_NOTE: &str = "CIELAB white = D65 chromaticity (the display's white and the film's neutral) at the luminance the shared exposure maps to scene value 1.0 (a perfect white diffuser when 18 % grey is exposed to 0.18); not adapted to the scene illuminant, so colour casts that a side-by-side viewer sees are counted.";

impl Report {
    /// The report as Markdown: a summary table per working space and a per-material table.
    #[must_use]
    pub fn to_markdown(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "# unweave compare: `{}`\n", self.scene);
        let _ = writeln!(
            s,
            "{}×{} px, {} spp, seed {}, max depth {}, observer {}; lights: {}{}.\n",
            self.width,
            self.height,
            self.spp,
            self.seed,
            self.max_depth,
            self.observer,
            self.lights.join("; "),
            self.lights_override
                .as_ref()
                .map_or(String::new(), |l| format!(
                    " (SPD overridden by --lights {l})"
                ))
        );
        let _ = writeln!(
            s,
            "Shared exposure `{}`: {:.4e} per cd/m² (EV100 {:.2}). ΔE00 reference white: Y_n = {:.4} cd/m², xy = ({:.4}, {:.4}). {}\n",
            self.exposure.method,
            self.exposure.scale_per_cd_m2,
            self.exposure.ev100,
            self.reference_white.luminance_cd_m2,
            self.reference_white.xy[0],
            self.reference_white.xy[1],
            self.reference_white_note
        );
        let _ = writeln!(
            s,
            "## ΔE2000, spectral vs RGB (pixels that see a surface)\n"
        );
        let _ = writeln!(
            s,
            "| working space | pixels | mean | median | 95th pct | max |"
        );
        let _ = writeln!(s, "| --- | ---: | ---: | ---: | ---: | ---: |");
        for r in &self.rgb {
            let d = &r.delta_e_2000;
            let _ = writeln!(
                s,
                "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} |",
                r.working_space, d.count, d.mean, d.median, d.p95, d.max
            );
        }
        for r in &self.rgb {
            let _ = writeln!(s, "\n## Per material, RGB in {}\n", r.working_space);
            let _ = writeln!(
                s,
                "| material | pixels | spectral Y (cd/m²) | RGB Y (cd/m²) | spectral / RGB | mean ΔE00 | ΔE00 of means |"
            );
            let _ = writeln!(s, "| --- | ---: | ---: | ---: | ---: | ---: | ---: |");
            for m in &r.materials {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} |",
                    m.name,
                    m.pixels,
                    m.luminance_spectral_cd_m2,
                    m.luminance_rgb_cd_m2,
                    m.ratio_spectral_over_rgb,
                    m.delta_e_2000_mean,
                    m.delta_e_2000_of_means
                );
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_matches_hand_computed_quantiles() {
        // 1..=20: mean 10.5, median 10.5, p95 at position 0.95·19 = 18.05 → 19.05, max 20.
        let s = Summary::of((1..=20).map(f64::from));
        assert_eq!(s.count, 20);
        assert!((s.mean - 10.5).abs() < 1e-12);
        assert!((s.median - 10.5).abs() < 1e-12);
        assert!((s.p95 - 19.05).abs() < 1e-12, "{}", s.p95);
        assert_eq!(s.max, 20.0);
    }

    #[test]
    fn identical_images_have_zero_delta_e_and_a_shift_does_not() {
        let white = ReferenceWhite::from_exposure_scale(0.01).unwrap();
        assert!((white.luminance_cd_m2 - 100.0).abs() < 1e-9);
        let img = vec![white.xyz() * 0.5, white.xyz() * 0.2];
        assert!(delta_e_map(&img, &img, &white)
            .unwrap()
            .iter()
            .all(|d| *d == 0.0));
        // Y/Yn 0.2 → 0.5 neutral: L* 51.84 → 76.07; CIEDE2000 of a pure lightness difference is
        // ΔL / S_L with S_L = 1 + 0.015 (L̄−50)² / sqrt(20 + (L̄−50)²) (Sharma et al. eq. 17).
        let l1 = crate::color::lab::lightness(0.2);
        let l2 = crate::color::lab::lightness(0.5);
        let lbar = 0.5 * (l1 + l2);
        let sl = 1.0 + 0.015 * (lbar - 50.0).powi(2) / (20.0 + (lbar - 50.0).powi(2)).sqrt();
        let d = delta_e_map(&img[1..], &img[..1], &white).unwrap()[0];
        assert!((d - (l2 - l1) / sl).abs() < 1e-6, "{d}");
    }

    #[test]
    fn material_stats_group_by_id_and_skip_background() {
        let names = vec!["a".to_string(), "b".to_string()];
        let ids = [0.0, 0.0, 1.0, -1.0];
        let s = [
            DVec3::splat(2.0),
            DVec3::splat(4.0),
            DVec3::splat(1.0),
            DVec3::ONE,
        ];
        let r = [
            DVec3::splat(1.0),
            DVec3::splat(1.0),
            DVec3::splat(1.0),
            DVec3::ONE,
        ];
        let de = [1.0, 3.0, 5.0, 100.0];
        let white = ReferenceWhite::from_exposure_scale(0.1).unwrap();
        let m = material_stats(&ids, &names, &s, &r, &de, &white);
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].pixels, 2);
        assert!((m[0].luminance_spectral_cd_m2 - 3.0).abs() < 1e-12);
        assert!((m[0].ratio_spectral_over_rgb - 3.0).abs() < 1e-12);
        assert!((m[0].delta_e_2000_mean - 2.0).abs() < 1e-12);
        assert_eq!(m[1].name, "b");
        assert!((m[1].delta_e_2000_mean - 5.0).abs() < 1e-12);
        // Same mean XYZ in both renders for material b → no difference of means.
        assert!(m[1].delta_e_2000_of_means.abs() < 1e-9);
        assert!(m[0].delta_e_2000_of_means > 1.0);
    }
}
