//! The `unweave` command line: one file per subcommand in `cli/`.

use clap::{Parser, Subcommand};

mod cli;

use cli::output::note;

/// unweave — a spectral path tracer for glTF 2.0 scenes, with an RGB comparison mode.
///
/// Renders are scene-referred: EXR pixels are linear RGB in the working space, scaled so that
/// luminance Y is in cd/m². Wavelengths are in nm (360–830).
#[derive(Parser)]
#[command(name = "unweave", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// The arguments are parsed once; boxing the large variant would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Render a glTF 2.0 scene to a scene-referred EXR (luminance in cd/m²).
    Render(cli::render::RenderArgs),
    /// Colorimetry without rendering: spectra → XYZ/Lab, colour-space conversion, ΔE.
    Color(cli::color::ColorArgs),
    /// Scene-referred EXR → display image (exposure, tone curve, gamut map, LUT, SDR/HDR encoding).
    Display(cli::display::DisplayArgs),
    /// 3D LUTs (.cube): identity, bake the display transform, apply to an image.
    Lut(cli::display::LutArgs),
    /// Write the scene for Mitsuba 3 (XML + PLY) for the radiometric cross-check.
    ExportMitsuba(cli::export_mitsuba::ExportMitsubaArgs),
    /// Render spectrally and in RGB with the same samples and report the ΔE2000 differences.
    Compare(cli::compare::CompareArgs),
    /// Build two reflectances that match under one illuminant and differ under others.
    Metamer(cli::metamer::MetamerArgs),
    /// Draw the 'Light and Color' chapter's figures (CMFs, chromaticity diagrams, gamuts, tone curves) from the library's data.
    Figure(cli::figure::FigureArgs),
    /// Merge the parts of a split render (--sample-range) into one EXR, weighted by their spp.
    Merge(cli::merge::MergeArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => cli::render::run(args),
        Command::Color(args) => cli::color::run(args),
        Command::Display(args) => cli::display::run(args),
        Command::Lut(args) => cli::display::run_lut(args),
        Command::ExportMitsuba(args) => cli::export_mitsuba::run(args),
        Command::Compare(args) => cli::compare::run(args),
        Command::Metamer(args) => cli::metamer::run(args),
        Command::Figure(args) => cli::figure::run(args),
        Command::Merge(args) => cli::merge::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            note!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
