//! `unweave render`: glTF scene → scene-referred EXR (luminance in cd/m²), with a PNG preview.

use crate::cli::common::{
    bytes_per_pixel, check_extension, check_film_memory, check_writable, progress_style,
    resolution, DepthArgs, EnvironmentArgs, SamplingArgs, VariantArgs,
};
use crate::cli::output::note;
use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use unweave::accel::Accel;
use unweave::color::{Observer, RgbSpace};
use unweave::film::PixelFilter;
use unweave::integrator::{Film, RenderOutput, RenderSettings, Renderer};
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
    /// First-hit distance in scene units: layer `depth` (Z); 3.4e38 (the largest f32) where the
    /// camera ray hits nothing.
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
    #[arg(long, default_value_t = 64, allow_negative_numbers = true)]
    pub spp: u64,
    /// Render only the sample indices START..END (for splitting a frame; spp is then END−START,
    /// so --spp is refused beside it).
    #[arg(long, value_name = "START..END", conflicts_with = "spp")]
    pub sample_range: Option<String>,
    /// Resolution WxH in pixels (default: the camera's aspect ratio, 512 wide).
    #[arg(long, value_name = "WxH", allow_hyphen_values = true)]
    pub res: Option<String>,
    /// Seed of the deterministic sampler (same seed and spp → the same image, on any machine).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub depth: DepthArgs,
    /// Pixel filter.
    #[arg(long, value_enum, default_value_t = FilterArg::Box)]
    pub filter: FilterArg,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    /// Camera by name or index (default: the first; a framing camera if the scene has none).
    #[arg(long)]
    pub camera: Option<String>,
    #[command(flatten)]
    pub environment: EnvironmentArgs,
    #[command(flatten)]
    pub variant: VariantArgs,
    /// Working space of the film and EXR (and of RGB-mode arithmetic): srgb, acescg, rec2020, p3.
    /// acescg's white is not D65: colours are Bradford-adapted to it, so the EXR's luminance is
    /// exact for neutrals and within a few per cent for saturated colours.
    #[arg(long, default_value = "srgb")]
    pub working_space: String,
    /// Observer for the spectral → XYZ projection: cie1931-2, cie1964-10, cie2015-2, cie2015-10,
    /// judd-vos-1978.
    #[arg(long, default_value = "cie1931-2")]
    pub observer: String,
    /// Store the EXR as 16-bit half floats (default: 32-bit float).
    #[arg(long)]
    pub half: bool,
    /// Extra EXR layers, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub aov: Vec<AovArg>,
    /// Also write a display-referred PNG through the scene-to-screen transform (options below,
    /// as in `unweave display`).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// In spectral mode, also write the radiance as N equal bands over 360–830 nm, in
    /// W·sr⁻¹·m⁻²·nm⁻¹, as spectral OpenEXR channels `S0.<λ>nm` (Fichet, Pacanowski & Wilkie 2021).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub spectral_bands: usize,
    /// Write a resumable checkpoint every SECONDS, beside the output with the extension `.ckpt`
    /// (`-o out.exr` → `out.ckpt`).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub checkpoint: Option<f64>,
    /// Continue a checkpointed render of the same scene and settings up to --spp.
    #[arg(long, value_name = "STATE")]
    pub resume: Option<PathBuf>,
    /// Write timing, counters and the sampling settings as JSON (render_seconds, load_seconds,
    /// build_seconds (the BVH), lights_seconds (light hierarchy, material and wavelength
    /// tables), paths_per_second, triangles, invalid_samples, threads, max_depth,
    /// rr_depth, sampler, light_sampling, light_selection, seed, …).
    #[arg(long)]
    pub stats: Option<PathBuf>,
    /// No progress bar (warnings, errors, the one-line summary of the render and, with --png,
    /// the exposure used are still printed).
    #[arg(long, short)]
    pub quiet: bool,
    /// Options of the --png display transform.
    #[command(flatten)]
    pub display: crate::cli::display::DisplayOptions,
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
    // The sample indices of a pixel are those of --spp: at most 2^24 (which keeps them exact in
    // the EXR's int header attributes and in f32 sample weights).
    if b > MAX_SPP {
        bail!("--sample-range {s}: END must be at most {MAX_SPP} (the largest --spp)");
    }
    Ok((a, b))
}

/// Set by the first SIGINT/SIGTERM: finish the pass in flight, write what is done, stop.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            // Second signal: leave at once, without touching the output.
            note!("\ninterrupted twice: exiting without writing");
            std::process::exit(130);
        }
        note!("\ninterrupt: finishing the samples in flight and writing the image (press Ctrl-C again to quit at once)");
    });
}

/// Largest sample count, and largest END of --sample-range.
const MAX_SPP: u64 = 1 << 24;

/// The 64-bit FNV-1a offset basis, the hash of no bytes.
const FNV_OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a, 64 bit: a stable hash of the scene bytes and every setting that changes pixels.
fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Runs `unweave render`.
pub fn run(mut args: RenderArgs) -> Result<()> {
    // `--aov albedo,albedo` asks for one layer.
    let mut seen = Vec::new();
    args.aov.retain(|a| {
        let first = !seen.contains(a);
        seen.push(*a);
        first
    });
    check_writable(&args.output)?;
    check_extension(&args.output, "exr", "render")?;
    for p in [&args.png, &args.stats].into_iter().flatten() {
        check_writable(p)?;
    }
    let mut files = vec![("-o", args.output.as_path())];
    files.extend(args.scene.as_deref().map(|p| ("the scene", p)));
    files.extend(args.png.as_deref().map(|p| ("--png", p)));
    files.extend(args.stats.as_deref().map(|p| ("--stats", p)));
    // Inputs that an output could overwrite, and the checkpoint the render writes.
    let environment = &args.environment;
    files.extend(
        environment
            .environment_map
            .as_deref()
            .map(|p| ("--environment-map", p)),
    );
    let spectrum_file = environment
        .environment_spectrum
        .as_deref()
        .map(Path::new)
        .filter(|p| p.is_file());
    files.extend(spectrum_file.map(|p| ("--environment-spectrum", p)));
    let checkpoint_path = args.output.with_extension("ckpt");
    if args.checkpoint.is_some() {
        files.push(("the checkpoint", checkpoint_path.as_path()));
    }
    crate::cli::common::check_distinct(&files)?;
    if let Some(png) = &args.png {
        // The preview's options are checked before the render, not after it.
        let transform = args.display.to_transform()?;
        crate::cli::display::check_output(png, &transform.display)?;
        if transform.exposure.needs_albedo() && !args.aov.contains(&AovArg::Albedo) {
            bail!("--png with --exposure auto:lighting: it meters on the albedo layer; add --aov albedo");
        }
    }
    args.sampling.check()?;
    if args.spp == 0 || args.spp > MAX_SPP {
        bail!("--spp {}: must be 1–{MAX_SPP}", args.spp);
    }
    args.depth.check()?;
    if args.spectral_bands > 0 && (args.mode != ModeArg::Spectral || args.spectral_bands > 470) {
        bail!(
            "--spectral-bands {}: needs --mode spectral and 1–470 bands",
            args.spectral_bands
        );
    }
    if let Some(c) = args.checkpoint {
        if !(c.is_finite() && c > 0.0) {
            bail!("--checkpoint {c}: expected a positive number of seconds");
        }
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
    let (mut scene, scene_bytes) = match &args.scene {
        Some(path) => {
            // Read once: the bytes are both parsed and hashed into the checkpoint's identity.
            let bytes = unweave::scene::read_scene_bytes(path)?;
            let base_dir = path.parent().unwrap_or(Path::new("."));
            (Scene::load_from_slice(&bytes, path, base_dir)?, bytes)
        }
        None => (
            Scene::load_from_slice(
                CORNELL_BOX_GLTF,
                Path::new("cornell-box.gltf (built-in)"),
                Path::new("."),
            )?,
            CORNELL_BOX_GLTF.to_vec(),
        ),
    };
    scene.environment = args.environment.environment()?;
    args.variant.apply(&mut scene)?;
    let load_seconds = t_load.elapsed().as_secs_f64();
    for w in &scene.warnings {
        note!("warning: {w}");
    }
    let camera = scene.camera(args.camera.as_deref())?.clone();
    let (width, height) = resolution(args.res.as_deref(), &camera, 512)?;
    check_film_memory(
        &args
            .res
            .as_ref()
            .map_or_else(|| "the default image".to_owned(), |r| format!("--res {r}")),
        width,
        height,
        bytes_per_pixel(args.spectral_bands),
        if args.spectral_bands > 0 {
            "--res or --spectral-bands"
        } else {
            "--res"
        },
    )?;
    let settings_text = format!(
        "v{} mode={:?} res={width}x{height} seed={} max_depth={} rr_depth={} filter={:?} sampler={:?} light_sampling={:?} light_selection={:?} camera={:?} working={} observer={} bands={} environment={} variant={:?}",
        env!("CARGO_PKG_VERSION"), args.mode, args.seed, args.depth.max_depth, args.depth.rr_depth, args.filter, args.sampling.sampler, args.sampling.light_sampling, args.sampling.light_selection, args.camera, working.name, args.observer, args.spectral_bands, args.environment.describe(), args.variant.variant
    );
    let settings_hash = format!(
        "{:016x}",
        fnv1a(
            settings_text.as_bytes(),
            fnv1a(&scene_bytes, FNV_OFFSET_BASIS)
        )
    );

    let t_build = Instant::now();
    let accel = Accel::build(&scene.positions, &scene.triangles);
    let build_seconds = t_build.elapsed().as_secs_f64();

    let settings = RenderSettings {
        width,
        height,
        sample_start,
        sample_end,
        seed: args.seed,
        max_depth: args.depth.max_depth,
        rr_depth: args.depth.rr_depth,
        filter: match args.filter {
            FilterArg::Box => PixelFilter::Box,
            FilterArg::Gaussian => PixelFilter::Gaussian,
        },
        sampler: args.sampling.sampler_kind(),
        light_sampling: args.sampling.triangle_sampling(),
        light_selection: args.sampling.light_selection(),
        ray_batches: unweave::integrator::RayBatches::Auto,
    };
    let ctx = ColorContext::new(working, observer);
    let mode = match args.mode {
        ModeArg::Spectral => RenderMode::Spectral,
        ModeArg::Rgb => RenderMode::Rgb,
    };
    let mut film = match &args.resume {
        Some(state) => {
            let limit = checkpoint::size_limit(width, height, args.spectral_bands);
            let (film, next) = checkpoint::read(state, &settings_hash, limit)?;
            if next != sample_start + film.spp || film.width != width || film.height != height {
                bail!(
                    "{}: the checkpoint does not continue this render's sample range",
                    state.display()
                );
            }
            if film.spp >= sample_end - sample_start {
                note!(
                    "{}: already has {} spp; writing the image",
                    state.display(),
                    film.spp
                );
            }
            film
        }
        None => Film::new(width, height, args.spectral_bands),
    };
    let pool = args.sampling.thread_pool()?;
    let first_sample = sample_start + film.spp;
    let total = (width * height) as u64 * (sample_end - first_sample.min(sample_end));
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(progress_style(
        "{spinner} [{elapsed_precise}] {wide_bar} {percent}% {human_pos}/{human_len} samples, {rate}, ETA {eta}",
    ));
    install_interrupt_handler();
    let t_render = Instant::now();
    let job = Progressive {
        scene: &scene,
        accel: &accel,
        ctx: &ctx,
        camera: &camera,
        settings: &settings,
        first_sample,
        bar: &bar,
        checkpoint_every_s: args.checkpoint,
        checkpoint_path: &checkpoint_path,
        settings_hash: &settings_hash,
    };
    let lights_seconds = pool.install(|| match mode {
        RenderMode::Spectral => job.run::<Spectral>(&mut film),
        RenderMode::Rgb => job.run::<Rgb>(&mut film),
    })?;
    let render_seconds = t_render.elapsed().as_secs_f64() - lights_seconds;
    bar.finish_and_clear();
    let interrupted = INTERRUPTED.load(Ordering::SeqCst);
    if args.checkpoint.is_some() || interrupted {
        checkpoint::write(
            &checkpoint_path,
            &film,
            sample_start + film.spp,
            &settings_hash,
        )?;
    }
    let out = match mode {
        RenderMode::Spectral => film.output::<Spectral>(&ctx),
        RenderMode::Rgb => film.output::<Rgb>(&ctx),
    };
    let rendered = (width * height) as f64 * (sample_start + film.spp - first_sample) as f64;
    let paths_per_second = rendered / render_seconds.max(1e-9);

    let mut exr = to_exr(&args, &scene, &out, working, mode, render_seconds);
    exr.attributes.push((
        "unweave:settingsHash".into(),
        AttributeValue::Text(settings_hash.clone()),
    ));
    if film.spectral_bands > 0 {
        add_spectral_layers(&mut exr, &film);
    }
    write_exr(&args.output, &exr)?;
    if let Some(png) = &args.png {
        // The render is kept: a preview that fails (an exposure the image makes unusable) says so.
        // The exposure line is part of the summary, which `-q` keeps.
        crate::cli::display::display_file(&args.output, png, &args.display, false).with_context(
            || {
                format!(
                    "{}: no preview written ({} is written and complete)",
                    png.display(),
                    args.output.display()
                )
            },
        )?;
    }
    note!(
        "{}: {width}x{height}, {} spp, {} mode, render {render_seconds:.2} s (load {load_seconds:.2} s, BVH {build_seconds:.2} s, lights {lights_seconds:.2} s), {:.2} M paths/s{}",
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
            "lights_seconds": lights_seconds,
            "paths_per_second": paths_per_second,
            "triangles": scene.triangles.len(),
            "invalid_samples": out.invalid_samples,
            "width": width,
            "height": height,
            "spp": out.spp,
            "mode": mode.name(),
            "threads": pool.current_num_threads(),
            "max_depth": args.depth.max_depth,
            "rr_depth": args.depth.rr_depth,
            "sampler": args.sampling.sampler_name(),
            "light_sampling": args.sampling.light_sampling_name(),
            "light_selection": args.sampling.light_selection_name(),
            "seed": args.seed,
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
    if interrupted {
        bail!(
            "interrupted after {} of {} spp: wrote {} (and the checkpoint {}; continue with --resume)",
            film.spp,
            sample_end - sample_start,
            args.output.display(),
            checkpoint_path.display()
        );
    }
    Ok(())
}

/// Most samples per pixel in one pass over the image. A pass renders each row's samples one after
/// another, so the geometry a row's rays reach is still in the caches for its next sample: on the
/// 1 M-triangle spheres (256², 16 spp, one thread) passes of 8 took 0.726 s and passes of 1
/// 0.790 s (minimum of 7), the image bit for bit the same.
const MAX_SAMPLES_PER_PASS: u64 = 8;

/// Passes double in size, up to [`MAX_SAMPLES_PER_PASS`], while twice the last pass's time stays
/// under this, so that an interrupt or a checkpoint still comes about this soon.
const PASS_SECONDS: f64 = 0.5;

/// A progressive render: passes of a few samples per pixel until done or interrupted, with
/// checkpoints on schedule between passes.
struct Progressive<'a> {
    scene: &'a Scene,
    accel: &'a Accel,
    ctx: &'a ColorContext,
    camera: &'a unweave::scene::Camera,
    settings: &'a RenderSettings,
    /// First sample index still to render.
    first_sample: u64,
    bar: &'a ProgressBar,
    checkpoint_every_s: Option<f64>,
    checkpoint_path: &'a Path,
    settings_hash: &'a str,
}

impl Progressive<'_> {
    /// Adds the remaining samples to `film` with carrier `C`; returns the seconds spent
    /// preparing the renderer (light hierarchy, materials, wavelength guide) before sampling.
    fn run<C: Carrier>(&self, film: &mut Film) -> Result<f64> {
        let t_prepare = Instant::now();
        let renderer =
            Renderer::<C>::new(self.scene, self.accel, self.ctx, self.camera, self.settings);
        let prepare_seconds = t_prepare.elapsed().as_secs_f64();
        if renderer.has_no_lights() {
            note!(
                "warning: {}: the scene has no lights or emissive materials; the image will be black",
                self.scene.source.display()
            );
        }
        let progress = |n: u64| self.bar.inc(n);
        let mut last_checkpoint = Instant::now();
        let (mut s, end) = (self.first_sample, self.settings.sample_end);
        let mut pass_spp = 1;
        while s < end {
            if INTERRUPTED.load(Ordering::SeqCst) {
                break;
            }
            let samples = s..(s + pass_spp).min(end);
            let t_pass = Instant::now();
            // Every pixel gets its samples in index order, so the passes' sizes do not change
            // the image.
            renderer.render_samples(film, samples.clone(), &progress);
            s = samples.end;
            if 2.0 * t_pass.elapsed().as_secs_f64() < PASS_SECONDS {
                pass_spp = (2 * pass_spp).min(MAX_SAMPLES_PER_PASS);
            }
            if let Some(every) = self.checkpoint_every_s {
                if last_checkpoint.elapsed().as_secs_f64() >= every {
                    checkpoint::write(self.checkpoint_path, film, s, self.settings_hash)?;
                    last_checkpoint = Instant::now();
                }
            }
        }
        Ok(prepare_seconds)
    }
}

/// Spectral OpenEXR layout (Fichet, Pacanowski & Wilkie 2021, JCGT 10(3)): one channel per band
/// named `S0.<centre λ>nm` with a comma as decimal separator, emissive units W·sr⁻¹·m⁻²·nm⁻¹.
fn add_spectral_layers(exr: &mut ExrImage, film: &Film) {
    let n = film.spectral_bands;
    let width_nm =
        (unweave::spectrum::LAMBDA_MAX_NM - unweave::spectrum::LAMBDA_MIN_NM) as f64 / n as f64;
    let values = film.band_radiance();
    let pixels = film.width * film.height;
    let mut channels = Vec::with_capacity(n);
    for b in 0..n {
        let centre = unweave::spectrum::LAMBDA_MIN_NM as f64 + (b as f64 + 0.5) * width_nm;
        let name = format!("{centre:.6}nm").replace('.', ",");
        channels.push((name, (0..pixels).map(|p| values[p * n + b]).collect()));
    }
    exr.layers.push(ExrLayer::new("S0", channels));
    exr.attributes.push((
        "spectralLayoutVersion".into(),
        AttributeValue::Text("1.0".into()),
    ));
    exr.attributes.push((
        "emissiveUnits".into(),
        AttributeValue::Text("W.m^-2.sr^-1".into()),
    ));
}

mod checkpoint {
    //! Resumable render state: a JSON header line, then the film's f64 sums, little-endian, then
    //! the 64-bit FNV-1a of everything before it (little-endian), so that a damaged or
    //! hand-edited checkpoint is refused instead of resumed into a wrong image.

    use super::{fnv1a, FNV_OFFSET_BASIS};
    use anyhow::{bail, Context as _, Result};
    use std::io::{Read, Write};
    use std::path::Path;
    use unweave::film::PixelSum;
    use unweave::integrator::{Film, FilmPixel};

    const MAGIC: &str = "unweave-checkpoint-2";

    /// Writes `film` (next sample index `next_sample`) atomically.
    pub fn write(path: &Path, film: &Film, next_sample: u64, settings_hash: &str) -> Result<()> {
        let header = serde_json::json!({
            "magic": MAGIC,
            "settings_hash": settings_hash,
            "width": film.width,
            "height": film.height,
            "spp": film.spp,
            "next_sample": next_sample,
            "spectral_bands": film.spectral_bands,
            "invalid_samples": film.invalid_samples,
        });
        let mut bytes = Vec::with_capacity(film.pixels.len() * PIXEL_BYTES + film.bands.len() * 8);
        writeln!(bytes, "{header}")?;
        for p in &film.pixels {
            for v in p
                .sum
                .value
                .iter()
                .chain(&p.albedo.to_array())
                .chain(&p.normal.to_array())
            {
                bytes.extend(v.to_le_bytes());
            }
            bytes.extend(p.sum.count.to_le_bytes());
            bytes.extend(p.depth.to_le_bytes());
            bytes.extend(p.material.to_le_bytes());
        }
        for v in &film.bands {
            bytes.extend(v.to_le_bytes());
        }
        let checksum = fnv1a(&bytes, FNV_OFFSET_BASIS);
        unweave::io::atomic::write_atomically(path, |w| {
            w.write_all(&bytes)?;
            w.write_all(&checksum.to_le_bytes())
        })?;
        Ok(())
    }

    /// The most bytes a checkpoint of a `width` × `height` film with `spectral_bands` can hold: its
    /// film, its checksum and a header well under 1 MiB. Anything longer (or a device that never
    /// ends) is not one, and is not read whole.
    pub fn size_limit(width: usize, height: usize, spectral_bands: usize) -> u64 {
        let pixels = (width * height) as u64;
        // `Film::bands` holds `spectral_bands` f64 per pixel, or one per row without bands.
        let bands = if spectral_bands == 0 {
            height as u64
        } else {
            pixels * spectral_bands as u64
        };
        pixels * PIXEL_BYTES as u64 + bands * 8 + 8 + (1 << 20)
    }

    /// Bytes per pixel: nine f64 (sum, albedo, normal), the u64 count, the f32 depth and material.
    const PIXEL_BYTES: usize = 9 * 8 + 8 + 4 + 4;

    /// Reads a checkpoint of at most `max_bytes`; refuses one from another scene, version or
    /// settings.
    pub fn read(path: &Path, settings_hash: &str, max_bytes: u64) -> Result<(Film, u64)> {
        let file = unweave::io::bounded::read_bounded(path, max_bytes)
            .with_context(|| format!("{}: cannot read the checkpoint", path.display()))?;
        let nl = file
            .iter()
            .position(|&b| b == b'\n')
            .with_context(|| format!("{}: not an unweave checkpoint", path.display()))?;
        let header: serde_json::Value = serde_json::from_slice(&file[..nl])
            .with_context(|| format!("{}: not an unweave checkpoint", path.display()))?;
        if header["magic"] != MAGIC {
            bail!(
                "{}: not an unweave checkpoint (or from another version)",
                path.display()
            );
        }
        let Some((bytes, stored)) = file.split_last_chunk::<8>().filter(|(b, _)| b.len() > nl)
        else {
            bail!("{}: truncated checkpoint (no checksum)", path.display());
        };
        let computed = fnv1a(bytes, FNV_OFFSET_BASIS);
        if u64::from_le_bytes(*stored) != computed {
            bail!(
                "{}: damaged checkpoint (its FNV-1a checksum does not match its contents); render again without --resume",
                path.display()
            );
        }
        if header["settings_hash"] != settings_hash {
            bail!(
                "{}: the checkpoint belongs to another scene, version or settings (hash {} ≠ {settings_hash}); resume with the same scene and options",
                path.display(),
                header["settings_hash"]
            );
        }
        let get = |k: &str| {
            header[k]
                .as_u64()
                .with_context(|| format!("{}: checkpoint header lacks `{k}`", path.display()))
        };
        let (w, h, bands) = (
            get("width")? as usize,
            get("height")? as usize,
            get("spectral_bands")? as usize,
        );
        let mut film = Film::new(w, h, bands);
        film.spp = get("spp")?;
        film.invalid_samples = get("invalid_samples")?;
        let mut r = &bytes[nl + 1..];
        let expect = w * h * PIXEL_BYTES + film.bands.len() * 8;
        if r.len() != expect {
            bail!(
                "{}: truncated checkpoint ({} of {expect} bytes)",
                path.display(),
                r.len()
            );
        }
        let f64s = |n: usize, r: &mut &[u8]| -> Vec<f64> {
            (0..n)
                .map(|_| {
                    let mut b = [0u8; 8];
                    r.read_exact(&mut b).expect("length checked");
                    f64::from_le_bytes(b)
                })
                .collect()
        };
        for p in film.pixels.iter_mut() {
            let v = f64s(9, &mut r);
            let mut c = [0u8; 8];
            r.read_exact(&mut c)?;
            let mut d = [0u8; 4];
            r.read_exact(&mut d)?;
            let mut m = [0u8; 4];
            r.read_exact(&mut m)?;
            *p = FilmPixel {
                sum: PixelSum {
                    value: [v[0], v[1], v[2]],
                    count: u64::from_le_bytes(c),
                },
                albedo: glam::DVec3::new(v[3], v[4], v[5]),
                normal: glam::DVec3::new(v[6], v[7], v[8]),
                depth: f32::from_le_bytes(d),
                material: f32::from_le_bytes(m),
            };
        }
        let n = film.bands.len();
        film.bands = f64s(n, &mut r);
        Ok((film, get("next_sample")?))
    }
}

fn to_exr(
    args: &RenderArgs,
    scene: &Scene,
    out: &RenderOutput,
    working: &RgbSpace,
    mode: RenderMode,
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
    ExrImage {
        width: out.width,
        height: out.height,
        layers,
        chromaticities: Some(unweave::io::exr::chromaticities_of(working)),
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
                AttributeValue::I32(args.depth.max_depth as i32),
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
