//! Unidirectional path tracing with next-event estimation, multiple importance sampling and
//! Russian roulette, written once and generic over the radiance [`Carrier`].
//!
//! - Path length follows Mitsuba 3's `path` integrator: `max_depth` = 1 renders directly visible
//!   emission only, 2 adds direct lighting, and so on; Russian roulette starts at `rr_depth`
//!   (default 5, as Mitsuba) with survival probability min(max(throughput · η²), 0.95).
//! - Emitter sampling picks a light by what it can send to the receiving point (a light
//!   hierarchy, [`RenderSettings::light_selection`], [`crate::light::bvh`]) or in proportion to
//!   power, and samples area lights uniformly by
//!   area or, near them, in the solid angle they subtend ([`RenderSettings::light_sampling`]) and
//!   the environment by its own sampler (uniform over the sphere, or a map by texel
//!   luminance, [`crate::light::environment`]); BSDF-sampled hits on emitters
//!   and BSDF-sampled rays that escape to the environment are weighted by the power heuristic
//!   (Veach 1997, §9.2).
//! - Refracting through a dispersive interface terminates the secondary wavelengths (Wilkie et al.
//!   2014); other transmissions of the same material (a lambertian one, η = 1) keep them.
//! - Samples whose radiance is NaN, infinite or negative are counted and not splatted.
//! - Pixels are independent and every random number comes from [`Sampler`], so the image is
//!   bitwise identical for any number of threads.

mod sampler;
mod surface;

pub use sampler::{Sampler, SamplerKind};
pub use surface::PreparedMaterial;

use crate::accel::{Accel, Hit};
use crate::film::{PixelFilter, PixelSum};
use crate::light::{
    area_pdf_solid_angle, sample_triangle_barycentrics, solid_angle_strategy, spot_falloff,
    LightRef, LightSelection, Lights, TriangleSampling,
};
use crate::scene::{Attenuation, Camera, ColorSpec, FilmRays, PunctualKind, Scene};
use crate::spectrum::carrier::{Carrier, ColorContext, RenderMode};
use crate::spectrum::{SampledSpectrum, SampledWavelengths, WavelengthPdf};
use glam::{Vec2, Vec3, Vec4Swizzles};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use surface::{emitted, is_transparent, opacity, shade, SurfacePoint};

/// Most alpha-transparent layers a ray passes through: the last is treated as opaque, so a
/// ray stopped there neither escapes to the environment nor reaches what lies behind.
const MAX_TRANSPARENT_LAYERS: usize = 64;

/// How many paths ahead [`Context::radiance_of_paths`] prefetches the vertex data of a path's hit
/// (and twice as far ahead its vertex indices): shading one vertex takes longer than a miss to
/// memory, so a short distance covers it.
const SHADING_PREFETCH_PATHS: usize = 2;

/// Render settings.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    /// Image width, pixels.
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
    /// First sample index rendered (inclusive).
    pub sample_start: u64,
    /// Last sample index rendered (exclusive); spp = end − start.
    pub sample_end: u64,
    /// Seed of the deterministic sampler.
    pub seed: u64,
    /// Longest path, in Mitsuba's counting (1 = emission only).
    pub max_depth: u32,
    /// Depth from which Russian roulette may end paths.
    pub rr_depth: u32,
    /// Pixel filter.
    pub filter: PixelFilter,
    /// Sample sequence.
    pub sampler: SamplerKind,
    /// How next-event estimation samples triangle lights.
    pub light_sampling: TriangleSampling,
    /// How next-event estimation chooses the light to sample.
    pub light_selection: LightSelection,
    /// Whether camera paths are traced a bounce at a time with batched rays; the image is the
    /// same either way, only the speed differs.
    pub ray_batches: RayBatches,
}

/// How the renderer traces its paths' rays (the image is the same bit for bit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RayBatches {
    /// Batched when the BVH is too large for the caches ([`Accel::prefers_batches`]).
    #[default]
    Auto,
    /// Each row's paths a bounce at a time, their rays traced together.
    Always,
    /// One path at a time, one ray at a time.
    Never,
}

/// What a render produces, in the working space with luminance in cd/m².
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Linear working-space RGB per pixel, row-major, top row first.
    pub rgb: Vec<Vec3>,
    /// First-hit albedo (working RGB) per pixel, averaged over samples.
    pub albedo: Vec<Vec3>,
    /// First-hit shading normal (world) per pixel.
    pub normal: Vec<Vec3>,
    /// First-hit distance (scene units), infinity where nothing was hit.
    pub depth: Vec<f32>,
    /// Material index of the first hit of the pixel centre ray, −1 for none.
    pub material_id: Vec<f32>,
    /// Samples rejected for NaN, infinite or negative radiance.
    pub invalid_samples: u64,
    /// Samples per pixel actually rendered.
    pub spp: u64,
}

struct Context<'a, C: Carrier> {
    scene: &'a Scene,
    accel: &'a Accel,
    ctx: &'a ColorContext,
    lights: Lights<C>,
    materials: Vec<PreparedMaterial<C>>,
    /// Some surface can be passed by a ray: an alpha cut-out or blend, or a smooth thin wall.
    has_pass_through: bool,
    settings: &'a RenderSettings,
    /// Ray offset scale: a fraction of the scene's size.
    epsilon_scale: f32,
    /// Density of the hero wavelengths (spectral mode), guided by the emitters' spectra.
    wavelengths: WavelengthPdf,
}

/// Per-sample first-hit AOVs.
#[derive(Default, Clone, Copy)]
struct FirstHit {
    albedo: Vec3,
    normal: Vec3,
    depth: f32,
    material: Option<u32>,
}

/// One camera path between two bounces: the ray to trace next and everything
/// [`Context::bounce`] needs to continue from its hit. Tracing one path to its end
/// ([`Context::radiance`]) and tracing a row of them a bounce at a time with batched rays
/// ([`Context::radiance_of_paths`]) run the same bounces, so both give the same image bit for bit.
struct Path {
    /// The ray to trace next: origin and unit direction.
    origin: Vec3,
    dir: Vec3,
    /// Radiance gathered so far (W·sr⁻¹·m⁻²·nm⁻¹ per wavelength, or working RGB).
    radiance: SampledSpectrum,
    throughput: SampledSpectrum,
    /// Product of η² over refractions, for Russian roulette (pbrt-v4's `etaScale`).
    eta_scale: f32,
    /// The previous vertex: its point, geometric normal, BSDF pdf and whether it was specular.
    prev_p: Vec3,
    prev_n: Vec3,
    prev_pdf_bsdf: f32,
    prev_delta: bool,
    first: FirstHit,
    /// Vertex index of the next hit (1 for the camera ray's).
    depth: u32,
    sampler: Sampler,
    wl: SampledWavelengths,
    /// Next-event estimation whose shadow ray is still to be traced, after its bounce:
    /// the contribution, throughput included, that the path gains if the ray is unblocked.
    shadowed: Option<(ShadowRay, SampledSpectrum)>,
}

/// A shadow ray of next-event estimation: the light is seen when nothing blocks the segment
/// `origin + t · dir`, 0 < t < `dist` (world units; `f32::MAX / 4` toward infinitely far lights).
#[derive(Clone, Copy)]
struct ShadowRay {
    origin: Vec3,
    dir: Vec3,
    dist: f32,
}

/// The sample values of the vertex a path's next ray will hit, drawn ([`Context::bounce_samples`])
/// before that ray is traced. They do not depend on the hit, so drawing them first lets their
/// hashing run alongside the traversal instead of after it: −6 % render time on the Cornell box
/// (1 thread), the image bit for bit the same.
///
/// A vertex's dimensions are, in order: the light choice (1) and the point on it (2), the BSDF
/// lobe (1) and direction (2), and from `rr_depth` on the roulette (1); all are drawn whether or
/// not the vertex uses them, so every vertex has the same layout. Stochastic alpha cut-outs at
/// the hit draw theirs after these.
#[derive(Clone, Copy, Default)]
struct BounceSamples {
    u_light: f32,
    u_point: Vec2,
    u_lobe: f32,
    u_dir: Vec2,
    u_roulette: f32,
}

impl Path {
    /// A path starting with the camera ray `origin + t · dir`.
    fn new(origin: Vec3, dir: Vec3, sampler: Sampler, wl: SampledWavelengths) -> Self {
        Self {
            origin,
            dir,
            radiance: SampledSpectrum::ZERO,
            throughput: SampledSpectrum::ONE,
            eta_scale: 1.0,
            prev_p: origin,
            prev_n: Vec3::ZERO,
            prev_pdf_bsdf: 0.0,
            prev_delta: true,
            first: FirstHit {
                depth: f32::INFINITY,
                ..FirstHit::default()
            },
            depth: 1,
            sampler,
            wl,
            shadowed: None,
        }
    }
}

impl<C: Carrier> Context<'_, C> {
    #[inline]
    fn offset(&self, p: Vec3, n: Vec3, toward: Vec3) -> Vec3 {
        let eps = self.epsilon_scale.max(p.abs().max_element() * 1e-5);
        if n.dot(toward) >= 0.0 {
            p + n * eps
        } else {
            p - n * eps
        }
    }

    /// The surface point of `hit`, the closest hit of the ray `origin + t · dir`, or, where
    /// alpha cuts it out, of the first surface behind it that is not; and its distance.
    /// `true` as the third value: the surface is a smooth thin wall that the ray did not pass,
    /// whose BSDF is to be taken without its straight transmission.
    #[inline(always)]
    fn surface_hit(
        &self,
        origin: Vec3,
        dir: Vec3,
        hit: Option<Hit>,
        sampler: &mut Sampler,
        throughput: &mut SampledSpectrum,
        wl: &SampledWavelengths,
    ) -> Option<(SurfacePoint, f32, bool)> {
        let hit = hit?;
        if self.has_pass_through {
            return self.surface_hit_passing(origin, dir, hit, sampler, throughput, wl);
        }
        let m =
            &self.scene.materials[self.scene.triangle_materials[hit.triangle as usize] as usize];
        Some((
            SurfacePoint::new(self.scene, &hit, origin, dir, m.normal_texture.is_some()),
            hit.t,
            false,
        ))
    }

    /// [`Self::surface_hit`] in a scene with surfaces a ray can pass: alpha-masked or blended
    /// ones (with probability 1 − opacity) and smooth thin walls (with probability P = the mean
    /// of their straight transmittance T, the throughput then × T/P, else × 1/(1 − P) and the
    /// wall is a surface without that transmission), up to `MAX_TRANSPARENT_LAYERS` of them. A
    /// pass is no vertex: the path's depth, and the previous vertex that MIS weighs emitters
    /// from, stay what they were — so that light sampling, whose shadow rays carry the same T
    /// ([`Self::transmittance`]), can reach lights behind glass.
    #[inline(never)]
    fn surface_hit_passing(
        &self,
        mut origin: Vec3,
        dir: Vec3,
        mut hit: Hit,
        sampler: &mut Sampler,
        throughput: &mut SampledSpectrum,
        wl: &SampledWavelengths,
    ) -> Option<(SurfacePoint, f32, bool)> {
        let mut travelled = 0.0;
        let mut layers = 1;
        loop {
            let material = self.scene.triangle_materials[hit.triangle as usize] as usize;
            let m = &self.scene.materials[material];
            let sp = SurfacePoint::new(self.scene, &hit, origin, dir, m.normal_texture.is_some());
            travelled += hit.t;
            if layers == MAX_TRANSPARENT_LAYERS {
                return Some((sp, travelled, false));
            }
            if !is_transparent(self.scene, m, &sp, sampler.next_1d()) {
                if !m.is_thin_wall() {
                    return Some((sp, travelled, false));
                }
                let Some(t) = self.straight_transmittance(material, &sp, -dir, wl) else {
                    return Some((sp, travelled, false));
                };
                let p = lane_mean::<C>(t).clamp(0.0, 1.0);
                if sampler.next_1d() >= p {
                    *throughput = *throughput / (1.0 - p);
                    return Some((sp, travelled, true));
                }
                *throughput *= t / p;
            }
            origin = self.offset(sp.p, sp.ng, dir);
            layers += 1;
            hit = self.accel.closest_hit(origin, dir, f32::INFINITY)?;
        }
    }

    /// The straight transmittance of the smooth thin wall of `material` at `sp` toward `wo`
    /// ([`crate::bsdf::Bsdf::straight_transmittance`], with the point's textures); `None` where
    /// the material is no such wall there.
    #[inline(never)]
    fn straight_transmittance(
        &self,
        material: usize,
        sp: &SurfacePoint,
        wo: Vec3,
        wl: &SampledWavelengths,
    ) -> Option<SampledSpectrum> {
        let m = &self.scene.materials[material];
        let shading = shade::<C>(
            self.scene,
            self.ctx,
            m,
            &self.materials[material],
            sp,
            wo,
            wl,
        );
        shading
            .bsdf
            .straight_transmittance(shading.frame.to_local(wo))
    }

    /// The share of light that passes the shadow ray's segment, per lane: 1 when nothing is on
    /// it, 0 when an opaque surface is, otherwise the product over the surfaces it crosses of
    /// what passes each ([`Self::transmittance_through`]).
    #[inline(always)]
    fn transmittance(&self, ray: &ShadowRay, wl: &SampledWavelengths) -> SampledSpectrum {
        let t_max = self.shadow_t_max(ray);
        if t_max <= 0.0 {
            return SampledSpectrum::ONE;
        }
        if !self.has_pass_through {
            return if self.accel.unoccluded(ray.origin, ray.dir, t_max) {
                SampledSpectrum::ONE
            } else {
                SampledSpectrum::ZERO
            };
        }
        self.transmittance_through(ray.origin, ray.dir, t_max, wl)
    }

    /// How far a shadow ray looks for blockers: short of its end by a little, so that the
    /// light's own surface does not count.
    #[inline(always)]
    fn shadow_t_max(&self, ray: &ShadowRay) -> f32 {
        ray.dist * (1.0 - 1e-4) - self.epsilon_scale
    }

    /// Traces the pending shadow rays of `paths[i]` for each `i` in `shadowed` together
    /// ([`Accel::unoccluded_many`]) and adds the contributions of the unblocked ones.
    fn resolve_shadow_rays(&self, paths: &mut [Path], shadowed: &[usize]) {
        if self.has_pass_through {
            for &i in shadowed {
                let path = &mut paths[i];
                if let Some((ray, contribution)) = path.shadowed.take() {
                    let passed = self.transmittance(&ray, &path.wl);
                    if !passed.is_black() {
                        path.radiance += contribution * passed;
                    }
                }
            }
            return;
        }
        let mut segments = Vec::with_capacity(shadowed.len());
        for &i in shadowed {
            let path = &mut paths[i];
            if let Some((ray, contribution)) = path.shadowed {
                let t_max = self.shadow_t_max(&ray);
                if t_max <= 0.0 {
                    // Too short to be blocked, as in `transmittance`.
                    path.radiance += contribution;
                    path.shadowed = None;
                } else {
                    segments.push((ray.origin, ray.dir, t_max));
                }
            }
        }
        let mut unoccluded = vec![false; segments.len()];
        self.accel.unoccluded_many(&segments, &mut unoccluded);
        let mut answers = unoccluded.into_iter();
        for &i in shadowed {
            let path = &mut paths[i];
            if let Some((_, contribution)) = path.shadowed.take() {
                if answers.next() == Some(true) {
                    path.radiance += contribution;
                }
            }
        }
    }

    /// [`Self::transmittance`] in a scene with surfaces a ray can pass: each surface on the
    /// segment passes 1 − its [`opacity`] around it, and of what it covers a smooth thin wall
    /// its straight transmittance T — the expected values of the camera and bounce rays' random
    /// passes ([`Self::surface_hit_passing`]), so both estimate the same light.
    #[inline(never)]
    fn transmittance_through(
        &self,
        p: Vec3,
        dir: Vec3,
        t_max: f32,
        wl: &SampledWavelengths,
    ) -> SampledSpectrum {
        let mut passed = SampledSpectrum::ONE;
        // A ray through an edge two triangles of one surface share hits both: the surface is
        // counted once (hits of its material within the ray offset of one counted).
        let mut counted = [(0.0f32, u32::MAX); 16];
        let mut n_counted = 0;
        self.accel.for_each_hit(p, dir, t_max, |hit| {
            if passed.is_black() {
                return;
            }
            let material = self.scene.triangle_materials[hit.triangle as usize] as usize;
            let seen = counted[..n_counted]
                .iter()
                .any(|&(t, m)| m == material as u32 && (t - hit.t).abs() <= self.epsilon_scale);
            if seen {
                return;
            }
            if n_counted < counted.len() {
                counted[n_counted] = (hit.t, material as u32);
                n_counted += 1;
            }
            let m = &self.scene.materials[material];
            let sp = SurfacePoint::new(self.scene, &hit, p, dir, m.normal_texture.is_some());
            let covered = opacity(self.scene, m, &sp);
            let mut through = SampledSpectrum::splat(1.0 - covered);
            if covered > 0.0 && m.is_thin_wall() {
                // Light travels along −dir, towards the shaded point: ωo = −dir.
                if let Some(t) = self.straight_transmittance(material, &sp, -dir, wl) {
                    through += t * covered;
                }
            }
            passed *= through;
        });
        passed
    }

    /// pdf (solid angle) of sampling the area light at `sp` by emitter sampling from `from`,
    /// a point with geometric normal `from_n`.
    fn area_light_pdf(&self, sp: &SurfacePoint, from: Vec3, from_n: Vec3) -> f32 {
        let Some((light, pmf)) = self.lights.area_light_of(sp.triangle, from, from_n) else {
            return 0.0;
        };
        let strategy = self.settings.light_sampling;
        if strategy == TriangleSampling::SolidAngle {
            let tri = self.scene.triangles[sp.triangle as usize];
            let v = tri.map(|i| self.scene.positions[i as usize]);
            if let Some(seen) = solid_angle_strategy(strategy, from, v, light.area) {
                return pmf * seen.pdf_cosine_weighted((sp.p - from).normalize(), from_n);
            }
        }
        let d = sp.p - from;
        area_pdf_solid_angle(
            pmf,
            light.area,
            d.length_squared(),
            sp.ng.dot(d.normalize()),
        )
    }

    /// One camera path traced to its end, one ray at a time: film value and first-hit AOVs.
    ///
    /// A vertex's shadow ray is traced after its bounce, as [`Self::radiance_of_paths`] traces
    /// them, not between the light sample and the BSDF sample (measured the same speed). The
    /// unblocked contribution is still added before the next vertex's emission, so the radiance
    /// sums its terms in the same order either way.
    #[inline(always)]
    fn radiance(&self, path: &mut Path) {
        loop {
            let u = self.bounce_samples(path);
            let hit = self.accel.closest_hit(path.origin, path.dir, f32::INFINITY);
            let goes_on = self.bounce(path, hit, u);
            if let Some((ray, contribution)) = path.shadowed.take() {
                let passed = self.transmittance(&ray, &path.wl);
                if !passed.is_black() {
                    path.radiance += contribution * passed;
                }
            }
            if !goes_on {
                return;
            }
        }
    }

    /// Many camera paths traced to their ends a bounce at a time, each bounce's rays, and then
    /// its shadow rays, traced together ([`Accel::closest_hits`], [`Accel::unoccluded_many`]),
    /// which pays in scenes too large for the caches. A path's shadow ray is resolved before its
    /// next bounce, so its radiance sums the same terms in the same order as [`Self::radiance`].
    fn radiance_of_paths(&self, paths: &mut [Path]) {
        let mut active: Vec<usize> = (0..paths.len()).collect();
        let mut shadowed = Vec::with_capacity(paths.len());
        let mut rays = Vec::with_capacity(paths.len());
        let mut us = Vec::with_capacity(paths.len());
        let mut hits = vec![None; paths.len()];
        while !active.is_empty() {
            rays.clear();
            us.clear();
            for &i in &active {
                us.push(self.bounce_samples(&mut paths[i]));
                rays.push((paths[i].origin, paths[i].dir));
            }
            self.accel.closest_hits(&rays, &mut hits[..rays.len()]);
            let mut kept = 0;
            shadowed.clear();
            for k in 0..active.len() {
                // The surface data of the hits a few paths ahead, two hops of misses in a scene
                // larger than the caches, start loading while this path is shaded.
                if let Some(Some(hit)) = hits[..active.len()].get(k + 2 * SHADING_PREFETCH_PATHS) {
                    self.scene.prefetch_triangle(hit.triangle);
                }
                if let Some(Some(hit)) = hits[..active.len()].get(k + SHADING_PREFETCH_PATHS) {
                    self.scene.prefetch_vertices(hit.triangle);
                }
                let i = active[k];
                let goes_on = self.bounce(&mut paths[i], hits[k], us[k]);
                if paths[i].shadowed.is_some() {
                    shadowed.push(i);
                }
                if goes_on {
                    active[kept] = i;
                    kept += 1;
                }
            }
            active.truncate(kept);
            self.resolve_shadow_rays(paths, &shadowed);
        }
    }

    /// The sample values of the vertex `path`'s ray will hit, to draw before the ray is traced:
    /// none at the last vertex (`max_depth`), which only collects emission.
    #[inline(always)]
    fn bounce_samples(&self, path: &mut Path) -> BounceSamples {
        if path.depth >= self.settings.max_depth {
            return BounceSamples::default();
        }
        let s = &mut path.sampler;
        BounceSamples {
            u_light: s.next_1d(),
            u_point: s.next_2d(),
            u_lobe: s.next_1d(),
            u_dir: s.next_2d(),
            // The roulette after this vertex's bounce, which tests the depth it leaves behind
            // (`path.depth + 1`) against `rr_depth` as `bounce` does.
            u_roulette: if path.depth + 1 > self.settings.rr_depth {
                s.next_1d()
            } else {
                0.0
            },
        }
    }

    /// Continues `path` from `hit`, the closest hit of its ray: emission, next-event estimation,
    /// the BSDF sample and Russian roulette. False when the path ends there; otherwise its next
    /// ray is set. The next-event estimate's shadow ray is left in `path.shadowed` for the caller
    /// to trace. `u` is the hit vertex's [`Self::bounce_samples`].
    #[inline(always)]
    fn bounce(&self, path: &mut Path, hit: Option<Hit>, u: BounceSamples) -> bool {
        let scene = self.scene;
        let max_depth = self.settings.max_depth;
        'bounce: {
            let Some((sp, dist, straight_excluded)) = self.surface_hit(
                path.origin,
                path.dir,
                hit,
                &mut path.sampler,
                &mut path.throughput,
                &path.wl,
            ) else {
                if self.lights.environment.is_some() {
                    path.radiance += path.throughput
                        * self.environment_seen(
                            path.dir,
                            path.prev_delta,
                            path.prev_pdf_bsdf,
                            &path.wl,
                        );
                }
                break 'bounce false;
            };
            let m = &scene.materials[sp.material as usize];
            let pm = &self.materials[sp.material as usize];
            let wo = -path.dir;
            let geometric_front = sp.n_face.dot(wo) > 0.0;
            // -- absorption inside a volume (KHR_materials_volume), leaving through a back face --
            if !geometric_front {
                if let Some(sigma) = &pm.sigma_a {
                    let distance = m.attenuation.as_ref().map_or(1.0, |a| a.distance);
                    let c = C::eval(sigma, &path.wl);
                    // σ_a = −ln(c)/d: transmittance over `dist` is c^(dist/d).
                    let lnc = SampledSpectrum(glam::Vec4::new(
                        c[0].max(Attenuation::MIN_TRANSMITTANCE).ln(),
                        c[1].max(Attenuation::MIN_TRANSMITTANCE).ln(),
                        c[2].max(Attenuation::MIN_TRANSMITTANCE).ln(),
                        c[3].max(Attenuation::MIN_TRANSMITTANCE).ln(),
                    ));
                    path.throughput *= (lnc * (dist / distance)).exp();
                }
            }
            if path.depth == 1 {
                path.first.depth = dist;
                path.first.normal = sp.ns;
                path.first.material = Some(sp.material);
                let base = m.base_color.rgb
                    * m.base_color_texture.as_ref().map_or(Vec3::ONE, |t| {
                        scene.textures[t.texture]
                            .lookup(t, sp.uv_for(t), true)
                            .xyz()
                    })
                    * sp.vertex_color(scene).truncate();
                path.first.albedo = self.ctx.rec709_to_working * base;
            }
            // -- emission hit --
            let le = emitted::<C>(scene, self.ctx, m, pm, &sp, geometric_front, wo, &path.wl);
            if !le.is_black() {
                let weight = if path.prev_delta {
                    1.0
                } else {
                    let pdf_light = self.area_light_pdf(&sp, path.prev_p, path.prev_n);
                    power_heuristic(path.prev_pdf_bsdf, pdf_light)
                };
                path.radiance += path.throughput * le * weight;
            }
            if path.depth >= max_depth {
                break 'bounce false;
            }
            let mut shading = shade::<C>(scene, self.ctx, m, pm, &sp, wo, &path.wl);
            if straight_excluded {
                shading.bsdf = shading.bsdf.without_straight_transmission();
            }
            let wo_local = shading.frame.to_local(wo);
            if wo_local.z == 0.0 {
                break 'bounce false;
            }
            // -- emitter sampling --
            if !shading.bsdf.is_delta() {
                if let Some((contrib, ray)) =
                    self.sample_light(&sp, &shading, wo_local, u.u_light, u.u_point, &path.wl)
                {
                    path.shadowed = Some((ray, path.throughput * contrib));
                }
            }
            // -- BSDF sampling --
            let Some(bs) = shading.bsdf.sample(wo_local, u.u_lobe, u.u_dir) else {
                break 'bounce false;
            };
            if bs.weight.is_black() {
                break 'bounce false;
            }
            let wi = shading.frame.to_world(bs.wi_local);
            // Reject directions that the geometric normal puts on the wrong side.
            let geo_reflect = sp.ng.dot(wi) * sp.ng.dot(wo) > 0.0;
            if geo_reflect == bs.is_transmission {
                break 'bounce false;
            }
            path.throughput *= bs.weight;
            if bs.is_transmission {
                path.eta_scale *= bs.eta * bs.eta;
                // Only a refraction (η ≠ 1) through a dispersive interface bends each wavelength
                // its own way; a thin wall or a lambertian transmission (η = 1) does not.
                if bs.eta != 1.0 && shading.bsdf.is_dispersive() {
                    C::terminate_secondary(&mut path.wl);
                }
            }
            path.prev_delta = bs.is_delta;
            path.prev_pdf_bsdf = bs.pdf;
            path.prev_p = sp.p;
            path.prev_n = sp.ng;
            path.origin = self.offset(sp.p, sp.ng, wi);
            path.dir = wi;
            path.depth += 1;
            // -- Russian roulette --
            if path.depth > self.settings.rr_depth {
                let q = ((path.throughput * path.eta_scale).max_element()).min(0.95);
                if u.u_roulette >= q {
                    break 'bounce false;
                }
                path.throughput = path.throughput / q;
            }
            true
        }
    }

    /// Next-event estimation from `sp`: contribution f · L · w / pdf (without throughput) if
    /// the returned shadow ray is unblocked.
    #[inline(always)]
    fn sample_light(
        &self,
        sp: &SurfacePoint,
        shading: &surface::Shading,
        wo_local: Vec3,
        u_light: f32,
        u_point: Vec2,
        wl: &SampledWavelengths,
    ) -> Option<(SampledSpectrum, ShadowRay)> {
        let (light, pmf) = self.lights.sample(sp.p, sp.ng, u_light)?;
        let scene = self.scene;
        match light {
            LightRef::Punctual(i) => {
                let l = &self.lights.punctual[i];
                let (wi, dist, falloff) = match l.kind {
                    PunctualKind::Directional => (-l.direction, f32::INFINITY, 1.0),
                    PunctualKind::Point | PunctualKind::Spot { .. } => {
                        let d = l.position - sp.p;
                        let dist2 = d.length_squared();
                        let wi = d / dist2.sqrt();
                        let f = match l.kind {
                            PunctualKind::Spot {
                                inner_cone_rad,
                                outer_cone_rad,
                            } => spot_falloff(l.direction.dot(-wi), inner_cone_rad, outer_cone_rad),
                            _ => 1.0,
                        };
                        (wi, dist2.sqrt(), f / dist2)
                    }
                };
                if falloff <= 0.0 || dist > l.range {
                    return None;
                }
                let f = shading.bsdf.eval(wo_local, shading.frame.to_local(wi));
                if f.is_black() || !self.geometry_allows(sp, wo_local, shading, wi) {
                    return None;
                }
                let ray = ShadowRay {
                    origin: self.offset(sp.p, sp.ng, wi),
                    dir: wi,
                    dist: if dist.is_finite() {
                        dist
                    } else {
                        f32::MAX / 4.0
                    },
                };
                let li = C::eval(&l.intensity, wl) * falloff;
                Some((f * li / pmf, ray))
            }
            LightRef::Environment => self.sample_environment(sp, shading, wo_local, u_point, wl),
            LightRef::Area(i) => {
                let a = self.lights.area[i];
                let tri = scene.triangles[a.triangle as usize];
                let [p0, p1, p2] = tri.map(|v| scene.positions[v as usize]);
                let by_solid_angle =
                    solid_angle_strategy(self.settings.light_sampling, sp.p, [p0, p1, p2], a.area);
                // By solid angle: (b1, b2, density in sr⁻¹) with the receiver's cosine warp.
                let by_solid_angle = match by_solid_angle {
                    Some(seen) => Some(seen.sample_cosine_weighted(u_point, sp.ng)?),
                    None => None,
                };
                let (b1, b2) = match by_solid_angle {
                    Some((b1, b2, _)) => (b1, b2),
                    None => sample_triangle_barycentrics(u_point),
                };
                let q = (1.0 - b1 - b2) * p0 + b1 * p1 + b2 * p2;
                let d = q - sp.p;
                let dist2 = d.length_squared();
                if dist2 <= 0.0 {
                    return None;
                }
                let dist = dist2.sqrt();
                let wi = d / dist;
                let ng_l = (p1 - p0).cross(p2 - p0).normalize();
                let cos_l = ng_l.dot(-wi);
                let m = &scene.materials[scene.triangle_materials[a.triangle as usize] as usize];
                if cos_l <= 0.0 && !m.double_sided {
                    return None;
                }
                let pdf_light = match by_solid_angle {
                    Some((_, _, pdf_sr)) => pmf * pdf_sr,
                    None => area_pdf_solid_angle(pmf, a.area, dist2, cos_l),
                };
                if pdf_light == 0.0 {
                    return None;
                }
                let f = shading.bsdf.eval(wo_local, shading.frame.to_local(wi));
                if f.is_black() || !self.geometry_allows(sp, wo_local, shading, wi) {
                    return None;
                }
                let lsp = SurfacePoint {
                    p: q,
                    n_face: ng_l,
                    ng: ng_l,
                    ns: ng_l,
                    uv: {
                        let uvs = |set: &[Vec2]| {
                            (1.0 - b1 - b2) * set[tri[0] as usize]
                                + b1 * set[tri[1] as usize]
                                + b2 * set[tri[2] as usize]
                        };
                        [uvs(&scene.uvs), uvs(&scene.uvs1)]
                    },
                    tangent: None,
                    material: scene.triangle_materials[a.triangle as usize],
                    triangle: a.triangle,
                    bary: Vec2::new(b1, b2),
                };
                let le = emitted::<C>(
                    scene,
                    self.ctx,
                    m,
                    &self.materials[lsp.material as usize],
                    &lsp,
                    cos_l > 0.0,
                    -wi,
                    wl,
                );
                // An emitter's cut-out or blended parts emit as little as they cover, as when a
                // bounce ray meets them (and passes with probability 1 − opacity).
                let le = if self.has_pass_through {
                    le * opacity(scene, m, &lsp)
                } else {
                    le
                };
                if le.is_black() {
                    return None;
                }
                let origin = self.offset(sp.p, sp.ng, wi);
                let to_light = q - origin;
                let ray = ShadowRay {
                    origin,
                    dir: to_light.normalize(),
                    dist: to_light.length(),
                };
                let pdf_bsdf = shading.bsdf.pdf(wo_local, shading.frame.to_local(wi));
                let w = power_heuristic(pdf_light, pdf_bsdf);
                Some((f * le * (w / pdf_light), ray))
            }
        }
    }

    /// Radiance of the environment reached by an escaping ray, MIS-weighted against light
    /// sampling unless the ray came from a delta lobe (or the camera).
    #[inline(never)]
    fn environment_seen(
        &self,
        dir: Vec3,
        prev_delta: bool,
        prev_pdf_bsdf: f32,
        wl: &SampledWavelengths,
    ) -> SampledSpectrum {
        let Some(env) = &self.lights.environment else {
            return SampledSpectrum::ZERO;
        };
        let weight = if prev_delta {
            1.0
        } else {
            power_heuristic(prev_pdf_bsdf, self.lights.environment_pdf(dir))
        };
        env.radiance(self.ctx, dir, wl) * weight
    }

    /// Next-event estimation toward the environment (a direction from its own sampler).
    #[inline(never)]
    fn sample_environment(
        &self,
        sp: &SurfacePoint,
        shading: &surface::Shading,
        wo_local: Vec3,
        u: Vec2,
        wl: &SampledWavelengths,
    ) -> Option<(SampledSpectrum, ShadowRay)> {
        let env = self.lights.environment.as_ref()?;
        let (wi, pdf_dir) = env.sample(u)?;
        let pdf_light = self.lights.environment_pmf() * pdf_dir;
        let f = shading.bsdf.eval(wo_local, shading.frame.to_local(wi));
        if f.is_black() || !self.geometry_allows(sp, wo_local, shading, wi) {
            return None;
        }
        let ray = ShadowRay {
            origin: self.offset(sp.p, sp.ng, wi),
            dir: wi,
            dist: f32::MAX / 4.0,
        };
        let pdf_bsdf = shading.bsdf.pdf(wo_local, shading.frame.to_local(wi));
        let w = power_heuristic(pdf_light, pdf_bsdf);
        Some((f * env.radiance(self.ctx, wi, wl) * (w / pdf_light), ray))
    }

    /// Light leaks through shading normals: wi must be on the side the BSDF lobe implies.
    #[inline]
    fn geometry_allows(
        &self,
        sp: &SurfacePoint,
        wo_local: Vec3,
        shading: &surface::Shading,
        wi: Vec3,
    ) -> bool {
        let wi_local = shading.frame.to_local(wi);
        let shading_reflect = wi_local.z * wo_local.z > 0.0;
        let wo = shading.frame.to_world(wo_local);
        let geo_reflect = sp.ng.dot(wi) * sp.ng.dot(wo) > 0.0;
        shading_reflect == geo_reflect
    }
}

/// The mean of a carrier's lanes: all four wavelengths in spectral mode, the three channels in
/// RGB mode (whose fourth lane is always 0).
#[inline]
fn lane_mean<C: Carrier>(s: SampledSpectrum) -> f32 {
    if C::MODE == RenderMode::Rgb {
        s.0.truncate().element_sum() / 3.0
    } else {
        s.average()
    }
}

/// Veach's power heuristic with β = 2.
#[inline]
#[must_use]
pub fn power_heuristic(pdf_a: f32, pdf_b: f32) -> f32 {
    let (a, b) = (pdf_a * pdf_a, pdf_b * pdf_b);
    if a + b == 0.0 {
        0.0
    } else if a.is_infinite() {
        1.0
    } else {
        a / (a + b)
    }
}

/// One row of a [`Film`] being rendered by one thread.
struct FilmRow<'a> {
    /// Row index, top row 0.
    y: usize,
    /// The film's height, pixels.
    height: usize,
    pixels: &'a mut [FilmPixel],
    /// Spectral bands per pixel (0 = none) and their sums, `bands` per pixel.
    bands: usize,
    band_sums: &'a mut [f64],
    /// Samples dropped for a NaN, infinite or negative radiance.
    invalid: u64,
}

/// A renderer: the scene's lights and materials prepared for carrier `C`, ready to add samples
/// to a [`Film`]. Build once, then call [`Renderer::render_samples`] for as many sample ranges as
/// needed (progressive passes, checkpoints, split renders).
pub struct Renderer<'a, C: Carrier> {
    context: Context<'a, C>,
    /// The camera's rays for the image's shape (`settings.width` / `settings.height`).
    camera_rays: FilmRays,
}

impl<'a, C: Carrier> Renderer<'a, C> {
    /// Prepares `scene` for rendering through `camera` with `settings` (its sample range is
    /// ignored here; pass ranges to [`Self::render_samples`]).
    #[must_use]
    pub fn new(
        scene: &'a Scene,
        accel: &'a Accel,
        ctx: &'a ColorContext,
        camera: &'a Camera,
        settings: &'a RenderSettings,
    ) -> Self {
        let (lo, hi) = scene.bounds();
        let extent = if lo.x <= hi.x {
            (hi - lo).max_element()
        } else {
            1.0
        };
        let lights = Lights::with_selection(scene, ctx, settings.light_selection);
        let materials: Vec<PreparedMaterial<C>> = scene
            .materials
            .iter()
            .map(|m| PreparedMaterial::new(m, ctx))
            .collect();
        let wavelengths = if C::MODE == RenderMode::Spectral {
            emitter_guided_wavelengths(scene, ctx, &lights, &materials)
        } else {
            WavelengthPdf::visible()
        };
        let context = Context::<C> {
            scene,
            accel,
            ctx,
            lights,
            materials,
            has_pass_through: scene
                .materials
                .iter()
                .any(|m| m.alpha != crate::scene::AlphaMode::Opaque || m.is_thin_wall()),
            settings,
            epsilon_scale: extent * 1e-5,
            wavelengths,
        };
        let camera_rays = camera.film_rays(settings.width as f32 / settings.height as f32);
        Self {
            context,
            camera_rays,
        }
    }

    /// True when the scene has no emitter at all (the image would be black).
    #[must_use]
    pub fn has_no_lights(&self) -> bool {
        self.context.lights.is_empty()
    }

    /// Adds samples `samples` of every pixel to `film`, in parallel over rows on the current
    /// rayon pool. `progress` receives the number of samples finished. Samples are added to each
    /// pixel in increasing index order, so rendering a range in one call or in consecutive
    /// pieces gives bitwise the same film.
    pub fn render_samples(
        &self,
        film: &mut Film,
        samples: std::ops::Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) {
        let w = film.width;
        let invalid = AtomicU64::new(0);
        let spp = samples.end.saturating_sub(samples.start);
        let bands = film.spectral_bands;
        let band_row_len = film.band_row_len();
        let batched = match self.context.settings.ray_batches {
            RayBatches::Auto => self.context.accel.prefers_batches(),
            RayBatches::Always => true,
            RayBatches::Never => false,
        };
        let height = film.height;
        film.pixels
            .par_chunks_mut(w)
            .zip(film.bands.par_chunks_mut(band_row_len))
            .enumerate()
            .for_each(|(y, (pixels, band_sums))| {
                let mut row = FilmRow {
                    y,
                    height,
                    pixels,
                    bands,
                    band_sums,
                    invalid: 0,
                };
                if batched {
                    self.render_row_batched(&mut row, samples.clone());
                } else {
                    self.render_row(&mut row, samples.clone());
                }
                invalid.fetch_add(row.invalid, Ordering::Relaxed);
                progress(w as u64 * spp);
            });
        film.invalid_samples += invalid.load(Ordering::Relaxed);
        film.spp += spp;
    }

    /// A row's samples, one path at a time.
    #[inline(never)]
    fn render_row(&self, row: &mut FilmRow, samples: std::ops::Range<u64>) {
        for x in 0..row.pixels.len() {
            for s in samples.clone() {
                let mut path = self.camera_path(row, x, s);
                self.context.radiance(&mut path);
                self.add_to_film(row, x, s, &path);
            }
        }
    }

    /// A row's samples, the row's paths a bounce at a time with their rays traced together
    /// ([`Accel::closest_hits`]); each pixel still gets its samples in increasing order, so the
    /// film is the same as [`Self::render_row`]'s.
    #[inline(never)]
    fn render_row_batched(&self, row: &mut FilmRow, samples: std::ops::Range<u64>) {
        let mut paths = Vec::with_capacity(row.pixels.len());
        for s in samples {
            paths.clear();
            paths.extend((0..row.pixels.len()).map(|x| self.camera_path(row, x, s)));
            self.context.radiance_of_paths(&mut paths);
            for (x, path) in paths.iter().enumerate() {
                self.add_to_film(row, x, s, path);
            }
        }
    }

    /// The camera ray of pixel x of `row`, sample `s`, with its sampler and wavelengths.
    #[inline(always)]
    fn camera_path(&self, row: &FilmRow, x: usize, s: u64) -> Path {
        let settings = self.context.settings;
        let (w, h) = (row.pixels.len(), row.height);
        let pixel_index = (row.y * w + x) as u64;
        let mut sampler = Sampler::with_kind(settings.sampler, settings.seed, pixel_index, s);
        let offset = settings.filter.sample_offset(sampler.next_2d());
        let wl = C::sample_wavelengths(&self.context.wavelengths, sampler.next_1d());
        let film_pos = Vec2::new(x as f32 + 0.5 + offset.x, row.y as f32 + 0.5 + offset.y);
        let ndc = Vec2::new(
            2.0 * film_pos.x / w as f32 - 1.0,
            1.0 - 2.0 * film_pos.y / h as f32,
        );
        let (origin, dir) = self.camera_rays.ray(ndc);
        Path::new(origin, dir, sampler, wl)
    }

    /// Adds the finished `path` of pixel x of `row`, sample `s`, to the film; a NaN, infinite
    /// or negative radiance is counted and dropped.
    #[inline(always)]
    fn add_to_film(&self, row: &mut FilmRow, x: usize, s: u64, path: &Path) {
        let (l, first, wl) = (path.radiance, &path.first, &path.wl);
        let px = &mut row.pixels[x];
        if !l.is_finite() || l.has_negative() {
            row.invalid += 1;
            px.sum.count += 1;
            return;
        }
        px.sum.add(C::to_film(self.context.ctx, l, wl));
        px.albedo += first.albedo.as_dvec3();
        px.normal += first.normal.as_dvec3();
        if s == 0 {
            px.depth = first.depth;
            px.material = first.material.map_or(-1.0, |m| m as f32);
        }
        let bands = row.bands;
        if bands > 0 {
            // Mean spectral radiance per band: Σ L(λᵢ)/pdfᵢ/4 over λᵢ in the band / width.
            let band_width_nm =
                (crate::spectrum::LAMBDA_MAX_NM - crate::spectrum::LAMBDA_MIN_NM) / bands as f32;
            let b = &mut row.band_sums[x * bands..(x + 1) * bands];
            for i in 0..crate::spectrum::N_SAMPLES {
                if wl.pdf[i] > 0.0 {
                    let k = (((wl.lambda_nm[i] - crate::spectrum::LAMBDA_MIN_NM) / band_width_nm)
                        as usize)
                        .min(bands - 1);
                    b[k] += (l[i] / wl.pdf[i] * 0.25 / band_width_nm) as f64;
                }
            }
        }
    }
}

/// The hero-wavelength density for a scene: the emitters' luminance-normalised spectra, each
/// weighted by its share of the emitted power (area lights summed per material), guide half of
/// the samples ([`WavelengthPdf::guided`]).
fn emitter_guided_wavelengths<C: Carrier>(
    scene: &Scene,
    ctx: &ColorContext,
    lights: &Lights<C>,
    materials: &[PreparedMaterial<C>],
) -> WavelengthPdf {
    let mut emitters: Vec<(&C::Color, f32)> = (0..lights.punctual.len())
        .map(|i| {
            (
                &lights.punctual[i].intensity,
                lights.power_share(LightRef::Punctual(i)),
            )
        })
        .collect();
    let mut per_material = vec![0.0f32; materials.len()];
    for (i, a) in lights.area.iter().enumerate() {
        per_material[scene.triangle_materials[a.triangle as usize] as usize] +=
            lights.power_share(LightRef::Area(i));
    }
    // A textured emitter's spectrum is its texels' uplift (see `emitted`): guide by the mean.
    let textured: Vec<Option<C::Color>> = scene
        .materials
        .iter()
        .zip(&per_material)
        .map(|(m, &pmf)| {
            (pmf > 0.0 && m.emissive_texture.is_some())
                .then(|| C::emission(ctx, &ColorSpec::rgb(scene.mean_emission_rgb(m))))
        })
        .collect();
    for ((m, &pmf), mean) in materials.iter().zip(&per_material).zip(&textured) {
        if pmf > 0.0 {
            emitters.push((mean.as_ref().unwrap_or(&m.emission), pmf));
        }
    }
    if let Some(env) = &lights.environment {
        emitters.push((
            env.representative(),
            lights.power_share(LightRef::Environment),
        ));
    }
    let at = |lambda_nm: f32| SampledWavelengths {
        lambda_nm: glam::Vec4::splat(lambda_nm),
        pdf: glam::Vec4::ONE,
    };
    WavelengthPdf::guided(
        |lambda_nm| {
            let wl = at(lambda_nm);
            emitters.iter().map(|(c, w)| w * C::eval(c, &wl)[0]).sum()
        },
        |lambda_nm| ctx.observer.xyz_bar_f32(lambda_nm).element_sum(),
    )
}

/// Accumulated samples of a whole image: per-pixel sums in f64 and first-hit AOVs.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Per-pixel accumulators, row-major, top row first.
    pub pixels: Vec<FilmPixel>,
    /// Number of spectral bands accumulated (0 = none).
    pub spectral_bands: usize,
    /// Band sums, `spectral_bands` per pixel (empty-but-one when `spectral_bands` = 0).
    pub bands: Vec<f64>,
    /// Samples per pixel added so far.
    pub spp: u64,
    /// Samples rejected for NaN, infinite or negative radiance.
    pub invalid_samples: u64,
}

/// One pixel of a [`Film`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmPixel {
    /// Sum of film values (XYZ or working RGB) and count.
    pub sum: PixelSum,
    /// Sum of first-hit albedos.
    pub albedo: glam::DVec3,
    /// Sum of first-hit normals.
    pub normal: glam::DVec3,
    /// First-hit distance of sample 0.
    pub depth: f32,
    /// First-hit material of sample 0 (−1 none).
    pub material: f32,
}

impl Default for FilmPixel {
    fn default() -> Self {
        Self {
            sum: PixelSum::default(),
            albedo: glam::DVec3::ZERO,
            normal: glam::DVec3::ZERO,
            depth: f32::INFINITY,
            material: -1.0,
        }
    }
}

impl Film {
    /// An empty film; `spectral_bands` > 0 also accumulates that many equal bands over 360–830 nm.
    #[must_use]
    pub fn new(width: usize, height: usize, spectral_bands: usize) -> Self {
        Self {
            width,
            height,
            pixels: vec![FilmPixel::default(); width * height],
            spectral_bands,
            bands: vec![0.0; height * Self::row_len(width, spectral_bands)],
            spp: 0,
            invalid_samples: 0,
        }
    }

    /// Band values per row (1 placeholder per row when no bands are kept, so rows zip).
    fn row_len(width: usize, bands: usize) -> usize {
        if bands == 0 {
            1
        } else {
            width * bands
        }
    }

    fn band_row_len(&self) -> usize {
        Self::row_len(self.width, self.spectral_bands)
    }

    /// The image: working RGB with Y in cd/m², and the AOVs.
    #[must_use]
    pub fn output<C: Carrier>(&self, ctx: &ColorContext) -> RenderOutput {
        let n = self.pixels.len();
        let mut out = RenderOutput {
            width: self.width,
            height: self.height,
            rgb: Vec::with_capacity(n),
            albedo: Vec::with_capacity(n),
            normal: Vec::with_capacity(n),
            depth: Vec::with_capacity(n),
            material_id: Vec::with_capacity(n),
            invalid_samples: self.invalid_samples,
            spp: self.spp,
        };
        let k = 1.0 / self.spp.max(1) as f64;
        for px in &self.pixels {
            out.rgb.push(C::film_to_working(ctx, px.sum.mean()));
            out.albedo.push((px.albedo * k).as_vec3());
            out.normal.push(px.normal.normalize_or_zero().as_vec3());
            out.depth.push(px.depth);
            out.material_id.push(px.material);
        }
        out
    }

    /// Mean spectral radiance per band in W·sr⁻¹·m⁻²·nm⁻¹ (the carrier's luminance-normalised
    /// units divided by K_m = 683 lm/W), `spectral_bands` values per pixel.
    #[must_use]
    pub fn band_radiance(&self) -> Vec<f32> {
        let k = 1.0 / (self.spp.max(1) as f64 * crate::color::photometry::K_M_LM_PER_W);
        self.bands[..self.pixels.len() * self.spectral_bands]
            .iter()
            .map(|v| (v * k) as f32)
            .collect()
    }
}

/// Renders `scene` with carrier `C` through `camera` in one call (tests, simple tools).
/// `cancel` is checked before starting.
#[allow(clippy::too_many_arguments)]
pub fn render<C: Carrier>(
    scene: &Scene,
    accel: &Accel,
    ctx: &ColorContext,
    camera: &Camera,
    settings: &RenderSettings,
    progress: &(dyn Fn(u64) + Sync),
    cancel: &AtomicBool,
) -> RenderOutput {
    let renderer = Renderer::<C>::new(scene, accel, ctx, camera, settings);
    let mut film = Film::new(settings.width, settings.height, 0);
    if !cancel.load(Ordering::Relaxed) {
        renderer.render_samples(
            &mut film,
            settings.sample_start..settings.sample_end,
            progress,
        );
    }
    film.output::<C>(ctx)
}
