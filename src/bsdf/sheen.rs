//! The sheen layer of `KHR_materials_sheen` (Khronos glTF extension, ratified;
//! `extensions/2.0/Khronos/KHR_materials_sheen/README.md`, "Implementation").
//!
//! The sheen BRDF is the "Charlie" microfiber distribution of Estevez & Kulla 2017 ("Production
//! Friendly Microfacet Sheen BRDF", SIGGRAPH 2017 course notes) with the visibility term the
//! extension gives (the same paper's fit of Λ), Fresnel omitted (F = 1), and α = sheenRoughness²:
//!
//! ```text
//! D(h)      = (2 + 1/α) · sin(θh)^(1/α) / (2π)
//! l(x)      = a / (1 + b x^c) + d x + e,   (a…e) = mix(published coefficients, (1 − α)²)
//! Λ(cos θ)  = exp(l(cos θ))                  if cos θ < 0.5
//!           = exp(2 l(0.5) − l(1 − cos θ))    otherwise
//! V         = 1 / ((1 + Λ(n·v) + Λ(n·l)) · 4 (n·v)(n·l))
//! sheen_brdf = sheenColor · D · V
//! ```
//!
//! The layer goes over the metallic-roughness material with the extension's simplified
//! albedo scaling, `f = sheen_brdf + f_base · (1 − max(sheenColor) · E(n·v))`, where E is the
//! directional albedo `∫ D V (n·l) dωl` of the lobe with sheenColor = 1. E is tabulated once, on
//! first use ([`directional_albedo`]), by numerical integration of this file's own lobe on a
//! 32 × 32 grid of (cos θo, sheen roughness), and interpolated bilinearly.
//!
//! Deviations, each deliberate:
//! - The cosines in the visibility term are clamped to ≥ [`MIN_VISIBILITY_COS`]: the fitted Λ
//!   stays finite at grazing, so V would diverge there.
//! - The sheen roughness is clamped to ≥ [`MIN_SHEEN_ROUGHNESS`]: at 0, 1/α is infinite and the
//!   fibres would be a Dirac distribution at grazing angles.
//! - `max(sheenColor)` is over the four lanes: in RGB mode the R, G, B channels (the extension's
//!   `max3`), in spectral mode the four wavelengths (the same whenever sheenColor is grey).
//!
//! Sampling is uniform over the hemisphere (pdf 1/(2π)), which covers the lobe's grazing peak.

use crate::spectrum::SampledSpectrum;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use std::num::NonZeroU32;
use std::sync::OnceLock;

/// Smallest sheen roughness used (α ≥ 0.0049, exponent 1/α ≤ 204).
pub const MIN_SHEEN_ROUGHNESS: f32 = 0.07;

/// Smallest cosine the visibility term sees. The fitted Λ grows more slowly than 1/cos θ
/// (exp(l(0)) ≈ 3·10⁷ is finite), so `cos θo · Λ(θo)` → 0 at grazing and, unclamped,
/// `f · cos θi` diverges for cos θo below ~10⁻⁸ (weights of 10⁹ seen with shading normals).
/// Clamped, `4 cos θo (1 + Λ)` ≥ about 3 at α = 1; E changes only within 0.006° of grazing.
pub const MIN_VISIBILITY_COS: f32 = 1e-4;

/// Solid-angle density of [`Sheen::sample`], 1/(2π).
pub const UNIFORM_HEMISPHERE_PDF: f32 = 0.5 / PI;

/// A sheen layer: colour per lane and perceptual roughness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sheen {
    /// `sheenColorFactor × sheenColorTexture.rgb`, per lane, in [0, 1].
    color: SampledSpectrum,
    /// The `f32` bits of `sheenRoughnessFactor × sheenRoughnessTexture.a`, in
    /// [`MIN_SHEEN_ROUGHNESS`], 1] and so never 0: the zero niche keeps `Option<Sheen>` (part
    /// of every `Bsdf` value the path loop copies) at the size of `Sheen`, 32 bytes, not 48.
    roughness_bits: NonZeroU32,
}

impl Sheen {
    /// A sheen of colour `color` (clamped to [0, 1]) and perceptual roughness `roughness`
    /// (clamped to [`MIN_SHEEN_ROUGHNESS`], 1]; α = roughness²).
    #[must_use]
    pub fn new(color: SampledSpectrum, roughness: f32) -> Self {
        // NaN clamps to NaN; treat it as the smoothest sheen.
        let r = if roughness.is_nan() {
            MIN_SHEEN_ROUGHNESS
        } else {
            roughness.clamp(MIN_SHEEN_ROUGHNESS, 1.0)
        };
        Self {
            color: color.clamp(0.0, 1.0),
            roughness_bits: NonZeroU32::new(r.to_bits()).expect("roughness ≥ MIN > 0"),
        }
    }

    /// The perceptual sheen roughness, in [`MIN_SHEEN_ROUGHNESS`], 1].
    #[inline]
    #[must_use]
    pub fn roughness(&self) -> f32 {
        f32::from_bits(self.roughness_bits.get())
    }

    /// True when the layer does something (some lane of the colour above 0).
    #[inline]
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.color.max_element() > 0.0
    }

    /// `max(sheenColor) · E(cos θ)`: the fraction of energy the layer takes from the base at
    /// cos θ (and its own albedo estimate). Out of line, like [`Self::layer`], [`Self::sample`]
    /// and the sheen paths of `metal_rough.rs`: with them inlined, the metallic-roughness
    /// material without a sheen rendered 5 % slower (lost inlining in its hot functions).
    #[inline(never)]
    #[must_use]
    pub fn weight(&self, cos_theta: f32) -> f32 {
        self.color.max_element() * directional_albedo(cos_theta, self.roughness())
    }

    /// The base's albedo scaling `1 − max(sheenColor) · E(cos θ)`.
    #[inline]
    #[must_use]
    pub fn albedo_scaling(&self, cos_theta: f32) -> f32 {
        (1.0 - self.weight(cos_theta)).max(0.0)
    }

    /// The layered material's `f · |cos θi|` from the base's, `base`: `sheen_brdf · cos θi +
    /// base · (1 − max(sheenColor) E(ωo))` for ωo above the surface; for ωo below (inside a
    /// transmissive material) light leaving through the sheen is scaled by the albedo scaling
    /// at ωi.
    #[inline(never)]
    #[must_use]
    pub fn layer(&self, base: SampledSpectrum, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if wo.z > 0.0 {
            let mut f = base * self.albedo_scaling(wo.z);
            if wi.z > 0.0 {
                f += self.eval(wo, wi);
            }
            f
        } else if wi.z > 0.0 {
            base * self.albedo_scaling(wi.z)
        } else {
            base
        }
    }

    /// `sheen_brdf · cos θi` per lane (0 unless both directions are above the surface).
    #[inline]
    #[must_use]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        let r = self.roughness();
        self.color * lobe(wo, wi, r * r)
    }

    /// A direction uniform over the upper hemisphere.
    #[inline(never)]
    #[must_use]
    pub fn sample(u: Vec2) -> Vec3 {
        let z = u.x;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * PI * u.y;
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

/// The Charlie distribution D(cos θh) for α.
#[inline]
#[must_use]
pub fn distribution(cos_theta_h: f32, alpha: f32) -> f32 {
    let inv_r = 1.0 / alpha;
    let sin2 = (1.0 - cos_theta_h * cos_theta_h).max(0.0);
    (2.0 + inv_r) * sin2.powf(0.5 * inv_r) / (2.0 * PI)
}

/// The fitted exponent l(x) of the Charlie Λ (the extension's coefficients, mixed by (1 − α)²).
#[inline]
fn l(x: f32, alpha: f32) -> f32 {
    let t = (1.0 - alpha) * (1.0 - alpha);
    let mix = |a: f32, b: f32| a + (b - a) * t;
    let a = mix(21.5473, 25.3245);
    let b = mix(3.82987, 3.32435);
    let c = mix(0.19823, 0.16801);
    let d = mix(-1.97760, -1.27393);
    let e = mix(-4.32054, -4.85967);
    a / (1.0 + b * x.powf(c)) + d * x + e
}

/// Λ(cos θ) of the Charlie visibility.
#[inline]
#[must_use]
pub fn lambda(cos_theta: f32, alpha: f32) -> f32 {
    // A direction rounded to |cos θ| > 1 would take a fractional power of a negative number.
    let c = cos_theta.abs().min(1.0);
    if c < 0.5 {
        l(c, alpha).exp()
    } else {
        (2.0 * l(0.5, alpha) - l(1.0 - c, alpha)).exp()
    }
}

/// `D · V · cos θi` for sheenColor = 1: D / (4 cos θo (1 + Λ(ωo) + Λ(ωi))), with the cosines
/// of the visibility clamped to ≥ [`MIN_VISIBILITY_COS`].
#[inline]
fn lobe(wo: Vec3, wi: Vec3, alpha: f32) -> f32 {
    if wo.z <= 0.0 || wi.z <= 0.0 {
        return 0.0;
    }
    let Some(h) = (wo + wi).try_normalize() else {
        return 0.0;
    };
    let (mu_o, mu_i) = (wo.z.max(MIN_VISIBILITY_COS), wi.z.max(MIN_VISIBILITY_COS));
    distribution(h.z, alpha) / (4.0 * mu_o * (1.0 + lambda(mu_o, alpha) + lambda(mu_i, alpha)))
}

/// Table resolution in cos θo and in roughness.
const N_TABLE: usize = 32;

/// E at cos θo = (i + 1)/N (up to normal incidence; below 1/N, within 1.8° of grazing, the
/// first column is used) and roughness MIN + (1 − MIN) j/(N − 1), row-major in j.
fn albedo_table() -> &'static [f32; N_TABLE * N_TABLE] {
    static TABLE: OnceLock<Box<[f32; N_TABLE * N_TABLE]>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = Box::new([0.0; N_TABLE * N_TABLE]);
        for j in 0..N_TABLE {
            let r = table_roughness(j);
            for i in 0..N_TABLE {
                t[j * N_TABLE + i] = integrate_albedo((i + 1) as f32 / N_TABLE as f32, r);
            }
        }
        t
    })
}

fn table_roughness(j: usize) -> f32 {
    MIN_SHEEN_ROUGHNESS + (1.0 - MIN_SHEEN_ROUGHNESS) * j as f32 / (N_TABLE - 1) as f32
}

/// `E(μo) = ∫ D V cos θi dωi` by the midpoint rule in (u, φ) with cos θi = u² (which crowds the
/// points toward the horizon, where the lobe peaks), φ over [0, π] and doubled by the lobe's
/// mirror symmetry about the plane of ωo.
fn integrate_albedo(mu_o: f32, roughness: f32) -> f32 {
    const N_U: usize = 64;
    const N_PHI: usize = 48;
    let alpha = roughness * roughness;
    let wo = Vec3::new((1.0 - mu_o * mu_o).max(0.0).sqrt(), 0.0, mu_o);
    let mut sum = 0.0f64;
    for a in 0..N_U {
        let u = (a as f32 + 0.5) / N_U as f32;
        let z = u * u;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let mut ring = 0.0f64;
        for b in 0..N_PHI {
            let phi = PI * (b as f32 + 0.5) / N_PHI as f32;
            let wi = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            ring += f64::from(lobe(wo, wi, alpha));
        }
        // dωi = dz dφ = 2u du dφ; φ over [0, π], doubled.
        sum += ring * f64::from(2.0 * u);
    }
    (sum * 2.0 * f64::from(PI) / (N_PHI * N_U) as f64) as f32
}

/// The sheen lobe's directional albedo E(cos θ) at perceptual `roughness` (from the table,
/// bilinear; cos θ and roughness clamped to the table's range).
#[inline]
#[must_use]
pub fn directional_albedo(cos_theta: f32, roughness: f32) -> f32 {
    let t = albedo_table();
    let x = (cos_theta.abs() * N_TABLE as f32 - 1.0).clamp(0.0, (N_TABLE - 1) as f32);
    let y = ((roughness - MIN_SHEEN_ROUGHNESS) / (1.0 - MIN_SHEEN_ROUGHNESS)
        * (N_TABLE - 1) as f32)
        .clamp(0.0, (N_TABLE - 1) as f32);
    let (i0, j0) = (x as usize, y as usize);
    let (i1, j1) = ((i0 + 1).min(N_TABLE - 1), (j0 + 1).min(N_TABLE - 1));
    let (fx, fy) = (x - i0 as f32, y - j0 as f32);
    let row = |j: usize| t[j * N_TABLE + i0] * (1.0 - fx) + t[j * N_TABLE + i1] * fx;
    row(j0) * (1.0 - fy) + row(j1) * fy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_optional_sheen_needs_no_tag() {
        assert_eq!(
            std::mem::size_of::<Option<Sheen>>(),
            std::mem::size_of::<Sheen>()
        );
        let s = Sheen::new(SampledSpectrum::ONE, 0.0);
        assert_eq!(s.roughness(), MIN_SHEEN_ROUGHNESS);
        assert_eq!(Sheen::new(SampledSpectrum::ONE, 0.4).roughness(), 0.4);
        assert_eq!(
            Sheen::new(SampledSpectrum::ONE, f32::NAN).roughness(),
            MIN_SHEEN_ROUGHNESS
        );
    }

    #[test]
    fn distribution_is_normalised_over_projected_half_vectors() {
        // ∫ D(h) cos θh dωh = 1 for a microfacet distribution (Estevez & Kulla 2017, §2):
        // 2π ∫₀¹ D(c) c dc, analytically (2 + 1/α)/(2π) · 2π · 1/(2 + 1/α) = 1.
        for alpha in [0.0049f32, 0.1, 0.5, 1.0] {
            let n = 200_000;
            let s: f64 = (0..n)
                .map(|k| {
                    let c = (k as f32 + 0.5) / n as f32;
                    f64::from(distribution(c, alpha) * c)
                })
                .sum();
            let integral = s * 2.0 * std::f64::consts::PI / f64::from(n);
            assert!((integral - 1.0).abs() < 2e-3, "α {alpha}: {integral}");
        }
    }

    #[test]
    fn lambda_is_continuous_at_one_half_and_matches_the_fit() {
        // The two branches meet at cos θ = 0.5 by construction: exp(2 l(0.5) − l(0.5)).
        for alpha in [0.01f32, 0.3, 1.0] {
            let (a, b) = (lambda(0.4999, alpha), lambda(0.5001, alpha));
            assert!((a - b).abs() < 1e-2 * a, "α {alpha}: {a} vs {b}");
        }
        // α = 1: (1 − α)² = 0, the first coefficient set; l(0.25) by hand:
        // 21.5473/(1 + 3.82987 · 0.25^0.19823) − 1.97760 · 0.25 − 4.32054.
        let x: f64 = 0.25;
        let l_hand = 21.5473 / (1.0 + 3.82987 * x.powf(0.19823)) - 1.97760 * x - 4.32054;
        assert!((f64::from(lambda(0.25, 1.0)) - l_hand.exp()).abs() < 1e-4 * l_hand.exp());
    }

    #[test]
    fn grazing_views_stay_bounded() {
        // Unclamped, cos θo = 1e-14 gave f · cos θi ≈ 1e5 (μo Λ(μo) → 0 with the fitted Λ).
        let s = Sheen::new(SampledSpectrum::ONE, 1.0);
        let wi = Vec3::new(-0.6, 0.0, 0.8);
        for mu in [1e-4f32, 1e-8, 1e-14, 1e-30] {
            let wo = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            let f = s.eval(wo, wi).max_element();
            assert!(f.is_finite() && f < 1.0, "cos θo {mu}: {f}");
        }
        // A sampled direction rounded just past the normal (|ωi| = 1 + 1e-7) gave NaN.
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let f = s
            .eval(wo, Vec3::new(-3e-4, 2e-4, 1.000_000_1))
            .max_element();
        assert!(f.is_finite() && f > 0.0, "{f}");
    }

    #[test]
    fn table_matches_a_finer_integration() {
        // The 64 × 48 rule of the table against 1024 × 1024 points of plain midpoint in
        // (cos θi, φ) over the full azimuth, at off-grid points.
        for (mu, r) in [
            (0.13f32, 0.3f32),
            (0.5, 0.07),
            (0.77, 0.62),
            (0.97, 1.0),
            (1.0, 0.5),
        ] {
            let alpha = r * r;
            let wo = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            let n = 1024;
            let mut s = 0.0f64;
            for a in 0..n {
                let z = (a as f32 + 0.5) / n as f32;
                let rr = (1.0 - z * z).sqrt();
                for b in 0..n {
                    let phi = 2.0 * PI * (b as f32 + 0.5) / n as f32;
                    s += f64::from(lobe(
                        wo,
                        Vec3::new(rr * phi.cos(), rr * phi.sin(), z),
                        alpha,
                    ));
                }
            }
            let fine = s * 2.0 * std::f64::consts::PI / (n * n) as f64;
            let table = f64::from(directional_albedo(mu, r));
            assert!(
                (table - fine).abs() < 0.01 * fine + 2e-3,
                "μo {mu}, roughness {r}: table {table}, fine {fine}"
            );
        }
    }
}
