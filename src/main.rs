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

/// The arguments, or exit: help and version as clap prints them; a usage error as one line
/// naming the argument and what was expected (clap's first line, whose tips and usage block
/// follow it on lines of their own), with a pointer to the subcommand's --help.
fn parse_arguments() -> Cli {
    use clap::error::ErrorKind;
    match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => match e.kind() {
            ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
            _ => {
                // clap's message up to its usage block: the error line, then the possible values
                // or a tip ("a similar subcommand exists") on lines of their own.
                let text = e.render().to_string();
                let message: Vec<&str> = text
                    .lines()
                    .take_while(|l| {
                        !l.starts_with("Usage:") && !l.starts_with("For more information")
                    })
                    .map(str::trim)
                    .filter(|l| !l.is_empty())
                    .collect();
                let mut joined = String::new();
                for line in &message {
                    if !joined.is_empty() {
                        joined.push_str(if joined.ends_with(':') { " " } else { "; " });
                    }
                    joined.push_str(line);
                }
                if joined.is_empty() {
                    joined = "error: invalid arguments".to_owned();
                }
                // The (sub)subcommand whose --help explains the argument.
                let args: Vec<String> = std::env::args().skip(1).collect();
                let mut path = vec!["unweave"];
                if e.kind() != ErrorKind::InvalidSubcommand {
                    if let Some(first) = args.first().filter(|a| !a.starts_with('-')) {
                        path.push(first);
                        if ["color", "lut"].contains(&first.as_str()) {
                            path.extend(
                                args.get(1)
                                    .filter(|a| !a.starts_with('-'))
                                    .map(String::as_str),
                            );
                        }
                    }
                }
                note!("{joined} (see `{} --help`)", path.join(" "));
                std::process::exit(2);
            }
        },
    }
}

fn main() -> std::process::ExitCode {
    let cli = parse_arguments();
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
