//! `unweave figure`: draws the 'Light and Color' chapter's figures from the library's own data.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use unweave::color::Observer;
use unweave::figure::{write_figure, Figure, FigureOptions, ImageFormat};

const AFTER_HELP: &str = "\
Figures (NAME):
  spds                 Fig. 8.3: SPDs of a green laser, an RGB laser projector showing white, and D65
  photometric          Fig. 8.4: photopic V(λ), scotopic V′(λ) dashed
  rgb-cmfs             Fig. 8.5: Stiles & Burch 1955 r̄ḡb̄, negative lobes included
  xyz-cmfs             Fig. 8.6: CIE 1931 2° x̄ȳz̄ (and --observer, dashed)
  chromaticity         Fig. 8.8: CIE 1931 xy diagram: locus in nm, purple line, sRGB gamut, D65, colour fill
  ucs-gamuts           Figs. 8.9/8.12: CIE 1976 u′v′ with sRGB, DCI-P3, ACEScg, Rec.2020 and their whites
  laser-screen         Fig. 8.10: screen reflectance above laser and D65 SPDs, reflected fractions printed
  banana               Fig. 8.11: the banana reflectance
  tone-curves          every tone operator, scene value → display value, log x, 0.18 marked
  tone-transforms      Fig. 8.15: one HDR render through clip, Reinhard, Hable filmic, Frostbite (2×2)
  dominant-wavelength  dominant/complementary wavelength and excitation purity on the xy diagram
  all                  every figure into the folder -o DIR (as DIR/NAME.svg, or .png with --format png)

Examples:
  unweave figure chromaticity -o chromaticity.svg
  unweave figure xyz-cmfs --observer cie1964-10 -o cmfs.png --size 1200x700
  unweave figure tone-transforms -o tone.png --spp 256
  unweave figure all -o docs/figures/";

/// Arguments of `unweave figure`.
#[derive(Args, Debug)]
#[command(after_help = AFTER_HELP)]
pub struct FigureArgs {
    /// Figure name (listed below), or `all`.
    pub name: String,
    /// Output: FILE.svg or FILE.png; for `all`, a folder (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Image size in pixels, WxH (default per figure, e.g. 900x560; diagrams 800x800).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Observer drawn beside CIE 1931 2° in xyz-cmfs and used for the diagrams' locus:
    /// cie1931-2, cie1964-10, cie2015-2, cie2015-10, judd-vos-1978.
    #[arg(long, default_value = "cie1931-2")]
    pub observer: String,
    /// Folder with laser-projector.csv, laser-screen.csv and banana.csv.
    #[arg(long, default_value = "scenes/spectra")]
    pub spectra: PathBuf,
    /// For `all`: file format of every figure (svg or png); tone-transforms is always png.
    #[arg(long, default_value = "svg")]
    pub format: String,
    /// tone-transforms: tone-map this scene-referred EXR instead of rendering.
    #[arg(long)]
    pub hdr: Option<PathBuf>,
    /// tone-transforms: render this glTF scene (default: the built-in Cornell box).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// tone-transforms: samples per pixel of the render.
    #[arg(long, default_value_t = 64)]
    pub spp: u64,
    /// tone-transforms: render width and height in pixels.
    #[arg(long, default_value_t = 320)]
    pub render_size: usize,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("{s:?}: expected WxH, e.g. 900x560"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|n| (50..=16384).contains(n))
            .ok_or_else(|| format!("{s:?}: width and height must be whole numbers 50–16384"))
    };
    Ok((parse(w)?, parse(h)?))
}

fn write_one(figure: Figure, options: &FigureOptions, path: &Path) -> Result<()> {
    write_figure(figure, options, path)?;
    eprintln!("{}: {}", path.display(), figure.summary());
    Ok(())
}

/// Runs `unweave figure`.
pub fn run(args: FigureArgs) -> Result<()> {
    let observer = Observer::by_name(&args.observer).context("--observer")?;
    if args.spp == 0 || args.spp > 1 << 20 {
        bail!("--spp {}: must be 1–1048576", args.spp);
    }
    if !(8..=4096).contains(&args.render_size) {
        bail!("--render-size {}: must be 8–4096", args.render_size);
    }
    let options = FigureOptions {
        size: args.size,
        observer,
        spectra_dir: args.spectra.clone(),
        hdr_image: args.hdr.clone(),
        scene: args.scene.clone(),
        render_size: args.render_size,
        spp: args.spp,
    };
    if args.name.trim().eq_ignore_ascii_case("all") {
        let format = match args.format.to_ascii_lowercase().as_str() {
            "svg" => ImageFormat::Svg,
            "png" => ImageFormat::Png,
            other => bail!("--format {other:?}: expected svg or png"),
        };
        std::fs::create_dir_all(&args.output)
            .with_context(|| format!("{}: cannot create the folder", args.output.display()))?;
        let mut failed = Vec::new();
        for figure in Figure::ALL {
            // A 2×2 grid of renders is a raster image: PNG even when the rest is SVG.
            let ext = if figure == Figure::ToneTransforms {
                "png"
            } else {
                format.extension()
            };
            let path = args.output.join(format!("{}.{ext}", figure.name()));
            if let Err(e) = write_one(figure, &options, &path) {
                eprintln!("error: {}: {e:#}", figure.name());
                failed.push(figure.name());
            }
        }
        if !failed.is_empty() {
            bail!(
                "{} of {} figures failed: {}",
                failed.len(),
                Figure::ALL.len(),
                failed.join(", ")
            );
        }
        return Ok(());
    }
    let figure = Figure::from_name(&args.name)?;
    write_one(figure, &options, &args.output)
}
