//! The radiance carriers of the two render modes, behind one trait.
//!
//! The integrator, lights and film are generic over [`Carrier`] and monomorphised twice (as
//! Mitsuba 3 does with its variants). Both carriers use the 4-wide [`SampledSpectrum`] as their
//! arithmetic type, so BSDFs are shared untouched; what differs is only how a colour becomes a
//! carrier value and how a carrier value reaches the film:
//!
//! | | [`Spectral`] | [`Rgb`] |
//! | --- | --- | --- |
//! | lanes | radiance at 4 hero wavelengths (nm) | working-space R, G, B, 0 |
//! | RGB reflectance | Jakob–Hanika sigmoid uplift (sRGB table) | Rec.709 → working matrix |
//! | RGB emission | uplift × the sRGB table's D65 | Rec.709 → working matrix |
//! | measured spectrum | evaluated at the 4 wavelengths | projected once: reflectance under the working white, emission by its XYZ |
//! | film | CIE XYZ: Σ x̄ȳz̄(λᵢ) Lᵢ / pdfᵢ / 4 | working RGB as is |
//!
//! Units: carrier radiance is *luminance-normalised*: spectral radiance in
//! W·sr⁻¹·m⁻²·nm⁻¹ times K_m = 683 lm/W, so that ∫ ȳ(λ) L(λ) dλ is luminance in cd/m² without a
//! constant in the hot loop; in RGB mode the working-space luminance of the RGB is cd/m².

use super::uplift::{UpliftTable, UpliftedRgb};
use super::{
    SampledSpectrum, SampledWavelengths, Spectrum, WavelengthPdf, LAMBDA_MAX_NM, LAMBDA_MIN_NM,
};
use crate::color::adaptation::{adaptation_matrix, ChromaticAdaptation};
use crate::color::space::conversion_matrix;
use crate::color::{Observer, RgbSpace};
use crate::scene::ColorSpec;
use glam::{Mat3, Vec3, Vec4};

/// Render mode, as named on the command line and in EXR headers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderMode {
    /// Hero-wavelength spectral rendering.
    Spectral,
    /// Three channels in the working space.
    Rgb,
}

impl RenderMode {
    /// `"spectral"` or `"rgb"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Spectral => "spectral",
            Self::Rgb => "rgb",
        }
    }
}

/// Everything the carriers need to convert colours, resolved once per render.
#[derive(Clone, Debug)]
pub struct ColorContext {
    /// The working space of the film and EXR (and of RGB-mode arithmetic).
    pub working: &'static RgbSpace,
    /// The observer whose CMFs project spectral radiance to XYZ.
    pub observer: &'static Observer,
    /// Uplift table for glTF colours (linear Rec.709).
    pub uplift: &'static UpliftTable,
    /// Linear Rec.709 → working RGB (Bradford-adapted when the whites differ).
    pub rec709_to_working: Mat3,
    /// Film XYZ → working RGB (D65 → working white, Bradford, then the space's matrix).
    pub xyz_to_working: Mat3,
    /// Working RGB → XYZ as seen by the film (inverse of `xyz_to_working`).
    pub working_to_xyz: Mat3,
    /// The working space's white SPD, relative, for projecting reflectances in RGB mode.
    white_spd: WhiteSpd,
    /// ∫ ȳ dλ of the observer, nm.
    y_integral: f32,
    /// The wavelength each RGB-mode lane stands for where a scattering law needs one (thin-film
    /// interference): the dominant wavelengths of the working space's R, G, B primaries against
    /// its white under `observer` (CIE 015:2018 §9.1), nm; the fourth lane 550 nm.
    pub rgb_lane_nm: Vec4,
}

#[derive(Clone, Debug)]
enum WhiteSpd {
    Table(&'static UpliftTable),
    D65,
}

/// Dominant wavelengths of `space`'s primaries (see [`ColorContext::rgb_lane_nm`]); a primary
/// whose dominant wavelength does not exist (a purple) keeps the sRGB primary's.
fn primary_wavelengths_nm(space: &RgbSpace, observer: &Observer) -> Vec4 {
    const SRGB_NM: [f32; 3] = [611.3, 549.1, 464.3];
    let lane = |i: usize| {
        crate::color::dominant::dominant_wavelength(observer, space.primaries_xy[i], space.white_xy)
            .ok()
            .filter(|d| !d.is_purple)
            .map_or(SRGB_NM[i], |d| d.wavelength_nm as f32)
    };
    Vec4::new(lane(0), lane(1), lane(2), 550.0)
}

impl ColorContext {
    /// The context for a working space and observer.
    #[must_use]
    pub fn new(working: &'static RgbSpace, observer: &'static Observer) -> Self {
        let srgb = RgbSpace::srgb();
        let uplift = UpliftTable::for_space("srgb").expect("the sRGB uplift table is embedded");
        let rec709_to_working =
            conversion_matrix(srgb, working, Some(ChromaticAdaptation::Bradford)).as_mat3();
        let adapt = if working.white_xy == srgb.white_xy {
            glam::DMat3::IDENTITY
        } else {
            adaptation_matrix(
                ChromaticAdaptation::Bradford,
                srgb.white_xyz(),
                working.white_xyz(),
            )
        };
        let xyz_to_working = (working.xyz_to_rgb * adapt).as_mat3();
        let white_spd = match UpliftTable::for_space(&working.name) {
            Some(t) => WhiteSpd::Table(t),
            None => WhiteSpd::D65,
        };
        Self {
            working,
            observer,
            uplift,
            rec709_to_working,
            xyz_to_working,
            working_to_xyz: xyz_to_working.inverse(),
            white_spd,
            y_integral: observer.y_integral() as f32,
            rgb_lane_nm: primary_wavelengths_nm(working, observer),
        }
    }

    fn white(&self, lambda_nm: f32) -> f32 {
        match &self.white_spd {
            WhiteSpd::Table(t) => t.illuminant(lambda_nm),
            WhiteSpd::D65 => {
                static D65: std::sync::OnceLock<Spectrum> = std::sync::OnceLock::new();
                D65.get_or_init(|| super::builtin::lookup("D65").ok().flatten().expect("D65"))
                    .eval(lambda_nm)
            }
        }
    }

    /// ∫ f(λ) (x̄, ȳ, z̄)(λ) dλ over 360–830 nm, by Simpson's rule between consecutive
    /// breakpoints — every integer nm (where the CMF tables, linearly interpolated, have their
    /// knots) and `knots_nm`. Exact when f is a product of up to two functions linear between
    /// those breakpoints (a tabulated spectrum, times a tabulated white), which is how the
    /// renderer evaluates them at sampled wavelengths; a sum over whole nm would misjudge
    /// lines narrower than a nanometre or with knots between whole nm.
    fn integrate_xyz(&self, f: impl Fn(f32) -> f32, knots_nm: &[f32]) -> Vec3 {
        let n = (LAMBDA_MAX_NM - LAMBDA_MIN_NM) as usize;
        let mut breaks: Vec<f32> = (0..=n).map(|i| LAMBDA_MIN_NM + i as f32).collect();
        breaks.extend(
            knots_nm
                .iter()
                .copied()
                .filter(|l| *l > LAMBDA_MIN_NM && *l < LAMBDA_MAX_NM),
        );
        breaks.sort_by(f32::total_cmp);
        breaks.dedup();
        let g = |l: f32| (self.observer.xyz_bar_f32(l) * f(l)).as_dvec3();
        let mut sum = glam::DVec3::ZERO;
        for w in breaks.windows(2) {
            let (a, b) = (w[0], w[1]);
            sum += (g(a) + 4.0 * g(0.5 * (a + b)) + g(b)) * f64::from(b - a) / 6.0;
        }
        sum.as_vec3()
    }

    /// Luminance (Y) of a linear Rec.709 RGB.
    #[must_use]
    pub fn rec709_luminance(rgb: Vec3) -> f32 {
        rgb.dot(Vec3::new(0.212_639, 0.715_169, 0.072_192))
    }

    /// Working RGB of a reflectance spectrum seen under the working white (white → 1, 1, 1).
    #[must_use]
    pub fn project_reflectance(&self, s: &Spectrum) -> Vec3 {
        let knots = s.knots_nm();
        let xyz = self.integrate_xyz(|l| s.eval(l) * self.white(l), &knots);
        let white = self.integrate_xyz(|l| self.white(l), &[]);
        self.working.xyz_to_rgb_f32() * (xyz / white.y)
    }

    /// Working RGB of an emission spectrum scaled so that its luminance is `luminance_cd_m2`.
    #[must_use]
    pub fn project_emission(&self, s: &Spectrum, luminance_cd_m2: f32) -> Vec3 {
        let xyz = self.integrate_xyz(|l| s.eval(l), &s.knots_nm());
        if xyz.y <= 0.0 {
            return Vec3::ZERO;
        }
        self.xyz_to_working * (xyz * (luminance_cd_m2 / xyz.y))
    }

    /// An emission's working RGB brought into the working gamut at its own luminance: a colour
    /// with a negative channel (a laser line outside the gamut) is mixed with the grey of equal
    /// luminance just enough to make that channel 0, so it keeps its luminance and its dominant
    /// wavelength as seen from the white, and lands on the gamut's boundary. (Clipping the channel
    /// instead would add luminance: +19 % for a 532 nm line in linear sRGB, +57 % at 465 nm.)
    #[must_use]
    pub fn emission_into_gamut(&self, rgb: Vec3) -> Vec3 {
        let y = self.working_to_xyz.row(1).dot(rgb);
        if rgb.min_element() >= 0.0 {
            return rgb;
        }
        if y <= 0.0 {
            return Vec3::ZERO;
        }
        // rgb + s (y·1 − rgb) has channel c at 0 for s = −c / (y − c); the largest such s.
        let s = rgb
            .to_array()
            .into_iter()
            .filter(|c| *c < 0.0)
            .map(|c| -c / (y - c))
            .fold(0.0, f32::max);
        (rgb + s * (Vec3::splat(y) - rgb)).max(Vec3::ZERO)
    }

    /// `s` scaled so that ∫ ȳ s dλ = `luminance` (luminance-normalised carrier units).
    #[must_use]
    pub fn normalise_emission(&self, s: &Spectrum, luminance: f32) -> Spectrum {
        match self.luminance_scale(|l| s.eval(l), &s.knots_nm(), luminance) {
            Some(k) => s.clone().scaled(k),
            None => Spectrum::Constant(0.0),
        }
    }

    /// The factor k with ∫ ȳ k f dλ = `luminance`; `None` when f has no luminance.
    fn luminance_scale(
        &self,
        f: impl Fn(f32) -> f32,
        knots_nm: &[f32],
        luminance: f32,
    ) -> Option<f32> {
        let y = self.integrate_xyz(f, knots_nm).y;
        (y > 0.0).then(|| luminance / y)
    }
}

/// A colour prepared for spectral evaluation.
#[derive(Clone, Debug)]
pub enum SpectralColor {
    /// A measured or analytic curve.
    Curve(Spectrum),
    /// An uplifted RGB times a factor.
    Uplifted(UpliftedRgb, f32),
}

/// The radiance carrier of a render mode. See the module docs.
pub trait Carrier: Send + Sync + 'static {
    /// The mode this carrier implements.
    const MODE: RenderMode;
    /// A colour prepared for evaluation at sampled wavelengths.
    type Color: Clone + Send + Sync + std::fmt::Debug;

    /// The wavelengths of one path from a uniform sample u ∈ [0, 1), drawn from `pdf`.
    fn sample_wavelengths(pdf: &WavelengthPdf, u: f32) -> SampledWavelengths;
    /// Drops the secondary wavelengths (a no-op in RGB mode).
    fn terminate_secondary(wl: &mut SampledWavelengths);
    /// A reflectance-like colour (albedo, transmission tint) in [0, 1].
    fn reflectance(ctx: &ColorContext, c: &ColorSpec) -> Self::Color;
    /// An unbounded, non-emissive quantity given as a curve (η, k) or RGB.
    fn unbounded(ctx: &ColorContext, c: &ColorSpec) -> Self::Color;
    /// An emitted luminance-normalised radiance or intensity: the RGB (× its own scale) or, when
    /// present, the spectrum scaled to the RGB's luminance.
    fn emission(ctx: &ColorContext, c: &ColorSpec) -> Self::Color;
    /// Values of a prepared colour at the path's wavelengths.
    fn eval(c: &Self::Color, wl: &SampledWavelengths) -> SampledSpectrum;
    /// A texel (linear Rec.709) used as a reflectance.
    fn reflectance_texel(ctx: &ColorContext, rgb: Vec3, wl: &SampledWavelengths)
        -> SampledSpectrum;
    /// A texel (linear Rec.709, already multiplied by the emissive factor and strength) as emission.
    fn emission_texel(ctx: &ColorContext, rgb: Vec3, wl: &SampledWavelengths) -> SampledSpectrum;
    /// Film value of one radiance sample: XYZ (spectral) or working RGB (rgb).
    fn to_film(ctx: &ColorContext, radiance: SampledSpectrum, wl: &SampledWavelengths) -> Vec3;
    /// Film value → working RGB.
    fn film_to_working(ctx: &ColorContext, film: Vec3) -> Vec3;
}

/// Hero-wavelength spectral carrier.
#[derive(Clone, Copy, Debug)]
pub struct Spectral;

/// RGB carrier in the working space.
#[derive(Clone, Copy, Debug)]
pub struct Rgb;

impl Carrier for Spectral {
    const MODE: RenderMode = RenderMode::Spectral;
    type Color = SpectralColor;

    #[inline]
    fn sample_wavelengths(pdf: &WavelengthPdf, u: f32) -> SampledWavelengths {
        pdf.sample_wavelengths(u)
    }

    #[inline]
    fn terminate_secondary(wl: &mut SampledWavelengths) {
        wl.terminate_secondary();
    }

    fn reflectance(ctx: &ColorContext, c: &ColorSpec) -> SpectralColor {
        match &c.spectrum {
            Some(s) => SpectralColor::Curve(s.clone()),
            None => SpectralColor::Uplifted(ctx.uplift.albedo(c.rgb.to_array()), 1.0),
        }
    }

    fn unbounded(ctx: &ColorContext, c: &ColorSpec) -> SpectralColor {
        match &c.spectrum {
            Some(s) => SpectralColor::Curve(s.clone()),
            None => SpectralColor::Uplifted(ctx.uplift.unbounded(c.rgb.to_array()), 1.0),
        }
    }

    fn emission(ctx: &ColorContext, c: &ColorSpec) -> SpectralColor {
        match &c.spectrum {
            Some(s) => SpectralColor::Curve(
                ctx.normalise_emission(s, ColorContext::rec709_luminance(c.rgb)),
            ),
            None => {
                // Scaled by the uplifted spectrum's own luminance integral rather than the
                // table's nominal ∫ ȳ: the coefficients' interpolation leaves saturated colours
                // up to 0.13 % dark otherwise. Once per emitter; texels keep the nominal scale.
                let rgb = c.rgb.max(Vec3::ZERO);
                let uplifted = ctx.uplift.illuminant_rgb(rgb.to_array());
                let target = ColorContext::rec709_luminance(rgb);
                let k = ctx
                    .luminance_scale(|l| uplifted.eval(l), &[], target)
                    .filter(|_| target > 0.0)
                    .unwrap_or(1.0 / ctx.y_integral);
                SpectralColor::Uplifted(uplifted, k)
            }
        }
    }

    #[inline]
    fn eval(c: &SpectralColor, wl: &SampledWavelengths) -> SampledSpectrum {
        match c {
            SpectralColor::Curve(s) => s.sample(wl),
            SpectralColor::Uplifted(u, k) => SampledSpectrum(u.eval4(wl.lambda_nm) * *k),
        }
    }

    #[inline]
    fn reflectance_texel(
        ctx: &ColorContext,
        rgb: Vec3,
        wl: &SampledWavelengths,
    ) -> SampledSpectrum {
        SampledSpectrum(ctx.uplift.lookup(rgb.to_array()).eval4(wl.lambda_nm))
    }

    #[inline]
    fn emission_texel(ctx: &ColorContext, rgb: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum(
            ctx.uplift
                .illuminant_rgb(rgb.to_array())
                .eval4(wl.lambda_nm)
                / ctx.y_integral,
        )
    }

    #[inline]
    fn to_film(ctx: &ColorContext, radiance: SampledSpectrum, wl: &SampledWavelengths) -> Vec3 {
        let w = SampledSpectrum(radiance.0 * 0.25).safe_div(SampledSpectrum(wl.pdf));
        let l = wl.lambda_nm;
        ctx.observer.xyz_bar_f32(l.x) * w[0]
            + ctx.observer.xyz_bar_f32(l.y) * w[1]
            + ctx.observer.xyz_bar_f32(l.z) * w[2]
            + ctx.observer.xyz_bar_f32(l.w) * w[3]
    }

    #[inline]
    fn film_to_working(ctx: &ColorContext, film: Vec3) -> Vec3 {
        ctx.xyz_to_working * film
    }
}

#[inline]
fn lanes(v: Vec3) -> SampledSpectrum {
    SampledSpectrum(Vec4::new(v.x, v.y, v.z, 0.0))
}

impl Carrier for Rgb {
    const MODE: RenderMode = RenderMode::Rgb;
    type Color = Vec3;

    #[inline]
    fn sample_wavelengths(_pdf: &WavelengthPdf, u: f32) -> SampledWavelengths {
        // Unused by the RGB carrier, but kept so both modes consume the same sample dimensions.
        SampledWavelengths::sample_visible(u)
    }

    #[inline]
    fn terminate_secondary(_wl: &mut SampledWavelengths) {}

    fn reflectance(ctx: &ColorContext, c: &ColorSpec) -> Vec3 {
        // A measured reflectance outside the working gamut (e.g. ColorChecker cyan in linear
        // sRGB) projects to a negative channel; RGB renderers clip it, as an artist would.
        match &c.spectrum {
            Some(s) => ctx.project_reflectance(s),
            None => ctx.rec709_to_working * c.rgb,
        }
        .max(Vec3::ZERO)
    }

    fn unbounded(_ctx: &ColorContext, c: &ColorSpec) -> Vec3 {
        // Optical constants (η, k) are sampled at representative wavelengths by the loader.
        c.rgb
    }

    fn emission(ctx: &ColorContext, c: &ColorSpec) -> Vec3 {
        // Narrow-band emitters (lasers) can fall outside the working gamut: brought onto its
        // boundary at their own luminance, which the photometric quantity fixes.
        ctx.emission_into_gamut(match &c.spectrum {
            Some(s) => ctx.project_emission(s, ColorContext::rec709_luminance(c.rgb)),
            None => ctx.rec709_to_working * c.rgb,
        })
    }

    #[inline]
    fn eval(c: &Vec3, _wl: &SampledWavelengths) -> SampledSpectrum {
        lanes(*c)
    }

    #[inline]
    fn reflectance_texel(
        ctx: &ColorContext,
        rgb: Vec3,
        _wl: &SampledWavelengths,
    ) -> SampledSpectrum {
        lanes(ctx.rec709_to_working * rgb)
    }

    #[inline]
    fn emission_texel(ctx: &ColorContext, rgb: Vec3, _wl: &SampledWavelengths) -> SampledSpectrum {
        lanes(ctx.rec709_to_working * rgb)
    }

    #[inline]
    fn to_film(_ctx: &ColorContext, radiance: SampledSpectrum, _wl: &SampledWavelengths) -> Vec3 {
        radiance.0.truncate()
    }

    #[inline]
    fn film_to_working(_ctx: &ColorContext, film: Vec3) -> Vec3 {
        film
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx() -> ColorContext {
        ColorContext::new(RgbSpace::srgb(), Observer::cie1931_2())
    }

    /// Monte Carlo film estimate of a constant-in-λ radiance, averaged over many wavelength
    /// samples, must converge to XYZ = L · ∫ x̄ȳz̄.
    #[test]
    fn spectral_film_estimator_is_unbiased() {
        let c = ctx();
        let n = 20_000;
        let mut sum = Vec3::ZERO;
        for i in 0..n {
            let wl = Spectral::sample_wavelengths(
                &WavelengthPdf::visible(),
                (i as f32 + 0.5) / n as f32,
            );
            sum += Spectral::to_film(&c, SampledSpectrum::splat(1.0), &wl);
        }
        let est = sum / n as f32;
        // CIE 1931 2°: ∫ȳ = 106.857 nm at 1 nm over 360–830 (sum of the table).
        let y_int = c.observer.y_integral() as f32;
        assert!((est.y / y_int - 1.0).abs() < 2e-3, "{est} vs {y_int}");
    }

    #[test]
    fn white_emission_has_its_luminance_in_both_modes() {
        let c = ctx();
        let spec = ColorSpec::rgb(Vec3::splat(100.0));
        // RGB: luminance of the working RGB.
        let rgb = Rgb::emission(&c, &spec);
        let y_rgb = (c.working_to_xyz * rgb).y;
        assert!((y_rgb - 100.0).abs() < 1e-3, "{y_rgb}");
        // Spectral: integrate the uplifted emission against ȳ at 1 nm.
        let s = Spectral::emission(&c, &spec);
        let mut y = 0.0;
        for i in 0..=470 {
            let l = 360.0 + i as f32;
            let wl = SampledWavelengths {
                lambda_nm: Vec4::splat(l),
                pdf: Vec4::ONE,
            };
            y += Spectral::eval(&s, &wl)[0] * c.observer.xyz_bar_f32(l).y;
        }
        assert!((y / 100.0 - 1.0).abs() < 2e-3, "{y}");
    }

    #[test]
    fn out_of_gamut_reflectances_are_clipped_not_negative() {
        let c = ctx();
        // ColorChecker cyan lies outside linear sRGB: its red channel projects below zero.
        let cyan = super::super::builtin::lookup("colorchecker:cyan")
            .unwrap()
            .unwrap();
        let raw = c.project_reflectance(&cyan);
        assert!(raw.x < 0.0, "{raw}");
        let clipped = Rgb::reflectance(
            &c,
            &ColorSpec {
                rgb: Vec3::ZERO,
                spectrum: Some(cyan),
            },
        );
        assert!(
            clipped.x == 0.0 && clipped.y > 0.0 && clipped.z > 0.0,
            "{clipped}"
        );
    }

    #[test]
    fn a_line_narrower_than_a_nanometre_gets_its_luminance() {
        // A 0.15 nm-wide line with knots between whole nm: its normalised spectrum, integrated
        // against ȳ by a 0.0005 nm Riemann sum (independent of the Simpson breakpoints), has
        // exactly the requested luminance. (A whole-nm sum saw 1 nm of line: 6.7× too bright.)
        let ctx = ctx();
        let line = Spectrum::tabulated(
            vec![360.0, 549.9, 549.95, 550.05, 550.1, 830.0],
            vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0],
        )
        .unwrap();
        let s = ctx.normalise_emission(&line, 100.0);
        let step = 0.0005f64;
        let y: f64 = (0..(2.0 / step) as usize)
            .map(|i| {
                let l = 549.0 + (i as f64 + 0.5) * step;
                f64::from(s.eval(l as f32)) * ctx.observer.xyz_bar(l).y * step
            })
            .sum();
        assert!((y - 100.0).abs() < 1e-3 * 100.0, "{y}");
    }

    #[test]
    fn srgb_lanes_are_the_primaries_dominant_wavelengths() {
        // ../shared/data/reference_values.json, dominant_wavelength_d65 (colour-science, locus
        // sampled at whole nm): sRGB red 611, green 549, blue 464 nm.
        let lanes = ctx().rgb_lane_nm;
        for (got, want) in [(lanes.x, 611.0), (lanes.y, 549.0), (lanes.z, 464.0)] {
            assert!((got - want).abs() <= 1.0, "{got} vs {want}");
        }
    }

    #[test]
    fn measured_emission_is_scaled_to_the_rgb_luminance() {
        let c = ctx();
        let a = super::super::builtin::lookup("A").unwrap().unwrap();
        let spec = ColorSpec {
            rgb: Vec3::splat(50.0),
            spectrum: Some(a),
        };
        let rgb = Rgb::emission(&c, &spec);
        assert!(((c.working_to_xyz * rgb).y - 50.0).abs() < 1e-2);
        // Illuminant A is reddish: R > B in sRGB.
        assert!(rgb.x > rgb.z);
    }

    #[test]
    fn out_of_gamut_emission_keeps_its_luminance_and_hue() {
        // A 532 nm laser line (3 nm) at 100 cd/m²: linear sRGB ≈ (−0.77, 1.48, −0.13) per unit Y,
        // outside the gamut. Clipping the negative channels made it 119 cd/m²; brought to the
        // boundary along the line from the white it keeps Y = 100 and its dominant wavelength.
        let c = ctx();
        let line = Spectrum::tabulated(vec![529.0, 532.0, 535.0], vec![0.0, 1.0, 0.0]).unwrap();
        let spec = ColorSpec {
            rgb: Vec3::splat(100.0),
            spectrum: Some(line.clone()),
        };
        let unclipped = c.project_emission(&line, 100.0);
        assert!(unclipped.x < -50.0 && unclipped.z < 0.0, "{unclipped}");
        let rgb = Rgb::emission(&c, &spec);
        let xyz = c.working_to_xyz * rgb;
        assert!((xyz.y / 100.0 - 1.0).abs() < 1e-5, "{xyz}");
        assert_eq!(rgb.min_element(), 0.0, "{rgb}");
        let xy = |v: Vec3| glam::Vec2::new(v.x, v.y) / v.element_sum();
        let white = xy(c.working_to_xyz * Vec3::ONE);
        let (to_laser, to_result) = (xy(c.working_to_xyz * unclipped) - white, xy(xyz) - white);
        assert!(to_laser.perp_dot(to_result).abs() < 1e-5 && to_laser.dot(to_result) > 0.0);
        // In gamut, nothing changes.
        let grey = Vec3::new(0.2, 0.5, 0.1);
        assert_eq!(c.emission_into_gamut(grey), grey);
    }
}
