//! `unweave metamer`: build a pair of reflectances that match under one illuminant and differ as
//! much as possible under others (metameric-black construction, see `unweave::metamer`).

use anyhow::{bail, Context as _, Result};
use clap::Args;
use glam::DVec3;
use std::path::{Path, PathBuf};
use unweave::color::delta_e::delta_e_2000;
use unweave::color::xyz::xyz_to_xy;
use unweave::color::{Observer, RgbSpace};
use unweave::io::atomic::FileSet;
use unweave::metamer::{
    construct, curves_svg, fit_target, resolve_illuminant, sample_on_grid, spectrum_csv,
    two_patch_scene, Colorimeter, IlluminantRow, MetamerSettings, LASER_PROJECTOR_CSV,
};
use unweave::spectrum::Spectrum;

/// The starting reflectance when neither --from nor --target-xyz is given.
pub const DEFAULT_FROM: &str = "colorchecker:neutral_6_5";

/// Arguments of `unweave metamer`.
#[derive(Args, Debug)]
#[command(
    after_long_help = "EXAMPLES:\n  unweave metamer --under D65 -o out/metamer\n  unweave metamer --under D65 --against A,F11 --from colorchecker:moderate_red -o out/red\n  unweave metamer --under D65 --target-xyz 30 25 10 -o out/target\n\nOUTPUT (in DIR): spectra/metamer-1.csv and spectra/metamer-2.csv (380–780 nm, 5 nm), curves.svg,\nmetamers.gltf (the pair under the reference and under the first test illuminant), metamer.json\nand metamer.md (xy, CIELAB and ΔE00 under each illuminant). XYZ are relative: the perfect white\nhas Y = 100 under each illuminant."
)]
pub struct MetamerArgs {
    /// Reference illuminant under which the two curves match (built-in name, `laser`, or CSV).
    #[arg(long)]
    pub under: String,
    /// Test illuminants under which they should differ, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "A,F11,laser")]
    pub against: Vec<String>,
    /// Starting reflectance (built-in `colorchecker:<patch>`, `constant:<v>` or a CSV); default
    /// colorchecker:neutral_6_5.
    #[arg(long, conflicts_with = "target_xyz")]
    pub from: Option<String>,
    /// Starting colour as XYZ under the reference (perfect white Y = 100): a smooth reflectance
    /// is fitted to it.
    #[arg(long, num_args = 3, value_names = ["X", "Y", "Z"], allow_negative_numbers = true)]
    pub target_xyz: Option<Vec<f64>>,
    /// Output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Seed of the random search (the result is deterministic for a seed); 0 by default, as for
    /// `unweave render --seed`.
    #[arg(long, default_value_t = MetamerSettings::default().seed)]
    pub seed: u64,
    /// Observer: cie1931-2, cie1964-10, …
    #[arg(long, default_value = "cie1931-2")]
    pub observer: String,
}

fn write_text(files: &mut FileSet, path: &Path, text: &str) -> Result<()> {
    files.write(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())
    })?;
    Ok(())
}

/// The scene reference of an illuminant (built-in name kept, files copied into `spectra/`).
fn scene_spd(
    reference: &str,
    base: &Path,
    spectra_dir: &Path,
    files: &mut FileSet,
) -> Result<String> {
    let lower = reference.to_ascii_lowercase();
    if lower == "laser" || lower == "laser-projector" {
        write_text(
            files,
            &spectra_dir.join("laser-projector.csv"),
            LASER_PROJECTOR_CSV,
        )?;
        return Ok("spectra/laser-projector.csv".into());
    }
    if unweave::spectrum::builtin::lookup(reference)?.is_some() {
        return Ok(reference.to_string());
    }
    let src = base.join(reference);
    let name = src
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("illuminant.csv")
        .to_string();
    let text = unweave::io::bounded::read_text_bounded(&src, unweave::io::bounded::MAX_TEXT_BYTES)
        .with_context(|| format!("{}: cannot read", src.display()))?;
    write_text(files, &spectra_dir.join(&name), &text)?;
    Ok(format!("spectra/{name}"))
}

/// Runs `unweave metamer`.
pub fn run(args: MetamerArgs) -> Result<()> {
    let observer =
        Observer::by_name(&args.observer).map_err(|e| anyhow::anyhow!("--observer: {e}"))?;
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    let under = resolve_illuminant(args.under.trim(), &cwd)
        .map_err(|e| anyhow::anyhow!("--under {}: {e}", args.under))?;
    let reference = Colorimeter::new(args.under.trim(), &under, observer)
        .map_err(|e| anyhow::anyhow!("--under {}: {e}", args.under))?;
    if args.against.is_empty() {
        bail!("--against: give at least one test illuminant");
    }
    let mut tests = Vec::new();
    for name in &args.against {
        let s = resolve_illuminant(name.trim(), &cwd)
            .map_err(|e| anyhow::anyhow!("--against {name}: {e}"))?;
        tests.push(
            Colorimeter::new(name.trim(), &s, observer)
                .map_err(|e| anyhow::anyhow!("--against {name}: {e}"))?,
        );
    }

    let (first_name, first) = match (&args.from, &args.target_xyz) {
        (_, Some(t)) => {
            let t = DVec3::new(t[0], t[1], t[2]);
            if !t.is_finite() {
                bail!("--target-xyz: expected three finite numbers");
            }
            let r = fit_target(t, &reference).map_err(|e| anyhow::anyhow!("--target-xyz: {e}"))?;
            (
                format!(
                    "smooth fit to XYZ {} {} {} under {}",
                    t.x, t.y, t.z, args.under
                ),
                r,
            )
        }
        (from, None) => {
            let name = from.as_deref().unwrap_or(DEFAULT_FROM);
            let s = Spectrum::from_reference(name, &cwd)
                .map_err(|e| anyhow::anyhow!("--from {name}: {e}"))?;
            (name.to_string(), sample_on_grid(&s))
        }
    };
    let pair = construct(
        &first_name,
        &first,
        &reference,
        &tests,
        &MetamerSettings {
            seed: args.seed,
            ..MetamerSettings::default()
        },
    )?;

    // -- table --
    let srgb = RgbSpace::srgb();
    let mut rows = Vec::new();
    for (role, c) in
        std::iter::once(("reference", &reference)).chain(tests.iter().map(|t| ("test", t)))
    {
        let (x1, x2) = (c.xyz(&pair.first), c.xyz(&pair.second));
        let (l1, l2) = (c.lab(&pair.first), c.lab(&pair.second));
        rows.push(IlluminantRow {
            illuminant: c.name.clone(),
            role: role.into(),
            xy_first: xyz_to_xy(x1).to_array(),
            xy_second: xyz_to_xy(x2).to_array(),
            lab_first: l1.to_array(),
            lab_second: l2.to_array(),
            delta_e_2000: delta_e_2000(l1, l2),
        });
    }
    let mut md = format!(
        "# unweave metamer\n\nFirst curve: {first_name}. Metamer under **{}** built from smooth metameric blacks ({} cosines, null space of observer × illuminant), maximising the sum of ΔE00 under {}. Largest |d²r/dλ²| of the metamer: {:.2e} nm⁻².\n\n| illuminant | role | xy (1) | xy (2) | L*a*b* (1) | L*a*b* (2) | ΔE00 |\n| --- | --- | --- | --- | --- | --- | ---: |\n",
        args.under,
        unweave::metamer::BASIS_SIZE,
        args.against.join(", "),
        pair.max_second_derivative_per_nm2
    );
    for r in &rows {
        md.push_str(&format!(
            "| {} | {} | {:.4}, {:.4} | {:.4}, {:.4} | {:.2}, {:.2}, {:.2} | {:.2}, {:.2}, {:.2} | {:.3} |\n",
            r.illuminant,
            r.role,
            r.xy_first[0],
            r.xy_first[1],
            r.xy_second[0],
            r.xy_second[1],
            r.lab_first[0],
            r.lab_first[1],
            r.lab_first[2],
            r.lab_second[0],
            r.lab_second[1],
            r.lab_second[2],
            r.delta_e_2000
        ));
    }

    // -- files -- (put in place together, once all are written)
    let mut files = FileSet::new();
    if args.output.exists() && !args.output.is_dir() {
        bail!(
            "{}: is a file; -o names the directory to write the spectra and the report into",
            args.output.display()
        );
    }
    let spectra = args.output.join("spectra");
    std::fs::create_dir_all(&spectra)
        .with_context(|| format!("{}: cannot create the directory", spectra.display()))?;
    let command = format!(
        "unweave metamer --under {} --against {} {} --seed {}",
        args.under,
        args.against.join(","),
        match (&args.from, &args.target_xyz) {
            (_, Some(t)) => format!("--target-xyz {} {} {}", t[0], t[1], t[2]),
            (Some(f), None) => format!("--from {f}"),
            (None, None) => format!("--from {DEFAULT_FROM} (default)"),
        },
        args.seed
    );
    let note = |what: &str| {
        vec![
            format!(
                "generated by `{command}` (unweave {}); do not edit",
                env!("CARGO_PKG_VERSION")
            ),
            what.to_string(),
            format!(
                "Metamers under {} for the {} observer: same XYZ there (ΔE00 {:.2e}).",
                args.under,
                observer.name(),
                rows[0].delta_e_2000
            ),
            "Reflectance factor 0-1, 380-780 nm at 5 nm (linear interpolation, end values held)."
                .into(),
        ]
    };
    write_text(
        &mut files,
        &spectra.join("metamer-1.csv"),
        &spectrum_csv(
            &note(&format!("Curve 1: {first_name}, resampled.")),
            "metamer_1",
            &pair.first,
        ),
    )?;
    write_text(
        &mut files,
        &spectra.join("metamer-2.csv"),
        &spectrum_csv(
            &note("Curve 2: curve 1 plus a smooth metameric black, optimised for the largest summed ΔE00 under the test illuminants."),
            "metamer_2",
            &pair.second,
        ),
    )?;
    let first_label = format!("1: {first_name}");
    write_text(
        &mut files,
        &args.output.join("curves.svg"),
        &curves_svg(
            &format!(
                "Metamers under {} (ΔE00 under {}: {:.2})",
                args.under, tests[0].name, rows[1].delta_e_2000
            ),
            (first_label.as_str(), &pair.first),
            ("2: metamer", &pair.second),
        ),
    )?;
    let d65 = Colorimeter::new("D65", &resolve_illuminant("D65", &cwd)?, observer)?;
    let fallback = |r: &[f64]| {
        let rgb = srgb.xyz_to_rgb * (d65.xyz(r) / 100.0);
        let c = rgb.clamp(DVec3::ZERO, DVec3::ONE);
        [
            (c.x * 1e4).round() / 1e4,
            (c.y * 1e4).round() / 1e4,
            (c.z * 1e4).round() / 1e4,
        ]
    };
    let ref_spd = scene_spd(args.under.trim(), &cwd, &spectra, &mut files)?;
    let test_spd = scene_spd(args.against[0].trim(), &cwd, &spectra, &mut files)?;
    let gltf = two_patch_scene(
        "spectra/metamer-1.csv",
        "spectra/metamer-2.csv",
        [
            (args.under.trim(), &ref_spd),
            (args.against[0].trim(), &test_spd),
        ],
        [fallback(&pair.first), fallback(&pair.second)],
    );
    write_text(&mut files, &args.output.join("metamers.gltf"), &gltf)?;
    let json = serde_json::json!({
        "command": command,
        "first": first_name,
        "under": args.under,
        "against": args.against,
        "observer": observer.name(),
        "objective_sum_delta_e_2000": pair.objective,
        "max_second_derivative_per_nm2": pair.max_second_derivative_per_nm2,
        "basis_cosines": unweave::metamer::BASIS_SIZE,
        "illuminants": rows,
    });
    write_text(
        &mut files,
        &args.output.join("metamer.json"),
        &(serde_json::to_string_pretty(&json)? + "\n"),
    )?;
    write_text(&mut files, &args.output.join("metamer.md"), &md)?;
    files.commit()?;
    crate::cli::output::stdout(&md)
}
