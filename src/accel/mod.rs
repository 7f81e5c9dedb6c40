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
//!
//! One ray's traversal is a chain of dependent loads (node, its children, their triangles); in a
//! BVH larger than the caches each link waits on memory. [`Accel::closest_hits`] (and
//! [`Accel::unoccluded_many`] for shadow rays) traces many rays by stepping [`INTERLEAVED_RAYS`] traversals in turn, each step ending with a prefetch of
//! what that ray reads next, so one ray's miss overlaps with the other rays' work (the idea of
//! asynchronous memory-access chaining, Kocberber et al. 2015, applied to BVH traversal). It
//! gives every ray exactly the hit [`Accel::closest_hit`] (the answer [`Accel::unoccluded`])
//! gives it.

mod node_test;
mod triangles;

use glam::{UVec2, Vec3, Vec3A};
use node_test::NodeRay;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::cwbvh::{CwBvh, Traversal};
use obvhs::faststack::FastStack;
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

/// Traversals [`Accel::closest_hits`] keeps in flight: enough to cover a miss to memory with
/// other rays' node and triangle tests. On the 1 M-triangle spheres scene, 12 trace 1.27× the
/// rays per second of one at a time (`examples/ray_throughput.rs`); 8 and 16 did about as well
/// in a first trial, 4 less.
pub const INTERLEAVED_RAYS: usize = 12;

/// Above this many bytes of nodes and triangles [`Accel::prefers_batches`]. Measured with
/// `examples/ray_throughput.rs`: batches trace 0.65× the rays per second of single rays on the
/// Cornell box (36 triangles), 0.83–0.88× at 4–19 k triangles, 0.93× on ToyCar (109 k
/// triangles, ≈ 4.5 MB), 1.27× on the spheres (1.04 M, ≈ 45 MB). Where between the last two the
/// gain starts is not measured; 16 MiB is about 370 k triangles.
const CACHE_RESIDENT_BYTES: usize = 16 << 20;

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

/// One ray's traversal in progress, for [`Accel::closest_hits`] and [`Accel::unoccluded_many`].
struct InFlight {
    ray: NodeRay,
    sheared: ShearedRay,
    state: Traversal,
    best: Option<(usize, TriangleHit)>,
    /// The node to test at the next step (already prefetched).
    next_node: Option<u32>,
    /// Index of the ray in the caller's slice.
    index: usize,
}

/// Starts loading the cache lines of node `i` (a node is 80 bytes, so it spans two).
#[inline(always)]
fn prefetch_node(nodes: &[CwBvhNode], i: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(node) = nodes.get(i) {
        let p: *const CwBvhNode = node;
        // SAFETY: a prefetch is a hint that never faults.
        unsafe {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            _mm_prefetch::<_MM_HINT_T0>(p.cast());
            _mm_prefetch::<_MM_HINT_T0>(p.cast::<i8>().add(64));
        }
    }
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

    /// Bytes that traversal reads from: the BVH's nodes and the stored triangles.
    #[must_use]
    pub fn traversal_bytes(&self) -> usize {
        self.bvh.nodes.len() * std::mem::size_of::<CwBvhNode>()
            + self.original.len() * (9 * std::mem::size_of::<f32>() + std::mem::size_of::<u32>())
    }

    /// True when the BVH is so large that tracing rays in batches ([`Self::closest_hits`]) pays
    /// (above [`CACHE_RESIDENT_BYTES`] of [`Self::traversal_bytes`]); below that, one ray at a
    /// time is faster.
    #[must_use]
    pub fn prefers_batches(&self) -> bool {
        self.traversal_bytes() > CACHE_RESIDENT_BYTES
    }

    /// The closest hit of each ray `(origin, unit direction)` (t < ∞) into `hits`, the same as
    /// [`Self::closest_hit`] gives it, traced [`INTERLEAVED_RAYS`] at a time (module docs).
    ///
    /// # Panics
    /// If `hits` is shorter than `rays`.
    pub fn closest_hits(&self, rays: &[(Vec3, Vec3)], hits: &mut [Option<Hit>]) {
        assert!(hits.len() >= rays.len(), "one hit slot per ray");
        if self.triangles.is_empty() {
            hits[..rays.len()].fill(None);
            return;
        }
        self.trace_interleaved::<false>(
            rays.len(),
            |i| (rays[i].0, rays[i].1, f32::INFINITY),
            |i, best| hits[i] = best.map(|(slot, hit)| self.world_hit(slot, hit)),
        );
    }

    /// For each segment `(origin, unit direction, t_max)`, whether nothing blocks it, the same as
    /// [`Self::unoccluded`] answers, traced [`INTERLEAVED_RAYS`] at a time (module docs).
    ///
    /// # Panics
    /// If `unoccluded` is shorter than `segments`.
    pub fn unoccluded_many(&self, segments: &[(Vec3, Vec3, f32)], unoccluded: &mut [bool]) {
        assert!(
            unoccluded.len() >= segments.len(),
            "one answer slot per segment"
        );
        if self.triangles.is_empty() {
            unoccluded[..segments.len()].fill(true);
            return;
        }
        self.trace_interleaved::<true>(
            segments.len(),
            |i| segments[i],
            |i, blocker| unoccluded[i] = blocker.is_none(),
        );
    }

    /// Traces rays `0..count` (`ray(i)` = origin, unit direction, t_max in world units) with
    /// [`INTERLEAVED_RAYS`] traversals in flight, and reports each one's result to
    /// `done(i, hit)`: the closest hit, or with `ANY_HIT` the first one found.
    #[inline(always)]
    fn trace_interleaved<const ANY_HIT: bool>(
        &self,
        count: usize,
        ray: impl Fn(usize) -> (Vec3, Vec3, f32),
        mut done: impl FnMut(usize, Option<(usize, TriangleHit)>),
    ) {
        let start = |index: usize| {
            let (origin, direction, t_max) = ray(index);
            let (ray, sheared) = self.local_ray(origin, direction, t_max);
            InFlight {
                ray,
                sheared,
                state: self.bvh.new_traversal(Vec3A::from(direction)),
                best: None,
                next_node: None,
                index,
            }
        };
        let mut flight: Vec<InFlight> = (0..count.min(INTERLEAVED_RAYS)).map(start).collect();
        let mut next = flight.len();
        while !flight.is_empty() {
            let mut k = 0;
            while k < flight.len() {
                if self.step::<ANY_HIT>(&mut flight[k]) {
                    done(flight[k].index, flight[k].best);
                    if next < count {
                        flight[k] = start(next);
                        next += 1;
                    } else {
                        flight.swap_remove(k);
                        continue;
                    }
                }
                k += 1;
            }
        }
    }

    /// One step of an interleaved traversal: test the prefetched node (and prefetch the
    /// triangles it hits, to be tested at the next step), or test those triangles, then choose
    /// the next node and prefetch it. The order of nodes and triangles is that of obvhs's
    /// `traverse!` in [`Self::closest_hit`]. True when the traversal is over, which with
    /// `ANY_HIT` is at the first hit, as in [`Self::unoccluded`].
    #[inline(always)]
    fn step<const ANY_HIT: bool>(&self, f: &mut InFlight) -> bool {
        let state = &mut f.state;
        if let Some(i) = f.next_node.take() {
            let node = &self.bvh.nodes[i as usize];
            let hitmask = f.ray.intersect(node, state.oct_inv4);
            state.current_group.x = node.child_base_idx;
            state.primitive_group.x = node.primitive_base_idx;
            state.current_group.y = (hitmask & 0xff00_0000) | u32::from(node.imask);
            state.primitive_group.y = hitmask & 0x00ff_ffff;
            if state.primitive_group.y != 0 {
                let first = state.primitive_group.x + state.primitive_group.y.trailing_zeros();
                self.triangles.prefetch(first as usize);
                return false;
            }
        }
        let group = state.primitive_group.y;
        if group != 0 {
            state.primitive_group.y = 0;
            for octet in 0..3u32 {
                let mask = (group >> (8 * octet)) & 0xff;
                if mask != 0 {
                    let first = (state.primitive_group.x + 8 * octet) as usize;
                    if let Some((j, hit)) =
                        self.triangles
                            .intersect8(first, mask, &f.sheared, f.ray.t_min, f.ray.t_max)
                    {
                        f.ray.t_max = hit.t;
                        f.best = Some((first + j as usize, hit));
                        if ANY_HIT {
                            return true;
                        }
                    }
                }
            }
        }
        loop {
            let hits_imask = state.current_group.y;
            if hits_imask & 0xff00_0000 != 0 {
                // The nearest child left in the group, as `traverse!` picks it.
                let child_index_offset = 31 - hits_imask.leading_zeros();
                state.current_group.y &= !(1u32 << child_index_offset);
                if state.current_group.y & 0xff00_0000 != 0 {
                    state.stack.push(state.current_group);
                }
                let slot_index = (child_index_offset - 24) ^ (state.oct_inv4 & 0xff);
                let relative_index = (hits_imask & !(u32::MAX << slot_index)).count_ones();
                let child = state.current_group.x + relative_index;
                prefetch_node(&self.bvh.nodes, child as usize);
                f.next_node = Some(child);
                return false;
            }
            if state.stack.is_empty() {
                return true;
            }
            state.current_group = state.stack.pop_fast();
        }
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

/// Reproducible uniform floats in [0, 1) for the module's tests (xorshift64, Marsaglia 2003).
#[cfg(test)]
fn uniform_floats(mut state: u64) -> impl FnMut() -> f32 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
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

    /// A direction with components of −0.0 (as negating a vector with a zero component gives)
    /// hits and is blocked like one with +0.0: every combination of signed zeros, along each axis.
    #[test]
    fn signed_zero_direction_components_hit() {
        let (p, t) = quad(1.0);
        for axis in 0..3 {
            // The quad turned to face `axis`.
            let turn = |v: Vec3| match axis {
                0 => Vec3::new(v.z, v.x, v.y),
                1 => Vec3::new(v.y, v.z, v.x),
                _ => v,
            };
            let positions: Vec<Vec3> = p.iter().map(|&v| turn(v)).collect();
            let accel = Accel::build(&positions, &t);
            for signs in 0..4u32 {
                for toward in [1.0f32, -1.0] {
                    let zero = |bit: u32| if signs & bit != 0 { -0.0f32 } else { 0.0 };
                    let d = turn(Vec3::new(zero(1), zero(2), -toward));
                    let origin = turn(Vec3::new(0.25, 0.125, toward));
                    let hit = accel.closest_hit(origin, d, f32::INFINITY);
                    assert_eq!(hit.map(|h| h.t), Some(1.0), "axis {axis}, direction {d:?}");
                    assert!(
                        !accel.unoccluded(origin, d, 2.0),
                        "axis {axis}, direction {d:?}"
                    );
                    let mut hits = [None];
                    accel.closest_hits(&[(origin, d)], &mut hits);
                    assert_eq!(hits[0], hit);
                }
            }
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

    /// 3000 random triangles of about `size` across in the box [−2, 2]³: a BVH with many nodes.
    fn triangle_soup(rnd: &mut impl FnMut() -> f32, size: f32) -> Accel {
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for i in 0..3000u32 {
            let c = Vec3::new(rnd(), rnd(), rnd()) * 4.0 - 2.0;
            for _ in 0..3 {
                positions.push(c + size * (Vec3::new(rnd(), rnd(), rnd()) - 0.5));
            }
            triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        Accel::build(&positions, &triangles)
    }

    /// Batched tracing gives every ray bit for bit the hit of one-at-a-time tracing, for batches
    /// shorter and longer than the interleave, on a BVH deep enough to have many nodes.
    #[test]
    fn batches_hit_what_single_rays_hit() {
        let mut rnd = uniform_floats(0x853c_49e6_748f_ea9b);
        let accel = triangle_soup(&mut rnd, 0.15);
        assert!(
            accel.bvh.nodes.len() > 100,
            "{} nodes",
            accel.bvh.nodes.len()
        );
        for n in [0, 1, INTERLEAVED_RAYS - 1, INTERLEAVED_RAYS + 1, 5000] {
            let rays: Vec<(Vec3, Vec3)> = (0..n)
                .map(|_| {
                    let origin = Vec3::new(rnd(), rnd(), rnd()) * 4.0 - 2.0;
                    let d = Vec3::new(rnd(), rnd(), rnd()) - 0.5;
                    (origin, d.normalize_or(Vec3::Z))
                })
                .collect();
            let mut hits = vec![None; n];
            accel.closest_hits(&rays, &mut hits);
            let mut hit_count = 0;
            for (&(o, d), batched) in rays.iter().zip(&hits) {
                let single = accel.closest_hit(o, d, f32::INFINITY);
                assert_eq!(*batched, single, "ray {o} {d}");
                hit_count += usize::from(single.is_some());
            }
            if n == 5000 {
                assert!(hit_count > 500 && hit_count < 4900, "{hit_count} hits");
            }
        }
        let empty = Accel::build(&[], &[]);
        let mut hits = vec![
            Some(Hit {
                triangle: 0,
                t: 1.0,
                b1: 0.0,
                b2: 0.0
            });
            2
        ];
        empty.closest_hits(&[(Vec3::ZERO, Vec3::Z); 2], &mut hits);
        assert_eq!(hits, [None, None]);
    }

    /// Batched shadow rays give every segment the answer of one-at-a-time shadow rays, with
    /// t_max short of, across and beyond the first surface.
    #[test]
    fn batched_shadow_rays_answer_what_single_rays_answer() {
        let mut rnd = uniform_floats(0x2545_f491_4f6c_dd1d);
        let accel = triangle_soup(&mut rnd, 0.5);
        for n in [0, 1, INTERLEAVED_RAYS + 1, 5000] {
            let segments: Vec<(Vec3, Vec3, f32)> = (0..n)
                .map(|_| {
                    let origin = Vec3::new(rnd(), rnd(), rnd()) * 4.0 - 2.0;
                    let d = (Vec3::new(rnd(), rnd(), rnd()) - 0.5).normalize_or(Vec3::Z);
                    (origin, d, 3.0 * rnd())
                })
                .collect();
            let mut answers = vec![false; n];
            accel.unoccluded_many(&segments, &mut answers);
            let mut free = 0;
            for (&(o, d, t_max), &batched) in segments.iter().zip(&answers) {
                let single = accel.unoccluded(o, d, t_max);
                assert_eq!(batched, single, "segment {o} {d} {t_max}");
                free += usize::from(single);
            }
            if n == 5000 {
                assert!(free > 500 && free < 4500, "{free} unoccluded");
            }
        }
        let mut answers = [false; 2];
        Accel::build(&[], &[]).unoccluded_many(&[(Vec3::ZERO, Vec3::Z, 1.0); 2], &mut answers);
        assert_eq!(answers, [true, true]);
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
