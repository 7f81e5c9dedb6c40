//! A bounding-volume hierarchy over the scene's bounded emitters (emissive triangles, point and
//! spot lights) that chooses a light in proportion to a conservative estimate of what it sends
//! to the receiving point: pbrt-v4's `BVHLightSampler` (Pharr, Jakob & Humphreys, *Physically
//! Based Rendering*, 4th ed., §12.6.3, after Conty Estevez & Kulla 2018, "Importance Sampling of
//! Many Lights with Adaptive Tree Splitting").
//!
//! Every node bounds its lights by a [`LightBounds`]: a box, the total power Φ, and a cone of
//! emission directions (axis w, spread θ_o around it, plus θ_e beyond each direction where light
//! still leaves, π/2 for a Lambertian emitter). Its importance for a receiver at p with normal n
//! is `Φ · cos θ′ / d²` — d² the squared distance to the box centre, no less than half the box's
//! diagonal, θ′ the smallest angle any emitter of the box can make with the direction to p
//! (0 inside the cone), zero when that exceeds θ_e — times the smallest incidence cosine at the
//! receiver the box allows (`LightBounds::importance`). Both bounds are conservative: a light
//! that can light p is never given importance 0, so the estimator stays unbiased; a light that
//! cannot is never chosen.
//!
//! Sampling walks from the root, choosing a child in proportion to its importance; the
//! selection probability of one light (for the MIS weight of a BSDF-sampled hit on it) follows
//! the same path, recorded as a trail per light. The tree is built top-down by the surface area
//! orientation heuristic (SAOH) over 12 buckets per axis, pbrt-v4's `EvaluateCost`, as a binary
//! tree whose levels are taken two at a time: a node has up to four children, whose bounds are
//! stored as 4-wide arrays so that one pass weighs them all (pbrt-v4's tree is binary).

use glam::{BVec4A, Quat, Vec3, Vec4};
use rayon::prelude::*;
use std::f32::consts::PI;

/// Bounds of the light a set of emitters sends out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBounds {
    /// Box of the emitters' positions (scene units).
    pub lo: Vec3,
    /// Box of the emitters' positions (scene units).
    pub hi: Vec3,
    /// Total emitted power, in the emitters' common photometric unit (lm for luminance-based
    /// estimates); 0 for an empty bound.
    pub phi: f32,
    /// Axis of the cone of emission normals (unit).
    pub w: Vec3,
    /// cos θ_o: the normals lie within θ_o of `w`.
    pub cos_theta_o: f32,
    /// cos θ_e: light leaves each emitter within θ_e of its normal (0 for Lambertian: π/2).
    pub cos_theta_e: f32,
    /// Emits on both sides of its normals.
    pub two_sided: bool,
}

impl LightBounds {
    /// A point emitter radiating in all directions (a point light).
    #[must_use]
    pub fn point(p: Vec3, phi: f32) -> Self {
        Self {
            lo: p,
            hi: p,
            phi,
            w: Vec3::Z,
            cos_theta_o: -1.0,
            cos_theta_e: 0.0,
            two_sided: false,
        }
    }

    /// A spot light at `p` along `axis` (unit) at full intensity within `inner` radians and
    /// falling off to zero at `outer`.
    #[must_use]
    pub fn spot(p: Vec3, axis: Vec3, inner_rad: f32, outer_rad: f32, phi: f32) -> Self {
        Self {
            lo: p,
            hi: p,
            phi,
            w: axis,
            cos_theta_o: inner_rad.cos(),
            cos_theta_e: (outer_rad - inner_rad).max(0.0).cos(),
            two_sided: false,
        }
    }

    /// A flat Lambertian emitter (a triangle, a quad) with corners `v` and unit normal `n`.
    #[must_use]
    pub fn planar(v: &[Vec3], n: Vec3, phi: f32, two_sided: bool) -> Self {
        Self {
            lo: v.iter().fold(Vec3::splat(f32::MAX), |a, b| a.min(*b)),
            hi: v.iter().fold(Vec3::splat(f32::MIN), |a, b| a.max(*b)),
            phi,
            w: n,
            cos_theta_o: 1.0,
            cos_theta_e: 0.0,
            two_sided,
        }
    }

    fn centroid(&self) -> Vec3 {
        0.5 * (self.lo + self.hi)
    }

    /// The bounds of both `self` and `other` (pbrt-v4 `Union(LightBounds, LightBounds)`).
    #[must_use]
    pub fn union(&self, other: &Self) -> Self {
        if self.phi == 0.0 {
            return *other;
        }
        if other.phi == 0.0 {
            return *self;
        }
        let (w, cos_theta_o) = cone_union((self.w, self.cos_theta_o), (other.w, other.cos_theta_o));
        Self {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
            phi: self.phi + other.phi,
            w,
            cos_theta_o,
            cos_theta_e: self.cos_theta_e.min(other.cos_theta_e),
            two_sided: self.two_sided || other.two_sided,
        }
    }

    /// Conservative importance of these emitters for a receiver at `p` with unit normal `n`
    /// (`Vec3::ZERO` for a point in a medium, no incidence cosine): see the module doc.
    #[must_use]
    pub fn importance(&self, p: Vec3, n: Vec3) -> f32 {
        let mut b = Bounds4::EMPTY;
        b.set(0, self);
        b.importance(p, n).x
    }
}

/// Four [`LightBounds`] (a node's children) in structure-of-arrays form, with what their
/// importance needs precomputed, so that one pass of 4-wide arithmetic weighs all four.
/// Unused lanes have Φ = 0, hence importance 0.
#[derive(Clone, Copy, Debug)]
struct Bounds4 {
    /// Box centres.
    centre: [Vec4; 3],
    /// The least squared distance importance divides by: half the box's diagonal (pbrt-v4).
    min_d2: Vec4,
    /// Squared radius of the box's bounding sphere.
    radius2: Vec4,
    w: [Vec4; 3],
    phi: Vec4,
    cos_theta_o: Vec4,
    sin_theta_o: Vec4,
    cos_theta_e: Vec4,
    two_sided: BVec4A,
}

impl Bounds4 {
    const EMPTY: Self = Self {
        centre: [Vec4::ZERO; 3],
        min_d2: Vec4::ONE,
        radius2: Vec4::ZERO,
        w: [Vec4::ZERO; 3],
        phi: Vec4::ZERO,
        cos_theta_o: Vec4::ONE,
        sin_theta_o: Vec4::ZERO,
        cos_theta_e: Vec4::ZERO,
        two_sided: BVec4A::FALSE,
    };

    fn set(&mut self, lane: usize, b: &LightBounds) {
        let diagonal = (b.hi - b.lo).length();
        let c = b.centroid();
        for k in 0..3 {
            self.centre[k][lane] = c[k];
            self.w[k][lane] = b.w[k];
        }
        self.min_d2[lane] = 0.5 * diagonal;
        self.radius2[lane] = 0.25 * diagonal * diagonal;
        self.phi[lane] = b.phi;
        self.cos_theta_o[lane] = b.cos_theta_o;
        self.sin_theta_o[lane] = safe_sqrt(1.0 - b.cos_theta_o * b.cos_theta_o);
        self.cos_theta_e[lane] = b.cos_theta_e;
        self.two_sided.set(lane, b.two_sided);
    }

    /// pbrt-v4 `LightBounds::Importance`, for the four lanes at once.
    #[inline]
    fn importance(&self, p: Vec3, n: Vec3) -> Vec4 {
        let d = [
            Vec4::splat(p.x) - self.centre[0],
            Vec4::splat(p.y) - self.centre[1],
            Vec4::splat(p.z) - self.centre[2],
        ];
        let dist2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let d2 = dist2.max(self.min_d2);
        let inv_dist = Vec4::select(dist2.cmpgt(Vec4::ZERO), dist2.sqrt().recip(), Vec4::ZERO);
        let wi = d.map(|c| c * inv_dist);
        let cos_w = self.w[0] * wi[0] + self.w[1] * wi[1] + self.w[2] * wi[2];
        let cos_w = Vec4::select(self.two_sided, cos_w.abs(), cos_w);
        let sin_w = (Vec4::ONE - cos_w * cos_w).max(Vec4::ZERO).sqrt();
        // The angle the box subtends from p, bounded by its bounding sphere's.
        let inside = dist2.cmplt(self.radius2);
        let sin2_b = self.radius2 / dist2.max(Vec4::splat(f32::MIN_POSITIVE));
        let cos_b = Vec4::select(
            inside,
            Vec4::NEG_ONE,
            (Vec4::ONE - sin2_b).max(Vec4::ZERO).sqrt(),
        );
        let sin_b = Vec4::select(inside, Vec4::ZERO, sin2_b.sqrt());
        // θ′ = max(0, θ_w − θ_o − θ_b), as cosines.
        let (cos_x, sin_x) = angle_minus_clamped(cos_w, sin_w, self.cos_theta_o, self.sin_theta_o);
        let (cos_p, _) = angle_minus_clamped(cos_x, sin_x, cos_b, sin_b);
        let mut importance = self.phi * cos_p / d2;
        if n != Vec3::ZERO {
            let cos_i = (wi[0] * n.x + wi[1] * n.y + wi[2] * n.z).abs();
            let sin_i = (Vec4::ONE - cos_i * cos_i).max(Vec4::ZERO).sqrt();
            importance *= angle_minus_clamped(cos_i, sin_i, cos_b, sin_b).0;
        }
        // θ′ ≤ θ_e: at θ_e = 0 (a spot with a hard edge, inner = outer cone) only θ′ = 0, inside
        // the cone, reaches — `cos_p > cos θ_e` (pbrt-v4's test) gave such a spot no importance.
        let reaches = cos_p.cmpge(self.cos_theta_e) & d2.cmpgt(Vec4::ZERO);
        Vec4::select(reaches, importance.max(Vec4::ZERO), Vec4::ZERO)
    }
}

#[inline]
fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

/// cos and sin of max(0, a − b) for angles a, b ∈ [0, π] given by their cosines and sines,
/// lane by lane.
#[inline]
fn angle_minus_clamped(cos_a: Vec4, sin_a: Vec4, cos_b: Vec4, sin_b: Vec4) -> (Vec4, Vec4) {
    let zero_angle = cos_a.cmpgt(cos_b);
    (
        Vec4::select(zero_angle, Vec4::ONE, cos_a * cos_b + sin_a * sin_b),
        Vec4::select(zero_angle, Vec4::ZERO, sin_a * cos_b - cos_a * sin_b),
    )
}

/// The smallest cone containing the cones (w_a, cos θ_a) and (w_b, cos θ_b) (pbrt-v4
/// `Union(DirectionCone, DirectionCone)`).
fn cone_union(a: (Vec3, f32), b: (Vec3, f32)) -> (Vec3, f32) {
    let theta_a = a.1.clamp(-1.0, 1.0).acos();
    let theta_b = b.1.clamp(-1.0, 1.0).acos();
    let theta_d = a.0.angle_between(b.0);
    if (theta_d + theta_b).min(PI) <= theta_a {
        return a;
    }
    if (theta_d + theta_a).min(PI) <= theta_b {
        return b;
    }
    let theta_o = 0.5 * (theta_a + theta_d + theta_b);
    if theta_o >= PI {
        return (a.0, -1.0);
    }
    let axis = a.0.cross(b.0);
    if axis.length_squared() == 0.0 {
        return (a.0, -1.0);
    }
    let w = Quat::from_axis_angle(axis.normalize(), theta_o - theta_a) * a.0;
    (w.normalize(), theta_o.cos())
}

/// The surface area orientation heuristic's cost of a node (pbrt-v4
/// `BVHLightSampler::EvaluateCost`): Φ · M_Ω · area · K_r, with M_Ω the solid-angle measure of
/// the directions the cone (θ_o, θ_e) can emit into and K_r the node's aspect along `axis`.
fn cost(b: &LightBounds, node_extent: Vec3, axis: usize) -> f32 {
    let theta_o = b.cos_theta_o.clamp(-1.0, 1.0).acos();
    let theta_e = b.cos_theta_e.clamp(-1.0, 1.0).acos();
    let theta_w = (theta_o + theta_e).min(PI);
    let sin_theta_o = safe_sqrt(1.0 - b.cos_theta_o * b.cos_theta_o);
    let m_omega = 2.0 * PI * (1.0 - b.cos_theta_o)
        + PI / 2.0
            * (2.0 * theta_w * sin_theta_o
                - (theta_o - 2.0 * theta_w).cos()
                - 2.0 * theta_o * sin_theta_o
                + b.cos_theta_o);
    let kr = node_extent.max_element() / node_extent[axis].max(f32::MIN_POSITIVE);
    let e = b.hi - b.lo;
    let area = 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
    b.phi * m_omega * kr * area
}

/// Deeper than this (in levels of the 4-wide tree) the build splits in the middle of the list.
/// Each light's path from the root must fit a 64-bit trail of two bits per level (32 levels):
/// nodes of more than `SAOH_MAX_LIGHTS` are split at the median anyway, so the SAOH works on
/// at most 4096 lights, which median quarters below this depth finish in 6 more levels.
const SAOH_MAX_DEPTH: u32 = 20;

/// Buckets per axis of the SAOH split search (pbrt-v4's 12; fewer for nodes of fewer lights).
const BUCKETS: usize = 12;

/// A node of the 4-wide tree: up to four children, each a light (leaf) or another node.
#[derive(Clone, Copy, Debug)]
struct Node {
    children: Bounds4,
    /// Per child: the light's index (leaf) or the node's index.
    entry: [u32; 4],
    /// Bit k set: child k is a light.
    leaf_mask: u8,
    /// Children in use (1–4).
    count: u8,
}

/// The light hierarchy (see the module doc): a 4-wide tree, so that one 4-wide importance
/// evaluation weighs all the children of a node (the SAOH builds it as a binary tree whose
/// levels are taken two at a time).
#[derive(Clone, Debug, Default)]
pub struct LightBvh {
    nodes: Vec<Node>,
    /// Per light: the child taken at each level from the root (bits 2k, 2k + 1 = level k).
    trail: Vec<u64>,
}

impl LightBvh {
    /// Builds the hierarchy over `lights` (their indices are what [`Self::sample`] returns).
    /// Lights of zero power are left out: never sampled, pmf 0.
    #[must_use]
    pub fn build(lights: &[LightBounds]) -> Self {
        let mut bvh = Self {
            nodes: Vec::new(),
            trail: vec![u64::MAX; lights.len()],
        };
        let mut items: Vec<(u32, LightBounds)> = lights
            .iter()
            .enumerate()
            .filter(|(_, b)| b.phi > 0.0 && b.phi.is_finite())
            .map(|(i, b)| (i as u32, *b))
            .collect();
        if !items.is_empty() {
            let mut builder = Builder::default();
            builder.build_node(&mut items, 0, 0);
            bvh.nodes = builder.nodes;
            for (light, trail) in builder.trails {
                bvh.trail[light as usize] = trail;
            }
        }
        bvh
    }

    /// True when no light can be sampled.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Chooses a light for the receiver at `p` (normal `n`, or zero) from u ∈ [0, 1): its index,
    /// its selection probability and u rescaled to [0, 1) within the choice (for a choice within
    /// the light), or `None` when no light can reach `p`. A hierarchy of one light always
    /// chooses it: whether it reaches `p` is for the light sample to find.
    #[must_use]
    pub fn sample(&self, p: Vec3, n: Vec3, mut u: f32) -> Option<(usize, f32, f32)> {
        let root = self.nodes.first()?;
        if root.count == 1 && root.leaf_mask == 1 {
            return Some((root.entry[0] as usize, 1.0, u));
        }
        let mut pmf = 1.0f32;
        let mut node = root;
        loop {
            let w = node.children.importance(p, n).to_array();
            let total: f32 = w.iter().sum();
            if total <= 0.0 || !total.is_finite() {
                return None;
            }
            // The child whose share of `total` contains u; the last non-zero one at the top.
            let (mut k, mut below_k, mut below) = (0, 0.0f32, 0.0f32);
            for (j, &wj) in w.iter().enumerate() {
                if wj > 0.0 {
                    (k, below_k) = (j, below);
                    if u * total < below + wj {
                        break;
                    }
                    below += wj;
                }
            }
            let share = w[k] / total;
            u = ((u - below_k / total) / share).clamp(0.0, ONE_MINUS_EPSILON);
            pmf *= share;
            if node.leaf_mask & (1 << k) != 0 {
                return Some((node.entry[k] as usize, pmf, u));
            }
            node = &self.nodes[node.entry[k] as usize];
        }
    }

    /// The probability that [`Self::sample`] chooses light `light` for the receiver at `p`
    /// (normal `n`, or zero).
    #[must_use]
    pub fn pmf(&self, p: Vec3, n: Vec3, light: usize) -> f32 {
        let Some(&trail) = self.trail.get(light) else {
            return 0.0;
        };
        let Some(root) = self.nodes.first() else {
            return 0.0;
        };
        if trail == u64::MAX {
            return 0.0;
        }
        if root.count == 1 && root.leaf_mask == 1 {
            return 1.0;
        }
        let (mut pmf, mut node, mut bits) = (1.0f32, root, trail);
        loop {
            let w = node.children.importance(p, n).to_array();
            let total: f32 = w.iter().sum();
            let k = (bits & 3) as usize;
            if total <= 0.0 || !total.is_finite() || w[k] <= 0.0 {
                return 0.0;
            }
            pmf *= w[k] / total;
            if node.leaf_mask & (1 << k) != 0 {
                return pmf;
            }
            node = &self.nodes[node.entry[k] as usize];
            bits >>= 2;
        }
    }
}

/// Subtrees of more lights than this are built in parallel.
const PARALLEL_MIN_LIGHTS: usize = 16384;

/// The tree under construction: nodes (children after their parent) and each light's trail.
#[derive(Default)]
struct Builder {
    nodes: Vec<Node>,
    trails: Vec<(u32, u64)>,
}

impl Builder {
    /// The node over `items` (at least one), its lights' trails starting with `trail`; returns
    /// its index and the union of its lights' bounds.
    fn build_node(
        &mut self,
        items: &mut [(u32, LightBounds)],
        trail: u64,
        depth: u32,
    ) -> (usize, LightBounds) {
        let items_len = items.len();
        // Two levels of binary splits make up to four children.
        let split = |items: &mut [(u32, LightBounds)]| -> usize {
            let mid = if items.len() <= 2 {
                None
            } else if depth < SAOH_MAX_DEPTH {
                saoh_split(items)
            } else {
                None
            };
            mid.unwrap_or(items.len() / 2)
        };
        let mut groups: Vec<&mut [(u32, LightBounds)]> = Vec::with_capacity(4);
        if items.len() <= 4 {
            // Every light is a child of its own, however the lights would be split.
            groups.extend(items.chunks_mut(1));
        } else {
            let mid = split(items);
            let (a, b) = items.split_at_mut(mid);
            for half in [a, b] {
                if half.len() == 1 {
                    groups.push(half);
                } else {
                    let mid = split(half);
                    let (c, d) = half.split_at_mut(mid);
                    groups.push(c);
                    groups.push(d);
                }
            }
        }
        debug_assert!(depth < 32, "light trail overflow at depth {depth}");
        let index = self.nodes.len();
        self.nodes.push(Node {
            children: Bounds4::EMPTY,
            entry: [0; 4],
            leaf_mask: 0,
            count: groups.len() as u8,
        });
        // Large subtrees are built on the worker threads, each into a builder of its own, and
        // appended; the tree is the same whatever the number of threads.
        let parallel = items_len > PARALLEL_MIN_LIGHTS;
        let child_trail = |k: usize| trail | ((k as u64) << (2 * depth));
        let subtrees: Vec<Option<(Builder, LightBounds)>> = if parallel {
            groups
                .par_iter_mut()
                .enumerate()
                .map(|(k, group)| {
                    (group.len() > 1).then(|| {
                        let mut sub = Builder::default();
                        let (_, bounds) = sub.build_node(group, child_trail(k), depth + 1);
                        (sub, bounds)
                    })
                })
                .collect()
        } else {
            (0..groups.len()).map(|_| None).collect()
        };
        let mut node_bounds: Option<LightBounds> = None;
        for (k, (group, subtree)) in groups.into_iter().zip(subtrees).enumerate() {
            let (entry, bounds) = match (group, subtree) {
                ([(light, bounds)], _) => {
                    self.trails.push((*light, child_trail(k)));
                    self.nodes[index].leaf_mask |= 1 << k;
                    (*light, *bounds)
                }
                (_, Some((sub, bounds))) => (self.append(sub) as u32, bounds),
                (group, None) => {
                    let (child, bounds) = self.build_node(group, child_trail(k), depth + 1);
                    (child as u32, bounds)
                }
            };
            let node = &mut self.nodes[index];
            node.children.set(k, &bounds);
            node.entry[k] = entry;
            node_bounds = Some(node_bounds.map_or(bounds, |b| b.union(&bounds)));
        }
        (index, node_bounds.expect("a node has a child"))
    }

    /// Appends the tree `sub` built on its own (node indices from 0) and returns the index of
    /// its root here.
    fn append(&mut self, sub: Builder) -> usize {
        let offset = self.nodes.len();
        self.nodes.extend(sub.nodes.into_iter().map(|mut node| {
            for k in 0..usize::from(node.count) {
                if node.leaf_mask & (1 << k) == 0 {
                    node.entry[k] += offset as u32;
                }
            }
            node
        }));
        self.trails.extend(sub.trails);
        offset
    }
}

/// The largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// Above this many lights a node is split at the median of its centroids along their longest
/// axis instead of by the SAOH: the SAOH's passes over millions of lights cost seconds, and a
/// median split of so many hardly changes the tree's cost.
const SAOH_MAX_LIGHTS: usize = 4096;

/// The SAOH's best split of `items` (partitioned in place): the index of the first item of the
/// second child, or `None` when the centroids coincide. A bucket's normal cone for the cost is
/// the cone about the mean of its normals that contains each light's cone (found without
/// trigonometry, one pass per bucket), not the smallest one; the node bounds themselves are
/// exact unions.
fn saoh_split(items: &mut [(u32, LightBounds)]) -> Option<usize> {
    let (clo, chi) = items.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), (_, b)| (lo.min(b.centroid()), hi.max(b.centroid())),
    );
    if items.len() > SAOH_MAX_LIGHTS {
        let c = chi - clo;
        let axis = if c.x >= c.y && c.x >= c.z {
            0
        } else if c.y >= c.z {
            1
        } else {
            2
        };
        if c[axis] <= 0.0 {
            return None;
        }
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |a, b| {
            a.1.centroid()[axis].total_cmp(&b.1.centroid()[axis])
        });
        return Some(mid);
    }
    let (lo, hi) = items.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), (_, b)| (lo.min(b.lo), hi.max(b.hi)),
    );
    let extent = hi - lo;
    // No more buckets than lights: a small node's split search is then as fine as before and
    // costs a few unions, not 2 × 11 per axis.
    let n_buckets = items.len().min(BUCKETS);
    let bucket_of = |b: &LightBounds, axis: usize| {
        let t = (b.centroid()[axis] - clo[axis]) / (chi[axis] - clo[axis]);
        ((t * n_buckets as f32) as usize).min(n_buckets - 1)
    };
    let join = |a: Option<LightBounds>, b: Option<LightBounds>| match (a, b) {
        (Some(a), Some(b)) => Some(a.union(&b)),
        (a, b) => a.or(b),
    };
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, first bucket above)
    for axis in 0..3 {
        if chi[axis] <= clo[axis] {
            continue;
        }
        let mut buckets = [None::<LightBounds>; BUCKETS];
        let mut normal_sum = [Vec3::ZERO; BUCKETS];
        for (_, b) in items.iter() {
            let k = bucket_of(b, axis);
            normal_sum[k] += b.w * b.phi;
            buckets[k] = Some(match buckets[k] {
                None => LightBounds {
                    cos_theta_o: 1.0,
                    ..*b
                },
                Some(acc) => LightBounds {
                    lo: acc.lo.min(b.lo),
                    hi: acc.hi.max(b.hi),
                    phi: acc.phi + b.phi,
                    cos_theta_e: acc.cos_theta_e.min(b.cos_theta_e),
                    two_sided: acc.two_sided || b.two_sided,
                    ..acc
                },
            });
        }
        for (bucket, sum) in buckets.iter_mut().zip(&normal_sum) {
            if let Some(bucket) = bucket {
                bucket.w = sum.normalize_or_zero();
                bucket.cos_theta_o = if bucket.w == Vec3::ZERO { -1.0 } else { 1.0 };
            }
        }
        for (_, b) in items.iter() {
            let Some(bucket) = buckets[bucket_of(b, axis)].as_mut() else {
                continue;
            };
            if bucket.cos_theta_o > -1.0 {
                let c = cos_of_sum(bucket.w.dot(b.w), b.cos_theta_o);
                bucket.cos_theta_o = bucket.cos_theta_o.min(c);
            }
        }
        // The unions of the buckets below and above each split, incrementally.
        let mut above = [None::<LightBounds>; BUCKETS];
        for k in (1..n_buckets).rev() {
            above[k] = join(buckets[k], above.get(k + 1).copied().flatten());
        }
        let mut below = None::<LightBounds>;
        for split in 1..n_buckets {
            below = join(below, buckets[split - 1]);
            let (Some(below), Some(above)) = (below, above[split]) else {
                continue;
            };
            let c = cost(&below, extent, axis) + cost(&above, extent, axis);
            if c.is_finite() && best.is_none_or(|(bc, _, _)| c < bc) {
                best = Some((c, axis, split));
            }
        }
    }
    let (_, axis, split) = best?;
    let mut mid = 0;
    for i in 0..items.len() {
        if bucket_of(&items[i].1, axis) < split {
            items.swap(i, mid);
            mid += 1;
        }
    }
    (mid > 0 && mid < items.len()).then_some(mid)
}

/// cos(a + b) for angles a, b ∈ [0, π] given by their cosines, −1 where a + b ≥ π.
#[inline]
fn cos_of_sum(cos_a: f32, cos_b: f32) -> f32 {
    let (cos_a, cos_b) = (cos_a.clamp(-1.0, 1.0), cos_b.clamp(-1.0, 1.0));
    if cos_a <= -cos_b {
        return -1.0;
    }
    (cos_a * cos_b - safe_sqrt(1.0 - cos_a * cos_a) * safe_sqrt(1.0 - cos_b * cos_b)).max(-1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (SplitMix64) for test inputs.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
        }
        fn vec(&mut self, scale: f32) -> Vec3 {
            Vec3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * 2.0 * scale
        }
        fn unit(&mut self) -> Vec3 {
            loop {
                let v = self.vec(1.0);
                if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
                    return v.normalize();
                }
            }
        }
    }

    /// Random triangle lights (one- and two-sided), point and spot lights.
    fn lights(rng: &mut Rng, n: usize) -> Vec<LightBounds> {
        (0..n)
            .map(|i| {
                let c = rng.vec(10.0);
                let phi = 0.1 + 10.0 * rng.next();
                match i % 4 {
                    0 => LightBounds::point(c, phi),
                    1 => LightBounds::spot(c, rng.unit(), 0.3, 0.6, phi),
                    _ => {
                        let v = [c, c + rng.vec(0.5), c + rng.vec(0.5)];
                        let nrm = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
                        LightBounds::planar(&v, nrm, phi, i % 4 == 3)
                    }
                }
            })
            .collect()
    }

    #[test]
    fn a_point_light_facing_the_receiver_has_importance_phi_over_d2() {
        // θ′ = 0 (a point light emits everywhere), no box: Φ cos θ_i / d².
        let b = LightBounds::point(Vec3::new(0.0, 3.0, 0.0), 12.0);
        let p = Vec3::new(0.0, 0.0, 4.0);
        let n = Vec3::new(0.0, 0.6, 0.8);
        let wi = (p - Vec3::new(0.0, 3.0, 0.0)).normalize();
        let want = 12.0 / 25.0 * wi.dot(n).abs();
        assert!((b.importance(p, n) - want).abs() < 1e-6 * want);
        assert!((b.importance(p, Vec3::ZERO) - 12.0 / 25.0).abs() < 1e-6);
    }

    #[test]
    fn nothing_behind_a_one_sided_light_and_something_behind_a_two_sided_one() {
        let v = [
            Vec3::new(-0.5, -0.5, 0.0),
            Vec3::new(0.5, -0.5, 0.0),
            Vec3::new(0.0, 0.5, 0.0),
        ];
        let behind = Vec3::new(0.3, -0.2, -10.0);
        let one = LightBounds::planar(&v, Vec3::Z, 1.0, false);
        let two = LightBounds::planar(&v, Vec3::Z, 1.0, true);
        assert_eq!(one.importance(behind, Vec3::Z), 0.0);
        assert!(two.importance(behind, Vec3::Z) > 0.0);
        assert!(one.importance(-behind, Vec3::Z) > 0.0);
        // A spot light's cone: nothing beyond the outer angle (+ the point's zero extent).
        let spot = LightBounds::spot(Vec3::ZERO, Vec3::Z, 0.2, 0.5, 1.0);
        let at = |deg: f32| Vec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos()) * 5.0;
        assert!(spot.importance(at(28.0), Vec3::ZERO) > 0.0);
        assert_eq!(spot.importance(at(29.5), Vec3::ZERO), 0.0);
        // A hard-edged spot (inner = outer, as Blender writes blend 0) lights its cone, and
        // only it.
        let hard = LightBounds::spot(Vec3::ZERO, Vec3::Z, 0.4, 0.4, 1.0);
        assert!(hard.importance(at(5.0), Vec3::ZERO) > 0.0);
        assert!(hard.importance(at(22.0), Vec3::ZERO) > 0.0);
        assert_eq!(hard.importance(at(23.5), Vec3::ZERO), 0.0);
    }

    /// Importance is conservative: wherever a point of a triangle light sends light to the
    /// receiver (in front of the light, and of the receiver's surface), the triangle's bound and
    /// every union containing it have importance > 0.
    #[test]
    fn importance_is_never_zero_where_a_light_reaches() {
        let mut rng = Rng(7);
        let mut checked = 0;
        for _ in 0..2000 {
            let c = rng.vec(2.0);
            let v = [c, c + rng.vec(1.0), c + rng.vec(1.0)];
            let nl = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
            let tri = LightBounds::planar(&v, nl, 1.0, false);
            let other = LightBounds::planar(
                &[rng.vec(3.0), rng.vec(3.0), rng.vec(3.0)],
                rng.unit(),
                2.0,
                false,
            );
            let union = tri.union(&other);
            let p = rng.vec(4.0);
            let n = rng.unit();
            let reaches = (0..64).any(|_| {
                let (a, b) = (rng.next(), rng.next());
                let (b1, b2) = if a + b > 1.0 {
                    (1.0 - a, 1.0 - b)
                } else {
                    (a, b)
                };
                let q = v[0] + b1 * (v[1] - v[0]) + b2 * (v[2] - v[0]);
                let wi = (q - p).normalize();
                nl.dot(-wi) > 1e-3 && wi.dot(n).abs() > 1e-3
            });
            if reaches {
                checked += 1;
                assert!(tri.importance(p, n) > 0.0, "{v:?} from {p} {n}");
                assert!(union.importance(p, n) > 0.0, "union, {v:?} from {p} {n}");
            }
        }
        assert!(checked > 500, "{checked}");
    }

    #[test]
    fn a_cone_union_contains_both_cones() {
        let mut rng = Rng(3);
        for _ in 0..500 {
            let a = (rng.unit(), (rng.next() * 2.0 - 1.0) * 0.99);
            let b = (rng.unit(), (rng.next() * 2.0 - 1.0) * 0.99);
            let (w, cos_u) = cone_union(a, b);
            assert!((w.length() - 1.0).abs() < 1e-4);
            // Every direction of either cone (its boundary included) is within the union.
            for (axis, cos_c) in [a, b] {
                for _ in 0..32 {
                    let d = rng.unit();
                    let inside = d.dot(axis) >= cos_c;
                    if inside {
                        assert!(d.dot(w) >= cos_u - 2e-4, "{a:?} ∪ {b:?} = {w} {cos_u}");
                    }
                }
            }
        }
        // Opposite axes of two half-spheres: the whole sphere.
        assert_eq!(cone_union((Vec3::Z, 0.0), (-Vec3::Z, 0.0)).1, -1.0);
    }

    /// The hierarchy's pmf is what its sampling does: the frequencies of 200 000 stratified
    /// samples match `pmf` (within 4.5σ of the binomial), every sample's own probability is
    /// `pmf`, and the probabilities sum to 1 where no branch is cut off.
    #[test]
    fn sampling_frequencies_match_the_pmf() {
        let mut rng = Rng(11);
        let bounds = lights(&mut rng, 37);
        let bvh = LightBvh::build(&bounds);
        for _ in 0..6 {
            let p = rng.vec(12.0);
            let n = rng.unit();
            let pmf: Vec<f32> = (0..bounds.len()).map(|i| bvh.pmf(p, n, i)).collect();
            let total: f64 = pmf.iter().map(|&x| f64::from(x)).sum();
            let samples = 200_000;
            let mut count = vec![0usize; bounds.len()];
            let mut none = 0usize;
            for k in 0..samples {
                let u = (k as f32 + 0.5) / samples as f32;
                match bvh.sample(p, n, u) {
                    Some((i, q, _)) => {
                        assert!(
                            (q - pmf[i]).abs() <= 1e-5 * pmf[i].max(1e-3),
                            "{q} vs {}",
                            pmf[i]
                        );
                        count[i] += 1;
                    }
                    None => none += 1,
                }
            }
            let chosen = (samples - none) as f64 / samples as f64;
            assert!(
                (chosen - total).abs() < 2e-3,
                "chosen {chosen}, Σ pmf {total}"
            );
            assert!(total <= 1.0 + 1e-5);
            for (i, &c) in count.iter().enumerate() {
                let expect = f64::from(pmf[i]) * samples as f64;
                let sigma = (expect * (1.0 - f64::from(pmf[i]))).sqrt().max(1.0);
                assert!(
                    (c as f64 - expect).abs() < 4.5 * sigma,
                    "light {i}: {c} samples, pmf {} expects {expect}",
                    pmf[i]
                );
            }
        }
    }

    #[test]
    fn point_lights_alone_are_always_chosen_and_nearer_ones_more_often() {
        // Point lights reach everywhere: Σ pmf = 1 at any receiver; of two equal lights the
        // one at a quarter of the distance gets most of the samples.
        let near = Vec3::new(1.0, 0.0, 0.0);
        let far = Vec3::new(-4.0, 0.0, 0.0);
        let bvh = LightBvh::build(&[LightBounds::point(near, 1.0), LightBounds::point(far, 1.0)]);
        let p = Vec3::ZERO;
        let (a, b) = (bvh.pmf(p, Vec3::ZERO, 0), bvh.pmf(p, Vec3::ZERO, 1));
        assert!((a + b - 1.0).abs() < 1e-6);
        assert!((a / b - 16.0).abs() < 1e-3, "{a} / {b}");
        // Zero-power lights are left out.
        let bvh = LightBvh::build(&[LightBounds::point(near, 0.0), LightBounds::point(far, 1.0)]);
        assert_eq!(bvh.pmf(p, Vec3::ZERO, 0), 0.0);
        assert_eq!(bvh.pmf(p, Vec3::ZERO, 1), 1.0);
        assert_eq!(bvh.sample(p, Vec3::ZERO, 0.1).map(|s| s.0), Some(1));
        // A hierarchy of one light chooses it even where it cannot reach (its sample finds that).
        let one = LightBvh::build(&[LightBounds::spot(Vec3::ZERO, Vec3::Z, 0.1, 0.2, 1.0)]);
        assert_eq!(one.sample(-Vec3::Z, Vec3::ZERO, 0.3), Some((0, 1.0, 0.3)));
        assert_eq!(one.pmf(-Vec3::Z, Vec3::ZERO, 0), 1.0);
    }

    /// A tree large enough to be built in parallel (its subtrees appended with their node
    /// indices offset) samples as it reports: every sample's probability is `pmf`'s for it.
    #[test]
    fn a_tree_built_in_parallel_samples_as_it_reports() {
        let mut rng = Rng(5);
        let bounds = lights(&mut rng, 3 * PARALLEL_MIN_LIGHTS);
        let bvh = LightBvh::build(&bounds);
        assert!(bvh.trail.iter().all(|&t| t != u64::MAX));
        for _ in 0..4 {
            let (p, n) = (rng.vec(12.0), rng.unit());
            let mut total = 0.0f64;
            for k in 0..2000 {
                let u = (k as f32 + 0.5) / 2000.0;
                if let Some((i, q, _)) = bvh.sample(p, n, u) {
                    let want = bvh.pmf(p, n, i);
                    assert!((q - want).abs() <= 1e-5 * want, "light {i}: {q} vs {want}");
                }
            }
            for i in 0..bounds.len() {
                total += f64::from(bvh.pmf(p, n, i));
            }
            assert!(total <= 1.0 + 1e-4 && total > 0.5, "Σ pmf = {total}");
        }
    }

    #[test]
    fn a_million_coincident_lights_build_a_tree_whose_trails_fit() {
        // Equal centroids give the SAOH nothing to split: halves of the list, depth ≤ 64.
        let bounds = vec![LightBounds::point(Vec3::ONE, 1.0); 1 << 20];
        let bvh = LightBvh::build(&bounds);
        let p = Vec3::new(3.0, 0.0, 0.0);
        let total: f64 = [0usize, 1, 77, 1 << 19, (1 << 20) - 1]
            .iter()
            .map(|&i| f64::from(bvh.pmf(p, Vec3::ZERO, i)))
            .sum();
        assert!((total / 5.0 - 1.0 / f64::from(1u32 << 20)).abs() < 1e-9);
    }
}
