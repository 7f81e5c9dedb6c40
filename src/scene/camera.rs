//! Perspective cameras (glTF 2.0 §3.10.2): the camera looks down its local −Z with +Y up.
//!
//! `yfov` is always the vertical field of view of the image. `aspectRatio`, when present, sets
//! the default image shape (the CLI's `--res` absent); the projection uses the image's own
//! width/height, so an image of another shape widens or narrows the horizontal field rather
//! than stretching the picture, as glTF viewers do with their viewport
//! (`tests/render_lights.rs` checks both).
//!
//! When a scene has no camera, [`Camera::framing`] places one on the +Z side of the scene's
//! bounding box centre, looking toward −Z, with a 39.6° vertical field of view (a 35 mm lens on
//! a 24 mm-high frame), at the distance where the bounding sphere just fits the vertical view.

use glam::{Mat4, Vec2, Vec3};

/// A pinhole perspective camera in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Name (glTF camera name, or `default`).
    pub name: String,
    /// Camera-to-world transform (rigid part only).
    pub camera_to_world: Mat4,
    /// Vertical field of view, radians.
    pub yfov_rad: f32,
    /// Aspect ratio width/height from the file, if given.
    pub aspect_ratio: Option<f32>,
}

/// Camera-to-world of a camera at `eye` whose −Z points at `target`, +Y toward `up`.
#[must_use]
pub fn looking_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let back = (eye - target).normalize();
    let right = up.cross(back).normalize();
    let true_up = back.cross(right);
    Mat4::from_cols(
        right.extend(0.0),
        true_up.extend(0.0),
        back.extend(0.0),
        eye.extend(1.0),
    )
}

impl Camera {
    /// Default vertical field of view for scenes without a camera, radians.
    pub const DEFAULT_YFOV_RAD: f32 = 0.691_15; // 39.6°

    /// A camera framing the box `[min, max]` as described in the module docs.
    #[must_use]
    pub fn framing(min: Vec3, max: Vec3) -> Self {
        let center = 0.5 * (min + max);
        let radius = (0.5 * (max - min).length()).max(1e-6);
        let distance = radius / (0.5 * Self::DEFAULT_YFOV_RAD).sin();
        let eye = center + Vec3::Z * distance;
        Self {
            name: "default".into(),
            camera_to_world: looking_at(eye, center, Vec3::Y),
            yfov_rad: Self::DEFAULT_YFOV_RAD,
            aspect_ratio: None,
        }
    }

    /// Position of the pinhole in world space.
    #[must_use]
    pub fn position(&self) -> Vec3 {
        self.camera_to_world.transform_point3(Vec3::ZERO)
    }

    /// The world-space direction through film point `ndc` ∈ [−1, 1]², +y up, for an image of
    /// aspect `aspect` (width/height).
    #[inline]
    #[must_use]
    pub fn ray_direction(&self, ndc: Vec2, aspect: f32) -> Vec3 {
        let tan_half = (0.5 * self.yfov_rad).tan();
        let d = Vec3::new(ndc.x * tan_half * aspect, ndc.y * tan_half, -1.0);
        self.camera_to_world.transform_vector3(d).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn framing_sees_the_whole_box() {
        let c = Camera::framing(Vec3::splat(-1.0), Vec3::splat(1.0));
        let p = c.position();
        assert!((p.x.abs() + p.y.abs()) < 1e-5 && p.z > 0.0);
        let d = c.ray_direction(Vec2::ZERO, 1.0);
        assert!((d - Vec3::NEG_Z).length() < 1e-5);
        // The top of the bounding sphere is inside the vertical field of view.
        let to_top = (Vec3::new(0.0, 3f32.sqrt(), 0.0) - p).normalize();
        assert!(to_top.angle_between(Vec3::NEG_Z) <= 0.5 * Camera::DEFAULT_YFOV_RAD + 1e-4);
    }
}
