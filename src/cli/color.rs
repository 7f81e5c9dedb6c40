//! `unweave color`: colorimetry without rendering — a spectrum's XYZ/Lab/sRGB/dominant
//! wavelength, conversion between colour spaces, ΔE, and the list of built-in names.

use crate::cli::output::note;
use std::path::Path;

use anyhow::{bail, Context};
use clap::{Subcommand, ValueEnum};
use glam::{DVec2, DVec3};
use serde_json::json;
use unweave::color::delta_e::{delta_e, DeltaEFormula};
use unweave::color::observer::OBSERVER_NAMES;
use unweave::color::space::{conversion_matrix, D65_XY, SPACE_NAMES};
use unweave::color::temperature::cct_duv_with;
use unweave::color::xyz::{xy_to_xyz, xyy_to_xyz, xyz_to_uv_prime, xyz_to_xy, xyz_to_xyy};
use unweave::color::{
    adaptation_matrix, dominant_wavelength, ictcp, jzazbz, lab, photometry, ChromaticAdaptation,
    ColorError, Observer, RgbSpace,
};
use unweave::display::transfer::srgb_encode;
use unweave::spectrum::{builtin, Spectrum};

/// `writeln!` into the output buffer (writing to a `String` cannot fail).
macro_rules! say {
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($o, $($t)*);
    }};
}

/// Colorimetry without rendering: spectra → XYZ/Lab/sRGB, colour-space conversion, ΔE.
///
/// Defaults: illuminant D65, CIE 1931 2° observer. Integrals are Riemann sums at 1 nm over
/// 360–830 nm; spectra are interpolated linearly and held at their end values.
#[derive(clap::Args)]
#[command(
    after_help = "Defaults: illuminant D65, observer CIE 1931 2°. Units: for a reflectance, XYZ has \
Y = 100 for the perfect diffuser under the illuminant; for an emission (--emissive, spectral radiance in \
W·sr⁻¹·m⁻²·nm⁻¹), XYZ is absolute (K_m = 683 lm/W) and, with the CIE 1931 2° observer (ȳ = V(λ)), \
Y is luminance in cd/m². Wavelengths in nm, 360–830. \
`unweave color <command> --help` explains each command's conventions.\n\n\
EXAMPLES:\n  \
unweave color spectrum colorchecker:dark_skin --illuminant A\n  \
unweave color spectrum blackbody:3200 --emissive --json\n  \
unweave color convert --from srgb --to lab 0.2 0.5 0.8\n  \
unweave color delta-e 50 2.6772 -79.7751 50 0 -82.7485   # Sharma et al. 2005, pair 1: 2.0425"
)]
pub struct ColorArgs {
    #[command(subcommand)]
    command: ColorCommand,
}

#[derive(Subcommand)]
enum ColorCommand {
    /// XYZ, xyY, u′v′, CIELAB, sRGB and dominant wavelength of a reflectance (or, with
    /// --emissive, luminance, efficacy and CCT of an emission spectrum).
    ///
    /// Reflectance (default): XYZ is relative, the perfect diffuser under the illuminant has
    /// Y = 100; CIELAB's white is the illuminant's white; linear sRGB has white = 1 and no
    /// chromatic adaptation unless --adapt is given (so a white under illuminant A comes out
    /// orange, as it looks to a camera set to D65); encoded sRGB (IEC 61966-2-1) is clipped to
    /// 0–1 and flagged when out of gamut (only in the text output); dominant wavelength
    /// (negative = complementary wavelength, purple stimulus) and excitation purity are
    /// against the illuminant's white.
    ///
    /// Emission (--emissive): REF is a spectral radiance in W·sr⁻¹·m⁻²·nm⁻¹ (the built-in
    /// illuminants are relative and are taken at their scale: the CIE tables and daylight:<K>
    /// are 100 at 560 nm, blackbody:<K> is 1 at its maximum over 360–830 nm); XYZ is absolute,
    /// K_m = 683 lm/W, so with the CIE 1931 2° observer Y is luminance in cd/m² (with another
    /// observer Y is that observer's tristimulus value, not a photometric quantity); the
    /// luminance line/key is always K_m ∫ L V(λ) dλ with V(λ) = CIE 1924 (= CIE 1931 ȳ),
    /// whatever --observer is. Luminous efficacy in lm/W is over 360–830 nm;
    /// CCT (K) is the minimum-distance CCT in CIE 1960 uv (null beyond 1000–100000 K).
    ///
    /// JSON keys: XYZ, xyY, uv_prime, Lab, srgb_linear, srgb_encoded, dominant_wavelength_nm,
    /// excitation_purity; with --emissive: XYZ, xyY, luminance_cd_m2, luminous_efficacy_lm_w, cct_k.
    Spectrum(SpectrumArgs),
    /// Convert a colour between spaces: every RGB space of `list` plus xyz, xyy, lab, luv,
    /// ictcp, jzazbz.
    ///
    /// Conventions: RGB values are linear (no transfer function), white = (1, 1, 1). xyz/xyy
    /// are relative with Y = 1 for that white. lab and luv use the D65 white (0.3127, 0.3290),
    /// Y = 1. ictcp and jzazbz take absolute XYZ in cd/m²: relative Y = 1 is taken as
    /// --white-cd-m2 (default 100 cd/m²). Conversions go through XYZ colorimetrically (same
    /// XYZ, no white-point change); with --adapt, RGB spaces whose white is not D65 (acescg,
    /// aces2065-1, dci-p3) are chromatically adapted to and from D65.
    ///
    /// JSON: {"value": [v1, v2, v3]}.
    Convert(ConvertArgs),
    /// Colour difference between two CIELAB colours (the first is the reference for ΔE94).
    ///
    /// Formulas: 76 = CIE 1976 ΔE*ab; 94 = CIE 1994 with graphic-arts weights (k_L = 1,
    /// K1 = 0.045, K2 = 0.015); 2000 = CIEDE2000 (Sharma, Wu & Dalal 2005), k_L = k_C = k_H = 1.
    /// JSON: {"delta_e": x}.
    DeltaE(DeltaEArgs),
    /// Every built-in name: illuminants, reflectances, observers, colour spaces, adaptation
    /// methods.
    List(ListArgs),
}

#[derive(clap::Args)]
struct SpectrumArgs {
    /// The spectrum: a built-in name (`colorchecker:dark_skin`, `D65`, `blackbody:3200`, … see
    /// `unweave color list`) or a CSV file `wavelength_nm,value`.
    reference: String,
    /// Illuminant for a reflectance: built-in name or CSV (an emission has none).
    #[arg(long, default_value = "D65", conflicts_with = "emissive")]
    illuminant: String,
    /// Colour-matching functions: cie1931-2, cie1964-10, cie2015-2, cie2015-10, judd-vos-1978.
    #[arg(long, default_value = "cie1931-2")]
    observer: String,
    /// Treat REF as an emission spectrum (spectral radiance, W·sr⁻¹·m⁻²·nm⁻¹).
    #[arg(long)]
    emissive: bool,
    /// Chromatically adapt from the illuminant's white to sRGB's D65 before the sRGB values
    /// (reflectances only).
    #[arg(long, value_enum, conflicts_with = "emissive")]
    adapt: Option<Adapt>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ConvertArgs {
    /// Source space (srgb, display-p3, dci-p3, rec2020, acescg, aces2065-1, adobe-rgb, xyz,
    /// xyy, lab, luv, ictcp, jzazbz; aliases such as rec709, linear-srgb, p3 also work).
    #[arg(long)]
    from: String,
    /// Destination space (same names as --from).
    #[arg(long)]
    to: String,
    /// The three components in the source space.
    #[arg(num_args = 3, value_names = ["V1", "V2", "V3"], allow_negative_numbers = true, required = true)]
    values: Vec<f64>,
    /// Luminance in cd/m² of relative Y = 1, for ictcp and jzazbz (absolute spaces).
    #[arg(long, default_value_t = 100.0)]
    white_cd_m2: f64,
    /// Adapt RGB spaces with a non-D65 white to D65 (and back) on the way through XYZ.
    #[arg(long, value_enum)]
    adapt: Option<Adapt>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct DeltaEArgs {
    /// L1 a1 b1 L2 a2 b2 (CIELAB).
    #[arg(num_args = 6, value_names = ["L1", "a1", "b1", "L2", "a2", "b2"], allow_negative_numbers = true, required = true)]
    values: Vec<f64>,
    /// Formula: 76, 94 or 2000.
    #[arg(long, value_enum, default_value = "2000")]
    formula: Formula,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ListArgs {
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum Adapt {
    /// Bradford (ICC).
    Bradford,
    /// CAT02 (CIECAM02).
    Cat02,
    /// von Kries in Hunt–Pointer–Estévez cone space.
    VonKries,
}

impl From<Adapt> for ChromaticAdaptation {
    fn from(a: Adapt) -> Self {
        match a {
            Adapt::Bradford => ChromaticAdaptation::Bradford,
            Adapt::Cat02 => ChromaticAdaptation::Cat02,
            Adapt::VonKries => ChromaticAdaptation::VonKries,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum Formula {
    /// CIE 1976 ΔE*ab.
    #[value(name = "76")]
    Cie76,
    /// CIE 1994, graphic arts.
    #[value(name = "94")]
    Cie94,
    /// CIEDE2000.
    #[value(name = "2000")]
    Ciede2000,
}

/// Runs `unweave color`.
pub fn run(args: ColorArgs) -> anyhow::Result<()> {
    let mut o = String::new();
    match args.command {
        ColorCommand::Spectrum(a) => spectrum(&a, &mut o),
        ColorCommand::Convert(a) => convert(&a, &mut o),
        ColorCommand::DeltaE(a) => delta(&a, &mut o),
        ColorCommand::List(a) => list(&a, &mut o),
    }?;
    crate::cli::output::stdout(&o)
}

fn load(reference: &str, what: &str) -> anyhow::Result<Spectrum> {
    Spectrum::from_reference(reference, Path::new("."))
        .with_context(|| format!("{what} `{reference}`"))
}

fn fmt3(v: DVec3) -> String {
    format!("{:.6} {:.6} {:.6}", v.x, v.y, v.z)
}

fn spectrum(a: &SpectrumArgs, o: &mut String) -> anyhow::Result<()> {
    let observer = Observer::by_name(&a.observer).context("--observer")?;
    let spd = load(&a.reference, "spectrum")?;
    let eval = |l: f64| f64::from(spd.eval(l as f32));
    if a.emissive {
        let (lo, _) = spd.range_on_domain();
        if lo < 0.0 {
            note!(
                "warning: {}: emission has negative values (min {lo}); they are counted as they are",
                a.reference
            );
        }
        return emission(a, observer, &eval, o);
    }
    for w in spd.reflectance_warnings(&a.reference) {
        note!("warning: {w}");
    }
    let illum = load(&a.illuminant, "--illuminant")?;
    illum
        .check_emission_shape()
        .with_context(|| format!("--illuminant `{}`", a.illuminant))?;
    let illum_eval = |l: f64| f64::from(illum.eval(l as f32));
    let white = observer.white_point_xyz(illum_eval);
    if white.y <= 0.0 {
        bail!(
            "--illuminant `{}` has no power where the observer sees (360–830 nm)",
            a.illuminant
        );
    }
    // As the warning says, a negative reflectance is clamped to 0 (as the renderer does).
    let reflectance = spd.clone().clamped_below(0.0);
    let xyz = observer.reflectance_to_xyz(|l| f64::from(reflectance.eval(l as f32)), illum_eval);
    // Black has no chromaticity of its own; it is given the white's (as colour-science's
    // XYZ_to_xyY does), so that it is achromatic: no dominant wavelength, purity 0.
    let black = xyz.element_sum() == 0.0;
    let chromatic = if black { white } else { xyz };
    let xyy = xyz_to_xyy(chromatic).truncate().extend(xyz.y);
    let uv = xyz_to_uv_prime(chromatic);
    let lab_v = lab::xyz_to_lab(xyz, white);
    let srgb = RgbSpace::srgb();
    let xyz_for_srgb = match a.adapt {
        Some(m) => adaptation_matrix(m.into(), white, srgb.white_xyz() * 100.0) * xyz,
        None => xyz,
    } / 100.0;
    let linear = srgb.xyz_to_rgb * xyz_for_srgb;
    let out_of_gamut = linear.min_element() < 0.0 || linear.max_element() > 1.0;
    let encoded = linear
        .clamp(DVec3::ZERO, DVec3::ONE)
        .to_array()
        .map(srgb_encode);
    let encoded = DVec3::from_array(encoded);
    let white_xy = xyz_to_xy(white);
    let dominant = dominant_wavelength(observer, xyy.truncate(), white_xy);
    let (dom_nm, purity) = match &dominant {
        Ok(d) => (Some(d.wavelength_nm), d.excitation_purity),
        Err(ColorError::AtWhitePoint { .. }) => (None, 0.0),
        Err(e) => return Err(anyhow::anyhow!("{e}")).context("dominant wavelength"),
    };
    if a.json {
        let v = json!({
            "XYZ": xyz.to_array(),
            "xyY": xyy.to_array(),
            "uv_prime": uv.to_array(),
            "Lab": lab_v.to_array(),
            "srgb_linear": linear.to_array(),
            "srgb_encoded": encoded.to_array(),
            "dominant_wavelength_nm": dom_nm,
            "excitation_purity": purity,
        });
        say!(o, "{v}");
        return Ok(());
    }
    say!(
        o,
        "{} (reflectance) under {}, {} observer",
        a.reference,
        a.illuminant,
        observer.name()
    );
    say!(
        o,
        "XYZ           {}   (perfect diffuser: Y = 100)",
        fmt3(xyz)
    );
    say!(o, "xyY           {}", fmt3(xyy));
    say!(o, "u'v'          {:.6} {:.6}", uv.x, uv.y);
    say!(
        o,
        "CIELAB        {}   (white = {})",
        fmt3(lab_v),
        a.illuminant
    );
    let adapt_note = match a.adapt {
        Some(Adapt::Bradford) => "Bradford-adapted to D65",
        Some(Adapt::Cat02) => "CAT02-adapted to D65",
        Some(Adapt::VonKries) => "von Kries-adapted to D65",
        None => "no chromatic adaptation",
    };
    say!(
        o,
        "sRGB linear   {}   (white = 1, {adapt_note})",
        fmt3(linear)
    );
    let bytes = encoded.to_array().map(|v| (v * 255.0).round() as u8);
    say!(
        o,
        "sRGB encoded  {}   (8-bit {} {} {}){}",
        fmt3(encoded),
        bytes[0],
        bytes[1],
        bytes[2],
        if out_of_gamut {
            "   OUT OF GAMUT: clipped to 0–1"
        } else {
            ""
        }
    );
    match dom_nm {
        Some(nm) if nm < 0.0 => say!(o,
            "dominant      none (purple); complementary wavelength {:.1} nm, excitation purity {purity:.4}",
            -nm
        ),
        Some(nm) => say!(o, "dominant      {nm:.1} nm, excitation purity {purity:.4}"),
        None if black => say!(o, "dominant      none (black)"),
        None => say!(o, "dominant      none (the stimulus is the white point)"),
    }
    Ok(())
}

fn emission(
    a: &SpectrumArgs,
    observer: &Observer,
    eval: &dyn Fn(f64) -> f64,
    o: &mut String,
) -> anyhow::Result<()> {
    let xyz = photometry::K_M_LM_PER_W * observer.spectrum_to_xyz(eval);
    let xyy = xyz_to_xyy(xyz);
    // Luminance is defined with V(λ) (CIE 015:2018 §7.2), not with the chosen observer's ȳ.
    let luminance_cd_m2 = photometry::luminance_cd_m2(eval);
    let efficacy = photometry::luminous_efficacy_lm_per_w(eval);
    let cct = if xyz.y > 0.0 {
        cct_duv_with(observer, xyy.truncate()).ok()
    } else {
        None
    };
    if a.json {
        let v = json!({
            "XYZ": xyz.to_array(),
            "xyY": xyy.to_array(),
            "luminance_cd_m2": luminance_cd_m2,
            "luminous_efficacy_lm_w": efficacy,
            "cct_k": cct.map(|c| c.cct_k),
        });
        say!(o, "{v}");
        return Ok(());
    }
    say!(
        o,
        "{} (emission, W·sr⁻¹·m⁻²·nm⁻¹), {} observer",
        a.reference,
        observer.name()
    );
    let y_note = if observer.name() == "cie1931-2" {
        "Y = luminance, cd/m²"
    } else {
        "absolute, K_m = 683 lm/W; Y is not V(λ)-weighted"
    };
    say!(o, "XYZ           {}   ({y_note})", fmt3(xyz));
    say!(o, "xyY           {}", fmt3(xyy));
    say!(o, "luminance     {luminance_cd_m2:.6} cd/m²   (V(λ))");
    say!(
        o,
        "efficacy      {efficacy:.3} lm/W (luminous efficacy of radiation, 360–830 nm)"
    );
    match cct {
        Some(c) => say!(o, "CCT           {:.1} K, Duv {:+.5}", c.cct_k, c.duv),
        None => say!(
            o,
            "CCT           none (too far from the Planckian locus, 1000–100000 K)"
        ),
    }
    Ok(())
}

/// A space of `unweave color convert`.
#[derive(Clone, Copy)]
enum Space {
    Rgb(&'static RgbSpace),
    Xyz,
    Xyy,
    Lab,
    Luv,
    Ictcp,
    Jzazbz,
}

const NON_RGB: [&str; 6] = ["xyz", "xyy", "lab", "luv", "ictcp", "jzazbz"];

fn parse_space(name: &str, flag: &str) -> anyhow::Result<Space> {
    let space = match name.trim().to_ascii_lowercase().as_str() {
        "xyz" => Space::Xyz,
        "xyy" => Space::Xyy,
        "lab" | "cielab" => Space::Lab,
        "luv" | "cieluv" => Space::Luv,
        "ictcp" => Space::Ictcp,
        "jzazbz" => Space::Jzazbz,
        _ => match RgbSpace::by_name(name) {
            Ok(s) => Space::Rgb(s),
            Err(_) => {
                let known: Vec<&'static str> =
                    SPACE_NAMES.iter().chain(&NON_RGB).copied().collect();
                return Err(ColorError::unknown("colour space", name, &known))
                    .context(flag.to_owned());
            }
        },
    };
    Ok(space)
}

/// Relative XYZ (Y = 1 for the diffuse white), D65-referred when `adapt` is given.
fn to_xyz(space: Space, v: DVec3, white_cd_m2: f64, adapt: Option<Adapt>) -> DVec3 {
    let d65 = xy_to_xyz(D65_XY, 1.0);
    match space {
        Space::Rgb(s) => {
            let xyz = s.rgb_to_xyz * v;
            match adapt {
                Some(m) if s.white_xy != D65_XY => {
                    adaptation_matrix(m.into(), s.white_xyz(), d65) * xyz
                }
                _ => xyz,
            }
        }
        Space::Xyz => v,
        Space::Xyy => xyy_to_xyz(v),
        Space::Lab => lab::lab_to_xyz(v, d65),
        Space::Luv => lab::luv_to_xyz(v, d65),
        Space::Ictcp => ictcp::ictcp_to_xyz(v) / white_cd_m2,
        Space::Jzazbz => jzazbz::jzazbz_to_xyz(v) / white_cd_m2,
    }
}

fn from_xyz(space: Space, xyz: DVec3, white_cd_m2: f64, adapt: Option<Adapt>) -> DVec3 {
    let d65 = xy_to_xyz(D65_XY, 1.0);
    match space {
        Space::Rgb(s) => {
            let xyz = match adapt {
                Some(m) if s.white_xy != D65_XY => {
                    adaptation_matrix(m.into(), d65, s.white_xyz()) * xyz
                }
                _ => xyz,
            };
            s.xyz_to_rgb * xyz
        }
        Space::Xyz => xyz,
        Space::Xyy => xyz_to_xyy(xyz),
        Space::Lab => lab::xyz_to_lab(xyz, d65),
        Space::Luv => lab::xyz_to_luv(xyz, d65),
        Space::Ictcp => ictcp::xyz_to_ictcp(xyz * white_cd_m2),
        Space::Jzazbz => jzazbz::xyz_to_jzazbz(xyz * white_cd_m2),
    }
}

fn convert(a: &ConvertArgs, o: &mut String) -> anyhow::Result<()> {
    let from = parse_space(&a.from, "--from")?;
    let to = parse_space(&a.to, "--to")?;
    if !(a.white_cd_m2.is_finite() && a.white_cd_m2 > 0.0) {
        bail!(
            "--white-cd-m2: {} is not a positive luminance in cd/m²",
            a.white_cd_m2
        );
    }
    if let Some(bad) = a.values.iter().find(|v| !v.is_finite()) {
        bail!("value {bad} is not a finite number");
    }
    let v = DVec3::from_slice(&a.values);
    if matches!(from, Space::Xyy) && v.y == 0.0 && v.z != 0.0 {
        bail!(
            "xyY {} {} {}: y = 0 with Y ≠ 0 is no colour (X = xY/y and Z = (1 − x − y)Y/y are undefined)",
            v.x,
            v.y,
            v.z
        );
    }
    if matches!(to, Space::Jzazbz) {
        let xyz_cd_m2 = to_xyz(from, v, a.white_cd_m2, a.adapt) * a.white_cd_m2;
        if !jzazbz::in_domain(xyz_cd_m2) {
            bail!(
                "{} {} {} in {}: XYZ ({:.6e}, {:.6e}, {:.6e}) cd/m² is beyond Jzazbz's domain (cone responses up to 10 000 cd/m², Safdar et al. 2017); lower the value or --white-cd-m2",
                a.values[0], a.values[1], a.values[2], a.from,
                xyz_cd_m2.x, xyz_cd_m2.y, xyz_cd_m2.z
            );
        }
    }
    let out = match (from, to) {
        // RGB → RGB through the combined matrix (identical result, one rounding).
        (Space::Rgb(f), Space::Rgb(t)) if a.adapt.is_none() => conversion_matrix(f, t, None) * v,
        _ => from_xyz(
            to,
            to_xyz(from, v, a.white_cd_m2, a.adapt),
            a.white_cd_m2,
            a.adapt,
        ),
    };
    if !out.is_finite() {
        bail!(
            "{:?} {:?} {:?} in {} has no finite value in {} (the input is beyond the range these conversions can represent)",
            a.values[0],
            a.values[1],
            a.values[2],
            a.from,
            a.to
        );
    }
    if a.json {
        say!(o, "{}", json!({ "value": out.to_array() }));
    } else {
        say!(o, "{}", fmt3(out));
    }
    Ok(())
}

fn delta(a: &DeltaEArgs, o: &mut String) -> anyhow::Result<()> {
    if let Some(bad) = a.values.iter().find(|v| !v.is_finite()) {
        bail!("value {bad} is not a finite number");
    }
    let lab1 = DVec3::from_slice(&a.values[0..3]);
    let lab2 = DVec3::from_slice(&a.values[3..6]);
    let formula = match a.formula {
        Formula::Cie76 => DeltaEFormula::Cie76,
        Formula::Cie94 => DeltaEFormula::Cie94,
        Formula::Ciede2000 => DeltaEFormula::Ciede2000,
    };
    let d = delta_e(formula, lab1, lab2);
    if !d.is_finite() {
        bail!(
            "ΔE of L*a*b* {:e} {:e} {:e} and {:e} {:e} {:e} is not a finite number (the components are too large for the formula in f64)",
            lab1.x, lab1.y, lab1.z, lab2.x, lab2.y, lab2.z
        );
    }
    if a.json {
        say!(o, "{}", json!({ "delta_e": d }));
    } else {
        say!(o, "{d:.6}");
    }
    Ok(())
}

fn list(a: &ListArgs, o: &mut String) -> anyhow::Result<()> {
    let illuminants = builtin::illuminant_names();
    let reflectances = builtin::reflectance_names();
    let observers: Vec<&Observer> = OBSERVER_NAMES
        .iter()
        .filter_map(|n| Observer::by_name(n).ok())
        .collect();
    let spaces = RgbSpace::builtins();
    if a.json {
        let v = json!({
            "illuminants": illuminants,
            "reflectances": reflectances,
            "observers": OBSERVER_NAMES,
            "rgb_spaces": SPACE_NAMES,
            "other_spaces": NON_RGB,
            "adaptation": ["bradford", "cat02", "von-kries"],
        });
        say!(o, "{v}");
        return Ok(());
    }
    say!(o, "illuminants (emission spectra; relative):");
    for n in &illuminants {
        say!(o, "  {n}");
    }
    say!(o, "reflectances:");
    for n in &reflectances {
        say!(o, "  {n}");
    }
    say!(o, "observers:");
    for obs in observers {
        say!(o, "  {:<14} {}", obs.name(), obs.description());
    }
    say!(o, "RGB colour spaces (linear):");
    for s in spaces {
        let p = s.primaries_xy;
        let xy = |c: DVec2| format!("({:.4}, {:.4})", c.x, c.y);
        say!(
            o,
            "  {:<11} R {} G {} B {} white {}",
            s.name,
            xy(p[0]),
            xy(p[1]),
            xy(p[2]),
            xy(s.white_xy)
        );
    }
    say!(o, "other spaces for `convert`: {}", NON_RGB.join(", "));
    say!(o, "chromatic adaptation: bradford, cat02, von-kries");
    Ok(())
}
