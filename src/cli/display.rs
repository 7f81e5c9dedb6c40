//! `unweave display` (scene-referred EXR → display image) and `unweave lut` (identity strips,
//! strip → .cube, baking, applying). The options come in two sets: [`TransformOptions`], the
//! scene-to-screen transform that `lut bake` bakes, and [`ImageOptions`], what only the
//! conversion of an image has (exposure, PNG bits and dither, the EXR layer).
//! [`DisplayOptions`] is both, as `display`, `lut apply` and `render --png` take them; `lut bake`
//! takes only the transform, so clap refuses the image options there.

use crate::cli::common::{check_extension, check_writable};
use crate::cli::output::note;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::{Args, Subcommand};
use glam::DVec3;
use unweave::display::lut::{identity_strip, lut_from_strip, Interpolation};
use unweave::display::{
    bake_lut, render_to_display, CubeFile, DisplayEncoding, DisplayImage, DisplayTransform,
    Exposure, GamutMap, LutGrade, LutPlacement, Shaper, ToneCurve, ToneOn,
};
use unweave::io::{read_exr, read_png, write_png, PngColour};

const DISPLAY_HELP: &str = "\
UNITS AND PIPELINE
  The input EXR is scene-referred linear RGB: primaries from its `chromaticities` attribute
  (Rec.709/D65 when absent), luminance Y in cd/m² (multiplied by `whiteLuminance` when present).
  exposure (cd/m² → scene value, 0.18 = middle grey) → tone curve → gamut map → display encoding
  → 8-bit PNG (TPDF-dithered) / 16-bit PNG / half-float EXR. The chosen exposure is printed as
  EV100 so a run can be repeated with --exposure ev100:<value>.

EXPOSURE (--exposure)
  ev:<stops>                     scale 2^stops (ev:0 = file values as they are)
  ev100:<EV>                     photographic EV at ISO 100; L_sat = 1.2·2^EV cd/m² → 1.0
  camera:iso=100,shutter=0.01,aperture=8
                                 ISO 12232 saturation-based: L_sat = 78·N²/(0.65·S·t) → 1.0
  nits:<L>                       L cd/m² → scene value 1.0
  auto:log-average[,key=0.18]    Reinhard 2002: log-average luminance → key   (default)
  auto:histogram[,p=50][,low=5,high=95][,key=0.18]
                                 percentile (median) of luminance → key; robust to highlights
  auto:lighting[,key=0.18]       incident-light metering from the render's `albedo` layer:
                                 an 18 % grey card in the dominant light → 0.18

TONE CURVES (--tonemap NAME[:k=v,...])
  clip  reinhard  reinhard-extended[:white=4]  drago[:bias=0.85,lmax=..]
  hable2010[:exposure-bias=2,white=11.2]  hable-piecewise[:toe-strength=0.5,toe-length=0.5,
  shoulder-strength=2,shoulder-length=0.5,shoulder-angle=1,gamma=1]
  day[:white=8,black=0,toe=0.2,shoulder=0.95,cross=0.4]
  lottes[:contrast=1.6,shoulder=0.977,hdr-max=8,mid-in=0.18,mid-out=0.267]
  aces-narkowicz  aces-hill  agx[:look=base|punchy|golden]  khronos-pbr-neutral (default)
  frostbite[:hue-shift=0,knee=0.5]  (hue-preserving, in ICtCp)
  --tonemap-on rgb|luminance: per channel (default) or on luminance with RGB scaled.
  On HDR displays (hdr10, hlg) reinhard, reinhard-extended, drago, frostbite and
  khronos-pbr-neutral use the peak; the others are SDR curves stretched to it (darker mid-tones
  than on SDR). aces-hill and agx work in linear sRGB: their colours stay within Rec.709.

GAMUT MAPPING (--gamut-map)
  clip | desaturate (constant luminance and hue, to the boundary) |
  compress[:threshold=0.8,power=1.2] (smooth chroma compression near the boundary, default)

DISPLAYS (--display)
  srgb (default; IEC 61966-2-1, 80 cd/m² white)   bt1886[:lw=100,lb=0.1]   gamma2.2
  hdr10[:peak=1000,white=203]  Rec.2020 + SMPTE ST 2084 PQ, 16-bit PNG with cICP 9/16/0/1
  hlg[:peak=1000,white=203]    Rec.2020 + BT.2100 HLG, 16-bit PNG with cICP 9/18/0/1
  scrgb[:white=80,peak=1000]   linear BT.709, 1.0 = 80 cd/m², half-float EXR

LUTS
  --lut look.cube               display-referred: applied to the encoded signal
  --lut look.cube --shaper log2[:min=-10,max=6.5] | pq[:scale=100] | sqrt[:max=16] | sqrt2[:max=16]
                                scene-referred: shaper → LUT → inverse shaper, before the tone curve
  --lut baked.cube --baked [--shaper ..]
                                a LUT from `unweave lut bake`: replaces tone curve, gamut map, encoding

EXAMPLES
  unweave display render.exr -o render.png
  unweave display render.exr -o hdr.png --display hdr10:peak=1000 --tonemap frostbite
  unweave display render.exr -o card.png --exposure auto:lighting --tonemap agx   (render --aov albedo)
  unweave display render.exr -o out.png --exposure camera:iso=400,shutter=0.02,aperture=2.8
  unweave display render.exr -o scrgb.exr --display scrgb";

/// `--exposure` when none is given.
pub(crate) const DEFAULT_EXPOSURE: &str = "auto:log-average";

/// The scene-to-screen transform: everything `unweave lut bake` can hold in a LUT (tone curve,
/// gamut map, LUT grade, display encoding with its peak and white luminance). Shared by
/// `unweave display`, `unweave render --png` and `unweave lut bake`/`apply`.
#[derive(Args, Debug, Clone, PartialEq)]
#[command(next_help_heading = "Display transform (what `lut bake` bakes)")]
pub struct TransformOptions {
    /// Tone curve NAME[:param=value,...]: clip, reinhard, reinhard-extended, drago, hable2010,
    /// hable-piecewise, day, lottes, aces-narkowicz, aces-hill, agx, khronos-pbr-neutral,
    /// frostbite (parameters and defaults: `unweave display --help`).
    #[arg(long, value_name = "CURVE", default_value = "khronos-pbr-neutral")]
    pub tonemap: ToneCurve,
    /// Apply the tone curve per RGB channel or to luminance.
    #[arg(long, value_name = "rgb|luminance", default_value = "rgb")]
    pub tonemap_on: ToneOn,
    /// Gamut mapping: clip, desaturate, compress[:threshold=,power=].
    #[arg(long, value_name = "METHOD", default_value = "compress")]
    pub gamut_map: GamutMap,
    /// A .cube LUT (display-referred unless --shaper or --baked).
    #[arg(long, value_name = "FILE.cube")]
    pub lut: Option<PathBuf>,
    /// Shaper for a scene-referred or baked LUT: log2[:min=,max=], pq[:scale=], sqrt[:max=], sqrt2[:max=].
    #[arg(long, value_name = "SHAPER")]
    pub shaper: Option<Shaper>,
    /// The LUT was baked by `unweave lut bake` (it replaces tone curve, gamut map and encoding).
    #[arg(long, requires = "lut")]
    pub baked: bool,
    /// 3D LUT interpolation: trilinear or tetrahedral.
    #[arg(long, value_name = "METHOD", default_value = "tetrahedral")]
    pub lut_interpolation: Interpolation,
    /// Display: srgb, bt1886[:lw=,lb=], gamma2.2, hdr10[:peak=,white=], hlg[:peak=,white=], scrgb[:white=,peak=].
    #[arg(long, value_name = "DISPLAY", default_value = "srgb")]
    pub display: DisplayEncoding,
}

/// The options of converting one image, which a LUT cannot hold: the exposure (applied before
/// the transform, and metered on the image for the automatic methods — a baked LUT is indexed by
/// exposed scene values, so exposure is given where the LUT is applied), the PNG's bits and
/// dither, and the EXR layer read.
#[derive(Args, Debug, Clone, PartialEq)]
#[command(next_help_heading = "Image conversion (not baked into a LUT)")]
pub struct ImageOptions {
    /// Exposure: ev:<stops>, ev100:<EV>, camera:iso=..,shutter=<s>,aperture=<N>, nits:<cd/m²>,
    /// auto:log-average[,key=], auto:histogram[,p=][,low=,high=], auto:lighting.
    #[arg(long, value_name = "METHOD", default_value = DEFAULT_EXPOSURE)]
    pub exposure: Exposure,
    /// Bits per PNG sample: 8 or 16 [default: 8 for SDR; HDR10/HLG are always 16].
    #[arg(long, value_name = "8|16")]
    pub bits: Option<u8>,
    /// Do not dither before 8-bit quantisation (dithering is on by default).
    #[arg(long)]
    pub no_dither: bool,
    /// The EXR layer holding the beauty RGB ("" = the main layer); a layer with only a `Y`
    /// (luminance) channel is shown grey.
    #[arg(long, value_name = "NAME", default_value = "")]
    pub layer: String,
}

/// Both option sets: the full conversion of a scene-referred EXR to a display image, as
/// `unweave display`, `unweave render --png` and `unweave lut apply` take it.
#[derive(Args, Debug, Clone)]
pub struct DisplayOptions {
    /// Exposure, bits, dither, layer.
    #[command(flatten)]
    pub image: ImageOptions,
    /// Tone curve, gamut map, LUT, display.
    #[command(flatten)]
    pub transform: TransformOptions,
}

impl DisplayOptions {
    /// Builds the library transform (reads the LUT file if any).
    ///
    /// # Errors
    /// Bad `--bits`, `--shaper` without `--lut`, an unreadable or malformed LUT.
    pub fn to_transform(&self) -> anyhow::Result<DisplayTransform> {
        self.transform.to_transform(Some(&self.image))
    }
}

impl TransformOptions {
    /// Builds the library transform (reads the LUT file if any), with `image`'s exposure, bits,
    /// dither and layer; `None` — a bake, which converts no image — leaves those at their
    /// defaults (the bake does not read them).
    ///
    /// # Errors
    /// Bad `--bits`, `--shaper` without `--lut`, an unreadable or malformed LUT.
    pub fn to_transform(&self, image: Option<&ImageOptions>) -> anyhow::Result<DisplayTransform> {
        let bits = match image.and_then(|i| i.bits) {
            None if self.display.needs_16_bit() => 16,
            None => 8,
            Some(b @ (8 | 16)) => b,
            Some(b) => bail!("--bits {b}: expected 8 or 16"),
        };
        let lut = match &self.lut {
            None => {
                if self.shaper.is_some() {
                    bail!("--shaper needs --lut (it shapes scene values for a LUT)");
                }
                None
            }
            Some(path) => {
                let cube = CubeFile::read(path)?;
                let placement = match (self.baked, self.shaper) {
                    (true, shaper) => LutPlacement::Baked(shaper.unwrap_or(default_shaper())),
                    (false, Some(shaper)) => LutPlacement::Scene(shaper),
                    (false, None) => LutPlacement::Display,
                };
                Some(LutGrade {
                    cube,
                    interpolation: self.lut_interpolation,
                    placement,
                })
            }
        };
        let defaults = DisplayTransform::default();
        Ok(DisplayTransform {
            exposure: image.map_or(defaults.exposure, |i| i.exposure.clone()),
            tone: self.tonemap.clone(),
            tone_on: self.tonemap_on,
            gamut: self.gamut_map,
            lut,
            display: self.display,
            bits,
            dither: image.map_or(defaults.dither, |i| !i.no_dither),
            layer: image.map_or(defaults.layer, |i| i.layer.clone()),
        })
    }
}

fn default_shaper() -> Shaper {
    Shaper::Log2 {
        min_stops: -10.0,
        max_stops: 6.5,
    }
}

/// Arguments of `unweave display`.
#[derive(Args, Debug)]
#[command(after_long_help = DISPLAY_HELP, after_help = "Run with --help for units, the option syntax and examples.")]
pub struct DisplayArgs {
    /// Scene-referred input EXR (any float/half layout, luminance in cd/m²).
    #[arg(value_name = "IN.exr")]
    pub input: PathBuf,
    /// Output: .png for srgb/bt1886/gamma2.2/hdr10/hlg, .exr for scrgb.
    #[arg(short, long, value_name = "OUT.png|OUT.exr")]
    pub output: PathBuf,
    /// Print nothing but errors and warnings (not the exposure used, nor the file written).
    // Before the flattened options: their help headings would otherwise cover it too.
    #[arg(long, short)]
    pub quiet: bool,
    /// The display transform options.
    #[command(flatten)]
    pub options: DisplayOptions,
}

pub fn check_output(path: &Path, display: &DisplayEncoding) -> anyhow::Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let want = if display.is_exr() { "exr" } else { "png" };
    if ext != want {
        bail!(
            "{}: --display {} writes {}; name the output *.{want}",
            path.display(),
            display_name(display),
            if display.is_exr() {
                "a half-float EXR"
            } else {
                "a PNG"
            }
        );
    }
    Ok(())
}

fn display_name(d: &DisplayEncoding) -> &'static str {
    match d {
        DisplayEncoding::Srgb => "srgb",
        DisplayEncoding::Bt1886 { .. } => "bt1886",
        DisplayEncoding::Gamma22 => "gamma2.2",
        DisplayEncoding::Hdr10 { .. } => "hdr10",
        DisplayEncoding::Hlg { .. } => "hlg",
        DisplayEncoding::Scrgb { .. } => "scrgb",
    }
}

/// Renders a display image from a scene-referred EXR file and writes it; prints the exposure
/// unless `quiet` (warnings always).
///
/// # Errors
/// Unreadable input, bad options, missing layers, unwritable output.
pub fn display_file(
    input: &Path,
    output: &Path,
    options: &DisplayOptions,
    quiet: bool,
) -> anyhow::Result<DisplayImage> {
    let transform = options.to_transform()?;
    check_output(output, &transform.display)?;
    check_writable(output)?;
    let image = read_exr(input)?;
    let out =
        render_to_display(&image, &transform).with_context(|| format!("{}", input.display()))?;
    if !quiet {
        note!("exposure: {}", out.exposure);
    }
    for w in &out.warnings {
        note!("warning: {w}");
    }
    out.write(output)?;
    Ok(out)
}

/// Runs `unweave display`.
pub fn run(args: DisplayArgs) -> anyhow::Result<()> {
    let mut files = vec![
        ("the input", args.input.as_path()),
        ("-o", args.output.as_path()),
    ];
    files.extend(args.options.transform.lut.as_deref().map(|p| ("--lut", p)));
    crate::cli::common::check_distinct(&files)?;
    display_file(&args.input, &args.output, &args.options, args.quiet)?;
    if !args.quiet {
        note!("wrote {}", args.output.display());
    }
    Ok(())
}

/// Arguments of `unweave lut`.
// `main.rs` wires `Command::Lut(cli::display::LutArgs)` → [`run_lut`]; until then unused.
#[derive(Args, Debug)]
#[command(after_help = "EXAMPLES:\n  \
unweave lut identity --size 33 -o strip.png            # grade strip.png in an image editor, then\n  \
unweave lut from-image strip.png -o look.cube\n  \
unweave display render.exr -o graded.png --lut look.cube      # applied to the encoded sRGB signal\n  \
unweave lut bake --tonemap agx -o agx.cube\n  \
unweave display render.exr -o agx.png --lut agx.cube --baked  # the same transform from the LUT")]
pub struct LutArgs {
    #[command(subcommand)]
    command: LutCommand,
    /// Print nothing but errors and warnings (not the file written).
    #[arg(long, short, global = true)]
    quiet: bool,
}

#[derive(Subcommand, Debug)]
enum LutCommand {
    /// Write the identity LUT as a 2-D strip image (Selan 2005) to grade in any image editor:
    /// N slices of N×N side by side (blue = slice, red = column, green = row).
    Identity {
        /// LUT size: lattice points per axis, 2–256 (N gives an N×N×N LUT, an N²×N-pixel strip;
        /// the .cube LUT_3D_SIZE). Not pixels.
        #[arg(long, value_name = "N", default_value_t = 32)]
        size: usize,
        /// Bits per sample of the strip PNG (8 or 16).
        #[arg(long, default_value_t = 16)]
        bits: u8,
        /// Output PNG.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Pack an edited identity strip back into a 3-D .cube LUT.
    FromImage {
        /// The edited strip PNG (N²×N pixels).
        input: PathBuf,
        /// Output .cube.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Bake tone curve, gamut map and encoding (and an optional --lut grade) into one LUT,
    /// indexed by --shaper values of exposed scene RGB in the display primaries.
    Bake {
        /// Output .cube.
        #[arg(short, long)]
        output: PathBuf,
        /// LUT size: lattice points per axis, 2–256 (N gives an N×N×N LUT; the .cube
        /// LUT_3D_SIZE). Not pixels.
        #[arg(long, value_name = "N", default_value_t = 33)]
        size: usize,
        /// Largest scene value, for drago.
        #[arg(long, default_value_t = 16.0)]
        scene_max: f64,
        /// The display transform to bake. Exposure, bits, dither and layer are options of an image
        /// conversion, not of the transform: give them where the LUT is applied.
        #[command(flatten)]
        options: TransformOptions,
    },
    /// Apply a LUT: to a PNG's code values (display-referred), or to an EXR as a baked LUT
    /// (exposure → shaper → LUT → signal).
    Apply {
        /// Input PNG or EXR.
        input: PathBuf,
        /// Output PNG.
        #[arg(short, long)]
        output: PathBuf,
        /// The display options (--lut is required). A PNG takes only --lut and
        /// --lut-interpolation; the others are for an EXR input.
        #[command(flatten)]
        options: DisplayOptions,
    },
}

/// `lut apply` to a PNG maps its code values through the LUT and nothing else: any other display
/// option given is refused by name rather than silently ignored.
fn refuse_options_a_png_lut_ignores(options: &DisplayOptions) -> anyhow::Result<()> {
    #[derive(clap::Parser)]
    struct Defaults {
        #[command(flatten)]
        options: DisplayOptions,
    }
    let d = <Defaults as clap::Parser>::try_parse_from(["apply"])
        .context("default display options")?
        .options;
    let (t, i, dt, di) = (&options.transform, &options.image, &d.transform, &d.image);
    // Exhaustive, so that an option added to either set must be placed here or the build fails.
    let ImageOptions {
        exposure: _,
        bits: _,
        no_dither: _,
        layer: _,
    } = i;
    let TransformOptions {
        tonemap: _,
        tonemap_on: _,
        gamut_map: _,
        lut: _,
        shaper: _,
        baked: _,
        lut_interpolation: _,
        display: _,
    } = t;
    // `--lut` and `--lut-interpolation` are what a PNG application uses.
    let ignored: Vec<&str> = [
        ("--exposure", i.exposure != di.exposure),
        ("--bits", i.bits != di.bits),
        ("--no-dither", i.no_dither != di.no_dither),
        ("--layer", i.layer != di.layer),
        ("--tonemap", t.tonemap != dt.tonemap),
        ("--tonemap-on", t.tonemap_on != dt.tonemap_on),
        ("--gamut-map", t.gamut_map != dt.gamut_map),
        ("--shaper", t.shaper != dt.shaper),
        ("--baked", t.baked != dt.baked),
        ("--display", t.display != dt.display),
    ]
    .into_iter()
    .filter_map(|(name, given)| given.then_some(name))
    .collect();
    if !ignored.is_empty() {
        bail!(
            "lut apply on a PNG only maps its code values through --lut (with --lut-interpolation); {} apply to an EXR input",
            ignored.join(", ")
        );
    }
    Ok(())
}

/// Runs `unweave lut`.
pub fn run_lut(args: LutArgs) -> anyhow::Result<()> {
    let quiet = args.quiet;
    match args.command {
        LutCommand::Identity { size, bits, output } => {
            if !(2..=256).contains(&size) {
                bail!("--size {size}: expected 2..=256");
            }
            if bits != 8 && bits != 16 {
                bail!("--bits {bits}: expected 8 or 16");
            }
            check_writable(&output)?;
            check_extension(&output, "png", "lut identity")?;
            let (w, h, rgb) = identity_strip(size, bits);
            write_png(&output, w, h, &rgb, bits, PngColour::Srgb)?;
            if !quiet {
                note!("wrote {} ({w}×{h}, {size}³ identity)", output.display());
            }
        }
        LutCommand::FromImage { input, output } => {
            crate::cli::common::check_distinct(&[("the strip", &input), ("-o", &output)])?;
            check_writable(&output)?;
            check_extension(&output, "cube", "lut from-image")?;
            let png = read_png(&input)?;
            let lut = lut_from_strip(&input, png.width, png.height, &png.rgb, png.bits)?;
            let title = format!(
                "from {}",
                input
                    .file_name()
                    .and_then(|n| n.to_str())
                    .unwrap_or("strip")
            );
            CubeFile {
                title: Some(title),
                lut1d: None,
                lut3d: Some(lut),
            }
            .write(&output)?;
            if !quiet {
                note!("wrote {}", output.display());
            }
        }
        LutCommand::Bake {
            output,
            size,
            scene_max,
            options,
        } => {
            if !(2..=256).contains(&size) {
                bail!("--size {size}: expected 2..=256");
            }
            if !(scene_max.is_finite() && scene_max > 0.0) {
                bail!("--scene-max {scene_max}: expected a positive scene value");
            }
            let mut options = options;
            let shaper = options.shaper.take().unwrap_or(default_shaper());
            if options.baked {
                bail!("--baked: the input of a bake must be an ordinary grade");
            }
            if let Some(grade) = options.lut.as_deref() {
                crate::cli::common::check_distinct(&[("--lut", grade), ("-o", &output)])?;
            }
            let transform = options.to_transform(None)?;
            check_writable(&output)?;
            check_extension(&output, "cube", "lut bake")?;
            let lut = bake_lut(&transform, shaper, size, scene_max);
            let title = format!(
                "unweave bake: {:?} on {}; apply with --baked --shaper {shaper}",
                transform.tone,
                display_name(&transform.display)
            );
            CubeFile {
                title: Some(title),
                lut1d: None,
                lut3d: Some(lut),
            }
            .write(&output)?;
            if !quiet {
                note!(
                    "wrote {} (apply with --lut {} --baked --shaper <the same shaper>)",
                    output.display(),
                    output.display()
                );
            }
        }
        LutCommand::Apply {
            input,
            output,
            options,
        } => {
            let Some(lut_path) = options.transform.lut.clone() else {
                bail!("unweave lut apply needs --lut FILE.cube")
            };
            crate::cli::common::check_distinct(&[
                ("the input", &input),
                ("-o", &output),
                ("--lut", &lut_path),
            ])?;
            check_writable(&output)?;
            let ext = input
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("")
                .to_ascii_lowercase();
            if ext == "png" {
                refuse_options_a_png_lut_ignores(&options)?;
                check_extension(&output, "png", "lut apply to a PNG")?;
                let png = read_png(&input)?;
                let cube = CubeFile::read(&lut_path)?;
                let max = f64::from((1u32 << png.bits) - 1);
                let rgb: Vec<u16> = png
                    .rgb
                    .chunks_exact(3)
                    .flat_map(|p| {
                        let v = DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])) / max;
                        let o = cube
                            .apply(v, options.transform.lut_interpolation)
                            .clamp(DVec3::ZERO, DVec3::ONE)
                            * max;
                        [o.x.round() as u16, o.y.round() as u16, o.z.round() as u16]
                    })
                    .collect();
                let colour = match png.cicp {
                    Some([9, 16, ..]) => PngColour::Bt2100Pq,
                    Some([9, 18, ..]) => PngColour::Bt2100Hlg,
                    Some([1, 1, ..]) => PngColour::Bt1886,
                    Some([1, 4, ..]) => PngColour::Gamma22,
                    _ => PngColour::Srgb,
                };
                write_png(&output, png.width, png.height, &rgb, png.bits, colour)?;
            } else {
                let mut options = options;
                options.transform.baked = true;
                display_file(&input, &output, &options, quiet)?;
            }
            if !quiet {
                note!("wrote {}", output.display());
            }
        }
    }
    Ok(())
}
