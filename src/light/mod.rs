//! Emitters prepared for a render: punctual lights (`KHR_lights_punctual`) and emissive
//! triangles as area lights, with light selection proportional to estimated power.
//!
//! Photometric conventions (glTF 2.0 `KHR_lights_punctual`): point and spot intensity I in cd,
//! so the illuminance at distance d facing the light is I/d² lux; a directional light's
//! intensity is the illuminance E in lux on a surface facing it; spot lights fall off between
//! the inner and outer cone with the extension's smooth factor
//! `clamp((cos θ − cos θ_outer)/(cos θ_inner − cos θ_outer), 0, 1)²`. The `range` property is
//! ignored: falloff is the physical inverse square. Emissive surfaces emit their luminance in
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

pub mod distribution;
pub mod environment;
pub mod spherical_triangle;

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

/// All emitters of a scene.
#[derive(Clone, Debug)]
pub struct Lights<C: Carrier> {
    /// Punctual lights.
    pub punctual: Vec<Punctual<C>>,
    /// Emissive triangles.
    pub area: Vec<AreaTriangle>,
    /// Cumulative selection probabilities over punctual then area lights.
    cdf: Vec<f32>,
    /// Selection probability of each area triangle (indexed like `area`).
    area_pmf: Vec<f32>,
    /// For each scene triangle, its index in `area` or `u32::MAX`.
    area_of_triangle: Vec<u32>,
    /// The environment, if any (selected last, after punctual and area lights).
    pub environment: Option<EnvironmentLight<C>>,
}

impl<C: Carrier> Lights<C> {
    /// Prepares the scene's emitters for the carrier `C`.
    #[must_use]
    pub fn new(scene: &Scene, ctx: &ColorContext) -> Self {
        let (lo, hi) = scene.bounds();
        let radius = if lo.x <= hi.x {
            0.5 * (hi - lo).length()
        } else {
            1.0
        };
        let mut punctual = Vec::new();
        let mut power = Vec::new();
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
            punctual.push(Punctual {
                kind: l.kind,
                position: l.position,
                direction: l.direction.normalize_or(Vec3::NEG_Z),
                intensity: C::emission(ctx, &color),
                photometric,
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
            let p = std::f32::consts::PI * luminance[material] * tri_area * sides;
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
        let np = punctual.len();
        let area_pmf = (0..area.len())
            .map(|i| {
                if total > 0.0 {
                    power[np + i] / total
                } else {
                    1.0 / power.len() as f32
                }
            })
            .collect();
        Self {
            punctual,
            area,
            cdf,
            area_pmf,
            area_of_triangle,
            environment,
        }
    }

    /// Selection probability of entry `i` of the selection CDF.
    #[inline]
    fn pmf(&self, i: usize) -> f32 {
        self.cdf[i] - if i == 0 { 0.0 } else { self.cdf[i - 1] }
    }

    /// Selection probability of punctual light `i`.
    #[must_use]
    pub fn punctual_pmf(&self, i: usize) -> f32 {
        self.pmf(i)
    }

    /// Selection probability of the environment (0 without one).
    #[inline]
    #[must_use]
    pub fn environment_pmf(&self) -> f32 {
        match self.environment {
            Some(_) => self.pmf(self.cdf.len() - 1),
            None => 0.0,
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

    /// Chooses a light with probability proportional to power; returns it and its probability.
    #[inline]
    #[must_use]
    pub fn sample(&self, u: f32) -> Option<(LightRef, f32)> {
        if self.cdf.is_empty() {
            return None;
        }
        let i = self
            .cdf
            .partition_point(|&c| c <= u)
            .min(self.cdf.len() - 1);
        let pmf = self.pmf(i);
        let (np, na) = (self.punctual.len(), self.area.len());
        Some(if i < np {
            (LightRef::Punctual(i), pmf)
        } else if i < np + na {
            (LightRef::Area(i - np), pmf)
        } else {
            (LightRef::Environment, pmf)
        })
    }

    /// The area light on scene triangle `triangle`, with its selection probability.
    #[inline]
    #[must_use]
    pub fn area_light_of(&self, triangle: u32) -> Option<(AreaTriangle, f32)> {
        match self.area_of_triangle.get(triangle as usize) {
            Some(&i) if i != u32::MAX => Some((self.area[i as usize], self.area_pmf[i as usize])),
            _ => None,
        }
    }
}

/// Spot attenuation of `KHR_lights_punctual` for the cosine between axis and direction.
#[inline]
#[must_use]
pub fn spot_falloff(cos_theta: f32, inner_cone_rad: f32, outer_cone_rad: f32) -> f32 {
    let cos_outer = outer_cone_rad.cos();
    let cos_inner = inner_cone_rad.cos();
    let scale = 1.0 / (cos_inner - cos_outer).max(1e-3);
    let t = ((cos_theta - cos_outer) * scale).clamp(0.0, 1.0);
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
    /// Uniformly in the solid angle the triangle subtends (Arvo 1995) where the receiver is near
    /// it (within [`SOLID_ANGLE_NEAR`] × its area, squared distance), by area elsewhere: far less
    /// noise beside large or close lights (a third of the error on the floor under a lamp), at
    /// the cost of a `sin_cos`, an `atan2` and a few normalisations per light sample there.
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
