//! Ray against the eight child boxes of a compressed wide BVH node (Ylitie, Karras & Laine 2017,
//! "Efficient Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs", HPG, §3.2), all
//! eight at once in one 256-bit register where the CPU has AVX2.
//!
//! A CWBVH node stores each child box as 8-bit offsets on a per-node grid (origin `p`, power-of-
//! two cell size `2^e`). The ray is moved into the grid once per node, so each child plane costs a
//! byte → float conversion and one fused multiply-add; the ray's sign per axis picks which of the
//! min/max planes is near, which here is a choice of field offset made once per ray instead of a
//! select per node. The child hit bits are then packed into one mask — inner children into the top
//! byte at their slot, leaf children as their unary primitive count at their primitive offset —
//! with a variable shift per lane and an OR-reduction, without a branch per child; the entry
//! distances come along, for the traversal to visit the nearest child first. Without AVX2 the same
//! arithmetic runs one child at a time.

use glam::Vec3A;
use obvhs::cwbvh::node::CwBvhNode;

/// Per-ray constants of the node test.
#[derive(Clone, Copy, Debug)]
pub struct NodeRay {
    /// Origin, BVH space.
    pub origin: Vec3A,
    /// 1 / direction, with ±1/ε for components within ε of zero (as obvhs).
    pub inv_direction: Vec3A,
    /// Boxes are intersected over (t_min, t_max).
    pub t_min: f32,
    /// End of the interval; lowered to the closest hit found so far.
    pub t_max: f32,
    /// For each axis, 0 when 1/d is positive (min plane is near), 8 otherwise (−0.0 included):
    /// the byte offset from `child_min_*` to the near plane's array.
    near_offset: [usize; 3],
}

/// The children of a node that a ray enters.
#[derive(Clone, Copy, Debug)]
pub struct NodeHits {
    /// Bits 24..32: the inner children entered, by slot (bit 24 + slot). Bits 0..24: the
    /// primitives of the leaf children entered, as offsets from the node's `primitive_base_idx`.
    pub mask: u32,
    /// Ray parameter at which each child's box is entered (clamped to t_min), by slot; only
    /// meaningful for the children entered.
    pub t_enter: [f32; 8],
}

impl NodeRay {
    /// The node-test form of a ray (direction need not be unit length).
    #[inline]
    #[must_use]
    pub fn new(origin: Vec3A, direction: Vec3A, t_min: f32, t_max: f32) -> Self {
        use obvhs::ray::safe_inverse;
        let inv_direction = Vec3A::new(
            safe_inverse(direction.x),
            safe_inverse(direction.y),
            safe_inverse(direction.z),
        );
        // The near plane follows the sign of 1/d, not of d: a component of −0.0 has 1/d < 0
        // (`safe_inverse` keeps the sign) although −0.0 < 0 is false.
        let near = |inv: f32| if inv < 0.0 { 8 } else { 0 };
        Self {
            origin,
            inv_direction,
            t_min,
            t_max,
            near_offset: [
                near(inv_direction.x),
                near(inv_direction.y),
                near(inv_direction.z),
            ],
        }
    }

    /// Which of `node`'s children the ray's interval (t_min, t_max) enters, and where.
    #[inline(always)]
    #[must_use]
    pub fn intersect(&self, node: &CwBvhNode) -> NodeHits {
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        {
            // SAFETY: AVX2 is enabled at compile time (cfg above).
            unsafe { self.intersect_avx2(node) }
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
        {
            self.intersect_scalar(node)
        }
    }

    /// [`Self::intersect`] one child at a time: the same arithmetic, fused the same way.
    #[cfg_attr(all(target_arch = "x86_64", target_feature = "avx2"), allow(dead_code))]
    #[must_use]
    pub fn intersect_scalar(&self, node: &CwBvhNode) -> NodeHits {
        let scale = node.compute_extent() * self.inv_direction;
        let shift = (Vec3A::from(node.p) - self.origin) * self.inv_direction;
        let (child_bits8, bit_index8) = node.get_child_and_index_bits(0);
        let mut hits = NodeHits {
            mask: 0,
            t_enter: [0.0; 8],
        };
        let planes = [
            (&node.child_min_x, &node.child_max_x),
            (&node.child_min_y, &node.child_max_y),
            (&node.child_min_z, &node.child_max_z),
        ];
        for child in 0..8 {
            let (mut t_enter, mut t_exit) = (self.t_min, self.t_max);
            for (axis, (min, max)) in planes.iter().enumerate() {
                let (near, far) = if self.near_offset[axis] == 0 {
                    (min[child], max[child])
                } else {
                    (max[child], min[child])
                };
                t_enter = t_enter.max(f32::from(near).mul_add(scale[axis], shift[axis]));
                t_exit = t_exit.min(f32::from(far).mul_add(scale[axis], shift[axis]));
            }
            hits.t_enter[child] = t_enter;
            if t_enter <= t_exit {
                let bits = (child_bits8 >> (8 * child)) & 0xff;
                let index = (bit_index8 >> (8 * child)) & 0xff;
                hits.mask |= (bits << index) as u32;
            }
        }
        hits
    }

    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    #[inline(always)]
    unsafe fn intersect_avx2(&self, node: &CwBvhNode) -> NodeHits {
        use std::arch::x86_64::*;
        // The grid: child plane q (0..=255) lies at p + q · 2^e; in ray parameter,
        // t = q · (2^e / d) + (p − o) / d.
        let scale = node.compute_extent() * self.inv_direction;
        let shift = (Vec3A::from(node.p) - self.origin) * self.inv_direction;
        // Eight u8 planes → eight f32.
        let planes = |bytes: &[u8; 8]| -> __m256 {
            _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(
                bytes.as_ptr().cast::<__m128i>(),
            )))
        };
        // child_min_* and child_max_* are adjacent 8-byte arrays: near = min + offset, far = the other.
        let axis = |min: &[u8; 8], near_offset: usize, s: f32, o: f32| -> (__m256, __m256) {
            let base = min.as_ptr();
            let near = &*base.add(near_offset).cast::<[u8; 8]>();
            let far = &*base.add(8 - near_offset).cast::<[u8; 8]>();
            let (s, o) = (_mm256_set1_ps(s), _mm256_set1_ps(o));
            (
                _mm256_fmadd_ps(planes(near), s, o),
                _mm256_fmadd_ps(planes(far), s, o),
            )
        };
        let (x0, x1) = axis(&node.child_min_x, self.near_offset[0], scale.x, shift.x);
        let (y0, y1) = axis(&node.child_min_y, self.near_offset[1], scale.y, shift.y);
        let (z0, z1) = axis(&node.child_min_z, self.near_offset[2], scale.z, shift.z);
        let t_enter = _mm256_max_ps(
            _mm256_max_ps(x0, y0),
            _mm256_max_ps(z0, _mm256_set1_ps(self.t_min)),
        );
        let t_exit = _mm256_min_ps(
            _mm256_min_ps(x1, y1),
            _mm256_min_ps(z1, _mm256_set1_ps(self.t_max)),
        );
        let hit = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LE_OQ>(t_enter, t_exit));
        // Each child's contribution to the mask: child_bits << bit_index, kept where hit.
        let (child_bits8, bit_index8) = node.get_child_and_index_bits(0);
        let bits = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(child_bits8 as i64));
        let index = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(bit_index8 as i64));
        let lanes = _mm256_and_si256(_mm256_sllv_epi32(bits, index), hit);
        // OR of the eight lanes.
        let m = _mm_or_si128(
            _mm256_castsi256_si128(lanes),
            _mm256_extracti128_si256::<1>(lanes),
        );
        let m = _mm_or_si128(m, _mm_shuffle_epi32::<0b01_00_11_10>(m));
        let m = _mm_or_si128(m, _mm_shuffle_epi32::<0b10_11_00_01>(m));
        let mut hits = NodeHits {
            mask: _mm_cvtsi128_si32(m) as u32,
            t_enter: [0.0; 8],
        };
        _mm256_storeu_ps(hits.t_enter.as_mut_ptr(), t_enter);
        hits
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use obvhs::cwbvh::builder::build_cwbvh_from_tris;
    use obvhs::triangle::Triangle;
    use obvhs::BvhBuildParams;

    /// The hit mask equals the one from obvhs's own node test on every node of a random BVH, for
    /// rays in all octants; the entry distances are the slab test's, computed here in f64 from
    /// the dequantised boxes; and the one-child-at-a-time test answers bit for bit the same.
    #[test]
    fn agrees_with_obvhs_node_test_and_the_slab_test() {
        let mut rnd = crate::accel::uniform_floats(0x2545_f491_4f6c_dd1d);
        let mut tris = Vec::new();
        for _ in 0..500 {
            let c = Vec3A::new(rnd(), rnd(), rnd()) - 0.5;
            let v = |r: &mut dyn FnMut() -> f32| c + 0.05 * Vec3A::new(r(), r(), r());
            tris.push(Triangle {
                v0: v(&mut rnd),
                v1: v(&mut rnd),
                v2: v(&mut rnd),
            });
        }
        let bvh = build_cwbvh_from_tris(
            &tris,
            BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        let mut compared = 0;
        let mut nonzero = 0;
        for _ in 0..2000 {
            let origin = Vec3A::new(rnd(), rnd(), rnd()) * 2.0 - 1.0;
            let dir = (Vec3A::new(rnd(), rnd(), rnd()) * 2.0 - 1.0).normalize();
            // obvhs clamps box entry at 1e-4; use the same t_min to compare like with like.
            let ray = NodeRay::new(origin, dir, 1e-4, 10.0);
            let reference = obvhs::ray::Ray::new(origin, dir, 0.0, 10.0);
            for node in &bvh.nodes {
                let hits = ray.intersect(node);
                assert_eq!(
                    hits.mask,
                    node.intersect_ray(&reference, 0),
                    "node {node:?} ray {origin} {dir}"
                );
                let scalar = ray.intersect_scalar(node);
                assert_eq!(hits.mask, scalar.mask);
                let extent = node.compute_extent();
                let inner = hits.mask >> 24;
                for slot in 0..8 {
                    let is_inner = node.imask & (1 << slot) != 0;
                    if is_inner && inner & (1 << slot) == 0 {
                        continue;
                    }
                    if !is_inner && hits.mask & 0x00ff_ffff == 0 {
                        continue;
                    }
                    assert_eq!(hits.t_enter[slot].to_bits(), scalar.t_enter[slot].to_bits());
                    if !is_inner {
                        continue;
                    }
                    // Slab test in f64 on the dequantised box.
                    let bounds = |q: [u8; 8], axis: usize| {
                        f64::from(node.p[axis]) + f64::from(q[slot]) * f64::from(extent[axis])
                    };
                    let mut t_enter = 1e-4f64;
                    // The f32 test's rounding is relative to the planes' distances, not to t.
                    let mut magnitude = 1.0f64;
                    for (axis, (lo, hi)) in [
                        (node.child_min_x, node.child_max_x),
                        (node.child_min_y, node.child_max_y),
                        (node.child_min_z, node.child_max_z),
                    ]
                    .into_iter()
                    .enumerate()
                    {
                        let inv = f64::from(ray.inv_direction[axis]);
                        let (a, b) = (
                            (bounds(lo, axis) - f64::from(origin[axis])) * inv,
                            (bounds(hi, axis) - f64::from(origin[axis])) * inv,
                        );
                        t_enter = t_enter.max(a.min(b));
                        magnitude = magnitude.max(a.abs()).max(b.abs());
                    }
                    let got = f64::from(hits.t_enter[slot]);
                    assert!(
                        (got - t_enter).abs() <= 1e-6 * magnitude,
                        "slot {slot}: t_enter {got} against {t_enter}"
                    );
                }
                compared += 1;
                nonzero += usize::from(hits.mask != 0);
            }
        }
        assert!(
            nonzero > 1000,
            "only {nonzero} of {compared} masks non-zero"
        );
    }
}
