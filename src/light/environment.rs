//! The environment as a light: radiance toward the scene, and direction sampling for
//! next-event estimation.
//!
//! A uniform environment is sampled uniformly over the sphere (pdf 1/4π). A latitude-longitude
//! map is importance-sampled texel by texel (Pharr, Jakob & Humphreys, *Physically Based
//! Rendering*, 4th ed., §12.5.2, here with texels of equal extent in φ and θ): a texel is chosen
//! with probability ∝ its mean interpolated luminance × its solid angle
//! Ω_j = (2π/W)(cos θ_j − cos θ_{j+1}) — a row first by its marginal, then a column within it —
//! and a direction uniformly within the texel's solid angle (φ uniform, cos θ uniform). The
//! solid-angle pdf is then constant over a texel and ∝ its mean luminance, with no 1/sin θ
//! singularity at the poles, and it is positive wherever the bilinearly interpolated radiance
//! is (the mean is over the texel's 3×3 neighbourhood), so light sampling alone is unbiased.

use super::distribution::Distribution1d;
use super::sample_uniform_sphere;
use crate::scene::{ColorSpec, Environment, EnvironmentMap};
use crate::spectrum::carrier::{Carrier, ColorContext};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, TAU};
use std::sync::Arc;

/// An environment prepared for rendering with carrier `C`.
#[derive(Clone, Debug)]
pub enum EnvironmentLight<C: Carrier> {
    /// The same radiance from every direction.
    Uniform(C::Color),
    /// A latitude-longitude map and its sampling distribution.
    Map(MapLight<C>),
}

/// A latitude-longitude environment map with its texel distribution.
#[derive(Clone, Debug)]
pub struct MapLight<C: Carrier> {
    map: Arc<EnvironmentMap>,
    /// Rows (top first), weighted by Σᵢ mean luminance × Ω.
    rows: Distribution1d,
    /// Columns of each row, weighted by mean luminance.
    columns: Vec<Distribution1d>,
    /// The map's mean radiance over the sphere, for guiding wavelength sampling.
    mean: C::Color,
}

impl<C: Carrier> EnvironmentLight<C> {
    /// Prepares `env`; `None` when it emits nothing.
    #[must_use]
    pub fn new(env: &Environment, ctx: &ColorContext) -> Option<Self> {
        match env {
            Environment::Uniform(color) => (ColorContext::rec709_luminance(color.rgb) > 0.0)
                .then(|| Self::Uniform(C::emission(ctx, color))),
            Environment::Map(map) => {
                let columns: Vec<Distribution1d> = (0..map.height)
                    .map(|j| {
                        Distribution1d::new((0..map.width).map(|i| map.texel_mean_luminance(i, j)))
                    })
                    .collect();
                let rows = Distribution1d::new(columns.iter().enumerate().map(|(j, c)| {
                    let (cos_top, cos_bottom) = map.row_cos_theta(j);
                    (c.total() * f64::from(cos_top - cos_bottom)) as f32
                }));
                if rows.total() <= 0.0 {
                    return None;
                }
                let mean = C::emission(ctx, &ColorSpec::rgb(map.mean_rec709()));
                Some(Self::Map(MapLight {
                    map: Arc::clone(map),
                    rows,
                    columns,
                    mean,
                }))
            }
        }
    }

    /// Radiance arriving from direction `dir` (world, unit length).
    #[inline]
    #[must_use]
    pub fn radiance(
        &self,
        ctx: &ColorContext,
        dir: Vec3,
        wl: &SampledWavelengths,
    ) -> SampledSpectrum {
        match self {
            Self::Uniform(color) => C::eval(color, wl),
            Self::Map(m) => m.radiance(ctx, dir, wl),
        }
    }

    /// Solid-angle pdf with which [`Self::sample`] produces `dir`.
    #[inline]
    #[must_use]
    pub fn pdf(&self, dir: Vec3) -> f32 {
        match self {
            Self::Uniform(_) => 0.25 * FRAC_1_PI,
            Self::Map(m) => m.pdf(dir),
        }
    }

    /// A direction toward the environment for u ∈ [0, 1)², with its solid-angle pdf.
    #[inline]
    #[must_use]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        match self {
            Self::Uniform(_) => Some((sample_uniform_sphere(u), 0.25 * FRAC_1_PI)),
            Self::Map(m) => m.sample(u),
        }
    }

    /// A representative colour of the environment's light (its mean radiance), for guiding
    /// hero-wavelength sampling.
    #[must_use]
    pub fn representative(&self) -> &C::Color {
        match self {
            Self::Uniform(color) => color,
            Self::Map(m) => &m.mean,
        }
    }
}

impl<C: Carrier> MapLight<C> {
    /// Solid angle of a texel in row `j`, sr.
    fn texel_solid_angle(&self, j: usize) -> f32 {
        let (cos_top, cos_bottom) = self.map.row_cos_theta(j);
        TAU / self.map.width as f32 * (cos_top - cos_bottom)
    }

    // The map's lookups and sampling stay out of line: inlined into the path loop they slowed
    // scenes without a map by 12 % (Cornell box, through how the loop was compiled).
    #[inline(never)]
    fn radiance(&self, ctx: &ColorContext, dir: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        C::emission_texel(ctx, self.map.radiance_rec709(dir), wl)
    }

    #[inline(never)]
    fn pdf(&self, dir: Vec3) -> f32 {
        let uv = self.map.uv_of(dir);
        let i = ((uv.x * self.map.width as f32) as usize).min(self.map.width - 1);
        let j = ((uv.y * self.map.height as f32) as usize).min(self.map.height - 1);
        let omega = self.texel_solid_angle(j);
        if omega <= 0.0 {
            return 0.0;
        }
        self.rows.pmf(j) * self.columns[j].pmf(i) / omega
    }

    #[inline(never)]
    fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        let (j, p_row, u_theta) = self.rows.sample(u.y);
        let (i, p_column, u_phi) = self.columns[j].sample(u.x);
        let omega = self.texel_solid_angle(j);
        let pdf = p_row * p_column / omega;
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        let (cos_top, cos_bottom) = self.map.row_cos_theta(j);
        let phi = TAU * (i as f32 + u_phi) / self.map.width as f32;
        let cos_theta = cos_top + (cos_bottom - cos_top) * u_theta;
        Some((self.map.direction_of(phi, cos_theta), pdf))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::{Observer, RgbSpace};
    use crate::spectrum::carrier::Rgb;
    use std::path::PathBuf;

    fn map_light(
        width: usize,
        height: usize,
        rotation_y_deg: f32,
        f: impl Fn(usize, usize) -> f32,
    ) -> EnvironmentLight<Rgb> {
        let map = EnvironmentMap {
            source: PathBuf::from("test.exr"),
            width,
            height,
            texels_rec709: (0..width * height)
                .map(|k| Vec3::splat(f(k % width, k / width)))
                .collect(),
            rotation_y_deg,
            clipped_texels: 0,
        };
        let ctx = ColorContext::new(RgbSpace::srgb(), Observer::cie1931_2());
        EnvironmentLight::new(&Environment::Map(Arc::new(map)), &ctx).expect("emits")
    }

    /// A sun-and-sky-like map: a bright spot, a gradient, one black quadrant.
    fn skyish(i: usize, j: usize) -> f32 {
        let spot = if (i, j) == (5, 3) { 200.0 } else { 0.0 };
        let black = i >= 12 && j >= 5;
        if black {
            0.0
        } else {
            spot + 1.0 + j as f32 * 0.5
        }
    }

    #[test]
    fn map_pdf_integrates_to_one_and_matches_sampling() {
        let light = map_light(16, 8, 25.0, skyish);
        // ∫ pdf dω = 1 over a fine uniform-sphere quadrature (stratified, 4π/N per point).
        let n = 600;
        let mut integral = 0.0f64;
        for a in 0..n {
            for b in 0..n {
                let d = sample_uniform_sphere(Vec2::new(
                    (a as f32 + 0.5) / n as f32,
                    (b as f32 + 0.5) / n as f32,
                ));
                integral += f64::from(light.pdf(d));
            }
        }
        integral *= 4.0 * std::f64::consts::PI / f64::from(n * n);
        assert!((integral - 1.0).abs() < 2e-3, "∫ pdf = {integral}");
        // Every sampled direction reports the pdf that pdf() gives it.
        for k in 0..4000 {
            let u = Vec2::new(((k * 37) % 4000) as f32 / 4000.0, (k as f32 + 0.5) / 4000.0);
            let (d, pdf) = light.sample(u).expect("sample");
            assert!((d.length() - 1.0).abs() < 1e-4);
            let back = light.pdf(d);
            assert!((back - pdf).abs() <= 1e-3 * pdf, "{pdf} vs {back}");
        }
    }

    #[test]
    fn map_sampling_histogram_follows_the_pdf() {
        // Chi-square-style check: the share of samples landing in each of 12 × 6 cells of the
        // sphere equals the integral of pdf() over the cell (computed by quadrature).
        let light = map_light(16, 8, 0.0, skyish);
        let (cells_u, cells_v) = (12usize, 6usize);
        let cell = |d: Vec3| {
            let mut u = d.x.atan2(-d.z) / TAU;
            if u < 0.0 {
                u += 1.0;
            }
            let v = d.y.clamp(-1.0, 1.0).acos() * FRAC_1_PI;
            let cu = ((u * cells_u as f32) as usize).min(cells_u - 1);
            let cv = ((v * cells_v as f32) as usize).min(cells_v - 1);
            cv * cells_u + cu
        };
        let mut expected = vec![0.0f64; cells_u * cells_v];
        let n = 800;
        for a in 0..n {
            for b in 0..n {
                let d = sample_uniform_sphere(Vec2::new(
                    (a as f32 + 0.5) / n as f32,
                    (b as f32 + 0.5) / n as f32,
                ));
                expected[cell(d)] +=
                    f64::from(light.pdf(d)) * 4.0 * std::f64::consts::PI / f64::from(n * n);
            }
        }
        let samples = 200_000usize;
        let mut observed = vec![0usize; cells_u * cells_v];
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        for _ in 0..samples {
            let (d, _) = light.sample(Vec2::new(next(), next())).expect("sample");
            observed[cell(d)] += 1;
        }
        let mut chi2 = 0.0;
        let mut dof = 0;
        for (o, e) in observed.iter().zip(&expected) {
            let e = e * samples as f64;
            if e > 5.0 {
                chi2 += (*o as f64 - e).powi(2) / e;
                dof += 1;
            } else {
                assert!(
                    (*o as f64) < 5.0 * e.max(1.0),
                    "cell with tiny pdf got {o} samples"
                );
            }
        }
        // 99.9th percentile of χ² with ≈ 60 degrees of freedom is ≈ 99.6.
        assert!(dof > 40, "{dof}");
        assert!(chi2 < 1.66 * dof as f64, "χ² = {chi2} over {dof} cells");
    }

    #[test]
    fn black_texels_far_from_light_are_never_sampled() {
        // The black quadrant's interior (two texels from any emitting texel) has pdf 0.
        let light = map_light(16, 8, 0.0, skyish);
        let EnvironmentLight::Map(m) = &light else {
            unreachable!()
        };
        let d = m
            .map
            .direction_of(TAU * 14.5 / 16.0, (std::f32::consts::PI * 7.5 / 8.0).cos());
        assert_eq!(light.pdf(d), 0.0);
        // …while its edge texel next to light has a positive pdf (bilinear leak is covered).
        let edge = m
            .map
            .direction_of(TAU * 12.5 / 16.0, (std::f32::consts::PI * 5.5 / 8.0).cos());
        assert!(light.pdf(edge) > 0.0);
    }
}
