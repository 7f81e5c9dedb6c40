//! Option parsing shared by the subcommands that render (`render`, `compare`, `export-mitsuba`).

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};
use unweave::integrator::SamplerKind;
use unweave::light::{LightSelection, TriangleSampling};
use unweave::scene::{Camera, ColorSpec, Environment, EnvironmentMap};
use unweave::spectrum::Spectrum;

/// `--environment [--environment-spectrum]` or `--environment-map [--environment-scale]
/// [--environment-rotation]`: what surrounds the scene.
#[derive(Args, Clone, Debug, Default)]
pub struct EnvironmentArgs {
    /// Surround the scene with a uniform environment of this luminance, in cd/m², lighting it
    /// from every direction that leaves it and seen behind it (glTF has no environment light).
    /// For scale: a daylit sky is of the order of 1000–10000 cd/m².
    #[arg(long, value_name = "CD_M2", allow_negative_numbers = true)]
    pub environment: Option<f32>,
    /// Spectral shape of --environment: a built-in name (D65, daylight:6500, blackbody:5000, …)
    /// or a CSV `wavelength_nm,value` (default: the working space's white — D65 for srgb,
    /// rec2020 and p3, the ACES white for acescg; D65 for export-mitsuba, which has no working
    /// space).
    #[arg(long, value_name = "SPECTRUM", requires = "environment")]
    pub environment_spectrum: Option<String>,
    /// Surround the scene with a latitude-longitude (equirectangular) environment map, OpenEXR
    /// (.exr) or Radiance (.hdr), Y up: top row +Y, image centre +Z, left/right edges −Z
    /// (Mitsuba's `envmap` convention). EXR RGB (primaries from `chromaticities`, Rec.709 if
    /// absent) × `whiteLuminance` (1 if absent) × --environment-scale is radiance, luminance in
    /// cd/m² — so an EXR written by `unweave render` lights a scene at its true level; .hdr
    /// values are relative (Rec.709), set their level with --environment-scale.
    /// Importance-sampled by luminance.
    #[arg(long, value_name = "EXR", conflicts_with = "environment")]
    pub environment_map: Option<PathBuf>,
    /// Factor on --environment-map's radiance (e.g. to bring a relative HDRI to cd/m²).
    #[arg(
        long,
        value_name = "FACTOR",
        default_value_t = 1.0,
        requires = "environment_map",
        allow_negative_numbers = true
    )]
    pub environment_scale: f32,
    /// Rotate --environment-map about +Y by this angle in degrees (counter-clockwise seen from
    /// above, map to world).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        requires = "environment_map",
        allow_negative_numbers = true
    )]
    pub environment_rotation: f32,
}

/// `--max-depth`, `--rr-depth`: path length and Russian roulette, both counted as Mitsuba 3's
/// `path` integrator counts them (`render`, `compare` and `export-mitsuba` alike).
#[derive(Args, Clone, Copy, Debug)]
pub struct DepthArgs {
    /// Longest path as Mitsuba counts it: 1 = directly visible emission, 2 = direct light, …
    #[arg(long, default_value_t = 8)]
    pub max_depth: u32,
    /// Depth from which Russian roulette may stop paths (Mitsuba's rr_depth).
    #[arg(long, default_value_t = 5)]
    pub rr_depth: u32,
}

impl DepthArgs {
    /// Refuses `--max-depth 0`, which would render nothing at all.
    pub fn check(&self) -> Result<()> {
        if self.max_depth == 0 {
            bail!("--max-depth 0: must be at least 1 (1 = directly visible emission)");
        }
        Ok(())
    }
}

/// Sample sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SamplerArg {
    /// Padded Owen-scrambled Sobol: stratified per pixel (lower noise at equal spp).
    Sobol,
    /// Independent uniform random numbers (as Mitsuba's `independent` sampler).
    Independent,
}

/// How next-event estimation samples area (emissive-triangle) lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LightSamplingArg {
    /// Uniformly by area, as Mitsuba 3: the cheapest; noisy beside large or close lights.
    Area,
    /// By solid angle where the receiver is near the light (Arvo 1995, warped towards the
    /// receiver's cosine as pbrt-v4): a fifth of the error on a floor 0.5 units under a 1-unit²
    /// lamp at equal samples; 12 % slower on the Cornell box, whose noise it does not change
    /// measurably.
    SolidAngle,
}

/// How next-event estimation chooses the light to sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LightSelectionArg {
    /// By what each light can send to the shaded point, through a light hierarchy (pbrt-v4's
    /// BVH light sampler): far less noise in scenes of many lights at different distances.
    Bvh,
    /// In proportion to each light's power, wherever the shaded point is (for comparison;
    /// Mitsuba 3 picks among its emitters uniformly).
    Power,
}

/// Most worker threads `--threads` accepts (each reserves a stack; more only thrash).
const MAX_THREADS: usize = 1024;

/// `--threads`, `--sampler`, `--light-sampling`, `--light-selection`: how the path tracer draws
/// its samples (`render` and `compare`). All but `--threads` change the image's noise, none its
/// expected value.
#[derive(Args, Clone, Copy, Debug)]
pub struct SamplingArgs {
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Sample sequence: stratified (Owen-scrambled Sobol) or independent random numbers.
    #[arg(long, value_enum, default_value_t = SamplerArg::Sobol)]
    pub sampler: SamplerArg,
    /// Sampling of emissive triangles: by area, or by solid angle near them (less noise there).
    #[arg(long, value_enum, default_value_t = LightSamplingArg::Area)]
    pub light_sampling: LightSamplingArg,
    /// Choice of the light each shadow ray samples: by its contribution estimated at the shaded
    /// point, or by power alone.
    #[arg(long, value_enum, default_value_t = LightSelectionArg::Bvh)]
    pub light_selection: LightSelectionArg,
}

impl SamplingArgs {
    /// Refuses a `--threads` count beyond [`MAX_THREADS`].
    pub fn check(&self) -> Result<()> {
        match self.threads {
            Some(t) if t > MAX_THREADS => {
                bail!("--threads {t}: expected 0 (all cores) to {MAX_THREADS}")
            }
            _ => Ok(()),
        }
    }

    /// The worker pool of `--threads` (all cores for none or 0).
    pub fn thread_pool(&self) -> Result<rayon::ThreadPool> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads.unwrap_or(0))
            .build()
            .context("cannot start the worker threads")
    }

    /// `--sampler`'s value as written on the command line (`sobol`, `independent`).
    pub fn sampler_name(&self) -> String {
        value_name(self.sampler)
    }

    /// `--light-sampling`'s value as written on the command line (`area`, `solid-angle`).
    pub fn light_sampling_name(&self) -> String {
        value_name(self.light_sampling)
    }

    /// The integrator's sample sequence.
    pub fn sampler_kind(&self) -> SamplerKind {
        match self.sampler {
            SamplerArg::Sobol => SamplerKind::Sobol,
            SamplerArg::Independent => SamplerKind::Independent,
        }
    }

    /// `--light-selection`'s value as written on the command line (`bvh`, `power`).
    pub fn light_selection_name(&self) -> String {
        value_name(self.light_selection)
    }

    /// The integrator's choice of light.
    pub fn light_selection(&self) -> LightSelection {
        match self.light_selection {
            LightSelectionArg::Bvh => LightSelection::Bvh,
            LightSelectionArg::Power => LightSelection::Power,
        }
    }

    /// The integrator's sampling of emissive triangles.
    pub fn triangle_sampling(&self) -> TriangleSampling {
        match self.light_sampling {
            LightSamplingArg::Area => TriangleSampling::Area,
            LightSamplingArg::SolidAngle => TriangleSampling::SolidAngle,
        }
    }
}

/// The command-line spelling of an option value.
fn value_name(value: impl ValueEnum) -> String {
    value
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_owned())
}

/// `--variant NAME`: a `KHR_materials_variants` variant of the scene's materials.
#[derive(Args, Clone, Debug, Default)]
pub struct VariantArgs {
    /// Render the scene's `KHR_materials_variants` variant of this name (or index), e.g. a
    /// product's colourway; primitives without a mapping for it keep their own material
    /// (default: every primitive's own material, the extension's default).
    #[arg(long, value_name = "NAME")]
    pub variant: Option<String>,
}

impl VariantArgs {
    /// Applies the variant to `scene` (nothing without `--variant`).
    pub fn apply(&self, scene: &mut unweave::scene::Scene) -> Result<()> {
        if let Some(v) = &self.variant {
            scene.select_variant(v).context("--variant")?;
        }
        Ok(())
    }
}

impl EnvironmentArgs {
    /// The environment (luminance in cd/m²), or `None` without `--environment` or
    /// `--environment-map`.
    pub fn environment(&self) -> Result<Option<Environment>> {
        if let Some(path) = &self.environment_map {
            let map =
                EnvironmentMap::from_file(path, self.environment_scale, self.environment_rotation)
                    .context("--environment-map")?;
            if map.clipped_texels > 0 {
                let all = map.width * map.height;
                let black = map.texels_rec709.iter().all(|t| *t == glam::Vec3::ZERO);
                crate::cli::output::note!(
                    "warning: {}: {} of {all} texels have negative components (colours outside Rec.709), clipped to 0{}",
                    path.display(),
                    map.clipped_texels,
                    if black { "; the map is black" } else { "" }
                );
            }
            return Ok(Some(Environment::Map(std::sync::Arc::new(map))));
        }
        let Some(luminance_cd_m2) = self.environment else {
            return Ok(None);
        };
        if !(0.0..=unweave::scene::MAX_PHOTOMETRIC).contains(&luminance_cd_m2) {
            bail!("--environment: expected a luminance in cd/m² (0–1e20), found {luminance_cd_m2}");
        }
        let spectrum = match &self.environment_spectrum {
            Some(reference) => {
                let s = Spectrum::from_reference(reference, Path::new("."))
                    .map_err(|e| anyhow::anyhow!("--environment-spectrum: {e}"))?;
                s.check_emission_shape()
                    .map_err(|e| anyhow::anyhow!("--environment-spectrum {reference}: {e}"))?;
                Some(s)
            }
            None => None,
        };
        Ok(Some(Environment::Uniform(ColorSpec {
            rgb: glam::Vec3::splat(luminance_cd_m2),
            spectrum,
        })))
    }

    /// A short description for image headers and logs.
    pub fn describe(&self) -> String {
        match (&self.environment_map, self.environment) {
            (Some(path), _) => format!(
                "map:{}×{}@{}°",
                path.display(),
                self.environment_scale,
                self.environment_rotation
            ),
            (None, Some(l)) => format!(
                "uniform:{l}cd/m2:{}",
                self.environment_spectrum.as_deref().unwrap_or("white")
            ),
            (None, None) => "none".into(),
        }
    }
}

/// Parses `--res WxH` (1–16384 pixels each way).
pub fn parse_res(s: &str) -> Result<(usize, usize)> {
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

/// The image size: `--res` when given, else `default_width` wide at the camera's aspect ratio
/// (perspective `aspectRatio` or orthographic `xmag / ymag`; square when the file gives none).
///
/// # Errors
/// `--res` malformed, or a camera so narrow that the default height exceeds 16384 pixels.
pub fn resolution(
    res: Option<&str>,
    camera: &Camera,
    default_width: usize,
) -> Result<(usize, usize)> {
    match res {
        Some(r) => parse_res(r),
        None => {
            let aspect = camera
                .aspect_ratio()
                .filter(|a| a.is_finite() && *a > 0.0)
                .unwrap_or(1.0);
            let height = (f64::from(default_width as f32 / aspect).round()).max(1.0);
            if height > 16384.0 {
                bail!(
                    "camera `{}`: its aspect ratio {aspect} makes the default image {default_width}x{height} pixels; give --res WxH",
                    camera.name
                );
            }
            Ok((default_width, height as usize))
        }
    }
}

/// Fails early when `path`'s directory does not exist or is not writable, or `path` is itself a
/// directory (before hours of work).
pub fn check_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        bail!(
            "{}: is a directory; expected the name of the file to write",
            path.display()
        );
    }
    // A device or pipe (`/dev/null`, `/dev/stdout`, a FIFO) is written through, not replaced
    // (opening a FIFO here would wait for its reader).
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        return Ok(());
    }
    // A link's file is replaced in the link's target directory.
    let resolved = path.canonicalize().ok();
    let path = resolved.as_deref().unwrap_or(path);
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

/// The file `path` names, for telling whether two paths are one file: canonical when it exists,
/// else its directory's canonical path joined with its name.
pub fn file_identity(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match (dir.canonicalize(), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => path.to_path_buf(),
    }
}

/// Fails when two of `files` (each with the option or role that names it: "the scene",
/// "--stats", …) are one file, so that an output never overwrites an input or another output.
pub fn check_distinct(files: &[(&str, &Path)]) -> Result<()> {
    let ids: Vec<PathBuf> = files.iter().map(|(_, p)| file_identity(p)).collect();
    for (i, a) in ids.iter().enumerate() {
        if let Some(j) = ids[..i].iter().position(|b| b == a) {
            bail!(
                "{}: {} and {} are the same file; refusing to overwrite it",
                files[i].1.display(),
                files[j].0,
                files[i].0
            );
        }
    }
    Ok(())
}

/// Fails unless `path` ends in `.<extension>` (any case): `what` names the format written, so a
/// PNG is not silently given an EXR's bytes.
pub fn check_extension(path: &Path, extension: &str, what: &str) -> Result<()> {
    let ok = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(extension));
    if !ok {
        bail!(
            "{}: {what} writes {}; name the output *.{extension}",
            path.display(),
            match extension {
                "exr" => "an OpenEXR image",
                "png" => "a PNG image",
                "cube" => "an Adobe .cube LUT",
                _ => "a file of another kind",
            }
        );
    }
    Ok(())
}

/// The progress bar of the renders: samples done, rate in millions of samples per second, ETA.
pub fn progress_style(template: &str) -> indicatif::ProgressStyle {
    indicatif::ProgressStyle::with_template(template)
        .expect("valid template")
        .with_key(
            "rate",
            |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.2} M samples/s", state.per_sec() / 1e6);
            },
        )
}

/// Bytes one pixel of a render needs: the film's accumulator, its spectral band sums and the
/// EXR written from it (f32 RGB, AOV layers and bands), an upper bound.
#[must_use]
pub fn bytes_per_pixel(spectral_bands: usize) -> u64 {
    let film =
        std::mem::size_of::<unweave::integrator::FilmPixel>() as u64 + 8 * spectral_bands as u64;
    let image = 4 * (3 + 3 + 3 + 1 + 1) + 4 * spectral_bands as u64;
    film + image
}

/// Refuses an image whose film cannot fit in the memory available (`MemAvailable`, or what an
/// address-space limit leaves), before
/// allocating it: the allocation would abort the process instead of failing. `what` names the
/// size's origin (`--res 16384x16384`, the default image), `hint` what to lower. Nothing is
/// checked where the available memory is unknown.
pub fn check_film_memory(
    what: &str,
    width: usize,
    height: usize,
    bytes_per_pixel: u64,
    hint: &str,
) -> Result<()> {
    let Some(available) = unweave::scene::available_memory_bytes() else {
        return Ok(());
    };
    let need = (width as u64)
        .saturating_mul(height as u64)
        .saturating_mul(bytes_per_pixel);
    if need > available {
        bail!(
            "{what}: {width}x{height} pixels need about {:.1} GB ({bytes_per_pixel} B per pixel), more than the {:.1} GB of memory available; lower {hint}",
            need as f64 / 1e9,
            available as f64 / 1e9
        );
    }
    Ok(())
}
