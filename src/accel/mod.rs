//! Ray–scene intersection: one obvhs compressed-wide BVH (CWBVH, Ylitie, Karras & Laine 2017)
//! over every triangle of the scene in world space. The only module that names obvhs.
//!
//! obvhs builds the BVH; traversal is obvhs's `traverse!` macro with our own node test
//! ([`node_test`], eight children per AVX2 instruction, honouring the ray's t_min) and our own
//! primitive test ([`triangles`], the watertight test of Woop, Benthin & Wald 2013, eight
//! triangles at a time). The BVH is built over the scene *rescaled* to a unit-sized box, so
//! precision-related constants are relative to the scene's size whatever its units, and the
//! triangles are stored in `primitive_indices` order so that a node's primitives are
//! consecutive. Distances returned are in world units.

mod node_test;
mod triangles;

use glam::{UVec2, Vec3, Vec3A};
use node_test::NodeRay;
use obvhs::cwbvh::CwBvh;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use std::time::Duration;
use triangles::{ShearedRay, TriangleHit, TriangleSoa};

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

/// The acceleration structure.
pub struct Accel {
    bvh: CwBvh,
    /// Triangles in `bvh.primitive_indices` order, in the rescaled space.
    triangles: TriangleSoa,
    /// Original triangle index of each stored triangle.
    original: Vec<u32>,
    /// World → BVH space: p′ = (p − offset) · scale.
    offset: Vec3A,
    scale: f32,
}

/// Calls `test(first, mask8)` for each run of eight primitive slots of a CWBVH node's primitive
/// group that has a hit bit, consuming the whole group (the `traverse!` macro hands primitives out
/// one at a time; taking the rest of the group at once lets the triangle test run eight wide).
macro_rules! for_primitive_octets {
    ($state:expr, |$first:ident, $mask:ident| $test:block) => {{
        let base = $state.primitive_group.x;
        let group = $state.primitive_group.y | (1u32 << ($state.primitive_id - base));
        $state.primitive_group.y = 0;
        for octet in 0..3u32 {
            let $mask = (group >> (8 * octet)) & 0xff;
            if $mask != 0 {
                let $first = (base + 8 * octet) as usize;
                $test
            }
        }
    }};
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
        let stored = TriangleSoa::new(bvh.primitive_indices.iter().map(|&i| {
            let t = &tris[i as usize];
            [t.v0, t.v1, t.v2]
        }));
        Self {
            original: bvh.primitive_indices.clone(),
            bvh,
            triangles: stored,
            offset,
            scale,
        }
    }

    /// The ray in BVH space, for the node test and the triangle test.
    #[inline]
    fn local_ray(&self, origin: Vec3, direction: Vec3, t_max: f32) -> (NodeRay, ShearedRay) {
        let o = (Vec3A::from(origin) - self.offset) * self.scale;
        let d = Vec3A::from(direction);
        let t_max_local = if t_max.is_finite() {
            t_max * self.scale
        } else {
            f32::INFINITY
        };
        (NodeRay::new(o, d, 0.0, t_max_local), ShearedRay::new(o, d))
    }

    #[inline]
    fn world_hit(&self, slot: usize, hit: TriangleHit) -> Hit {
        Hit {
            triangle: self.original[slot],
            t: hit.t / self.scale,
            b1: hit.b1,
            b2: hit.b2,
        }
    }

    /// The closest hit along `origin + t · direction` (`direction` unit length) with t < t_max.
    #[must_use]
    pub fn closest_hit(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<Hit> {
        if self.triangles.is_empty() {
            return None;
        }
        let (mut ray, sheared) = self.local_ray(origin, direction, t_max);
        let mut best: Option<(usize, TriangleHit)> = None;
        let mut state = self.bvh.new_traversal(Vec3A::from(direction));
        let mut node;
        obvhs::traverse!(
            self.bvh,
            node,
            state,
            ray.intersect(node, state.oct_inv4),
            {
                for_primitive_octets!(state, |first, mask| {
                    if let Some((j, hit)) = self
                        .triangles
                        .intersect8(first, mask, &sheared, ray.t_min, ray.t_max)
                    {
                        ray.t_max = hit.t;
                        best = Some((first + j as usize, hit));
                    }
                });
            }
        );
        best.map(|(slot, hit)| self.world_hit(slot, hit))
    }

    /// True when nothing blocks the segment from `origin` along `direction` up to `t_max`.
    #[must_use]
    pub fn unoccluded(&self, origin: Vec3, direction: Vec3, t_max: f32) -> bool {
        if self.triangles.is_empty() {
            return true;
        }
        let (ray, sheared) = self.local_ray(origin, direction, t_max);
        let mut state = self.bvh.new_traversal(Vec3A::from(direction));
        let mut node;
        let mut blocked = false;
        'traversal: {
            obvhs::traverse!(
                self.bvh,
                node,
                state,
                ray.intersect(node, state.oct_inv4),
                {
                    for_primitive_octets!(state, |first, mask| {
                        if self
                            .triangles
                            .intersect8(first, mask, &sheared, ray.t_min, ray.t_max)
                            .is_some()
                        {
                            blocked = true;
                            break 'traversal;
                        }
                    });
                }
            );
        }
        !blocked
    }

    /// Every triangle crossed by the segment, nearest first is *not* guaranteed; calls `f` with
    /// (triangle, t, b1, b2) for each. Used for shadow rays through alpha-masked surfaces.
    pub fn for_each_hit(&self, origin: Vec3, direction: Vec3, t_max: f32, mut f: impl FnMut(Hit)) {
        if self.triangles.is_empty() {
            return;
        }
        let (ray, sheared) = self.local_ray(origin, direction, t_max);
        let mut state = self.bvh.new_traversal(Vec3A::from(direction));
        let mut node;
        obvhs::traverse!(
            self.bvh,
            node,
            state,
            ray.intersect(node, state.oct_inv4),
            {
                let slot = state.primitive_id as usize;
                if let Some(hit) = self
                    .triangles
                    .intersect(slot, &sheared, ray.t_min, ray.t_max)
                {
                    f(self.world_hit(slot, hit));
                }
            }
        );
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
