//! Cameras (glTF 2.0 §3.10): the camera looks down its local −Z with +X right and +Y up; the
//! node's scale is ignored (§3.10.2). Two projections (§3.10.3):
//!
//! - **Perspective**: a pinhole at the node's origin. `yfov` is always the vertical field of view
//!   of the image; rays leave the pinhole through the film point.
//! - **Orthographic**: parallel rays along −Z leaving the camera's z = 0 plane; `ymag` is half
//!   the height of the view volume in scene units (metres in glTF), so an object covers the same
//!   pixels at any distance. (`xmag` is half the width in the file, see below.)
//!
//! **Image shape.** `aspectRatio` (perspective) or `xmag / ymag` (orthographic) sets only the
//! default image shape (the CLI's `--res` absent). The projection uses the image's own
//! width/height: the vertical extent (`yfov`, `ymag`) is kept and the horizontal one follows the
//! image — half-width tan(yfov/2)·W/H at unit distance, or `ymag`·W/H scene units — so an image
//! of another shape shows more or less of the scene to the sides rather than stretching the
//! picture, as glTF viewers do with their viewport and as §3.10.3 asks ("SHOULD NOT crop or
//! perform non-uniform scaling"). At the default resolution the orthographic half-width is
//! `xmag` (to the rounding of the pixel count). `tests/render_lights.rs` checks both projections
//! and `tests/render_cli.rs` the default image shape.
//!
//! **Clipping planes.** `znear`/`zfar` are validated by the loader (the schema's ranges) but do
//! not clip: perspective rays start at the pinhole, orthographic rays on the z = 0 plane, and
//! both run to infinity. The depth AOV is the distance along the ray, so for an orthographic
//! camera it is the distance from the camera's plane.
//!
//! When a scene has no camera, [`Camera::framing`] places a perspective one on the +Z side of
//! the scene's bounding box centre, looking toward −Z, with a 39.6° vertical field of view (a
//! 35 mm lens on a 24 mm-high frame), at the distance where the bounding sphere just fits the
//! vertical view.

use glam::{Mat4, Vec2, Vec3};

/// How film points map to rays (glTF 2.0 §3.10.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole perspective.
    Perspective {
        /// Vertical field of view, radians, in (0, π).
        yfov_rad: f32,
        /// Aspect ratio width/height from the file, if given (default image shape only).
        aspect_ratio: Option<f32>,
    },
    /// Parallel projection along the camera's −Z.
    Orthographic {
        /// Half the width of the view volume, scene units, > 0 (default image shape only).
        xmag: f32,
        /// Half the height of the view volume, scene units, > 0.
        ymag: f32,
    },
}

/// A camera in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Name (glTF camera name, or `default`).
    pub name: String,
    /// Camera-to-world transform (rigid part only).
    pub camera_to_world: Mat4,
    /// The projection and its parameters.
    pub projection: Projection,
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
            projection: Projection::Perspective {
                yfov_rad: Self::DEFAULT_YFOV_RAD,
                aspect_ratio: None,
            },
        }
    }

    /// The camera's origin in world space: the pinhole, or the centre of the orthographic film.
    #[must_use]
    pub fn position(&self) -> Vec3 {
        self.camera_to_world.transform_point3(Vec3::ZERO)
    }

    /// The world-space viewing direction (the camera's −Z), unit length.
    #[must_use]
    pub fn forward(&self) -> Vec3 {
        self.camera_to_world
            .transform_vector3(Vec3::NEG_Z)
            .normalize()
    }

    /// The image shape (width/height) the file asks for: `aspectRatio`, or `xmag / ymag`;
    /// `None` when a perspective camera gives none.
    #[must_use]
    pub fn aspect_ratio(&self) -> Option<f32> {
        match self.projection {
            Projection::Perspective { aspect_ratio, .. } => aspect_ratio,
            Projection::Orthographic { xmag, ymag } => Some(xmag / ymag),
        }
    }

    /// The world-space camera ray (origin, unit direction) through film point `ndc` ∈ [−1, 1]²,
    /// +y up, for an image of aspect `aspect` (width/height); see the module docs for how the
    /// image's shape is handled. A renderer takes [`Self::film_rays`] once instead.
    #[must_use]
    pub fn ray(&self, ndc: Vec2, aspect: f32) -> (Vec3, Vec3) {
        self.film_rays(aspect).ray(ndc)
    }

    /// The rays of an image of aspect `aspect` (width/height), with what they all share
    /// computed once.
    #[must_use]
    pub fn film_rays(&self, aspect: f32) -> FilmRays {
        let shared = match self.projection {
            Projection::Perspective { yfov_rad, .. } => SharedByRays::Perspective {
                pinhole: self.position(),
                tan_half_yfov: (0.5 * yfov_rad).tan(),
            },
            Projection::Orthographic { ymag, .. } => SharedByRays::Orthographic {
                ymag,
                forward: self.forward(),
            },
        };
        FilmRays {
            camera_to_world: self.camera_to_world,
            aspect,
            shared,
        }
    }
}

/// A camera's rays for one image shape ([`Camera::film_rays`]): the pinhole and tan(yfov/2), or
/// the viewing direction, are computed once rather than for every ray.
#[derive(Clone, Copy, Debug)]
pub struct FilmRays {
    camera_to_world: Mat4,
    /// Image width / height.
    aspect: f32,
    shared: SharedByRays,
}

#[derive(Clone, Copy, Debug)]
enum SharedByRays {
    Perspective { pinhole: Vec3, tan_half_yfov: f32 },
    Orthographic { ymag: f32, forward: Vec3 },
}

impl FilmRays {
    /// The world-space ray (origin, unit direction) through film point `ndc` ∈ [−1, 1]², +y up.
    #[inline]
    #[must_use]
    pub fn ray(&self, ndc: Vec2) -> (Vec3, Vec3) {
        match self.shared {
            SharedByRays::Perspective {
                pinhole,
                tan_half_yfov,
            } => {
                let d = Vec3::new(
                    ndc.x * tan_half_yfov * self.aspect,
                    ndc.y * tan_half_yfov,
                    -1.0,
                );
                (
                    pinhole,
                    self.camera_to_world.transform_vector3(d).normalize(),
                )
            }
            SharedByRays::Orthographic { ymag, forward } => {
                let p = Vec3::new(ndc.x * ymag * self.aspect, ndc.y * ymag, 0.0);
                (self.camera_to_world.transform_point3(p), forward)
            }
        }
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
        let (o, d) = c.ray(Vec2::ZERO, 1.0);
        assert!((d - Vec3::NEG_Z).length() < 1e-5 && (o - p).length() < 1e-6);
        // The top of the bounding sphere is inside the vertical field of view.
        let to_top = (Vec3::new(0.0, 3f32.sqrt(), 0.0) - p).normalize();
        assert!(to_top.angle_between(Vec3::NEG_Z) <= 0.5 * Camera::DEFAULT_YFOV_RAD + 1e-4);
    }

    /// An orthographic camera at (1, 2, 3) turned 90° about +Y (looking along −X): film corners
    /// land ymag·aspect to the side along the camera's +X (world −Z) and ymag up, all rays
    /// parallel to −X.
    #[test]
    fn orthographic_rays_are_parallel_and_offset_on_the_film_plane() {
        let c = Camera {
            name: "o".into(),
            camera_to_world: Mat4::from_rotation_translation(
                glam::Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
                Vec3::new(1.0, 2.0, 3.0),
            ),
            projection: Projection::Orthographic {
                xmag: 3.0,
                ymag: 0.5,
            },
        };
        assert_eq!(c.aspect_ratio(), Some(6.0));
        for (ndc, want) in [
            (Vec2::ZERO, Vec3::new(1.0, 2.0, 3.0)),
            (Vec2::new(1.0, 1.0), Vec3::new(1.0, 2.5, 3.0 - 0.5 * 2.0)),
            (Vec2::new(-1.0, -1.0), Vec3::new(1.0, 1.5, 3.0 + 0.5 * 2.0)),
        ] {
            let (o, d) = c.ray(ndc, 2.0);
            assert!((o - want).length() < 1e-5, "{ndc}: origin {o}, want {want}");
            assert!((d - Vec3::NEG_X).length() < 1e-6, "{ndc}: direction {d}");
        }
    }
}
