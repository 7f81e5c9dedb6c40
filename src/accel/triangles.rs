//! Triangles in structure-of-arrays form and the watertight ray–triangle test of Woop, Benthin &
//! Wald (2013), "Watertight Ray/Triangle Intersection", JCGT 2(1), for one triangle or for eight
//! consecutive ones at once (AVX2).
//!
//! The ray is prepared once (`ShearedRay`): its axes are permuted so that the largest direction
//! component is z, and a shear maps the direction onto +z. Each triangle is then translated to the
//! ray origin and sheared; the three 2D edge functions U, V, W of the sheared vertices decide the
//! hit, and when one is exactly zero in f32 all three are recomputed in f64 so that neighbouring
//! triangles agree on who owns a shared edge or vertex. A ray aimed at a shared edge or vertex
//! therefore hits at least one of the triangles around it.
//!
//! Coordinates are kept per vertex and axis in separate arrays (`coords[vertex][axis][i]`), in
//! BVH leaf order, so the up-to-24 primitives of a CWBVH node are eight-wide unaligned loads; the
//! arrays are padded so such a load never runs past the end.

use glam::Vec3A;

/// Padding after the last triangle: a node's primitives span at most 24 slots, read 8 at a time.
const PAD: usize = 32;

/// A ray prepared for the watertight test.
#[derive(Clone, Copy, Debug)]
pub struct ShearedRay {
    origin: [f32; 3],
    /// Axis permutation: kz is the largest direction component, (kx, ky) keep the handedness.
    k: [usize; 3],
    /// Shear constants: Sx = dx/dz, Sy = dy/dz, Sz = 1/dz (permuted components).
    s: [f32; 3],
}

impl ShearedRay {
    /// Prepares a ray with origin `origin` and direction `d` (any length).
    ///
    /// Without a branch on the direction (random directions mispredict them): the shear
    /// constants of all three choices of kz come from three vector divisions, each lane the
    /// same IEEE quotient as the scalar `d[kx] / d[kz]`, and the choice is an index.
    #[inline]
    #[must_use]
    pub fn new(origin: Vec3A, d: Vec3A) -> Self {
        let a = d.abs();
        let x_largest = a.x >= a.y && a.x >= a.z;
        let y_largest = !x_largest && a.y >= a.z;
        let kz = usize::from(y_largest) + 2 * usize::from(!x_largest && !y_largest);
        // For kz = 0, 1, 2 the next two axes in cyclic order are (1, 2), (2, 0), (0, 1): the
        // quotients d[kz + 1] / d[kz] and d[kz + 2] / d[kz] are lane kz of these.
        let next = Vec3A::new(d.y, d.z, d.x) / d;
        let after_next = Vec3A::new(d.z, d.x, d.y) / d;
        let inv = Vec3A::ONE / d;
        let (k1, k2) = ((kz + 1) % 3, (kz + 2) % 3);
        let (s1, s2) = (next[kz], after_next[kz]);
        // A negative d[kz] mirrors the sheared frame; swapping x and y keeps it right-handed.
        let mirrored = d[kz] < 0.0;
        let (kx, ky) = if mirrored { (k2, k1) } else { (k1, k2) };
        let (sx, sy) = if mirrored { (s2, s1) } else { (s1, s2) };
        Self {
            origin: origin.to_array(),
            k: [kx, ky, kz],
            s: [sx, sy, inv[kz]],
        }
    }

    /// The ray as the textbook construction gives it (branches, scalar divisions), which
    /// [`Self::new`] must equal bit for bit.
    #[cfg(test)]
    fn reference(origin: Vec3A, d: Vec3A) -> Self {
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
        Self {
            origin: origin.to_array(),
            k: [kx, ky, kz],
            s: [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]],
        }
    }
}

/// A hit of the triangle test: distance along the ray (in units of the direction's length) and
/// barycentrics (b1, b2) of vertices 1 and 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter.
    pub t: f32,
    /// Barycentric coordinate of vertex 1.
    pub b1: f32,
    /// Barycentric coordinate of vertex 2.
    pub b2: f32,
}

/// Triangle vertices, structure of arrays.
#[derive(Clone, Debug, Default)]
pub struct TriangleSoa {
    /// `coords[vertex][axis][triangle]`, padded with `PAD` degenerate triangles.
    coords: [[Vec<f32>; 3]; 3],
    len: usize,
}

impl TriangleSoa {
    /// Stores `triangles` (three vertices each) in the given order.
    #[must_use]
    pub fn new(triangles: impl ExactSizeIterator<Item = [Vec3A; 3]>) -> Self {
        let len = triangles.len();
        let mut coords: [[Vec<f32>; 3]; 3] =
            std::array::from_fn(|_| std::array::from_fn(|_| Vec::with_capacity(len + PAD)));
        for tri in triangles {
            for (vertex, p) in tri.iter().enumerate() {
                for axis in 0..3 {
                    coords[vertex][axis].push(p[axis]);
                }
            }
        }
        // Degenerate padding (all vertices at the origin) never reports a hit: det = 0.
        for per_vertex in &mut coords {
            for per_axis in per_vertex.iter_mut() {
                per_axis.resize(len + PAD, 0.0);
            }
        }
        Self { coords, len }
    }

    /// Starts loading the cache lines of the eight triangles from slot `first` (one line in each
    /// of the nine coordinate arrays), so that their misses overlap with other work.
    #[inline(always)]
    pub fn prefetch(&self, first: usize) {
        // Nested loops over the fixed arrays unroll; `iter().flatten()` compiled to a loop with
        // a branch per array (6.6 % of the spheres' `closest_hits`).
        for per_vertex in &self.coords {
            for per_axis in per_vertex {
                crate::prefetch::prefetch(per_axis, first, 0);
            }
        }
    }

    /// True when there are no triangles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Watertight test of triangle `i`: the hit with t in (t_min, t_max), if any.
    #[inline]
    #[must_use]
    pub fn intersect(
        &self,
        i: usize,
        ray: &ShearedRay,
        t_min: f32,
        t_max: f32,
    ) -> Option<TriangleHit> {
        let [kx, ky, kz] = ray.k;
        let [sx, sy, sz] = ray.s;
        let c = &self.coords;
        let sheared = |vertex: usize| {
            let x = c[vertex][kx][i] - ray.origin[kx];
            let y = c[vertex][ky][i] - ray.origin[ky];
            let z = c[vertex][kz][i] - ray.origin[kz];
            // Fused, exactly as the eight-wide test: both must agree bit for bit on shared edges.
            ((-sx).mul_add(z, x), (-sy).mul_add(z, y), sz * z)
        };
        let (ax, ay, az) = sheared(0);
        let (bx, by, bz) = sheared(1);
        let (cx, cy, cz) = sheared(2);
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
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let t = u.mul_add(az, v.mul_add(bz, w * cz)) / det;
        let inv_det = 1.0 / det;
        (t > t_min && t < t_max).then_some(TriangleHit {
            t,
            b1: v * inv_det,
            b2: w * inv_det,
        })
    }

    /// The closest hit among triangles `first + j` for the set bits j of `mask` (0..8), with t in
    /// (t_min, t_max): (j, hit).
    #[inline]
    #[must_use]
    pub fn intersect8(
        &self,
        first: usize,
        mask: u32,
        ray: &ShearedRay,
        t_min: f32,
        t_max: f32,
    ) -> Option<(u32, TriangleHit)> {
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        {
            // SAFETY: AVX2 is enabled at compile time; `first + 8 <= len + PAD` as node
            // primitives start below `len`.
            debug_assert!(first + 8 <= self.len + PAD);
            unsafe { self.intersect8_avx2(first, mask, ray, t_min, t_max) }
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
        {
            self.closest_one_by_one(first, mask, ray, t_min, None, t_max)
        }
    }

    /// The scalar test on the slots `first + j` for the set bits j of `bits`, keeping the
    /// closest of them and `best` (whose distance is `t_max`).
    #[inline]
    fn closest_one_by_one(
        &self,
        first: usize,
        mut bits: u32,
        ray: &ShearedRay,
        t_min: f32,
        mut best: Option<(u32, TriangleHit)>,
        mut t_max: f32,
    ) -> Option<(u32, TriangleHit)> {
        while bits != 0 {
            let j = bits.trailing_zeros();
            bits &= bits - 1;
            if let Some(hit) = self.intersect(first + j as usize, ray, t_min, t_max) {
                t_max = hit.t;
                best = Some((j, hit));
            }
        }
        best
    }

    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    #[inline(always)]
    unsafe fn intersect8_avx2(
        &self,
        first: usize,
        mask: u32,
        ray: &ShearedRay,
        t_min: f32,
        t_max: f32,
    ) -> Option<(u32, TriangleHit)> {
        use std::arch::x86_64::*;
        let [kx, ky, kz] = ray.k;
        let c = &self.coords;
        let load = |vertex: usize, axis: usize| {
            _mm256_sub_ps(
                _mm256_loadu_ps(c[vertex][axis].as_ptr().add(first)),
                _mm256_set1_ps(ray.origin[axis]),
            )
        };
        let (sx, sy, sz) = (
            _mm256_set1_ps(ray.s[0]),
            _mm256_set1_ps(ray.s[1]),
            _mm256_set1_ps(ray.s[2]),
        );
        // x − Sx·z, y − Sy·z, Sz·z, as in the scalar test.
        let sheared = |vertex: usize| {
            let z = load(vertex, kz);
            (
                _mm256_fnmadd_ps(sx, z, load(vertex, kx)),
                _mm256_fnmadd_ps(sy, z, load(vertex, ky)),
                _mm256_mul_ps(sz, z),
            )
        };
        let (ax, ay, az) = sheared(0);
        let (bx, by, bz) = sheared(1);
        let (cx, cy, cz) = sheared(2);
        let cross = |p, q, r, s| _mm256_sub_ps(_mm256_mul_ps(p, q), _mm256_mul_ps(r, s));
        let u = cross(cx, by, cy, bx);
        let v = cross(ax, cy, ay, cx);
        let w = cross(bx, ay, by, ax);
        let zero = _mm256_setzero_ps();
        let lanes = mask & 0xff;
        let on_edge = (_mm256_movemask_ps(_mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(u, zero),
                _mm256_cmp_ps::<_CMP_EQ_OQ>(v, zero),
            ),
            _mm256_cmp_ps::<_CMP_EQ_OQ>(w, zero),
        )) as u32)
            & lanes;
        let any_negative = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_LT_OQ>(u, zero),
                _mm256_cmp_ps::<_CMP_LT_OQ>(v, zero),
            ),
            _mm256_cmp_ps::<_CMP_LT_OQ>(w, zero),
        );
        let any_positive = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_GT_OQ>(u, zero),
                _mm256_cmp_ps::<_CMP_GT_OQ>(v, zero),
            ),
            _mm256_cmp_ps::<_CMP_GT_OQ>(w, zero),
        );
        let det = _mm256_add_ps(_mm256_add_ps(u, v), w);
        let t_scaled = _mm256_fmadd_ps(u, az, _mm256_fmadd_ps(v, bz, _mm256_mul_ps(w, cz)));
        let t = _mm256_div_ps(t_scaled, det);
        let inside = _mm256_andnot_ps(
            _mm256_and_ps(any_negative, any_positive),
            _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_NEQ_OQ>(det, zero),
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GT_OQ>(t, _mm256_set1_ps(t_min)),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(t, _mm256_set1_ps(t_max)),
                ),
            ),
        );
        let hits = (_mm256_movemask_ps(inside) as u32) & lanes & !on_edge;
        let mut best: Option<(u32, TriangleHit)> = None;
        let mut best_t = t_max;
        if hits != 0 {
            let mut ts = [0.0f32; 8];
            _mm256_storeu_ps(ts.as_mut_ptr(), t);
            let mut bits = hits;
            let mut j_best = 0;
            while bits != 0 {
                let j = bits.trailing_zeros();
                bits &= bits - 1;
                if ts[j as usize] < best_t {
                    best_t = ts[j as usize];
                    j_best = j;
                }
            }
            let (mut us, mut vs, mut ws) = ([0.0f32; 8], [0.0f32; 8], [0.0f32; 8]);
            _mm256_storeu_ps(us.as_mut_ptr(), u);
            _mm256_storeu_ps(vs.as_mut_ptr(), v);
            _mm256_storeu_ps(ws.as_mut_ptr(), w);
            let j = j_best as usize;
            let inv_det = 1.0 / (us[j] + vs[j] + ws[j]);
            best = Some((
                j_best,
                TriangleHit {
                    t: best_t,
                    b1: vs[j] * inv_det,
                    b2: ws[j] * inv_det,
                },
            ));
        }
        // Lanes with an edge function exactly 0 take the scalar path (f64 edge functions).
        self.closest_one_by_one(first, on_edge, ray, t_min, best, best_t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch-free construction equals the textbook one bit for bit: random directions,
    /// the axes, ±0 components and ties between the largest components.
    #[test]
    fn sheared_ray_equals_the_reference_construction() {
        let mut rnd = crate::accel::uniform_floats(0x5851_f42d_4c95_7f2d);
        let mut directions: Vec<Vec3A> = (0..20_000)
            .map(|_| Vec3A::new(rnd(), rnd(), rnd()) * 2.0 - 1.0)
            .collect();
        for x in [-1.0f32, -0.0, 0.0, 0.5, 1.0] {
            for y in [-1.0f32, -0.0, 0.0, 0.5, 1.0] {
                for z in [-1.0f32, -0.0, 0.0, 1.0] {
                    directions.push(Vec3A::new(x, y, z));
                }
            }
        }
        for d in directions
            .into_iter()
            .filter(|d| d.abs().max_element() > 0.0)
        {
            let (a, b) = (
                ShearedRay::new(Vec3A::ONE, d),
                ShearedRay::reference(Vec3A::ONE, d),
            );
            assert_eq!(a.k, b.k, "{d}");
            assert_eq!(a.s.map(f32::to_bits), b.s.map(f32::to_bits), "{d}");
        }
    }

    /// Eight-wide and one-at-a-time tests find the same closest hit, bit for bit, on random
    /// triangle soups, including masked-out lanes, lanes beyond the end and near-edge rays.
    #[test]
    fn eight_wide_agrees_with_scalar() {
        let mut r = crate::accel::uniform_floats(0x9e37_79b9_7f4a_7c15);
        let n = 61;
        let tris: Vec<[Vec3A; 3]> = (0..n)
            .map(|_| {
                let c = Vec3A::new(r(), r(), r()) - 0.5;
                [0, 1, 2].map(|_| c + 0.3 * (Vec3A::new(r(), r(), r()) - 0.5))
            })
            .collect();
        let soa = TriangleSoa::new(tris.iter().copied());
        let mut hits = 0;
        for _ in 0..5000 {
            let o = (Vec3A::new(r(), r(), r()) - 0.5) * 3.0;
            let first = (r() * n as f32) as usize;
            let mask = (r() * 256.0) as u32;
            // Aim near a point of one of the eight triangles (barycentrics slightly outside
            // [0, 1] too, so that misses and edges occur).
            let aim = tris[(first + (r() * 8.0) as usize).min(n - 1)];
            let (b1, b2) = (r() * 1.2 - 0.1, r() * 1.2 - 0.1);
            let target = (1.0 - b1 - b2) * aim[0] + b1 * aim[1] + b2 * aim[2];
            let d = (target - o).normalize();
            let ray = ShearedRay::new(o, d);
            let got = soa.intersect8(first, mask, &ray, 0.0, 10.0);
            let mut want: Option<(u32, TriangleHit)> = None;
            for j in 0..8u32 {
                if mask & (1 << j) != 0 {
                    let t_max = want.map_or(10.0, |(_, h)| h.t);
                    if let Some(h) = soa.intersect(first + j as usize, &ray, 0.0, t_max) {
                        want = Some((j, h));
                    }
                }
            }
            match (got, want) {
                (None, None) => {}
                (Some((j, a)), Some((k, b))) => {
                    hits += 1;
                    // The same arithmetic in both: equal bit for bit.
                    assert_eq!(a.t, b.t, "lane {j} vs {k}");
                    if j == k {
                        assert_eq!(a, b);
                    }
                }
                _ => panic!("{got:?} vs {want:?}"),
            }
        }
        assert!(hits > 500, "only {hits} hits");
    }

    /// The hit point reconstructed from t and from the barycentrics agree (independent check of
    /// the shear and of the barycentric scaling).
    #[test]
    fn hit_point_from_t_and_barycentrics_agree() {
        let mut r = crate::accel::uniform_floats(7);
        let tri = [
            Vec3A::new(-1.0, -0.5, 0.2),
            Vec3A::new(1.0, -0.7, -0.1),
            Vec3A::new(0.1, 1.0, 0.3),
        ];
        let soa = TriangleSoa::new([tri].into_iter());
        let mut n = 0;
        for _ in 0..1000 {
            let o = Vec3A::new(r() - 0.5, r() - 0.5, 2.0 + r());
            let target = Vec3A::new(r() - 0.5, r() - 0.5, 0.1);
            let d = target - o; // not unit length
            if let Some(h) = soa.intersect(0, &ShearedRay::new(o, d), 0.0, f32::INFINITY) {
                let p = o + d * h.t;
                let q = (1.0 - h.b1 - h.b2) * tri[0] + h.b1 * tri[1] + h.b2 * tri[2];
                assert!((p - q).length() < 1e-5, "{p} {q}");
                n += 1;
            }
        }
        assert!(n > 300);
    }
}
