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
//! The triangle test is the watertight one of Woop, Benthin & Wald (2013), "Watertight
//! Ray/Triangle Intersection", JCGT 2(1): the ray is sheared once per query so that it runs along
//! +z, each triangle is tested with three 2D edge functions (recomputed in f64 when one is exactly
//! 0), and a ray aimed at a shared edge or vertex hits at least one of the triangles around it —
//! Möller–Trumbore, which obvhs uses, misses about 1.5 % of such rays. Barycentrics are recomputed
//! once for the closest hit.

use glam::{Mat3A, Vec3, Vec3A};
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
    v: [Vec3A; 3],
}

/// A ray prepared for the watertight test: its origin and the per-ray affine map that permutes
/// the axes (largest direction component → z) and shears the direction onto +z, as one matrix so
/// that each vertex is transformed by three SIMD multiply-adds.
#[derive(Clone, Copy, Debug)]
struct ShearedRay {
    origin: Vec3A,
    shear: Mat3A,
}

impl ShearedRay {
    #[inline]
    fn new(ray: &BvhRay) -> Self {
        let d = ray.direction;
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        // Column j is the image of axis j: (1,0,0) for kx, (0,1,0) for ky, (−Sx, −Sy, Sz) for kz.
        let mut cols = [Vec3A::ZERO; 3];
        cols[kx] = Vec3A::X;
        cols[ky] = Vec3A::Y;
        cols[kz] = Vec3A::new(-d[kx] / d[kz], -d[ky] / d[kz], 1.0 / d[kz]);
        Self {
            origin: ray.origin,
            shear: Mat3A::from_cols(cols[0], cols[1], cols[2]),
        }
    }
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
                    v: [t.v0, t.v1, t.v2],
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

    /// Watertight test (Woop, Benthin & Wald 2013): (t, b1, b2) of a hit with t in
    /// (t_min, t_max), or t = ∞.
    #[inline(always)]
    fn intersect_packed(
        tri: &PackedTriangle,
        ray: &ShearedRay,
        t_min: f32,
        t_max: f32,
    ) -> (f32, f32, f32) {
        const MISS: (f32, f32, f32) = (f32::INFINITY, 0.0, 0.0);
        let a = ray.shear * (tri.v[0] - ray.origin);
        let b = ray.shear * (tri.v[1] - ray.origin);
        let c = ray.shear * (tri.v[2] - ray.origin);
        let (ax, ay) = (a.x, a.y);
        let (bx, by) = (b.x, b.y);
        let (cx, cy) = (c.x, c.y);
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            // On an edge in f32: decide in f64 so neighbouring triangles agree.
            let f =
                |p: f32, q: f32, r: f32, s: f32| (p as f64 * q as f64 - r as f64 * s as f64) as f32;
            u = f(cx, by, cy, bx);
            v = f(ax, cy, ay, cx);
            w = f(bx, ay, by, ax);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return MISS;
        }
        let det = u + v + w;
        if det == 0.0 {
            return MISS;
        }
        let t_scaled = u * a.z + v * b.z + w * c.z;
        let inv_det = 1.0 / det;
        let t = t_scaled * inv_det;
        if t > t_min && t < t_max {
            (t, v * inv_det, w * inv_det)
        } else {
            MISS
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
        let sheared = ShearedRay::new(&ray);
        let mut hit = RayHit::none();
        let packed = &self.packed;
        if !self.bvh.ray_traverse(ray, &mut hit, |r, id| {
            Self::intersect_packed(&packed[id], &sheared, r.tmin, r.tmax).0
        }) {
            return None;
        }
        let id = hit.primitive_id as usize;
        let (t, b1, b2) = Self::intersect_packed(&packed[id], &sheared, ray.tmin, ray.tmax);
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
        let sheared = ShearedRay::new(&ray);
        let packed = &self.packed;
        self.bvh.ray_traverse_miss(ray, |r, id| {
            Self::intersect_packed(&packed[id], &sheared, r.tmin, r.tmax).0
        })
    }

    /// Every triangle crossed by the segment, nearest first is *not* guaranteed; calls `f` with
    /// (triangle, t, b1, b2) for each. Used for shadow rays through alpha-masked surfaces.
    pub fn for_each_hit(&self, origin: Vec3, direction: Vec3, t_max: f32, mut f: impl FnMut(Hit)) {
        if self.packed.is_empty() {
            return;
        }
        let ray = self.local_ray(origin, direction, t_max);
        let sheared = ShearedRay::new(&ray);
        let packed = &self.packed;
        let original = &self.original;
        let scale = self.scale;
        self.bvh.ray_traverse_anyhit(ray, |r, id| {
            let (t, b1, b2) = Self::intersect_packed(&packed[id], &sheared, r.tmin, r.tmax);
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

    /// Rays aimed exactly at the shared edges and the centre vertex of a fan of triangles must
    /// hit the fan (Möller–Trumbore misses some of them).
    #[test]
    fn watertight_on_shared_edges_and_vertices() {
        let n = 7;
        let mut p = vec![Vec3::new(0.1, -0.05, 0.0)];
        for i in 0..n {
            let a = i as f32 / n as f32 * std::f32::consts::TAU + 0.3;
            p.push(Vec3::new(a.cos(), a.sin(), 0.013 * i as f32));
        }
        let tris: Vec<[u32; 3]> = (0..n as u32)
            .map(|i| [0, 1 + i, 1 + (i + 1) % n as u32])
            .collect();
        let accel = Accel::build(&p, &tris);
        let mut misses = 0;
        let mut total = 0;
        for k in 0..2000 {
            let f = k as f32 * 0.618_034;
            let origin = Vec3::new(
                (f * 7.3).sin() * 3.0,
                (f * 3.1).cos() * 3.0,
                2.0 + (f * 1.7).sin(),
            );
            // Points exactly on the segments from the centre to each rim vertex.
            for i in 0..n {
                let s = (f * 13.7).fract() * 0.9 + 0.05;
                let target = p[0] + (p[1 + i] - p[0]) * s;
                let dir = (target - origin).normalize();
                total += 1;
                if accel.closest_hit(origin, dir, f32::INFINITY).is_none() {
                    misses += 1;
                }
            }
            let dir = (p[0] - origin).normalize();
            total += 1;
            if accel.closest_hit(origin, dir, f32::INFINITY).is_none() {
                misses += 1;
            }
        }
        assert_eq!(misses, 0, "{misses} of {total} edge/vertex rays missed");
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
