//! `unweave figure`: draws the 'Light and Color' chapter's figures from the library's own data.

use crate::cli::output::note;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use unweave::color::Observer;
use unweave::figure::{write_figure, Figure, FigureOptions, ImageFormat};

/// The figure list and examples under `--help`, from the library's own names and summaries.
fn after_help() -> String {
    let mut text = String::from("Figures (NAME):\n");
    for f in Figure::ALL {
        text.push_str(&format!("  {:<20} {}\n", f.name(), f.summary()));
    }
    text.push_str(&format!(
        "  {:<20} every figure into the folder -o DIR (DIR/NAME.svg, or .png with --format png)\n",
        "all"
    ));
    text.push_str(
        "\nExamples:\n  unweave figure chromaticity -o chromaticity.svg\n  \
         unweave figure xyz-cmfs --observer cie1964-10 -o cmfs.png --size 1200x700\n  \
         unweave figure tone-transforms -o tone.png --spp 256\n  \
         unweave figure all -o docs/figures/\n",
    );
    text
}

/// Arguments of `unweave figure`.
#[derive(Args, Debug)]
#[command(after_help = after_help())]
pub struct FigureArgs {
    /// Figure name (listed below), or `all`.
    pub name: String,
    /// Output: FILE.svg or FILE.png; for `all`, a folder (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output image size in pixels, WIDTHxHEIGHT, 50–16384 each (default per figure, e.g.
    /// 900x560; diagrams 800x800). Not the LUT lattice size of `unweave lut --size`.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Observer drawn beside CIE 1931 2° in xyz-cmfs and used for the diagrams' locus:
    /// cie1931-2, cie1964-10, cie2015-2, cie2015-10, judd-vos-1978.
    #[arg(long, default_value = "cie1931-2")]
    pub observer: String,
    /// Folder (a directory path) to read laser-projector.csv, laser-screen.csv and banana.csv
    /// from [default: the built-in copies of the repository's scenes/spectra/]. Not the colour
    /// mode of `unweave export-mitsuba --spectra`.
    #[arg(long, value_name = "DIR")]
    pub spectra: Option<PathBuf>,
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
    /// tone-transforms: width and height of the square render, in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 320)]
    pub render_size: usize,
    /// Print nothing but errors and warnings (not the line per figure written).
    #[arg(long, short)]
    pub quiet: bool,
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

fn write_one(figure: Figure, options: &FigureOptions, path: &Path, quiet: bool) -> Result<()> {
    write_figure(figure, options, path)?;
    if !quiet {
        note!("{}: {}", path.display(), figure.summary());
    }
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
            if let Err(e) = write_one(figure, &options, &path, args.quiet) {
                note!("error: {}: {e:#}", figure.name());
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
    crate::cli::common::check_writable(&args.output)?;
    write_one(figure, &options, &args.output, args.quiet)
}
