//! `unweave merge`: combine the parts of a split render (`unweave render --sample-range`) into
//! one EXR, weighted by their spp (see `unweave::io::merge` for the checks and the rounding).

use crate::cli::output::note;
use anyhow::{bail, Result};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `unweave merge`.
#[derive(Args, Debug)]
#[command(
    after_long_help = "EXAMPLE:\n  unweave render scene.gltf --seed 1 --sample-range 0..32  -o part_0.exr\n  unweave render scene.gltf --seed 1 --sample-range 32..64 -o part_1.exr\n  unweave merge part_0.exr part_1.exr -o scene.exr      # = unweave render scene.gltf --seed 1 --spp 64\n\nThe parts must come from the same scene, settings, seed and version, with disjoint sample\nranges; the merged pixel is Σ mean_i·spp_i / Σ spp_i (f64), equal to the single render to f32\nrounding. depth and material_id come from the part that starts lowest."
)]
pub struct MergeArgs {
    /// The parts (EXR files written by `unweave render --sample-range`).
    #[arg(required = true, value_name = "PART.exr")]
    pub parts: Vec<PathBuf>,
    /// The merged EXR (written atomically; nothing is written on error).
    #[arg(short, long, value_name = "OUT.exr")]
    pub output: PathBuf,
    /// Print nothing but errors and warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `unweave merge`.
pub fn run(args: MergeArgs) -> Result<()> {
    let output = crate::cli::common::file_identity(&args.output);
    if let Some(part) = args
        .parts
        .iter()
        .find(|p| crate::cli::common::file_identity(p) == output)
    {
        bail!(
            "{}: the output is also a part; write the merge to another file",
            part.display()
        );
    }
    crate::cli::common::check_writable(&args.output)?;
    crate::cli::common::check_extension(&args.output, "exr", "merge")?;
    let merged = unweave::io::merge::merge_files(&args.parts, &args.output)?;
    for w in &merged.warnings {
        note!("warning: {w}");
    }
    if !args.quiet {
        let spp: u64 = merged.ranges.iter().map(|(a, b)| b - a).sum();
        let ranges: Vec<String> = merged
            .ranges
            .iter()
            .map(|(a, b)| format!("{a}..{b}"))
            .collect();
        let n = merged.ranges.len();
        note!(
            "{}: {}x{}, {n} {} (samples {}), {spp} spp",
            args.output.display(),
            merged.image.width,
            merged.image.height,
            if n == 1 { "part" } else { "parts" },
            ranges.join(", ")
        );
    }
    Ok(())
}
