//! `unweave render`: glTF scene → scene-referred EXR (luminance in cd/m²), with a PNG preview.

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;
use unweave::accel::Accel;
use unweave::color::{Observer, RgbSpace};
use unweave::film::PixelFilter;
use unweave::integrator::{render, RenderOutput, RenderSettings};
use unweave::io::exr::{write_exr, AttributeValue, ExrImage, ExrLayer};
use unweave::scene::Scene;
use unweave::spectrum::carrier::{Carrier, ColorContext, RenderMode, Rgb, Spectral};

/// The built-in default scene: Mitsuba 3's `cornell_box()` (see scenes/README.md).
const CORNELL_BOX_GLTF: &[u8] = include_bytes!("../../scenes/cornell-box.gltf");

/// Render mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Hero-wavelength spectral rendering (4 wavelengths per path, 360–830 nm).
    Spectral,
    /// Three channels in the working space, as most renderers do.
    Rgb,
}

/// Pixel filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FilterArg {
    /// 1-pixel box (Mitsuba's `box`).
    Box,
    /// Gaussian, σ = 0.5 px, truncated at 1.5 px.
    Gaussian,
}

/// Auxiliary output layers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AovArg {
    /// First-hit base colour (working RGB, 0–1): layer `albedo` (R, G, B).
    Albedo,
    /// First-hit shading normal, world space: layer `normal` (X, Y, Z).
    Normal,
    /// First-hit distance in scene units: layer `depth` (Z).
    Depth,
    /// Material index of the first hit (−1 for none): layer `material_id` (ID).
    MaterialId,
}

/// Arguments of `unweave render`.
#[derive(Args, Debug)]
#[command(
    after_long_help = "EXAMPLES:\n  unweave render                                 # the built-in Cornell box → render.exr\n  unweave render scene.gltf -o out.exr --spp 256 --png out.png\n  unweave render scene.glb --mode rgb --working-space acescg --res 1280x720\n\nUNITS: EXR pixels are linear RGB in the working space, scaled so that luminance Y is in cd/m²\n(whiteLuminance = 1). Lights follow glTF: point/spot intensity in candela, directional in lux,\nemission = emissiveFactor × emissiveStrength in cd/m²."
)]
pub struct RenderArgs {
    /// glTF 2.0 scene (.gltf or .glb); without it, the built-in Cornell box (Mitsuba's cornell_box()).
    pub scene: Option<PathBuf>,
    /// Output EXR (scene-referred, linear, Y in cd/m²).
    #[arg(short, long, default_value = "render.exr")]
    pub output: PathBuf,
    /// Spectral (hero wavelengths) or RGB rendering.
    #[arg(long, value_enum, default_value_t = ModeArg::Spectral)]
    pub mode: ModeArg,
    /// Samples per pixel.
    #[arg(long, default_value_t = 64)]
    pub spp: u64,
    /// Render only the sample indices START..END (for splitting a frame; spp is then END−START).
    #[arg(long, value_name = "START..END")]
    pub sample_range: Option<String>,
    /// Resolution WxH in pixels (default: the camera's aspect ratio, 512 wide).
    #[arg(long, value_name = "WxH")]
    pub res: Option<String>,
    /// Seed of the deterministic sampler (same seed and spp → the same image, on any machine).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Longest path as Mitsuba counts it: 1 = directly visible emission, 2 = direct light, …
    #[arg(long, default_value_t = 8)]
    pub max_depth: u32,
    /// Depth from which Russian roulette may stop paths (Mitsuba's rr_depth).
    #[arg(long, default_value_t = 5)]
    pub rr_depth: u32,
    /// Pixel filter.
    #[arg(long, value_enum, default_value_t = FilterArg::Box)]
    pub filter: FilterArg,
    /// Camera by name or index (default: the first; a framing camera if the scene has none).
    #[arg(long)]
    pub camera: Option<String>,
    /// Working space of the film and EXR (and of RGB-mode arithmetic): srgb, acescg, rec2020, p3.
    #[arg(long, default_value = "srgb")]
    pub working_space: String,
    /// Observer for the spectral → XYZ projection: cie1931-2, cie1964-10, cie2015-2, cie2015-10.
    #[arg(long, default_value = "cie1931-2")]
    pub observer: String,
    /// Store the EXR as 16-bit half floats (default: 32-bit float).
    #[arg(long)]
    pub half: bool,
    /// Extra EXR layers, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub aov: Vec<AovArg>,
    /// Also write a quick sRGB preview PNG (log-average auto exposure, Reinhard curve).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Write timing and counters as JSON (render_seconds, load_seconds, build_seconds, …).
    #[arg(long)]
    pub stats: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

fn parse_res(s: &str) -> Result<(usize, usize)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--res {s}: expected WxH, e.g. 640x480"))?;
    let w: usize = w
        .trim()
        .parse()
        .with_context(|| format!("--res {s}: width `{w}` is not a whole number"))?;
    let h: usize = h
        .trim()
        .parse()
        .with_context(|| format!("--res {s}: height `{h}` is not a whole number"))?;
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        bail!("--res {s}: width and height must be 1–16384 pixels");
    }
    Ok((w, h))
}

fn parse_range(s: &str) -> Result<(u64, u64)> {
    let (a, b) = s
        .split_once("..")
        .with_context(|| format!("--sample-range {s}: expected START..END, e.g. 0..64"))?;
    let a: u64 = a
        .trim()
        .parse()
        .with_context(|| format!("--sample-range {s}: `{a}` is not a whole number"))?;
    let b: u64 = b
        .trim()
        .parse()
        .with_context(|| format!("--sample-range {s}: `{b}` is not a whole number"))?;
    if b <= a {
        bail!("--sample-range {s}: END must be greater than START");
    }
    Ok((a, b))
}

/// Output directory must exist and be writable before hours of rendering.
fn check_writable(path: &Path) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        bail!(
            "{}: the output directory {} does not exist",
            path.display(),
            dir.display()
        );
    }
    let probe = dir.join(format!(".unweave-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("{}: the output directory is not writable", path.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Runs `unweave render`.
pub fn run(args: RenderArgs) -> Result<()> {
    check_writable(&args.output)?;
    if let Some(p) = &args.png {
        check_writable(p)?;
    }
    if args.spp == 0 || args.spp > 1 << 24 {
        bail!("--spp {}: must be 1–16777216", args.spp);
    }
    if args.max_depth == 0 {
        bail!("--max-depth 0: must be at least 1 (1 = directly visible emission)");
    }
    let working = RgbSpace::by_name(&args.working_space)
        .map_err(|e| anyhow::anyhow!("--working-space: {e}"))?;
    let observer =
        Observer::by_name(&args.observer).map_err(|e| anyhow::anyhow!("--observer: {e}"))?;
    let (sample_start, sample_end) = match &args.sample_range {
        Some(r) => parse_range(r)?,
        None => (0, args.spp),
    };

    let t_load = Instant::now();
    let scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::load_from_slice(
            CORNELL_BOX_GLTF,
            Path::new("cornell-box.gltf (built-in)"),
            Path::new("."),
        )?,
    };
    let load_seconds = t_load.elapsed().as_secs_f64();
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let camera = scene.camera(args.camera.as_deref())?.clone();
    let (width, height) = match &args.res {
        Some(r) => parse_res(r)?,
        None => {
            let aspect = camera
                .aspect_ratio
                .filter(|a| a.is_finite() && *a > 0.0)
                .unwrap_or(1.0);
            (512, ((512.0 / aspect).round() as usize).max(1))
        }
    };
    let t_build = Instant::now();
    let accel = Accel::build(&scene.positions, &scene.triangles);
    let build_seconds = t_build.elapsed().as_secs_f64();

    let settings = RenderSettings {
        width,
        height,
        sample_start,
        sample_end,
        seed: args.seed,
        max_depth: args.max_depth,
        rr_depth: args.rr_depth,
        filter: match args.filter {
            FilterArg::Box => PixelFilter::Box,
            FilterArg::Gaussian => PixelFilter::Gaussian,
        },
    };
    let ctx = ColorContext::new(working, observer);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let total = (width * height) as u64 * (sample_end - sample_start);
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {percent}% {human_pos}/{human_len} samples, {per_sec}, ETA {eta}")
            .expect("valid template"),
    );
    let cancel = AtomicBool::new(false);
    let progress = |n: u64| bar.inc(n);
    let t_render = Instant::now();
    let mode = match args.mode {
        ModeArg::Spectral => RenderMode::Spectral,
        ModeArg::Rgb => RenderMode::Rgb,
    };
    let out = pool.install(|| match mode {
        RenderMode::Spectral => {
            render::<Spectral>(&scene, &accel, &ctx, &camera, &settings, &progress, &cancel)
        }
        RenderMode::Rgb => {
            render::<Rgb>(&scene, &accel, &ctx, &camera, &settings, &progress, &cancel)
        }
    });
    let render_seconds = t_render.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let paths = (width * height) as f64 * (sample_end - sample_start) as f64;
    let paths_per_second = paths / render_seconds.max(1e-9);

    let exr = to_exr(&args, &scene, &out, working, mode, &ctx, render_seconds);
    write_exr(&args.output, &exr)?;
    if let Some(png) = &args.png {
        crate::cli::preview::write_preview(png, &out, working)?;
    }
    eprintln!(
        "{}: {width}x{height}, {} spp, {} mode, render {render_seconds:.2} s (load {load_seconds:.2} s, BVH {build_seconds:.2} s), {:.2} M paths/s{}",
        args.output.display(),
        out.spp,
        mode.name(),
        paths_per_second / 1e6,
        if out.invalid_samples > 0 { format!(", {} invalid samples dropped", out.invalid_samples) } else { String::new() }
    );
    if let Some(stats) = &args.stats {
        let json = serde_json::json!({
            "render_seconds": render_seconds,
            "load_seconds": load_seconds,
            "build_seconds": build_seconds,
            "paths_per_second": paths_per_second,
            "triangles": scene.triangles.len(),
            "invalid_samples": out.invalid_samples,
            "width": width,
            "height": height,
            "spp": out.spp,
            "mode": mode.name(),
            "threads": pool.current_num_threads(),
        });
        unweave::io::atomic::write_atomically(stats, |w| {
            use std::io::Write;
            writeln!(
                w,
                "{}",
                serde_json::to_string_pretty(&json).expect("serialisable")
            )
        })?;
    }
    let _ = <Spectral as Carrier>::MODE;
    Ok(())
}

fn to_exr(
    args: &RenderArgs,
    scene: &Scene,
    out: &RenderOutput,
    working: &RgbSpace,
    mode: RenderMode,
    ctx: &ColorContext,
    render_seconds: f64,
) -> ExrImage {
    let channel = |name: &str, f: &dyn Fn(usize) -> f32| {
        (
            name.to_owned(),
            (0..out.rgb.len()).map(f).collect::<Vec<f32>>(),
        )
    };
    let mut layers = vec![ExrLayer::new(
        "",
        vec![
            channel("R", &|i| out.rgb[i].x),
            channel("G", &|i| out.rgb[i].y),
            channel("B", &|i| out.rgb[i].z),
        ],
    )];
    for aov in &args.aov {
        layers.push(match aov {
            AovArg::Albedo => ExrLayer::new(
                "albedo",
                vec![
                    channel("R", &|i| out.albedo[i].x),
                    channel("G", &|i| out.albedo[i].y),
                    channel("B", &|i| out.albedo[i].z),
                ],
            ),
            AovArg::Normal => ExrLayer::new(
                "normal",
                vec![
                    channel("X", &|i| out.normal[i].x),
                    channel("Y", &|i| out.normal[i].y),
                    channel("Z", &|i| out.normal[i].z),
                ],
            ),
            AovArg::Depth => ExrLayer::new(
                "depth",
                vec![channel("Z", &|i| {
                    if out.depth[i].is_finite() {
                        out.depth[i]
                    } else {
                        f32::MAX
                    }
                })],
            ),
            AovArg::MaterialId => {
                ExrLayer::new("material_id", vec![channel("ID", &|i| out.material_id[i])])
            }
        });
    }
    let p = working.primaries_xy;
    let w = working.white_xy;
    let xy = |v: glam::DVec2| [v.x as f32, v.y as f32];
    let _ = ctx;
    ExrImage {
        width: out.width,
        height: out.height,
        layers,
        chromaticities: Some([xy(p[0]), xy(p[1]), xy(p[2]), xy(w)]),
        white_luminance: Some(1.0),
        attributes: vec![
            ("unweave:spp".into(), AttributeValue::I32(out.spp as i32)),
            (
                "unweave:sampleStart".into(),
                AttributeValue::I32(
                    args.sample_range
                        .as_deref()
                        .and_then(|r| parse_range(r).ok())
                        .map_or(0, |r| r.0 as i32),
                ),
            ),
            (
                "unweave:seed".into(),
                AttributeValue::Text(args.seed.to_string()),
            ),
            (
                "unweave:mode".into(),
                AttributeValue::Text(mode.name().into()),
            ),
            (
                "unweave:workingSpace".into(),
                AttributeValue::Text(working.name.clone()),
            ),
            (
                "unweave:observer".into(),
                AttributeValue::Text(args.observer.clone()),
            ),
            (
                "unweave:scene".into(),
                AttributeValue::Text(scene.source.display().to_string()),
            ),
            (
                "unweave:maxDepth".into(),
                AttributeValue::I32(args.max_depth as i32),
            ),
            (
                "unweave:renderSeconds".into(),
                AttributeValue::F64(render_seconds),
            ),
            (
                "unweave:invalidSamples".into(),
                AttributeValue::I32(out.invalid_samples.min(i32::MAX as u64) as i32),
            ),
            (
                "unweave:version".into(),
                AttributeValue::Text(env!("CARGO_PKG_VERSION").into()),
            ),
            (
                "unweave:units".into(),
                AttributeValue::Text("linear working-space RGB, luminance Y in cd/m^2".into()),
            ),
        ],
        half: args.half,
    }
}
