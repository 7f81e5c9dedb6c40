//! Ray–scene intersection: one obvhs compressed-wide BVH (CWBVH, Ylitie, Karras & Laine 2017)
//! over every triangle of the scene in world space. The only module that names obvhs.
//!
//! Two facts of obvhs 0.4 shape this module (measured, see `DESIGN.md`): its node test clamps
//! box entry at 1e-4 in units of the ray direction's length and ignores `tmin`, and its
//! primitive ids index `primitive_indices`. So the BVH is built over the scene *rescaled* to a
//! unit-sized box (hits are found down to 1e-4 of the scene's size, whatever its units), and
//! the triangle data are stored in `primitive_indices` order so the hot loop reads them
//! sequentially. Distances returned are in world units.
//!
//! The triangle test is Möller & Trumbore (1997) on precomputed edges, returning the nearest
//! t in (t_min, t_max); barycentrics are recomputed once for the closest hit.

use glam::{Vec3, Vec3A};
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray as BvhRay, RayHit};
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use std::time::Duration;

/// A closest hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index of the triangle in the scene's triangle list.
    pub triangle: u32,
    /// Distance along the (unit) ray direction, world units.
    pub t: f32,
    /// Barycentric coordinates (b1, b2) of the hit; b0 = 1 − b1 − b2.
    pub b1: f32,
    /// Second barycentric coordinate.
    pub b2: f32,
}

#[derive(Clone, Copy, Debug)]
struct PackedTriangle {
    v0: Vec3A,
    e1: Vec3A,
    e2: Vec3A,
}

/// The acceleration structure.
pub struct Accel {
    bvh: CwBvh,
    /// Triangles in `bvh.primitive_indices` order, in the rescaled space.
    packed: Vec<PackedTriangle>,
    /// Original triangle index of each packed triangle.
    original: Vec<u32>,
    /// World → BVH space: p′ = (p − offset) · scale.
    offset: Vec3A,
    scale: f32,
}

impl Accel {
    /// Builds the BVH over `triangles` (vertex indices into `positions`, world space).
    #[must_use]
    pub fn build(positions: &[Vec3], triangles: &[[u32; 3]]) -> Self {
        let (lo, hi) = positions.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let extent = if triangles.is_empty() {
            1.0
        } else {
            (hi - lo).max_element().max(f32::MIN_POSITIVE)
        };
        let offset = if triangles.is_empty() {
            Vec3A::ZERO
        } else {
            Vec3A::from(0.5 * (lo + hi))
        };
        let scale = 1.0 / extent;
        let to_local = |p: Vec3| (Vec3A::from(p) - offset) * scale;
        let tris: Vec<Triangle> = triangles
            .iter()
            .map(|t| Triangle {
                v0: to_local(positions[t[0] as usize]),
                v1: to_local(positions[t[1] as usize]),
                v2: to_local(positions[t[2] as usize]),
            })
            .collect();
        let mut build_time = Duration::ZERO;
        let bvh = if tris.is_empty() {
            CwBvh::default()
        } else {
            obvhs::cwbvh::builder::build_cwbvh_from_tris(
                &tris,
                BvhBuildParams::medium_build(),
                &mut build_time,
            )
        };
        let packed = bvh
            .primitive_indices
            .iter()
            .map(|&i| {
                let t = &tris[i as usize];
                PackedTriangle {
                    v0: t.v0,
                    e1: t.v1 - t.v0,
                    e2: t.v2 - t.v0,
                }
            })
            .collect();
        Self {
            original: bvh.primitive_indices.clone(),
            bvh,
            packed,
            offset,
            scale,
        }
    }

    /// Möller–Trumbore: t of the hit within (t_min, t_max) or `f32::INFINITY`; also (b1, b2).
    #[inline(always)]
    fn intersect_packed(tri: &PackedTriangle, ray: &BvhRay) -> (f32, f32, f32) {
        let p = ray.direction.cross(tri.e2);
        let det = tri.e1.dot(p);
        if det.abs() < 1e-20 {
            return (f32::INFINITY, 0.0, 0.0);
        }
        let inv_det = 1.0 / det;
        let s = ray.origin - tri.v0;
        let b1 = s.dot(p) * inv_det;
        if !(0.0..=1.0).contains(&b1) {
            return (f32::INFINITY, 0.0, 0.0);
        }
        let q = s.cross(tri.e1);
        let b2 = ray.direction.dot(q) * inv_det;
        if b2 < 0.0 || b1 + b2 > 1.0 {
            return (f32::INFINITY, 0.0, 0.0);
        }
        let t = tri.e2.dot(q) * inv_det;
        if t > ray.tmin && t < ray.tmax {
            (t, b1, b2)
        } else {
            (f32::INFINITY, 0.0, 0.0)
        }
    }

    #[inline]
    fn local_ray(&self, origin: Vec3, direction: Vec3, t_max: f32) -> BvhRay {
        let o = (Vec3A::from(origin) - self.offset) * self.scale;
        let t_max_local = if t_max.is_finite() {
            t_max * self.scale
        } else {
            f32::INFINITY
        };
        BvhRay::new(o, Vec3A::from(direction), 0.0, t_max_local)
    }

    /// The closest hit along `origin + t · direction` (`direction` unit length) with t < t_max.
    #[must_use]
    pub fn closest_hit(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<Hit> {
        if self.packed.is_empty() {
            return None;
        }
        let ray = self.local_ray(origin, direction, t_max);
        let mut hit = RayHit::none();
        let packed = &self.packed;
        if !self.bvh.ray_traverse(ray, &mut hit, |r, id| {
            Self::intersect_packed(&packed[id], r).0
        }) {
            return None;
        }
        let id = hit.primitive_id as usize;
        let (t, b1, b2) = Self::intersect_packed(&packed[id], &ray);
        if !t.is_finite() {
            return None;
        }
        Some(Hit {
            triangle: self.original[id],
            t: t / self.scale,
            b1,
            b2,
        })
    }

    /// True when nothing blocks the segment from `origin` along `direction` up to `t_max`.
    #[must_use]
    pub fn unoccluded(&self, origin: Vec3, direction: Vec3, t_max: f32) -> bool {
        if self.packed.is_empty() {
            return true;
        }
        let ray = self.local_ray(origin, direction, t_max);
        let packed = &self.packed;
        self.bvh
            .ray_traverse_miss(ray, |r, id| Self::intersect_packed(&packed[id], r).0)
    }

    /// Every triangle crossed by the segment, nearest first is *not* guaranteed; calls `f` with
    /// (triangle, t, b1, b2) for each. Used for shadow rays through alpha-masked surfaces.
    pub fn for_each_hit(&self, origin: Vec3, direction: Vec3, t_max: f32, mut f: impl FnMut(Hit)) {
        if self.packed.is_empty() {
            return;
        }
        let ray = self.local_ray(origin, direction, t_max);
        let packed = &self.packed;
        let original = &self.original;
        let scale = self.scale;
        self.bvh.ray_traverse_anyhit(ray, |r, id| {
            let (t, b1, b2) = Self::intersect_packed(&packed[id], r);
            if t.is_finite() {
                f(Hit {
                    triangle: original[id],
                    t: t / scale,
                    b1,
                    b2,
                });
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(scale: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let p = [
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ]
        .map(|v| Vec3::from_array(v) * scale);
        (p.to_vec(), vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn hits_at_every_scale() {
        // obvhs clamps box entry at 1e-4 direction lengths; rescaling must keep tiny scenes.
        for scale in [1e-3f32, 1.0, 1e4] {
            let (p, t) = quad(scale);
            let accel = Accel::build(&p, &t);
            let origin = Vec3::new(0.3, 0.2, 1.0) * scale;
            let hit = accel
                .closest_hit(origin, Vec3::NEG_Z, f32::INFINITY)
                .expect("hit");
            assert!((hit.t - scale).abs() < 1e-4 * scale, "{scale}: {}", hit.t);
            assert!(!accel.unoccluded(origin, Vec3::NEG_Z, 2.0 * scale));
            assert!(accel.unoccluded(origin, Vec3::NEG_Z, 0.5 * scale));
            assert!(accel.closest_hit(origin, Vec3::Z, f32::INFINITY).is_none());
        }
    }

    #[test]
    fn barycentrics_reconstruct_the_point() {
        let (p, t) = quad(1.0);
        let accel = Accel::build(&p, &t);
        let hit = accel
            .closest_hit(Vec3::new(0.5, -0.25, 2.0), Vec3::NEG_Z, f32::INFINITY)
            .unwrap();
        let tri = t[hit.triangle as usize];
        let b0 = 1.0 - hit.b1 - hit.b2;
        let q = b0 * p[tri[0] as usize] + hit.b1 * p[tri[1] as usize] + hit.b2 * p[tri[2] as usize];
        assert!((q - Vec3::new(0.5, -0.25, 0.0)).length() < 1e-5, "{q}");
    }
}
