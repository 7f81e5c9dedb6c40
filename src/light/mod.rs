//! Emitters prepared for a render: punctual lights (`KHR_lights_punctual`) and emissive
//! triangles as area lights, with light selection by what each light sends to the receiver
//! (a light hierarchy, [`bvh`]) or in proportion to estimated power ([`LightSelection`]).
//!
//! Photometric conventions (glTF 2.0 `KHR_lights_punctual`): point and spot intensity I in cd,
//! so the illuminance at distance d facing the light is I/d² lux; a directional light's
//! intensity is the illuminance E in lux on a surface facing it; spot lights fall off between
//! the inner and outer cone with the extension's smooth factor
//! `clamp((cos θ − cos θ_outer)/(cos θ_inner − cos θ_outer), 0, 1)²`. A point or spot light's
//! `range` is a hard cutoff: the extension says the light "MUST be considered zero" beyond it and
//! asks for the inverse square "as closely as possible" within it, so nothing is blended in
//! between (the extension's sample window `1 − (d/range)⁴` is a real-time renderer's compromise
//! that dims the light well inside its range). Emissive surfaces emit their luminance in
//! cd/m² from the front face (both faces when the material is double-sided).
//!
//! An area light's triangle is sampled uniformly by area (pdf converted to solid angle at the
//! receiver) or, with [`TriangleSampling::SolidAngle`], uniformly in the solid angle it subtends
//! ([`spherical_triangle`], Arvo 1995) where the receiver is near it; either is combined with BSDF
//! sampling by MIS (Veach 1997, power heuristic), whose pdf follows the same choice
//! ([`triangle_light_pdf`]).
//!
//! The environment (radiance from every direction that leaves the scene, luminance in cd/m²;
//! uniform or a latitude-longitude map, [`environment`]) is sampled uniformly over the sphere
//! or, for a map, by its texels' luminance. It is selected with probability 1/2
//! when the scene has other emitters too, which share the other half by power — as pbrt-v4's
//! `BVHLightSampler` treats infinite lights; the power an environment sends through the scene's
//! bounding sphere (4π · πR² · L) says little about what a given point receives from it, and
//! selecting by it starves small lights of samples.

pub mod bvh;
pub mod distribution;
pub mod environment;
pub mod spherical_triangle;

pub use bvh::{LightBounds, LightBvh};
pub use environment::EnvironmentLight;
pub use spherical_triangle::SphericalTriangle;

use crate::scene::{PunctualKind, Scene};
use crate::spectrum::carrier::{Carrier, ColorContext};
use glam::{Vec2, Vec3};

/// A prepared punctual light.
#[derive(Clone, Debug)]
pub struct Punctual<C: Carrier> {
    /// Kind and cone.
    pub kind: PunctualKind,
    /// Position (point, spot).
    pub position: Vec3,
    /// Unit direction the light travels / points to.
    pub direction: Vec3,
    /// Intensity (cd, luminance-normalised carrier units) or illuminance (lux) spectrum.
    pub intensity: C::Color,
    /// Scalar luminous intensity (cd) or illuminance (lux), for power estimates.
    pub photometric: f32,
    /// Distance beyond which the light is zero (glTF `range`), scene units; ∞ without one.
    pub range: f32,
}

/// A prepared emissive triangle.
#[derive(Clone, Copy, Debug)]
pub struct AreaTriangle {
    /// Scene triangle index.
    pub triangle: u32,
    /// Area in scene units².
    pub area: f32,
}

/// A light chosen by [`Lights::sample`].
#[derive(Clone, Copy, Debug)]
pub enum LightRef {
    /// Index into `punctual`.
    Punctual(usize),
    /// Index into `area`.
    Area(usize),
    /// The environment.
    Environment,
}

/// How [`Lights::sample`] chooses among the emitters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LightSelection {
    /// By a conservative estimate of what each light sends to the receiving point, through the
    /// light hierarchy of [`bvh`] (pbrt-v4's default); directional lights and the environment,
    /// which no bound in space contains, share 1/(n + 1) each with the hierarchy.
    #[default]
    Bvh,
    /// In proportion to each light's power, wherever the receiver is (the environment taking
    /// half when there are other emitters).
    Power,
}

/// All emitters of a scene.
#[derive(Clone, Debug)]
pub struct Lights<C: Carrier> {
    /// Punctual lights.
    pub punctual: Vec<Punctual<C>>,
    /// Emissive triangles.
    pub area: Vec<AreaTriangle>,
    /// The environment, if any.
    pub environment: Option<EnvironmentLight<C>>,
    selection: LightSelection,
    /// Cumulative power shares over punctual, then area lights, then the environment: the
    /// selection of [`LightSelection::Power`], and every light's share for wavelength guiding.
    cdf: Vec<f32>,
    /// For each scene triangle, its index in `area` or `u32::MAX`.
    area_of_triangle: Vec<u32>,
    /// The hierarchy over point and spot lights (`bounded` order), then every area light.
    bvh: LightBvh,
    /// The punctual lights in the hierarchy, by their index there; after them come `area_groups`.
    bounded_punctual: Vec<usize>,
    /// The area lights as the hierarchy holds them: single triangles, and the two triangles of
    /// each quad (chosen between by area once the hierarchy has chosen the quad).
    area_groups: Vec<AreaGroup>,
    /// The group of each area light (indexed like `area`).
    group_of_area: Vec<u32>,
    /// Lights without a bound in space (directional lights, then the environment).
    infinite: Vec<LightRef>,
}

impl<C: Carrier> Lights<C> {
    /// Prepares the scene's emitters for the carrier `C`, selected by the light hierarchy.
    #[must_use]
    pub fn new(scene: &Scene, ctx: &ColorContext) -> Self {
        Self::with_selection(scene, ctx, LightSelection::default())
    }

    /// Prepares the scene's emitters for the carrier `C`, selected as `selection` says.
    #[must_use]
    pub fn with_selection(scene: &Scene, ctx: &ColorContext, selection: LightSelection) -> Self {
        let (lo, hi) = scene.bounds();
        let radius = if lo.x <= hi.x {
            0.5 * (hi - lo).length()
        } else {
            1.0
        };
        let mut punctual = Vec::new();
        let mut power = Vec::new();
        let mut bounds = Vec::new();
        let mut bounded_punctual = Vec::new();
        let mut infinite = Vec::new();
        for l in &scene.lights {
            let mut color = l.color.clone();
            color.rgb *= l.intensity;
            let photometric = ColorContext::rec709_luminance(color.rgb);
            let p = match l.kind {
                PunctualKind::Point => 4.0 * std::f32::consts::PI * photometric,
                PunctualKind::Spot {
                    inner_cone_rad,
                    outer_cone_rad,
                } => {
                    2.0 * std::f32::consts::PI
                        * (1.0 - (0.5 * (inner_cone_rad + outer_cone_rad)).cos())
                        * photometric
                }
                PunctualKind::Directional => std::f32::consts::PI * radius * radius * photometric,
            };
            power.push(p.max(0.0));
            let direction = l.direction.normalize_or(Vec3::NEG_Z);
            // pbrt-v4 bounds point and spot lights alike by Φ = 4π I.
            let phi = 4.0 * std::f32::consts::PI * photometric.max(0.0);
            let bound = match l.kind {
                PunctualKind::Point => Some(LightBounds::point(l.position, phi)),
                PunctualKind::Spot {
                    inner_cone_rad,
                    outer_cone_rad,
                } => Some(LightBounds::spot(
                    l.position,
                    direction,
                    inner_cone_rad,
                    outer_cone_rad,
                    phi,
                )),
                PunctualKind::Directional => None,
            };
            match bound {
                Some(b) => {
                    bounds.push(b);
                    bounded_punctual.push(punctual.len());
                }
                None => infinite.push(LightRef::Punctual(punctual.len())),
            }
            punctual.push(Punctual {
                kind: l.kind,
                position: l.position,
                direction,
                intensity: C::emission(ctx, &color),
                photometric,
                range: l.range.unwrap_or(f32::INFINITY),
            });
        }
        let mut area = Vec::new();
        let mut area_of_triangle = vec![u32::MAX; scene.triangles.len()];
        let mut area_power = Vec::new();
        // Mean emitted luminance per material, emissive textures averaged in.
        let luminance: Vec<f32> = scene
            .materials
            .iter()
            .map(|m| {
                if m.is_emissive() {
                    ColorContext::rec709_luminance(scene.mean_emission_rgb(m))
                } else {
                    0.0
                }
            })
            .collect();
        for (i, tri) in scene.triangles.iter().enumerate() {
            let material = scene.triangle_materials[i] as usize;
            let m = &scene.materials[material];
            if !m.is_emissive() {
                continue;
            }
            let [a, b, c] = tri.map(|v| scene.positions[v as usize]);
            let tri_area = 0.5 * (b - a).cross(c - a).length();
            let sides = if m.double_sided { 2.0 } else { 1.0 };
            if luminance[material] <= 0.0 {
                continue;
            }
            // An emissive texture's triangles by their own part of it; no less than 1 % of the
            // material's mean, so a bright feature between the few texels looked at is still
            // sampled now and then.
            let l = if m.emissive_texture.is_some() {
                ColorContext::rec709_luminance(scene.triangle_emission_rgb(i))
                    .max(0.01 * luminance[material])
            } else {
                luminance[material]
            };
            let p = std::f32::consts::PI * l * tri_area * sides;
            if p <= 0.0 {
                continue;
            }
            area_of_triangle[i] = area.len() as u32;
            area.push(AreaTriangle {
                triangle: i as u32,
                area: tri_area,
            });
            area_power.push(p.max(1e-12));
        }
        let area_groups = quad_groups(scene, &area, &area_power);
        let mut group_of_area = vec![0u32; area.len()];
        for (g, group) in area_groups.iter().enumerate() {
            let members = &area[group.first as usize..][..group.count as usize];
            let mut corners = Vec::with_capacity(6);
            for (k, a) in members.iter().enumerate() {
                group_of_area[group.first as usize + k] = g as u32;
                let tri = scene.triangles[a.triangle as usize];
                corners.extend(tri.map(|v| scene.positions[v as usize]));
            }
            let m =
                &scene.materials[scene.triangle_materials[members[0].triangle as usize] as usize];
            let normal = (corners[1] - corners[0])
                .cross(corners[2] - corners[0])
                .normalize_or(Vec3::Z);
            let phi = area_power[group.first as usize..][..group.count as usize]
                .iter()
                .sum();
            bounds.push(LightBounds::planar(&corners, normal, phi, m.double_sided));
        }
        power.extend(area_power);
        let environment = scene
            .environment
            .as_ref()
            .and_then(|env| EnvironmentLight::new(env, ctx));
        if environment.is_some() {
            // Half of all selections, whatever the other emitters' power (see the module doc).
            let others: f32 = power.iter().sum();
            power.push(if power.is_empty() { 1.0 } else { others });
        }
        let total: f32 = power.iter().sum();
        let mut cdf = Vec::with_capacity(power.len());
        let mut acc = 0.0;
        for p in &power {
            acc += if total > 0.0 {
                p / total
            } else {
                1.0 / power.len() as f32
            };
            cdf.push(acc);
        }
        if environment.is_some() {
            infinite.push(LightRef::Environment);
        }
        Self {
            punctual,
            area,
            environment,
            selection,
            cdf,
            area_of_triangle,
            bvh: if selection == LightSelection::Bvh {
                LightBvh::build(&bounds)
            } else {
                LightBvh::default()
            },
            bounded_punctual,
            area_groups,
            group_of_area,
            infinite,
        }
    }

    /// Under [`LightSelection::Bvh`], the probability of choosing any one light without a bound
    /// in space (directional lights, the environment): 1/(n + 1), or 1/n without bounded lights.
    #[inline]
    fn infinite_pmf(&self) -> f32 {
        let n = self.infinite.len() + usize::from(!self.bvh.is_empty());
        if self.infinite.is_empty() {
            0.0
        } else {
            1.0 / n as f32
        }
    }

    /// The light of index `i` in the hierarchy, with u ∈ [0, 1) choosing within a quad: the
    /// light and the probability of that choice.
    #[inline]
    fn bounded(&self, i: usize, u: f32) -> (LightRef, f32) {
        match self.bounded_punctual.get(i) {
            Some(&p) => (LightRef::Punctual(p), 1.0),
            None => {
                let g = &self.area_groups[i - self.bounded_punctual.len()];
                if g.count == 2 && u >= g.first_fraction {
                    (LightRef::Area(g.first as usize + 1), 1.0 - g.first_fraction)
                } else {
                    (LightRef::Area(g.first as usize), g.first_fraction)
                }
            }
        }
    }

    /// Power share of entry `i` of the power CDF.
    #[inline]
    fn share(&self, i: usize) -> f32 {
        self.cdf[i] - if i == 0 { 0.0 } else { self.cdf[i - 1] }
    }

    /// The light's share of the scene's emitted power (the environment: half when there are
    /// other emitters): what [`LightSelection::Power`] selects by, and a receiver-independent
    /// weight of each light's spectrum for wavelength guiding.
    #[must_use]
    pub fn power_share(&self, light: LightRef) -> f32 {
        match light {
            LightRef::Punctual(i) => self.share(i),
            LightRef::Area(i) => self.share(self.punctual.len() + i),
            LightRef::Environment if self.environment.is_some() => self.share(self.cdf.len() - 1),
            LightRef::Environment => 0.0,
        }
    }

    /// Selection probability of the environment (0 without one); the same at every receiver.
    #[inline]
    #[must_use]
    pub fn environment_pmf(&self) -> f32 {
        match (&self.environment, self.selection) {
            (None, _) => 0.0,
            (Some(_), LightSelection::Power) => self.power_share(LightRef::Environment),
            (Some(_), LightSelection::Bvh) => self.infinite_pmf(),
        }
    }

    /// Solid-angle pdf with which light sampling produces direction `dir` toward the
    /// environment (selection probability × the environment's own direction pdf).
    #[inline]
    #[must_use]
    pub fn environment_pdf(&self, dir: Vec3) -> f32 {
        match &self.environment {
            Some(env) => self.environment_pmf() * env.pdf(dir),
            None => 0.0,
        }
    }

    /// True when the scene has no emitter.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.cdf.is_empty()
    }

    /// Chooses a light for the receiver at `p` with geometric normal `n` (zero for none) from
    /// u ∈ [0, 1); returns it and its selection probability, or `None` when no light is chosen
    /// (none can reach `p`).
    #[inline]
    #[must_use]
    pub fn sample(&self, p: Vec3, n: Vec3, u: f32) -> Option<(LightRef, f32)> {
        if self.cdf.is_empty() {
            return None;
        }
        if self.selection == LightSelection::Power {
            let i = self
                .cdf
                .partition_point(|&c| c <= u)
                .min(self.cdf.len() - 1);
            let (np, na) = (self.punctual.len(), self.area.len());
            let light = if i < np {
                LightRef::Punctual(i)
            } else if i < np + na {
                LightRef::Area(i - np)
            } else {
                LightRef::Environment
            };
            return Some((light, self.share(i)));
        }
        let p_infinite = self.infinite_pmf() * self.infinite.len() as f32;
        if u < p_infinite {
            let k = ((u / p_infinite * self.infinite.len() as f32) as usize)
                .min(self.infinite.len() - 1);
            return Some((self.infinite[k], self.infinite_pmf()));
        }
        let u = ((u - p_infinite) / (1.0 - p_infinite)).min(1.0 - f32::EPSILON / 2.0);
        let (i, pmf, u_within) = self.bvh.sample(p, n, u)?;
        let (light, pmf_within) = self.bounded(i, u_within);
        Some((light, pmf * pmf_within * (1.0 - p_infinite)))
    }

    /// The area light on scene triangle `triangle` and the probability that [`Self::sample`]
    /// chooses it for the receiver at `p` with geometric normal `n` (for the MIS weight of a
    /// BSDF-sampled hit on it).
    #[inline]
    #[must_use]
    pub fn area_light_of(&self, triangle: u32, p: Vec3, n: Vec3) -> Option<(AreaTriangle, f32)> {
        let i = *self.area_of_triangle.get(triangle as usize)?;
        if i == u32::MAX {
            return None;
        }
        let i = i as usize;
        let pmf = match self.selection {
            LightSelection::Power => self.power_share(LightRef::Area(i)),
            LightSelection::Bvh => {
                let p_infinite = self.infinite_pmf() * self.infinite.len() as f32;
                let g = self.group_of_area[i] as usize;
                let group = &self.area_groups[g];
                let within = if i == group.first as usize {
                    group.first_fraction
                } else {
                    1.0 - group.first_fraction
                };
                (1.0 - p_infinite) * within * self.bvh.pmf(p, n, self.bounded_punctual.len() + g)
            }
        };
        Some((self.area[i], pmf))
    }

    /// The area light on scene triangle `triangle`, if it is one.
    #[inline]
    #[must_use]
    pub fn area_index(&self, triangle: u32) -> Option<usize> {
        match self.area_of_triangle.get(triangle as usize) {
            Some(&i) if i != u32::MAX => Some(i as usize),
            _ => None,
        }
    }
}

/// One or two consecutive area lights that the light hierarchy holds as one: a quad's two
/// triangles.
#[derive(Clone, Copy, Debug)]
struct AreaGroup {
    /// Index of the first in `Lights::area`.
    first: u32,
    /// 1 or 2.
    count: u8,
    /// The first's share of the group's power (1 for a single triangle).
    first_fraction: f32,
}

/// Groups the area lights into quads where two consecutive ones are the halves of one: the
/// same material, an edge in common (two vertex positions) and the same plane. The hierarchy's
/// importance could not tell such halves apart, so choosing between them by power (by area
/// unless an emissive texture varies over the quad) loses nothing, and a quad light takes one
/// node instead of three.
fn quad_groups(scene: &Scene, area: &[AreaTriangle], power: &[f32]) -> Vec<AreaGroup> {
    let mut groups = Vec::with_capacity(area.len());
    let mut k = 0;
    while k < area.len() {
        let pair = area.get(k + 1).filter(|next| {
            let (t0, t1) = (area[k].triangle as usize, next.triangle as usize);
            let (a, b) = (scene.triangles[t0], scene.triangles[t1]);
            // By position: flat-shaded meshes give each triangle vertices of its own.
            let at = |v: &u32| scene.positions[*v as usize];
            let shared = a
                .iter()
                .filter(|v| b.iter().any(|w| at(w) == at(v)))
                .count();
            let normal = |t: [u32; 3]| {
                let [p0, p1, p2] = t.map(|v| scene.positions[v as usize]);
                (p1 - p0).cross(p2 - p0).normalize_or_zero()
            };
            scene.triangle_materials[t0] == scene.triangle_materials[t1]
                && shared == 2
                && normal(a).dot(normal(b)) > 1.0 - 1e-6
        });
        let group = match pair {
            Some(_) => AreaGroup {
                first: k as u32,
                count: 2,
                first_fraction: power[k] / (power[k] + power[k + 1]),
            },
            None => AreaGroup {
                first: k as u32,
                count: 1,
                first_fraction: 1.0,
            },
        };
        k += usize::from(group.count);
        groups.push(group);
    }
    groups
}

/// Spot attenuation of `KHR_lights_punctual` for the cosine between axis and direction: 1 inside
/// the inner cone, 0 outside the outer one, and between them t² of the linear ramp t in cos θ,
/// the extension's recommended curve.
///
/// The extension's sample code divides by max(0.001, cos inner − cos outer), a shader's guard
/// against a zero width; for cones narrower than that (a 0.8°/0.9° spot has a width of 2.6·10⁻⁵)
/// it would put the whole cone on the ramp and light its axis at 1.5 % of the stated intensity.
/// Here only a width that is not positive in f32 is special: a hard edge at the outer cone.
#[inline]
#[must_use]
pub fn spot_falloff(cos_theta: f32, inner_cone_rad: f32, outer_cone_rad: f32) -> f32 {
    let cos_outer = outer_cone_rad.cos();
    let width = inner_cone_rad.cos() - cos_outer;
    if width <= 0.0 {
        return if cos_theta > cos_outer { 1.0 } else { 0.0 };
    }
    let t = ((cos_theta - cos_outer) / width).clamp(0.0, 1.0);
    t * t
}

/// Solid-angle pdf of sampling a point on an area light uniformly by area, after choosing the
/// light with probability `pmf`: pmf · d² / (A |cos θ_l|), 0 at grazing angles.
#[inline]
#[must_use]
pub fn area_pdf_solid_angle(pmf: f32, area: f32, dist2: f32, cos_light: f32) -> f32 {
    let c = cos_light.abs();
    if c <= 0.0 || area <= 0.0 {
        0.0
    } else {
        pmf * dist2 / (area * c)
    }
}

/// How next-event estimation samples a point on a triangle light.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TriangleSampling {
    /// Uniformly by area (as Mitsuba 3 does): the cheapest, and as good as solid-angle sampling
    /// where the light is small as seen from the receiver.
    #[default]
    Area,
    /// In the solid angle the triangle subtends (Arvo 1995), warped towards the receiver's
    /// cosine (pbrt-v4's bilinear warp), where the receiver is near it (within
    /// [`SOLID_ANGLE_NEAR`] × its area, squared distance), by area elsewhere: far less noise
    /// beside large or close lights (a fifth of the error on the floor under a lamp), at the cost
    /// of a `sin_cos`, an `atan2` and a few normalisations per light sample there, and of the
    /// inverse map for the MIS weight of a BSDF-sampled hit there.
    SolidAngle,
}

/// With [`TriangleSampling::SolidAngle`]: squared distance from the receiver to a triangle
/// light's centroid, in units of the light's area, beyond which the light is still sampled by
/// area. There it subtends less than about 1/16 sr and area sampling's density varies over it by
/// less than about ±25 %, too little to pay for the spherical construction (on the floor under a
/// lamp of `tests/render_area_light.rs` this threshold and none at all give the same noise).
const SOLID_ANGLE_NEAR: f32 = 16.0;

/// The triangle light `v` (area `area`) as seen from the receiver `from` when `strategy` samples
/// it there by solid angle ([`SphericalTriangle::sample`], density 1/Ω); `None` when it is
/// sampled by area (density d²/(A |cos θ_l|)). Both the light sample and the MIS weight of a
/// BSDF-sampled hit on the light follow this one decision.
#[inline]
#[must_use]
pub fn solid_angle_strategy(
    strategy: TriangleSampling,
    from: Vec3,
    v: [Vec3; 3],
    area: f32,
) -> Option<SphericalTriangle> {
    if strategy == TriangleSampling::Area {
        return None;
    }
    let centroid = (v[0] + v[1] + v[2]) * (1.0 / 3.0);
    if (centroid - from).length_squared() > SOLID_ANGLE_NEAR * area {
        return None;
    }
    near_spherical_triangle(from, v)
}

/// A near triangle light seen from `from`, when [`spherical_triangle::use_solid_angle`] accepts
/// its solid angle. Out of line: the path loop's common case keeps its code as compact as
/// without it.
#[inline(never)]
fn near_spherical_triangle(from: Vec3, v: [Vec3; 3]) -> Option<SphericalTriangle> {
    let seen = SphericalTriangle::new(from, v);
    spherical_triangle::use_solid_angle(seen.solid_angle_sr).then_some(seen)
}

/// Uniform direction on the unit sphere from u ∈ [0,1)² (pdf 1/4π; pbrt-v4 `SampleUniformSphere`).
#[inline]
#[must_use]
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (sin, cos) = (std::f32::consts::TAU * u.y).sin_cos();
    Vec3::new(r * cos, r * sin, z)
}

/// Uniform point on a triangle from u ∈ [0,1)² (barycentrics b1, b2), Heitz 2019's
/// low-distortion square-to-triangle map.
#[inline]
#[must_use]
pub fn sample_triangle_barycentrics(u: Vec2) -> (f32, f32) {
    let (mut b0, mut b1);
    if u.x < u.y {
        b0 = u.x / 2.0;
        b1 = u.y - b0;
    } else {
        b1 = u.y / 2.0;
        b0 = u.x - b1;
    }
    b0 = b0.clamp(0.0, 1.0);
    b1 = b1.clamp(0.0, 1.0 - b0);
    (b1, 1.0 - b0 - b1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spot_falloff_follows_the_extension() {
        let (inner, outer) = (0.2f32, 0.5f32);
        assert_eq!(spot_falloff(1.0, inner, outer), 1.0);
        assert_eq!(spot_falloff(inner.cos(), inner, outer), 1.0);
        assert_eq!(spot_falloff(outer.cos(), inner, outer), 0.0);
        let mid = 0.5 * (inner.cos() + outer.cos());
        assert!((spot_falloff(mid, inner, outer) - 0.25).abs() < 1e-5);
        // A narrow spot (cos inner − cos outer = 2.6·10⁻⁵, below the sample code's 0.001 floor)
        // is still fully lit inside its inner cone and ramps only between the two cones.
        let (inner, outer) = (0.8f32.to_radians(), 0.9f32.to_radians());
        assert_eq!(spot_falloff(1.0, inner, outer), 1.0);
        assert_eq!(spot_falloff(0.7f32.to_radians().cos(), inner, outer), 1.0);
        assert_eq!(spot_falloff(0.95f32.to_radians().cos(), inner, outer), 0.0);
        let mid = 0.85f32.to_radians().cos();
        let t = f64::from(mid - outer.cos()) / f64::from(inner.cos() - outer.cos());
        assert!((f64::from(spot_falloff(mid, inner, outer)) - t * t).abs() < 1e-3);
        // Equal cones in f32: a hard edge at the outer cone.
        assert_eq!(spot_falloff(1.0, 0.5, 0.5), 1.0);
        assert_eq!(spot_falloff(0.6f32.cos(), 0.5, 0.5), 0.0);
    }

    #[test]
    fn uniform_sphere_directions_are_unit_and_uniform() {
        // Unit length; mean direction 0; the fraction within any cap of half-angle θ is
        // (1 − cos θ)/2 (Archimedes' hat-box theorem).
        let n = 200;
        let (mut mean, mut in_cap) = (Vec3::ZERO, 0usize);
        let axis = Vec3::new(0.3, -0.5, 0.8).normalize();
        let cos_cap = 0.6f32;
        for i in 0..n {
            for j in 0..n {
                let w = sample_uniform_sphere(Vec2::new(
                    (i as f32 + 0.5) / n as f32,
                    (j as f32 + 0.5) / n as f32,
                ));
                assert!((w.length() - 1.0).abs() < 1e-5);
                mean += w;
                in_cap += usize::from(w.dot(axis) > cos_cap);
            }
        }
        let total = (n * n) as f32;
        assert!((mean / total).length() < 1e-3);
        let fraction = in_cap as f32 / total;
        assert!(
            (fraction - (1.0 - cos_cap) / 2.0).abs() < 3e-3,
            "{fraction}"
        );
    }

    #[test]
    fn triangle_sampling_is_uniform() {
        // Mean of uniform barycentrics is (1/3, 1/3).
        let n = 256;
        let mut s = Vec2::ZERO;
        for i in 0..n {
            for j in 0..n {
                let (b1, b2) = sample_triangle_barycentrics(Vec2::new(
                    (i as f32 + 0.5) / n as f32,
                    (j as f32 + 0.5) / n as f32,
                ));
                assert!(b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0 + 1e-6);
                s += Vec2::new(b1, b2);
            }
        }
        s /= (n * n) as f32;
        assert!((s - Vec2::splat(1.0 / 3.0)).length() < 1e-3, "{s}");
    }
}
