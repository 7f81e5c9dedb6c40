//! Uniform sampling of the solid angle a triangle subtends (Arvo 1995, "Stratified Sampling of
//! Spherical Triangles", SIGGRAPH, §2–3; in the form of pbrt-v4, Pharr, Jakob & Humphreys 2023,
//! §6.5.4 `SampleSphericalTriangle`).
//!
//! Sampling an area light uniformly by area gives a solid-angle density d²/(A |cos θ_l|), which
//! varies over the light as the distance and the light's foreshortening vary; near a light (the
//! ceiling beside a Cornell box lamp, a wall lit at grazing incidence) that variation is large and
//! so is the estimator's variance. Sampling the spherical triangle uniformly makes the density the
//! constant 1/Ω, so only the BSDF, the receiver's cosine and visibility are left to vary.
//!
//! The solid angle Ω is Van Oosterom & Strackee's formula (1983, "The Solid Angle of a Plane
//! Triangle", IEEE Trans. Biomed. Eng. 30(2)): tan(Ω/2) = a·(b×c) / (1 + a·b + b·c + c·a) for the
//! unit directions a, b, c to the vertices. As pbrt-v4 does, triangles subtending less than
//! [`MIN_SOLID_ANGLE_SR`] (where the f32 spherical arithmetic loses precision, and area sampling is
//! as good) or more than [`MAX_SOLID_ANGLE_SR`] (nearly a hemisphere, where the construction is
//! ill-conditioned) are sampled by area instead; [`use_solid_angle`] decides, and the sampling pdf
//! and the pdf for MIS must both follow its decision.
//!
//! The receiver's cosine is then the largest factor left. As pbrt-v4 does (§12.3.2,
//! `Triangle::Sample` with a reference point), [`SphericalTriangle::sample_cosine_weighted`]
//! first warps u by a bilinear density whose corner values are |n·ω| towards the vertices that
//! those corners of the sample domain map to, so that directions at which the receiver's cosine
//! is large get more samples; the density of a given direction
//! ([`SphericalTriangle::pdf_cosine_weighted`]) needs the inverse of Arvo's map, which is pbrt-v4's
//! `InvertSphericalTriangleSample`.

use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// Below this solid angle (sr) a triangle is sampled by area (pbrt-v4's `MinSphericalSampleArea`).
pub const MIN_SOLID_ANGLE_SR: f32 = 3e-4;
/// Above this solid angle (sr) a triangle is sampled by area (pbrt-v4's `MaxSphericalSampleArea`).
pub const MAX_SOLID_ANGLE_SR: f32 = 6.22;

/// True when a triangle subtending `solid_angle_sr` is sampled by solid angle.
#[inline]
#[must_use]
pub fn use_solid_angle(solid_angle_sr: f32) -> bool {
    (MIN_SOLID_ANGLE_SR..=MAX_SOLID_ANGLE_SR).contains(&solid_angle_sr)
}

/// A triangle seen from a point: the unit directions to its vertices and the solid angle they
/// span, computed once for both the sampling decision and the sample.
#[derive(Clone, Copy, Debug)]
pub struct SphericalTriangle {
    /// The point the triangle is seen from.
    p: Vec3,
    /// The triangle's vertices.
    v: [Vec3; 3],
    /// Unit directions from `p` to the vertices.
    a: Vec3,
    b: Vec3,
    c: Vec3,
    /// Solid angle (sr) the triangle subtends at `p` (0 when degenerate or when `p` lies in its
    /// plane outside it).
    pub solid_angle_sr: f32,
}

/// `v` made orthogonal to the unit vector `w`, normalised.
#[inline]
fn orthogonal_unit(v: Vec3, w: Vec3) -> Vec3 {
    (v - v.dot(w) * w).normalize_or_zero()
}

impl SphericalTriangle {
    /// The triangle `v` seen from `p`.
    #[inline]
    #[must_use]
    pub fn new(p: Vec3, v: [Vec3; 3]) -> Self {
        let [a, b, c] = v.map(|q| (q - p).normalize_or_zero());
        let numerator = a.dot(b.cross(c));
        let denominator = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
        Self {
            p,
            v,
            a,
            b,
            c,
            solid_angle_sr: (2.0 * numerator.atan2(denominator)).abs(),
        }
    }

    /// A point of the triangle whose direction from `p` is uniformly distributed over the
    /// spherical triangle, from u ∈ [0, 1)²: its barycentrics (b1, b2) of vertices 1 and 2. The
    /// density is 1 / `solid_angle_sr` per steradian. `None` when the triangle is degenerate as
    /// seen from `p`.
    ///
    /// Arvo's construction needs the spherical triangle's area (Ω) and its angle α at the first
    /// vertex; α's cosine and sine come from the unit normals of the great circles through it
    /// (the cosine by a dot product, the sine as the length of their cross product), so that the
    /// only trigonometry left is one `sin_cos` (and Ω's `atan2` in [`Self::new`]).
    #[must_use]
    pub fn sample(&self, u: Vec2) -> Option<(f32, f32)> {
        let (a, b, c, p, v) = (self.a, self.b, self.c, self.p, self.v);
        let solid_angle_sr = self.solid_angle_sr;
        let (n_ab, n_ca) = (a.cross(b), c.cross(a));
        if n_ab.length_squared() == 0.0 || n_ca.length_squared() == 0.0 {
            return None;
        }
        let (n_ab, n_ca) = (n_ab.normalize(), -n_ca.normalize());
        // The interior angle at a, between the great circles a–b and a–c.
        let cos_alpha = n_ab.dot(n_ca).clamp(-1.0, 1.0);
        let sin_alpha = n_ab.cross(n_ca).length().min(1.0);
        if sin_alpha == 0.0 {
            return None;
        }
        // The sub-triangle a b c′ with c′ on the arc a–c has area u.x · Ω (Arvo's A′), plus π.
        let (sin_ap, cos_ap) = (PI + u.x * solid_angle_sr).sin_cos();
        let sin_phi = sin_ap * cos_alpha - cos_ap * sin_alpha;
        let cos_phi = cos_ap * cos_alpha + sin_ap * sin_alpha;
        let k1 = cos_phi + cos_alpha;
        let k2 = sin_phi - sin_alpha * a.dot(b);
        let cos_bp = ((k2 + (k2 * cos_phi - k1 * sin_phi) * cos_alpha)
            / ((k2 * sin_phi + k1 * cos_phi) * sin_alpha))
            .clamp(-1.0, 1.0);
        let sin_bp = (1.0 - cos_bp * cos_bp).max(0.0).sqrt();
        let c_prime = cos_bp * a + sin_bp * orthogonal_unit(c, a);
        // Uniform in solid angle along the arc from b towards c′ (Arvo's z).
        let cos_theta = 1.0 - u.y * (1.0 - c_prime.dot(b));
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let w = cos_theta * b + sin_theta * orthogonal_unit(c_prime, b);
        if !w.is_finite() {
            return None;
        }
        // Where p + t·w meets the triangle's plane (Möller–Trumbore), clamped onto the triangle.
        let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
        let s1 = w.cross(e2);
        let divisor = s1.dot(e1);
        if divisor == 0.0 {
            return Some((1.0 / 3.0, 1.0 / 3.0));
        }
        let s = p - v[0];
        let mut b1 = (s.dot(s1) / divisor).clamp(0.0, 1.0);
        let mut b2 = (w.dot(s.cross(e1)) / divisor).clamp(0.0, 1.0);
        let sum = b1 + b2;
        if sum > 1.0 {
            b1 /= sum;
            b2 /= sum;
        }
        Some((b1, b2))
    }
}

/// Angle (rad) between unit vectors, accurate near 0 and π (pbrt-v4 `AngleBetween`).
#[inline]
fn angle_between(v1: Vec3, v2: Vec3) -> f32 {
    if v1.dot(v2) < 0.0 {
        PI - 2.0 * ((v1 + v2).length() / 2.0).min(1.0).asin()
    } else {
        2.0 * ((v2 - v1).length() / 2.0).min(1.0).asin()
    }
}

/// x ∈ [0, 1] with density ∝ (1 − x) a + x b, from u ∈ [0, 1) (pbrt-v4 `SampleLinear`).
#[inline]
fn sample_linear(u: f32, a: f32, b: f32) -> f32 {
    if u == 0.0 && a == 0.0 {
        return 0.0;
    }
    let x = u * (a + b) / (a + ((1.0 - u) * a * a + u * b * b).sqrt());
    x.min(1.0 - f32::EPSILON / 2.0)
}

/// A point of [0, 1]² with density ∝ the bilinear interpolation of the corner values `w` at
/// (0, 0), (1, 0), (0, 1), (1, 1) (pbrt-v4 `SampleBilinear`): y from its marginal, then x.
#[inline]
fn sample_bilinear(u: Vec2, w: [f32; 4]) -> Vec2 {
    let y = sample_linear(u.y, w[0] + w[1], w[2] + w[3]);
    let x = sample_linear(u.x, w[0] + (w[2] - w[0]) * y, w[1] + (w[3] - w[1]) * y);
    Vec2::new(x, y)
}

/// The density of [`sample_bilinear`] at `p` (pbrt-v4 `BilinearPDF`).
#[inline]
fn bilinear_pdf(p: Vec2, w: [f32; 4]) -> f32 {
    if !(0.0..=1.0).contains(&p.x) || !(0.0..=1.0).contains(&p.y) {
        return 0.0;
    }
    let sum = w[0] + w[1] + w[2] + w[3];
    if sum == 0.0 {
        return 1.0;
    }
    let (x, y) = (p.x, p.y);
    4.0 * ((1.0 - x) * (1.0 - y) * w[0]
        + x * (1.0 - y) * w[1]
        + (1.0 - x) * y * w[2]
        + x * y * w[3])
        / sum
}

impl SphericalTriangle {
    /// The bilinear warp's corner values for a receiver with normal `n`: |n·ω| (at least 0.01,
    /// so that no direction gets a zero density) towards the vertex each corner of the sample
    /// domain maps to — u.y = 0 is vertex b whatever u.x; (0, 1) is a and (1, 1) is c.
    #[inline]
    fn cosine_corner_weights(&self, n: Vec3) -> [f32; 4] {
        let w = |d: Vec3| n.dot(d).abs().max(0.01);
        let wb = w(self.b);
        [wb, wb, w(self.a), w(self.c)]
    }

    /// Like [`Self::sample`], but with a density closer to the receiver's cosine |n·ω| (the
    /// bilinear warp of pbrt-v4): barycentrics (b1, b2) and the solid-angle density (sr⁻¹) of
    /// the direction. `n` is the receiver's normal; either hemisphere counts.
    #[must_use]
    pub fn sample_cosine_weighted(&self, u: Vec2, n: Vec3) -> Option<(f32, f32, f32)> {
        let weights = self.cosine_corner_weights(n);
        let warped = sample_bilinear(u, weights);
        let (b1, b2) = self.sample(warped)?;
        Some((b1, b2, bilinear_pdf(warped, weights) / self.solid_angle_sr))
    }

    /// The solid-angle density (sr⁻¹) with which [`Self::sample_cosine_weighted`] returns the
    /// unit direction `w` (which must point into the triangle) for a receiver with normal `n`.
    #[must_use]
    pub fn pdf_cosine_weighted(&self, w: Vec3, n: Vec3) -> f32 {
        bilinear_pdf(self.invert(w), self.cosine_corner_weights(n)) / self.solid_angle_sr
    }

    /// The u ∈ [0, 1]² that [`Self::sample`] maps to the unit direction `w` (pbrt-v4
    /// `InvertSphericalTriangleSample`): u.x from the area of the sub-triangle a b c′ whose arc
    /// a–c′ the great circle through b and `w` ends on, u.y from the position of `w` on that arc.
    #[must_use]
    pub fn invert(&self, w: Vec3) -> Vec2 {
        let (a, b, c) = (self.a, self.b, self.c);
        let (n_ab, n_bc, n_ca) = (a.cross(b), b.cross(c), c.cross(a));
        if n_ab.length_squared() == 0.0
            || n_bc.length_squared() == 0.0
            || n_ca.length_squared() == 0.0
        {
            return Vec2::splat(0.5);
        }
        let (n_ab, n_bc, n_ca) = (n_ab.normalize(), n_bc.normalize(), n_ca.normalize());
        let alpha = angle_between(n_ab, -n_ca);
        let beta = angle_between(n_bc, -n_ab);
        let gamma = angle_between(n_ca, -n_bc);
        let mut c_prime = b.cross(w).cross(c.cross(a)).normalize_or_zero();
        if c_prime.dot(a + c) < 0.0 {
            c_prime = -c_prime;
        }
        let u0 = if a.dot(c_prime) > 0.999_998_5 {
            // c′ within 0.1° of a: the sub-triangle is empty.
            0.0
        } else {
            let (n_cpb, n_acp) = (c_prime.cross(b), a.cross(c_prime));
            if n_cpb.length_squared() == 0.0 || n_acp.length_squared() == 0.0 {
                return Vec2::splat(0.5);
            }
            let (n_cpb, n_acp) = (n_cpb.normalize(), n_acp.normalize());
            let sub_area = alpha + angle_between(n_ab, n_cpb) + angle_between(n_acp, -n_cpb) - PI;
            sub_area / (alpha + beta + gamma - PI)
        };
        let u1 = (1.0 - w.dot(b)) / (1.0 - c_prime.dot(b));
        Vec2::new(u0.clamp(0.0, 1.0), u1.clamp(0.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid_angle_sr(p: Vec3, v: [Vec3; 3]) -> f32 {
        SphericalTriangle::new(p, v).solid_angle_sr
    }

    /// Ω of the octant triangle seen from its corner is π/2 (an eighth of the sphere); a small
    /// far triangle subtends A cos θ / d²; from its plane (outside it), 0.
    #[test]
    fn solid_angle_of_known_triangles() {
        let octant = [Vec3::X, Vec3::Y, Vec3::Z];
        assert!((solid_angle_sr(Vec3::ZERO, octant) - PI / 2.0).abs() < 1e-6);
        // Orientation does not matter.
        let reversed = [Vec3::Z, Vec3::Y, Vec3::X];
        assert!((solid_angle_sr(Vec3::ZERO, reversed) - PI / 2.0).abs() < 1e-6);
        let d = 100.0f32;
        let tri = [
            Vec3::new(0.0, 0.0, d),
            Vec3::new(1.0, 0.0, d),
            Vec3::new(0.0, 1.0, d),
        ];
        let omega = solid_angle_sr(Vec3::ZERO, tri);
        assert!((omega / (0.5 / (d * d)) - 1.0).abs() < 2e-2, "{omega}");
        assert!(solid_angle_sr(Vec3::new(2.0, 2.0, d), tri).abs() < 1e-6);
    }

    /// Directions sampled uniformly over the spherical triangle: every sample lands on the
    /// triangle, and the estimator Ω · mean f(ω) of ∫ f dω agrees with a fine quadrature of
    /// ∫ f(ω(q)) cos θ_q / r² dA over the triangle's area, for several f, triangles and viewpoints.
    #[test]
    fn samples_are_uniform_in_solid_angle() {
        let triangles = [
            [
                Vec3::new(-0.5, -0.4, 1.0),
                Vec3::new(0.7, -0.2, 1.2),
                Vec3::new(0.1, 0.6, 0.9),
            ],
            // Large and close: Ω ≈ 1.7 sr.
            [
                Vec3::new(-1.0, -1.0, 0.3),
                Vec3::new(1.5, -0.8, 0.4),
                Vec3::new(-0.2, 1.3, 0.2),
            ],
            // Seen at grazing incidence.
            [
                Vec3::new(0.2, -0.3, 0.05),
                Vec3::new(2.0, 0.1, 0.3),
                Vec3::new(0.4, 0.5, 0.08),
            ],
        ];
        let tests: [&dyn Fn(Vec3) -> f64; 3] = [&|_| 1.0, &|w| f64::from(w.x * w.x + 0.1), &|w| {
            f64::from((3.0 * w.y).exp())
        }];
        for tri in triangles {
            let p = Vec3::ZERO;
            let seen = SphericalTriangle::new(p, tri);
            let omega = seen.solid_angle_sr;
            assert!(use_solid_angle(omega), "{omega}");
            let n = 512;
            let mut sums = [0.0f64; 3];
            for i in 0..n {
                for j in 0..n {
                    let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                    let (b1, b2) = seen.sample(u).expect("sample");
                    assert!(b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0 + 1e-6);
                    let q = (1.0 - b1 - b2) * tri[0] + b1 * tri[1] + b2 * tri[2];
                    let w = (q - p).normalize();
                    for (s, f) in sums.iter_mut().zip(tests) {
                        *s += f(w);
                    }
                }
            }
            // Reference: midpoint rule over a fine barycentric grid (sub-triangles).
            let normal = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
            let area = 0.5 * f64::from(normal.length());
            let normal = normal.normalize();
            let m = 600;
            let mut reference = [0.0f64; 3];
            for i in 0..m {
                for j in 0..m - i {
                    // Upward and downward sub-triangles, by their centroids.
                    let mut centroids = vec![(i as f32 + 1.0 / 3.0, j as f32 + 1.0 / 3.0)];
                    if i + j + 1 < m {
                        centroids.push((i as f32 + 2.0 / 3.0, j as f32 + 2.0 / 3.0));
                    }
                    for (x, y) in centroids {
                        let (b1, b2) = (x / m as f32, y / m as f32);
                        let q = (1.0 - b1 - b2) * tri[0] + b1 * tri[1] + b2 * tri[2];
                        let d = q - p;
                        let r2 = f64::from(d.length_squared());
                        let w = d.normalize();
                        let jacobian = f64::from(normal.dot(w).abs()) / r2;
                        let da = area / (m * m) as f64;
                        for (s, f) in reference.iter_mut().zip(tests) {
                            *s += f(w) * jacobian * da;
                        }
                    }
                }
            }
            assert!(
                (reference[0] / f64::from(omega) - 1.0).abs() < 1e-3,
                "Ω {omega} vs quadrature {}",
                reference[0]
            );
            for k in 0..3 {
                let estimate = f64::from(omega) * sums[k] / (n * n) as f64;
                assert!(
                    (estimate / reference[k] - 1.0).abs() < 2e-3,
                    "f{k}: {estimate} vs {}",
                    reference[k]
                );
            }
        }
    }

    /// The bilinear warp: its density integrates to 1, and a histogram of its samples follows it.
    #[test]
    fn bilinear_warp_samples_its_density() {
        for w in [
            [1.0, 1.0, 1.0, 1.0],
            [0.01, 0.9, 0.4, 0.02],
            [0.7, 0.1, 0.05, 1.0],
        ] {
            let n = 200;
            let mut integral = 0.0f64;
            for i in 0..n {
                for j in 0..n {
                    let p = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                    integral += f64::from(bilinear_pdf(p, w));
                }
            }
            assert!(
                (integral / f64::from(n * n) - 1.0).abs() < 1e-4,
                "{w:?}: {integral}"
            );
            // 4 × 4 bins; 512² stratified samples.
            let (m, bins) = (512, 4);
            let mut counts = [[0u32; 4]; 4];
            for i in 0..m {
                for j in 0..m {
                    let u = Vec2::new((i as f32 + 0.5) / m as f32, (j as f32 + 0.5) / m as f32);
                    let p = sample_bilinear(u, w);
                    assert!(
                        (0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y),
                        "{p}"
                    );
                    counts[(p.x * bins as f32) as usize][(p.y * bins as f32) as usize] += 1;
                }
            }
            for (bx, column) in counts.iter().enumerate() {
                for (by, &count) in column.iter().enumerate() {
                    // The bin's probability by the midpoint rule on a 50 × 50 grid inside it.
                    let k = 50;
                    let mut expected = 0.0f64;
                    for i in 0..k {
                        for j in 0..k {
                            let p = Vec2::new(
                                (bx as f32 + (i as f32 + 0.5) / k as f32) / bins as f32,
                                (by as f32 + (j as f32 + 0.5) / k as f32) / bins as f32,
                            );
                            expected += f64::from(bilinear_pdf(p, w));
                        }
                    }
                    let expected = expected / f64::from(k * k * bins * bins);
                    let observed = f64::from(count) / f64::from(m * m);
                    assert!(
                        (observed - expected).abs() < 1e-2 * expected.max(0.01) + 1e-5,
                        "{w:?} bin ({bx}, {by}): {observed} vs {expected}"
                    );
                }
            }
        }
    }

    /// `invert` undoes `sample`: u → direction → u, over the whole domain, for near, large and
    /// grazing triangles.
    #[test]
    fn invert_recovers_the_sample() {
        let cases = [
            (
                Vec3::ZERO,
                [
                    Vec3::new(-0.5, -0.4, 1.0),
                    Vec3::new(0.7, -0.2, 1.2),
                    Vec3::new(0.1, 0.6, 0.9),
                ],
            ),
            (
                Vec3::new(0.1, 0.0, -0.2),
                [
                    Vec3::new(-1.0, -1.0, 0.3),
                    Vec3::new(1.5, -0.8, 0.4),
                    Vec3::new(-0.2, 1.3, 0.2),
                ],
            ),
            (
                Vec3::ZERO,
                [
                    Vec3::new(0.2, -0.3, 0.05),
                    Vec3::new(2.0, 0.1, 0.3),
                    Vec3::new(0.4, 0.5, 0.08),
                ],
            ),
        ];
        for (p, tri) in cases {
            let seen = SphericalTriangle::new(p, tri);
            let mut worst = 0.0f32;
            let n = 40;
            for i in 0..n {
                for j in 0..n {
                    let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                    let (b1, b2) = seen.sample(u).unwrap();
                    let q = (1.0 - b1 - b2) * tri[0] + b1 * tri[1] + b2 * tri[2];
                    let back = seen.invert((q - p).normalize());
                    // u.x is undetermined where the arc from b has length zero (u.y → 0).
                    let error = if u.y < 0.05 {
                        (back.y - u.y).abs()
                    } else {
                        (back - u).abs().max_element()
                    };
                    worst = worst.max(error);
                }
            }
            assert!(worst < 2e-3, "{tri:?}: worst |Δu| {worst}");
        }
    }

    /// The cosine-weighted samples: the density they report is the one `pdf_cosine_weighted`
    /// gives their direction; Σ f/pdf estimates ∫ f dω (against the area quadrature); and for the
    /// receiver's cosine itself the estimator's variance falls below uniform solid-angle
    /// sampling's.
    #[test]
    fn cosine_weighted_samples_are_unbiased_and_less_noisy() {
        let tri = [
            Vec3::new(-1.0, -1.0, 0.3),
            Vec3::new(1.5, -0.8, 0.4),
            Vec3::new(-0.2, 1.3, 0.2),
        ];
        let p = Vec3::ZERO;
        // A receiver tilted away from the triangle's centre, so the cosine varies over it.
        let normal = Vec3::new(0.8, 0.0, 0.6).normalize();
        let seen = SphericalTriangle::new(p, tri);
        let omega = f64::from(seen.solid_angle_sr);
        let cosine = |w: Vec3| f64::from(normal.dot(w).abs());
        let n = 256;
        let (mut sum, mut sum_sq, mut uniform_sq) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let (b1, b2, pdf) = seen.sample_cosine_weighted(u, normal).unwrap();
                let q = (1.0 - b1 - b2) * tri[0] + b1 * tri[1] + b2 * tri[2];
                let w = (q - p).normalize();
                let again = seen.pdf_cosine_weighted(w, normal);
                assert!((again / pdf - 1.0).abs() < 1e-2, "{pdf} vs {again} at {u}");
                let x = cosine(w) / f64::from(pdf);
                sum += x;
                sum_sq += x * x;
                let (b1, b2) = seen.sample(u).unwrap();
                let q = (1.0 - b1 - b2) * tri[0] + b1 * tri[1] + b2 * tri[2];
                let y = cosine((q - p).normalize()) * omega;
                uniform_sq += y * y;
            }
        }
        let count = f64::from(n * n);
        let mean = sum / count;
        // ∫ |n·ω| dω over the triangle by the midpoint rule over its area.
        let face = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        let (area, face) = (0.5 * f64::from(face.length()), face.normalize());
        let m = 400;
        let mut reference = 0.0f64;
        for i in 0..m {
            for j in 0..m - i {
                let (b1, b2) = (
                    (i as f32 + 1.0 / 3.0) / m as f32,
                    (j as f32 + 1.0 / 3.0) / m as f32,
                );
                let q = (1.0 - b1 - b2) * tri[0] + b1 * tri[1] + b2 * tri[2];
                let d = q - p;
                let w = d.normalize();
                let jacobian = f64::from(face.dot(w).abs() / d.length_squared());
                // Each lattice point stands for one up- and (but on the diagonal) one down-triangle.
                let weight = if i + j + 1 < m { 2.0 } else { 1.0 };
                reference += weight * cosine(w) * jacobian * area / f64::from(m * m);
            }
        }
        assert!(
            (mean / reference - 1.0).abs() < 3e-3,
            "{mean} vs {reference}"
        );
        let variance = sum_sq / count - mean * mean;
        let uniform_variance = uniform_sq / count - mean * mean;
        assert!(
            variance < 0.65 * uniform_variance,
            "variance {variance} (cosine-weighted) vs {uniform_variance} (uniform)"
        );
    }

    /// The map is measure-preserving in u.x, not merely unbiased on average: u.x ∈ [0, ½) covers
    /// the sub-triangle a b c′(½), which subtends exactly Ω/2.
    #[test]
    fn half_of_u_covers_half_the_solid_angle() {
        let tri = [
            Vec3::new(-0.5, -0.4, 1.0),
            Vec3::new(0.7, -0.2, 1.2),
            Vec3::new(0.1, 0.6, 0.9),
        ];
        let p = Vec3::new(0.05, 0.02, -0.1);
        let seen = SphericalTriangle::new(p, tri);
        let omega = seen.solid_angle_sr;
        let corners = |ux: f32| {
            let (b1, b2) = seen.sample(Vec2::new(ux, 0.999_999)).unwrap();
            (1.0 - b1 - b2) * tri[0] + b1 * tri[1] + b2 * tri[2]
        };
        let c_half = corners(0.5);
        let half = solid_angle_sr(p, [tri[0], tri[1], c_half]);
        assert!((half / omega - 0.5).abs() < 2e-3, "{half} vs {omega}");
    }
}
