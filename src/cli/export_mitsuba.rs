//! `unweave export-mitsuba`: glTF scene → Mitsuba 3 XML + binary PLY meshes, for the radiometric
//! cross-check (`docs/crosscheck.md`). The writer is `unweave::io::mitsuba`.

use crate::cli::common::{resolution, DepthArgs, EnvironmentArgs, VariantArgs};
use crate::cli::output::note;
use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use unweave::io::mitsuba::{build, write, ExportOptions, SpectraMode};
use unweave::scene::Scene;

/// How colours are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SpectraArg {
    /// Every reflectance and emission as the exact sampled spectrum unweave uses.
    Explicit,
    /// RGB-only colours as Mitsuba `rgb` (Mitsuba's own uplifting); measured spectra stay explicit.
    Rgb,
}

/// Arguments of `unweave export-mitsuba`.
#[derive(Args, Debug)]
#[command(
    after_long_help = "EXAMPLES:\n  unweave export-mitsuba scenes/cornell-box.gltf -o /tmp/cbox --spp 64 --res 256x256\n  python3 -c \"import mitsuba as mi; mi.set_variant('scalar_spectral'); mi.Bitmap(mi.render(mi.load_file('/tmp/cbox/scene.xml'))).write('m.exr')\"\n\nUNITS: the film is XYZ with a box filter; its Y equals unweave's luminance in cd/m^2\n(explicit emission spectra are scaled by 1/MI_CIE_Y_NORMALIZATION = 106.75026; see docs/crosscheck.md).\nThe XML declares $spp, $width, $height, $max_depth and $rr_depth defaults that mi.load_file(..., spp=N) overrides."
)]
pub struct ExportMitsubaArgs {
    /// glTF 2.0 scene (.gltf or .glb).
    pub scene: PathBuf,
    /// Output directory (created): scene.xml, meshes/*.ply, export.json.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Samples per pixel written as the XML default.
    #[arg(long, default_value_t = 64, allow_negative_numbers = true)]
    pub spp: u32,
    /// Film resolution WxH (default: the camera's aspect ratio, 512 wide, as `unweave render`).
    #[arg(long, value_name = "WxH", allow_hyphen_values = true)]
    pub res: Option<String>,
    #[command(flatten)]
    pub depth: DepthArgs,
    /// How colours are written (a mode, not a folder): explicit spectra, or Mitsuba's own
    /// uplifting of RGB colours.
    #[arg(long, value_name = "MODE", value_enum, default_value_t = SpectraArg::Explicit)]
    pub spectra: SpectraArg,
    /// Camera by name or index (default: the first).
    #[arg(long)]
    pub camera: Option<String>,
    /// Exit with an error when the export is not comparable (approximated or dropped features).
    #[arg(long)]
    pub strict: bool,
    #[command(flatten)]
    pub environment: EnvironmentArgs,
    #[command(flatten)]
    pub variant: VariantArgs,
    /// Print nothing but errors and warnings (not the summary of what was written).
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `unweave export-mitsuba`.
pub fn run(args: ExportMitsubaArgs) -> Result<()> {
    if args.spp == 0 {
        bail!("--spp 0: must be at least 1");
    }
    args.depth.check()?;
    if args.output.exists() && !args.output.is_dir() {
        bail!(
            "{}: is a file; -o names the directory to write scene.xml and meshes/ into",
            args.output.display()
        );
    }
    let mut scene = Scene::load(&args.scene)?;
    scene.environment = args.environment.environment()?;
    args.variant.apply(&mut scene)?;
    for w in &scene.warnings {
        note!("warning: {w}");
    }
    let camera = scene.camera(args.camera.as_deref())?.clone();
    let (width, height) = resolution(args.res.as_deref(), &camera, 512)?;
    let opts = ExportOptions {
        spp: args.spp,
        width,
        height,
        max_depth: args.depth.max_depth,
        rr_depth: args.depth.rr_depth,
        spectra: match args.spectra {
            SpectraArg::Explicit => SpectraMode::Explicit,
            SpectraArg::Rgb => SpectraMode::Rgb,
        },
    };
    let export = build(&scene, &camera, &opts);
    let xml = write(&export, &opts, &args.output)?;
    for w in &export.warnings {
        note!("warning: {w}");
    }
    let summary = format!(
        "{}: {} meshes, {} textures, {} punctual lights, {width}x{height}, {} spp, max depth {}, --spectra {}; {}",
        xml.display(),
        export.meshes.len(),
        export.textures.len(),
        scene.lights.len(),
        args.spp,
        args.depth.max_depth,
        opts.spectra.name(),
        if export.comparable {
            "comparable".to_owned()
        } else {
            format!(
                "NOT comparable ({} warnings{})",
                export.warnings.len(),
                if export.approximations.is_empty() {
                    String::new()
                } else {
                    format!(", approximated materials: {}", export.approximations.join(", "))
                }
            )
        }
    );
    if !args.quiet {
        note!("{summary}");
    }
    if args.strict && !export.comparable {
        bail!(
            "{}: the export is not comparable (see the warnings above)",
            args.scene.display()
        );
    }
    Ok(())
}
