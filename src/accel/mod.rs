//! Ray–scene intersection: one obvhs compressed-wide BVH (CWBVH, Ylitie, Karras & Laine 2017)
//! over every triangle of the scene in world space. The only module that names obvhs.
//!
//! obvhs builds the BVH; traversal is our own, with our own node test ([`node_test`], eight
//! children per AVX2 instruction, honouring the ray's t_min) and primitive test ([`triangles`], the
//! watertight test of Woop, Benthin & Wald 2013, eight triangles at a time). A closest-hit search
//! visits the children a ray enters nearest first, by the distance at which the ray enters their
//! boxes, and skips a waiting subtree whose box starts beyond the closest hit found so far, as
//! Embree and pbrt do; the CWBVH paper's traversal takes children in a fixed order per ray octant
//! instead, and on the 1 M-triangle spheres visits 44 % more nodes per camera ray that hits
//! (12.8 against 8.9; `examples/ray_throughput.rs`). A search for any hit (shadow rays) keeps the
//! slot order, which costs nothing to build. The BVH is built over the scene *rescaled* to a unit-sized box, so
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

use glam::{Vec3, Vec3A};
use node_test::NodeRay;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::cwbvh::CwBvh;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use std::mem::MaybeUninit;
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
    /// The BVH is too deep for an [`InlineStack`]: traversals keep their stack on the heap.
    deep: bool,
}

/// Traversals [`Accel::closest_hits`] keeps in flight: enough to cover a miss to memory with
/// other rays' node and triangle tests. On the 1 M-triangle spheres scene, 12 trace 1.5× the
/// path-like rays per second of one at a time (`examples/ray_throughput.rs`, nearest-first
/// traversal; 1.27× with the CWBVH's octant order); 8, 16 and 24 measured within noise of 12,
/// 4 less.
pub const INTERLEAVED_RAYS: usize = 12;

/// Above this many bytes of nodes and triangles [`Accel::prefers_batches`]. Measured with
/// `examples/ray_throughput.rs`: batches trace 0.65× the rays per second of single rays on the
/// Cornell box (36 triangles), 0.83–0.88× at 4–19 k triangles, 0.93× on ToyCar (109 k
/// triangles, ≈ 4.5 MB), 1.27× on the spheres (1.04 M, ≈ 45 MB). Where between the last two the
/// gain starts is not measured; 16 MiB is about 370 k triangles.
const CACHE_RESIDENT_BYTES: usize = 16 << 20;

/// Entries an [`InlineStack`] holds: a traversal at depth d keeps at most seven siblings per level
/// above it plus the eight children just pushed, so BVHs up to 36 levels deep fit.
const INLINE_STACK_ENTRIES: usize = 256;

/// Inner nodes a traversal has still to visit, each with the ray parameter at which the ray enters
/// its box. One node's children are pushed as a run kept sorted farthest first, so that the nearest
/// is popped next.
trait NodeStack: Default {
    fn len(&self) -> usize;
    /// Pushes `entry` (node, entry distance) on top.
    fn push(&mut self, entry: (u32, f32));
    /// Pushes `entry` into the run that starts at `run_start`.
    fn push_sorted(&mut self, run_start: usize, entry: (u32, f32));
    fn pop(&mut self) -> Option<(u32, f32)>;
}

/// A [`NodeStack`] in a fixed array on the traversal's own stack frame, for BVHs that cannot
/// overflow it (not zero-filled: a traversal that misses everything touches one entry at most).
struct InlineStack {
    entries: [MaybeUninit<(u32, f32)>; INLINE_STACK_ENTRIES],
    len: usize,
}

impl Default for InlineStack {
    fn default() -> Self {
        Self {
            entries: [const { MaybeUninit::uninit() }; INLINE_STACK_ENTRIES],
            len: 0,
        }
    }
}

impl NodeStack for InlineStack {
    #[inline(always)]
    fn len(&self) -> usize {
        self.len
    }

    #[inline(always)]
    fn push(&mut self, entry: (u32, f32)) {
        self.entries[self.len] = MaybeUninit::new(entry);
        self.len += 1;
    }

    #[inline(always)]
    fn push_sorted(&mut self, run_start: usize, entry: (u32, f32)) {
        let mut k = self.len;
        while k > run_start {
            // SAFETY: entries below `len` have been written.
            let below = unsafe { self.entries[k - 1].assume_init() };
            if below.1 >= entry.1 {
                break;
            }
            self.entries[k] = MaybeUninit::new(below);
            k -= 1;
        }
        self.entries[k] = MaybeUninit::new(entry);
        self.len += 1;
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<(u32, f32)> {
        self.len = self.len.checked_sub(1)?;
        // SAFETY: the entry at the old `len − 1` has been written.
        Some(unsafe { self.entries[self.len].assume_init() })
    }
}

/// The heap [`NodeStack`] for BVHs deeper than an [`InlineStack`] allows.
impl NodeStack for Vec<(u32, f32)> {
    fn len(&self) -> usize {
        Vec::len(self)
    }

    fn push(&mut self, entry: (u32, f32)) {
        Vec::push(self, entry);
    }

    fn push_sorted(&mut self, run_start: usize, entry: (u32, f32)) {
        let at = run_start + self[run_start..].partition_point(|e| e.1 >= entry.1);
        self.insert(at, entry);
    }

    fn pop(&mut self) -> Option<(u32, f32)> {
        Vec::pop(self)
    }
}

/// Evaluates `$body` with the type name `$stack` bound to the [`NodeStack`] that `$accel`'s BVH
/// needs: an [`InlineStack`], or a heap one when the BVH is too deep for it.
macro_rules! with_node_stack {
    ($accel:expr, $stack:ident => $body:expr) => {
        if $accel.deep {
            type $stack = Vec<(u32, f32)>;
            $body
        } else {
            type $stack = InlineStack;
            $body
        }
    };
}

/// Primitives of a node's leaf children that a ray enters: bit j of `mask` is stored triangle
/// `first + j` (j < 24, in runs of eight for the eight-wide triangle test).
#[derive(Clone, Copy, Debug, Default)]
struct Primitives {
    first: u32,
    mask: u32,
}

/// One ray's traversal in progress, for [`Accel::closest_hits`] and [`Accel::unoccluded_many`].
struct InFlight<S> {
    ray: NodeRay,
    sheared: ShearedRay,
    stack: S,
    best: Option<(usize, TriangleHit)>,
    /// The node to test at the next step (already prefetched).
    next_node: Option<u32>,
    /// Primitives to test at the next step (already prefetched).
    pending: Primitives,
    /// Index of the ray in the caller's slice.
    index: usize,
}

/// The next node to visit: the top waiting one (the nearest, on a stack pushed sorted) whose box
/// the ray enters before `t_max`.
#[inline(always)]
fn next_node(stack: &mut impl NodeStack, t_max: f32) -> Option<u32> {
    while let Some((node, t_enter)) = stack.pop() {
        if t_enter <= t_max {
            return Some(node);
        }
    }
    None
}

/// Levels of the BVH (1 for a root alone, 0 when empty).
fn depth(nodes: &[CwBvhNode]) -> usize {
    let mut deepest = 0;
    let mut todo = if nodes.is_empty() {
        vec![]
    } else {
        vec![(0u32, 1usize)]
    };
    while let Some((i, level)) = todo.pop() {
        deepest = deepest.max(level);
        let node = &nodes[i as usize];
        let inner = u32::from(node.imask).count_ones();
        todo.extend((0..inner).map(|k| (node.child_base_idx + k, level + 1)));
    }
    deepest
}

/// The triangles the BVH is built over: every triangle except later copies of one with the same
/// three vertex positions in the same winding (any starting vertex).
///
/// A copy is met at the same distance as the first, so dropping it leaves the geometry as it was
/// (where copies differ in material, the first now always wins the tie instead of whichever the
/// traversal met first); and it keeps the build fast. obvhs 0.4's PLOC build finds no mutual nearest
/// neighbours among equal boxes and merges a few per pass: 20 000 copies of one triangle took
/// 22–29 s to build, 400 000 instanced at one spot more than 200 s.
fn distinct_triangles(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<u32> {
    use rayon::prelude::*;
    type Key = [[u32; 3]; 3];
    let key = |i: u32| -> Key {
        let [a, b, c] =
            triangles[i as usize].map(|v| positions[v as usize].to_array().map(f32::to_bits));
        // The rotation that starts at the smallest vertex: equal for a, b, c and b, c, a.
        [[a, b, c], [b, c, a], [c, a, b]]
            .into_iter()
            .min()
            .expect("three rotations")
    };
    // Sorted by a 64-bit mix of the key, copies are neighbours; equal mixes are compared in
    // full, so a collision only keeps a triangle.
    let mix = |k: &Key| {
        k.as_flattened()
            .iter()
            .fold(0x243f_6a88_85a3_08d3u64, |h, &x| {
                (h ^ u64::from(x))
                    .wrapping_mul(0x9e37_79b9_7f4a_7c15)
                    .rotate_left(29)
            })
    };
    let mut order: Vec<(u64, u32)> = (0..triangles.len() as u32)
        .into_par_iter()
        .map(|i| (mix(&key(i)), i))
        .collect();
    order.par_sort_unstable();
    let mut copy = vec![false; triangles.len()];
    for run in order.chunk_by(|a, b| a.0 == b.0).filter(|r| r.len() > 1) {
        // Within a run of equal mixes (in index order), a triangle is a copy of an earlier one.
        for (k, &(_, i)) in run.iter().enumerate() {
            let ki = key(i);
            copy[i as usize] = run[..k]
                .iter()
                .any(|&(_, j)| !copy[j as usize] && key(j) == ki);
        }
    }
    (0..triangles.len() as u32)
        .filter(|&i| !copy[i as usize])
        .collect()
}

/// Starts loading the cache lines of node `i` (a node is 80 bytes, so it spans two).
#[inline(always)]
fn prefetch_node(nodes: &[CwBvhNode], i: usize) {
    crate::prefetch::prefetch(nodes, i, 1);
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
        let unique = distinct_triangles(positions, triangles);
        let tris: Vec<Triangle> = unique
            .iter()
            .map(|&i| &triangles[i as usize])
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
            original: bvh
                .primitive_indices
                .iter()
                .map(|&p| unique[p as usize])
                .collect(),
            deep: 7 * depth(&bvh.nodes) + 1 > INLINE_STACK_ENTRIES,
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
        let best = with_node_stack!(self, S => self.trace::<false, S>(origin, direction, t_max));
        best.map(|(slot, hit)| self.world_hit(slot, hit))
    }

    /// True when nothing blocks the segment from `origin` along `direction` up to `t_max`.
    #[must_use]
    pub fn unoccluded(&self, origin: Vec3, direction: Vec3, t_max: f32) -> bool {
        with_node_stack!(self, S => self.trace::<true, S>(origin, direction, t_max)).is_none()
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
        let ray = |i: usize| (rays[i].0, rays[i].1, f32::INFINITY);
        let done = |i: usize, best: Option<(usize, TriangleHit)>| {
            hits[i] = best.map(|(slot, hit)| self.world_hit(slot, hit));
        };
        with_node_stack!(self, S => self.trace_interleaved::<false, S>(rays.len(), ray, done));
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
        let segment = |i: usize| segments[i];
        let done = |i: usize, blocker: Option<(usize, TriangleHit)>| {
            unoccluded[i] = blocker.is_none();
        };
        with_node_stack!(self, S => {
            self.trace_interleaved::<true, S>(segments.len(), segment, done);
        });
    }

    /// Every triangle crossed by the segment, nearest first is *not* guaranteed; calls `f` with
    /// (triangle, t, b1, b2) for each. Used for shadow rays through alpha-masked surfaces.
    pub fn for_each_hit(&self, origin: Vec3, direction: Vec3, t_max: f32, mut f: impl FnMut(Hit)) {
        with_node_stack!(self, S => self.visit_all::<S>(origin, direction, t_max, &mut f));
    }

    /// Tests node `index` against `ray`: pushes the inner children it enters onto `stack` (when
    /// `nearest_first`, sorted so that the nearest is on top; a search for any hit or for all of
    /// them does not need the order) and returns the primitives of the leaf children it enters.
    #[inline(always)]
    fn visit(
        &self,
        index: u32,
        ray: &NodeRay,
        stack: &mut impl NodeStack,
        nearest_first: bool,
    ) -> Primitives {
        let node = &self.bvh.nodes[index as usize];
        let hits = ray.intersect(node);
        let run_start = stack.len();
        let mut inner = hits.mask >> 24;
        while inner != 0 {
            let slot = inner.trailing_zeros();
            inner &= inner - 1;
            // A node's inner children are stored consecutively, in slot order.
            let child =
                node.child_base_idx + (u32::from(node.imask) & ((1u32 << slot) - 1)).count_ones();
            let entry = (child, hits.t_enter[slot as usize]);
            if nearest_first {
                stack.push_sorted(run_start, entry);
            } else {
                stack.push(entry);
            }
        }
        Primitives {
            first: node.primitive_base_idx,
            mask: hits.mask & 0x00ff_ffff,
        }
    }

    /// The closest hit in (t_min, t_max) among `primitives`, or with `ANY_HIT` the first found.
    ///
    /// The triangles are tested eight at a time in windows that start at the lowest primitive
    /// still to test, not at fixed octets of the node's 24: the leaves a ray enters hold 2–3
    /// triangles each, and fixed octets split neighbouring leaves across two tests (on the
    /// Cornell box 2.03 tests per ray for 4.6 triangles; windows take 1.66). Windows go up in
    /// slot order as the octets did, so ties between equally distant triangles resolve the same
    /// way.
    #[inline(always)]
    fn intersect_primitives<const ANY_HIT: bool>(
        &self,
        primitives: Primitives,
        sheared: &ShearedRay,
        t_min: f32,
        mut t_max: f32,
    ) -> Option<(usize, TriangleHit)> {
        let mut best = None;
        let mut pending = primitives.mask;
        while pending != 0 {
            let low = pending.trailing_zeros();
            let window = (pending >> low) & 0xff;
            pending &= !(0xff << low);
            let first = (primitives.first + low) as usize;
            if let Some((j, hit)) = self
                .triangles
                .intersect8(first, window, sheared, t_min, t_max)
            {
                t_max = hit.t;
                best = Some((first + j as usize, hit));
                if ANY_HIT {
                    break;
                }
            }
        }
        best
    }

    /// One ray's traversal: the closest hit (stored slot, hit) with t < t_max, or with `ANY_HIT`
    /// the first hit found.
    #[inline(always)]
    fn trace<const ANY_HIT: bool, S: NodeStack>(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_max: f32,
    ) -> Option<(usize, TriangleHit)> {
        if self.triangles.is_empty() {
            return None;
        }
        let (mut ray, sheared) = self.local_ray(origin, direction, t_max);
        let mut stack = S::default();
        let mut best = None;
        let mut node = Some(0);
        while let Some(index) = node {
            let primitives = self.visit(index, &ray, &mut stack, !ANY_HIT);
            if primitives.mask != 0 {
                if let Some(hit) =
                    self.intersect_primitives::<ANY_HIT>(primitives, &sheared, ray.t_min, ray.t_max)
                {
                    ray.t_max = hit.1.t;
                    best = Some(hit);
                    if ANY_HIT {
                        break;
                    }
                }
            }
            node = next_node(&mut stack, ray.t_max);
        }
        best
    }

    /// Calls `f` for every hit with t < t_max.
    fn visit_all<S: NodeStack>(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_max: f32,
        f: &mut impl FnMut(Hit),
    ) {
        if self.triangles.is_empty() {
            return;
        }
        let (ray, sheared) = self.local_ray(origin, direction, t_max);
        let mut stack = S::default();
        let mut node = Some(0);
        while let Some(index) = node {
            let primitives = self.visit(index, &ray, &mut stack, false);
            let mut mask = primitives.mask;
            while mask != 0 {
                let slot = (primitives.first + mask.trailing_zeros()) as usize;
                mask &= mask - 1;
                if let Some(hit) = self
                    .triangles
                    .intersect(slot, &sheared, ray.t_min, ray.t_max)
                {
                    f(self.world_hit(slot, hit));
                }
            }
            node = next_node(&mut stack, ray.t_max);
        }
    }

    /// Traces rays `0..count` (`ray(i)` = origin, unit direction, t_max in world units) with
    /// [`INTERLEAVED_RAYS`] traversals in flight, and reports each one's result to
    /// `done(i, hit)`: the closest hit, or with `ANY_HIT` the first one found.
    #[inline(always)]
    fn trace_interleaved<const ANY_HIT: bool, S: NodeStack>(
        &self,
        count: usize,
        ray: impl Fn(usize) -> (Vec3, Vec3, f32),
        mut done: impl FnMut(usize, Option<(usize, TriangleHit)>),
    ) {
        if self.triangles.is_empty() {
            (0..count).for_each(|i| done(i, None));
            return;
        }
        let start = |index: usize| {
            let (origin, direction, t_max) = ray(index);
            let (ray, sheared) = self.local_ray(origin, direction, t_max);
            InFlight {
                ray,
                sheared,
                stack: S::default(),
                best: None,
                next_node: Some(0),
                pending: Primitives::default(),
                index,
            }
        };
        let mut flight: Vec<InFlight<S>> = (0..count.min(INTERLEAVED_RAYS)).map(start).collect();
        let mut next = flight.len();
        while !flight.is_empty() {
            let mut k = 0;
            while k < flight.len() {
                if self.step::<ANY_HIT, S>(&mut flight[k]) {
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
    /// primitives it enters, to be tested at the next step), or test those primitives, then take
    /// the next node and prefetch it. Nodes and primitives are visited in the order of
    /// [`Self::trace`], so the answer is the same bit for bit. True when the traversal is over,
    /// which with `ANY_HIT` is at the first hit.
    #[inline(always)]
    fn step<const ANY_HIT: bool, S: NodeStack>(&self, f: &mut InFlight<S>) -> bool {
        if let Some(index) = f.next_node.take() {
            f.pending = self.visit(index, &f.ray, &mut f.stack, !ANY_HIT);
            if f.pending.mask != 0 {
                let first = f.pending.first + f.pending.mask.trailing_zeros();
                self.triangles.prefetch(first as usize);
                return false;
            }
        }
        let primitives = std::mem::take(&mut f.pending);
        if primitives.mask != 0 {
            if let Some(hit) = self.intersect_primitives::<ANY_HIT>(
                primitives,
                &f.sheared,
                f.ray.t_min,
                f.ray.t_max,
            ) {
                f.ray.t_max = hit.1.t;
                f.best = Some(hit);
                if ANY_HIT {
                    return true;
                }
            }
        }
        match next_node(&mut f.stack, f.ray.t_max) {
            Some(index) => {
                prefetch_node(&self.bvh.nodes, index as usize);
                f.next_node = Some(index);
                false
            }
            None => true,
        }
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

    #[test]
    fn copies_of_a_triangle_are_built_once() {
        // 20 000 copies of one triangle (some rotated, which is the same triangle), one mirror
        // image (reverse winding: another face, kept) and one other triangle. The copies made
        // obvhs's PLOC build take 22–29 s.
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 2.0),
            Vec3::new(1.0, 0.0, 2.0),
            Vec3::new(0.0, 1.0, 2.0),
        ];
        let mut t: Vec<[u32; 3]> = (0..20_000)
            .map(|k| match k % 3 {
                0 => [0, 1, 2],
                1 => [1, 2, 0],
                _ => [2, 0, 1],
            })
            .collect();
        t.push([0, 2, 1]);
        t.push([3, 4, 5]);
        let accel = Accel::build(&p, &t);
        let mut kept = accel.original.clone();
        kept.sort_unstable();
        assert_eq!(kept, vec![0, 20_000, 20_001]);
        let near = accel
            .closest_hit(Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z, f32::INFINITY)
            .expect("the copies' triangle");
        assert!(near.triangle == 0 || near.triangle == 20_000, "{near:?}");
        assert!((near.t - 1.0).abs() < 1e-6);
        let far = accel
            .closest_hit(Vec3::new(0.2, 0.2, 1.0), Vec3::Z, f32::INFINITY)
            .expect("the other triangle");
        assert_eq!(far.triangle, 20_001);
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

    /// The nearest-first traversal finds what testing every triangle finds: the same closest
    /// distance for every ray (and, away from exact ties, the same triangle), and every hit of
    /// `for_each_hit`; with the heap stack of deep BVHs exactly what the inline stack gives.
    #[test]
    fn traversal_finds_what_testing_every_triangle_finds() {
        let mut rnd = uniform_floats(0x9e37_79b9_7f4a_7c15);
        let accel = triangle_soup(&mut rnd, 0.3);
        assert!(depth(&accel.bvh.nodes) >= 3, "a BVH with several levels");
        let mut hit_count = 0;
        for _ in 0..3000 {
            let origin = Vec3::new(rnd(), rnd(), rnd()) * 6.0 - 3.0;
            let direction = (Vec3::new(rnd(), rnd(), rnd()) - 0.5).normalize_or(Vec3::Z);
            let t_max = if rnd() < 0.5 {
                f32::INFINITY
            } else {
                4.0 * rnd()
            };
            let (_, sheared) = accel.local_ray(origin, direction, t_max);
            let local_t_max = t_max * accel.scale;
            let all: Vec<(usize, TriangleHit)> = (0..accel.original.len())
                .filter_map(|slot| {
                    accel
                        .triangles
                        .intersect(slot, &sheared, 0.0, local_t_max)
                        .map(|h| (slot, h))
                })
                .collect();
            let nearest = all
                .iter()
                .min_by(|a, b| a.1.t.total_cmp(&b.1.t))
                .map(|&(slot, hit)| accel.world_hit(slot, hit));
            let hit = accel.closest_hit(origin, direction, t_max);
            assert_eq!(
                hit.map(|h| h.t),
                nearest.map(|h| h.t),
                "ray {origin} {direction}"
            );
            let ties = all
                .iter()
                .filter(|h| Some(h.1.t / accel.scale) == hit.map(|h| h.t))
                .count();
            if ties == 1 {
                assert_eq!(hit, nearest);
            }
            assert_eq!(
                accel.unoccluded(origin, direction, t_max),
                all.is_empty(),
                "segment {origin} {direction} {t_max}"
            );
            let mut found = Vec::new();
            accel.for_each_hit(origin, direction, t_max, |h| found.push(h.triangle));
            found.sort_unstable();
            let mut expected: Vec<u32> = all.iter().map(|h| accel.original[h.0]).collect();
            expected.sort_unstable();
            assert_eq!(found, expected);
            assert_eq!(
                accel.trace::<false, Vec<_>>(origin, direction, t_max),
                accel.trace::<false, InlineStack>(origin, direction, t_max)
            );
            hit_count += usize::from(hit.is_some());
        }
        assert!(hit_count > 300 && hit_count < 2900, "{hit_count} hits");
    }

    /// A BVH deeper than the inline stack allows is traced with the heap stack, and right.
    #[test]
    fn deep_bvhs_use_the_heap_stack() {
        // Triangles at x = ±2^−k: each one's nearest neighbour is the next smaller, so the
        // builder chains them, about one level per two triangles. (Symmetric about 0, so that
        // the BVH's rescaled space keeps them apart in f32.)
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for k in 0..240u32 {
            let x = 0.5f32.powi((k % 120) as i32) * if k < 120 { 1.0 } else { -1.0 };
            let size = 0.1 * x;
            let i = positions.len() as u32;
            positions.extend([
                Vec3::new(x, -size, -size),
                Vec3::new(x, size, -size),
                Vec3::new(x, 0.0, size),
            ]);
            triangles.push([i, i + 1, i + 2]);
        }
        let accel = Accel::build(&positions, &triangles);
        let levels = depth(&accel.bvh.nodes);
        assert!(accel.deep, "{levels} levels");
        // Below x ≈ 2^−40 the triangle test's products underflow f32; aim at the larger ones,
        // whose leaves are tens of levels down.
        for k in 0..36 {
            for (side, first) in [(1.0, 0), (-1.0, 120)] {
                let x = side * 0.5f32.powi(k);
                let hit = accel
                    .closest_hit(Vec3::new(x * 1.5, 0.0, 0.0), -side * Vec3::X, f32::INFINITY)
                    .unwrap_or_else(|| panic!("no hit towards x = {x} (k {k})"));
                assert_eq!(
                    hit.triangle,
                    first + k as u32,
                    "ray towards x = {x} ({levels} levels)"
                );
                assert!(!accel.unoccluded(Vec3::new(x * 1.5, 0.0, 0.0), -side * Vec3::X, x.abs()));
            }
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
