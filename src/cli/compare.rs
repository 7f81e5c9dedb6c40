//! `unweave compare`: render a scene spectrally and in RGB (one render per working space) with
//! the same seed, samples and exposure, and report where and by how much they differ.

use crate::cli::common::{resolution, DepthArgs, EnvironmentArgs, SamplingArgs, VariantArgs};
use crate::cli::output::note;
use anyhow::{bail, Context as _, Result};
use clap::Args;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;
use unweave::accel::Accel;
use unweave::color::{Observer, RgbSpace};
use unweave::compare::figure::{compose, HeatMap, Tile};
use unweave::compare::{
    delta_e_map, material_stats, xyz_image, CompareError, ExposureReport, ReferenceWhite, Report,
    RgbComparison, Summary, REFERENCE_WHITE_NOTE,
};
use unweave::display::{
    render_to_display, DisplayPixels, DisplayTransform, Exposure, ExposureInput,
};
use unweave::film::PixelFilter;
use unweave::integrator::{render, RenderOutput, RenderSettings};
use unweave::io::atomic::FileSet;
use unweave::io::exr::{write_exr, AttributeValue, ExrImage, ExrLayer};
use unweave::io::png::{write_png, PngColour};
use unweave::scene::{Camera, Environment, Scene};
use unweave::spectrum::carrier::{ColorContext, Rgb, Spectral};

/// Arguments of `unweave compare`.
#[derive(Args, Debug)]
#[command(
    after_long_help = "EXAMPLES:\n  unweave compare scenes/laser-screen.gltf -o out/laser\n  unweave compare scenes/colorchecker.gltf -o out/cc --lights A,F11 --working-space srgb,acescg,rec2020\n\nOUTPUT (in DIR, or DIR/<light>/ when several --lights are given): spectral.exr, rgb-<space>.exr\n(with a deltaE2000 layer), compare.png, report.json, report.md. ΔE00 is computed in CIELAB from\nthe two XYZ images after one shared exposure; the reference white is stated in the report."
)]
pub struct CompareArgs {
    /// glTF 2.0 scene (.gltf or .glb).
    pub scene: PathBuf,
    /// Output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Samples per pixel, the same for every render.
    #[arg(long, default_value_t = 64, allow_negative_numbers = true)]
    pub spp: u64,
    /// Resolution WxH (default: 384 wide at the camera's aspect ratio).
    #[arg(long, value_name = "WxH", allow_hyphen_values = true)]
    pub res: Option<String>,
    /// Sampler seed, the same for every render.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub depth: DepthArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    /// Working spaces of the RGB renders, comma-separated: srgb, acescg, rec2020, p3, …
    #[arg(long, value_delimiter = ',', default_value = "srgb")]
    pub working_space: Vec<String>,
    /// Replace the SPD of every light (punctual and emissive) by this spectrum: a built-in name
    /// (D65, A, F11, …), `laser` (the RGB laser projector), or a CSV path. Several,
    /// comma-separated, run one comparison each into DIR/<light>/.
    #[arg(long, value_delimiter = ',')]
    pub lights: Vec<String>,
    /// Shared exposure (as `unweave display --exposure`), resolved on the spectral render.
    #[arg(long, value_name = "METHOD", default_value = crate::cli::display::DEFAULT_EXPOSURE)]
    pub exposure: String,
    /// Camera by name or index.
    #[arg(long)]
    pub camera: Option<String>,
    /// Print nothing but errors and warnings (no progress bar, no summary of the ΔE00 maps).
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub environment: EnvironmentArgs,
    #[command(flatten)]
    pub variant: VariantArgs,
}

/// A file-name-safe form of a light reference (`F11`, `spectra/x.csv` → `x`).
fn slug(reference: &str) -> String {
    let base = Path::new(reference)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(reference);
    base.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Runs `unweave compare`.
pub fn run(args: CompareArgs) -> Result<()> {
    if args.spp == 0 || args.spp > 1 << 24 {
        bail!("--spp {}: must be 1–16777216", args.spp);
    }
    args.depth.check()?;
    args.sampling.check()?;
    if args.working_space.is_empty() {
        bail!("--working-space: give at least one space (srgb, acescg, rec2020, p3)");
    }
    let mut spaces = Vec::new();
    for name in &args.working_space {
        let s = RgbSpace::by_name(name.trim())
            .map_err(|e| anyhow::anyhow!("--working-space {name}: {e}"))?;
        spaces.push((name.trim().to_string(), s));
    }
    let exposure: Exposure = args.exposure.parse().map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut scene = Scene::load(&args.scene)?;
    scene.environment = args.environment.environment()?;
    args.variant.apply(&mut scene)?;
    let has_light = !scene.lights.is_empty()
        || scene.materials.iter().any(|m| m.is_emissive())
        || scene.environment.is_some();
    if !has_light {
        return Err(CompareError::NoLights {
            scene: args.scene.display().to_string(),
        }
        .into());
    }
    for w in &scene.warnings {
        note!("warning: {w}");
    }
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    let mut overrides = Vec::new();
    for l in &args.lights {
        let spd = unweave::metamer::resolve_illuminant(l.trim(), &cwd)
            .map_err(|e| anyhow::anyhow!("--lights {l}: {e}"))?;
        overrides.push((l.trim().to_string(), spd));
    }
    // Everything that can be refused without rendering is checked before the directory exists.
    let camera = scene.camera(args.camera.as_deref())?.clone();
    let size = resolution(args.res.as_deref(), &camera, 384)?;
    // The spectral render and every RGB render are held for the ΔE maps.
    crate::cli::common::check_film_memory(
        &args
            .res
            .as_ref()
            .map_or_else(|| "the default image".to_owned(), |r| format!("--res {r}")),
        size.0,
        size.1,
        crate::cli::common::bytes_per_pixel(0) * (1 + spaces.len() as u64),
        "--res or the number of --working-space",
    )?;
    let view = View {
        camera: &camera,
        size,
        spaces: &spaces,
        exposure: &exposure,
    };
    let pool = args.sampling.thread_pool()?;
    let mut created = Vec::new();
    let result = pool.install(|| compare_all(&args, &scene, &overrides, &view, &mut created));
    if result.is_err() {
        // A failed run leaves no empty directory of its own behind (`remove_dir` only removes
        // an empty one: files an earlier light's comparison completed stay).
        for dir in created.iter().rev() {
            let _ = std::fs::remove_dir(dir);
        }
    }
    result
}

/// What every comparison of one run shares.
struct View<'a> {
    camera: &'a Camera,
    size: (usize, usize),
    spaces: &'a [(String, &'static RgbSpace)],
    exposure: &'a Exposure,
}

/// Creates `dir` and its missing parents, appending each one this call made to `created`
/// (outermost first).
fn create_dir(dir: &Path, created: &mut Vec<PathBuf>) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!(
            "{}: is a file; -o names the directory to write the renders and the report into",
            dir.display()
        );
    }
    let mut missing: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
        .map(Path::to_path_buf)
        .collect();
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the output directory", dir.display()))?;
    missing.reverse();
    created.extend(missing);
    Ok(())
}

fn compare_all(
    args: &CompareArgs,
    scene: &Scene,
    overrides: &[(String, unweave::spectrum::Spectrum)],
    view: &View<'_>,
    created: &mut Vec<PathBuf>,
) -> Result<()> {
    if overrides.len() > 1 {
        // Each light's comparison goes to a directory named after it: two must not share one.
        for (k, (name, _)) in overrides.iter().enumerate() {
            if let Some((other, _)) = overrides[..k].iter().find(|(o, _)| slug(o) == slug(name)) {
                anyhow::bail!(
                    "--lights: `{other}` and `{name}` would both be compared into {}; give the spectra distinct file names",
                    args.output.join(slug(name)).display()
                );
            }
        }
    }
    create_dir(&args.output, created)?;
    // Every render and report of the run, put in place together once all are written.
    let mut files = FileSet::new();
    if overrides.is_empty() {
        compare_one(args, scene, view, None, &args.output, &mut files)?;
    } else if overrides.len() == 1 {
        let (name, spd) = &overrides[0];
        let s = recoloured(scene, spd);
        compare_one(args, &s, view, Some(name), &args.output, &mut files)?;
    } else {
        for (name, spd) in overrides {
            let dir = args.output.join(slug(name));
            create_dir(&dir, created)?;
            let s = recoloured(scene, spd);
            compare_one(args, &s, view, Some(name), &dir, &mut files)?;
        }
    }
    files.commit()?;
    Ok(())
}

/// The scene with every light's SPD replaced (photometric scale kept).
fn recoloured(scene: &Scene, spd: &unweave::spectrum::Spectrum) -> Scene {
    let mut s = scene.clone();
    for l in &mut s.lights {
        l.color.spectrum = Some(spd.clone());
    }
    for m in &mut s.materials {
        if m.is_emissive() {
            m.emission.spectrum = Some(spd.clone());
        }
    }
    // A uniform environment takes the test light's SPD too; a map keeps its texels' colours.
    if let Some(Environment::Uniform(env)) = &mut s.environment {
        env.spectrum = Some(spd.clone());
    }
    s
}

fn describe_light(l: &unweave::scene::PunctualLight) -> String {
    let lum = ColorContext::rec709_luminance(l.color.rgb) * l.intensity;
    let unit = match l.kind {
        unweave::scene::PunctualKind::Directional => "lx",
        _ => "cd",
    };
    let spd = if l.color.spectrum.is_some() {
        "SPD"
    } else {
        "RGB colour"
    };
    format!("{} ({lum:.1} {unit}, {spd})", l.name)
}

/// An emissive material as the report lists it: name, luminance (factor × strength, before any
/// emissive texture) and whether it has a spectrum.
fn describe_emissive(m: &unweave::scene::Material) -> String {
    let lum = ColorContext::rec709_luminance(m.emission.rgb);
    let spd = if m.emission.spectrum.is_some() {
        "SPD"
    } else {
        "RGB colour"
    };
    format!("{} (emissive surface, {lum:.1} cd/m², {spd})", m.name)
}

fn to_exr(
    out: &RenderOutput,
    space: &RgbSpace,
    mode: &str,
    args: &CompareArgs,
    delta_e: Option<&[f64]>,
) -> ExrImage {
    let channel = |name: &str, f: &dyn Fn(usize) -> f32| {
        (
            name.to_owned(),
            (0..out.rgb.len()).map(f).collect::<Vec<f32>>(),
        )
    };
    let mut layers = vec![
        ExrLayer::new(
            "",
            vec![
                channel("R", &|i| out.rgb[i].x),
                channel("G", &|i| out.rgb[i].y),
                channel("B", &|i| out.rgb[i].z),
            ],
        ),
        ExrLayer::new("material_id", vec![channel("ID", &|i| out.material_id[i])]),
    ];
    if let Some(d) = delta_e {
        layers.push(ExrLayer::new(
            "deltaE2000",
            vec![channel("Y", &|i| d[i] as f32)],
        ));
    }
    ExrImage {
        width: out.width,
        height: out.height,
        layers,
        chromaticities: Some(unweave::io::exr::chromaticities_of(space)),
        white_luminance: Some(1.0),
        attributes: vec![
            ("unweave:spp".into(), AttributeValue::I32(out.spp as i32)),
            (
                "unweave:seed".into(),
                AttributeValue::Text(args.seed.to_string()),
            ),
            ("unweave:mode".into(), AttributeValue::Text(mode.into())),
            (
                "unweave:workingSpace".into(),
                AttributeValue::Text(space.name.clone()),
            ),
            (
                "unweave:scene".into(),
                AttributeValue::Text(args.scene.display().to_string()),
            ),
            (
                "unweave:units".into(),
                AttributeValue::Text("linear working-space RGB, luminance Y in cd/m^2".into()),
            ),
        ],
        half: false,
    }
}

/// The display-transformed tile (RGB8) of an EXR image at a fixed exposure scale.
fn display_tile(image: &ExrImage, scale: f64) -> Result<Vec<u8>> {
    let t = DisplayTransform {
        exposure: Exposure::Nits(1.0 / scale),
        dither: false,
        bits: 8,
        ..DisplayTransform::default()
    };
    let d = render_to_display(image, &t)?;
    match d.pixels {
        DisplayPixels::Png { rgb, .. } => Ok(rgb.iter().map(|v| (*v).min(255) as u8).collect()),
        DisplayPixels::Exr(_) => bail!("the default display transform should give PNG pixels"),
    }
}

fn compare_one(
    args: &CompareArgs,
    scene: &Scene,
    view: &View<'_>,
    lights_override: Option<&String>,
    dir: &Path,
    files: &mut FileSet,
) -> Result<()> {
    let (camera, spaces, exposure) = (view.camera, view.spaces, view.exposure);
    let (width, height) = view.size;
    let accel = Accel::build(&scene.positions, &scene.triangles);
    let settings = RenderSettings {
        width,
        height,
        sample_start: 0,
        sample_end: args.spp,
        seed: args.seed,
        max_depth: args.depth.max_depth,
        rr_depth: args.depth.rr_depth,
        filter: PixelFilter::Box,
        sampler: args.sampling.sampler_kind(),
        light_sampling: args.sampling.triangle_sampling(),
        light_selection: args.sampling.light_selection(),
        ray_batches: unweave::integrator::RayBatches::Auto,
    };
    let observer = Observer::cie1931_2();
    let total = (width * height) as u64 * args.spp * (1 + spaces.len() as u64);
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(crate::cli::common::progress_style(
        "{spinner} [{elapsed_precise}] {msg} {wide_bar} {percent}% {rate}, ETA {eta}",
    ));
    let cancel = AtomicBool::new(false);
    let progress = |n: u64| bar.inc(n);

    // -- spectral reference, stored in the first working space --
    let (first_name, first_space) = &spaces[0];
    let spectral_ctx = ColorContext::new(first_space, observer);
    bar.set_message("spectral");
    let t0 = Instant::now();
    let spectral = render::<Spectral>(
        scene,
        &accel,
        &spectral_ctx,
        camera,
        &settings,
        &progress,
        &cancel,
    );
    let spectral_seconds = t0.elapsed().as_secs_f64();
    let spectral_xyz = xyz_image(&spectral, &spectral_ctx);

    // -- one shared exposure, from the spectral render --
    let luminance: Vec<f64> = spectral_xyz.iter().map(|c| c.y).collect();
    // `auto:lighting` divides by the first-hit albedo, which every render keeps.
    let k = first_space.luminance_coefficients();
    let albedo_luminance: Vec<f64> = spectral
        .albedo
        .iter()
        .map(|a| k.dot(a.as_dvec3()))
        .collect();
    let choice = exposure
        .resolve(&ExposureInput {
            luminance_cd_m2: &luminance,
            albedo_luminance: Some(&albedo_luminance),
        })
        .map_err(anyhow::Error::new)?;
    if choice.nothing_to_meter {
        note!(
            "warning: the spectral render is black (its lights reach nothing the camera sees): --exposure {exposure} has nothing to meter; {choice} is used"
        );
    }
    let white = ReferenceWhite::from_exposure_scale(choice.scale)?;

    let spectral_exr = to_exr(&spectral, first_space, "spectral", args, None);
    files.write_with(&dir.join("spectral.exr"), |f| write_exr(f, &spectral_exr))?;
    let mut tiles_rgb = vec![(
        format!("spectral ({first_name})"),
        display_tile(&spectral_exr, choice.scale)?,
    )];
    let mut maps = Vec::new();
    let names: Vec<String> = scene.materials.iter().map(|m| m.name.clone()).collect();
    let mut comparisons = Vec::new();
    for (name, space) in spaces {
        let ctx = ColorContext::new(space, observer);
        bar.set_message(format!("rgb {name}"));
        let t = Instant::now();
        let out = render::<Rgb>(scene, &accel, &ctx, camera, &settings, &progress, &cancel);
        let seconds = t.elapsed().as_secs_f64();
        let xyz = xyz_image(&out, &ctx);
        let de = delta_e_map(&spectral_xyz, &xyz, &white)?;
        let surface = spectral
            .material_id
            .iter()
            .zip(&de)
            .filter(|(id, _)| **id >= 0.0)
            .map(|(_, d)| *d);
        let summary = Summary::of(surface);
        let materials = material_stats(
            &spectral.material_id,
            &names,
            &spectral_xyz,
            &xyz,
            &de,
            &white,
        );
        let file = format!("rgb-{}.exr", slug(name));
        let exr = to_exr(&out, space, "rgb", args, Some(&de));
        files.write_with(&dir.join(&file), |f| write_exr(f, &exr))?;
        tiles_rgb.push((format!("rgb {name}"), display_tile(&exr, choice.scale)?));
        maps.push((format!("ΔE00 {name}"), de));
        comparisons.push(RgbComparison {
            working_space: name.clone(),
            file,
            render_seconds: seconds,
            delta_e_2000: summary,
            materials,
        });
    }
    bar.finish_and_clear();

    // -- compare.png --
    let tiles: Vec<Tile<'_>> = tiles_rgb
        .iter()
        .map(|(label, px)| Tile {
            label: label.clone(),
            rgb8: px,
        })
        .collect();
    let heat: Vec<HeatMap<'_>> = maps
        .iter()
        .map(|(label, d)| HeatMap {
            label: label.clone(),
            delta_e: d,
        })
        .collect();
    let fig = compose(width, height, &tiles, &heat);
    let rgb16: Vec<u16> = fig.rgb8.iter().map(|v| u16::from(*v)).collect();
    files.write_with(&dir.join("compare.png"), |f| {
        write_png(f, fig.width, fig.height, &rgb16, 8, PngColour::Srgb)
    })?;

    // -- report --
    let report = Report {
        scene: args.scene.display().to_string(),
        width,
        height,
        spp: args.spp,
        seed: args.seed,
        max_depth: args.depth.max_depth,
        rr_depth: args.depth.rr_depth,
        sampler: args.sampling.sampler_name(),
        light_sampling: args.sampling.light_sampling_name(),
        light_selection: args.sampling.light_selection_name(),
        observer: observer.name().to_string(),
        lights_override: lights_override.cloned(),
        lights: scene
            .lights
            .iter()
            .map(describe_light)
            .chain(
                scene
                    .materials
                    .iter()
                    .filter(|m| m.is_emissive())
                    .map(describe_emissive),
            )
            .collect(),
        exposure: ExposureReport {
            method: args.exposure.clone(),
            scale_per_cd_m2: choice.scale,
            ev100: choice.ev100(),
        },
        reference_white: white,
        reference_white_note: REFERENCE_WHITE_NOTE.to_string(),
        spectral_file: "spectral.exr".into(),
        spectral_render_seconds: spectral_seconds,
        rgb: comparisons,
    };
    let json = serde_json::to_string_pretty(&report).context("report serialisation")?;
    files.write(&dir.join("report.json"), |w| {
        use std::io::Write;
        writeln!(w, "{json}")
    })?;
    let md = report.to_markdown();
    files.write(&dir.join("report.md"), |w| {
        use std::io::Write;
        write!(w, "{md}")
    })?;
    if !args.quiet {
        note!("{}", dir.display());
        for r in &report.rgb {
            note!(
                "  {}: ΔE00 mean {:.3}, median {:.3}, p95 {:.3}, max {:.3} (colour scale 0–{})",
                r.working_space,
                r.delta_e_2000.mean,
                r.delta_e_2000.median,
                r.delta_e_2000.p95,
                r.delta_e_2000.max,
                fig.scale_max
            );
        }
    }
    Ok(())
}
