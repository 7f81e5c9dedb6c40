//! Orthonormal shading frames: world ↔ local coordinates with the shading normal on +Z.
//!
//! The local frame is the convention of pbrt-v4 and Mitsuba 3: `s` (tangent) is +X, `t`
//! (bitangent) is +Y and the normal `n` is +Z, so `cos θ = w.z`. A frame built from a normal alone
//! uses the branchless construction of Duff, Burgess, Christensen, Hery, Kensler, Liani &
//! Villemin 2017, "Building an Orthonormal Basis, Revisited", JCGT 6(1), Listing 3.
//! Vectors are unit directions (dimensionless).

use glam::Vec3;

/// An orthonormal frame `{ s, t, n }` (right-handed: `s × t = n`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Tangent, local +X.
    pub s: Vec3,
    /// Bitangent, local +Y.
    pub t: Vec3,
    /// Shading normal, local +Z.
    pub n: Vec3,
}

impl Frame {
    /// A frame around the unit normal `n` with an arbitrary (but continuous away from
    /// n.z = −1) tangent (Duff et al. 2017).
    #[inline]
    #[must_use]
    pub fn from_normal(n: Vec3) -> Self {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Self { s, t, n }
    }

    /// A frame around the unit normal `n` whose `s` axis follows `tangent` (projected onto the
    /// plane ⟂ n, Gram–Schmidt). Falls back to [`Frame::from_normal`] when the tangent is
    /// (nearly) parallel to the normal or not finite. Anisotropic α_x is along `s`.
    #[inline]
    #[must_use]
    pub fn from_normal_tangent(n: Vec3, tangent: Vec3) -> Self {
        let s = tangent - n * n.dot(tangent);
        let len2 = s.length_squared();
        if !len2.is_finite() || len2 <= 1e-12 {
            return Self::from_normal(n);
        }
        let s = s / len2.sqrt();
        let t = n.cross(s);
        Self { s, t, n }
    }

    /// World direction → local coordinates.
    #[inline]
    #[must_use]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }

    /// Local direction → world coordinates.
    #[inline]
    #[must_use]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_orthonormal(f: &Frame) {
        for (a, b) in [(f.s, f.t), (f.t, f.n), (f.s, f.n)] {
            assert!(a.dot(b).abs() < 1e-6, "{f:?}");
        }
        for v in [f.s, f.t, f.n] {
            assert!((v.length() - 1.0).abs() < 1e-6, "{f:?}");
        }
        assert!(
            (f.s.cross(f.t) - f.n).length() < 1e-5,
            "not right-handed: {f:?}"
        );
    }

    #[test]
    fn frames_are_orthonormal_and_round_trip() {
        let normals = [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.5, 0.81).normalize(),
            Vec3::new(-1e-4, 2e-4, -1.0).normalize(),
        ];
        let v = Vec3::new(0.2, 0.7, -0.4).normalize();
        for n in normals {
            let f = Frame::from_normal(n);
            check_orthonormal(&f);
            assert!((f.to_local(n) - Vec3::Z).length() < 1e-6);
            assert!((f.to_world(f.to_local(v)) - v).length() < 1e-6);
            let g = Frame::from_normal_tangent(n, Vec3::new(0.6, 0.3, 0.1));
            check_orthonormal(&g);
            assert!((g.to_world(g.to_local(v)) - v).length() < 1e-6);
        }
    }

    #[test]
    fn tangent_frame_follows_the_tangent_and_falls_back_when_degenerate() {
        let f = Frame::from_normal_tangent(Vec3::Z, Vec3::new(1.0, 0.0, 0.5));
        assert!((f.s - Vec3::X).length() < 1e-6);
        assert!((f.t - Vec3::Y).length() < 1e-6);
        let g = Frame::from_normal_tangent(Vec3::Z, Vec3::Z * 2.0);
        assert_eq!(g, Frame::from_normal(Vec3::Z));
    }
}
