//! The environment around a scene: radiance arriving from every direction that leaves it.
//!
//! glTF 2.0 has no environment light, so it comes from the command line: a uniform radiance
//! (`--environment CD_M2`) or a latitude-longitude (equirectangular) OpenEXR or Radiance image
//! (`--environment-map FILE.exr|.hdr`).
//!
//! Map convention (the one Mitsuba 3's `envmap` and most HDRI tools use, Y up): a direction
//! d = (x, y, z) in the map's frame has u = atan2(x, −z)/2π (wrapped to [0, 1)) and
//! v = acos(y)/π, so the top row looks up (+Y), the image centre looks along +Z and its left
//! and right edges along −Z (the default glTF camera's view). Texel (i, j) is centred at
//! ((i + ½)/W, (j + ½)/H); radiance between centres is interpolated bilinearly, wrapping in u
//! and clamping in v. The map is rotated about +Y by `rotation_y_deg` (counter-clockwise seen
//! from above, as Mitsuba's `<rotate y="1" angle=".."/>`), map frame to world.
//!
//! Units: a texel's luminance, after conversion to linear Rec.709 (from the file's
//! `chromaticities`, Rec.709 when absent) and multiplication by the file's `whiteLuminance`
//! (1 when absent) and the user's scale, is the radiance's luminance in cd/m² — the same
//! convention `unweave render` writes its own EXRs with, so a render can light another scene.

use super::ColorSpec;
use crate::color::space::conversion_matrix;
use crate::color::RgbSpace;
use crate::io::{read_exr, IoError};
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What surrounds the scene.
#[derive(Clone, Debug)]
pub enum Environment {
    /// The same radiance from every direction; the colour's luminance is in cd/m².
    Uniform(ColorSpec),
    /// A latitude-longitude image of radiance (see the module docs).
    Map(Arc<EnvironmentMap>),
}

/// A latitude-longitude environment image, linear Rec.709, luminance in cd/m².
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    /// The file it was read from.
    pub source: PathBuf,
    /// Width in texels (the 2π of longitude).
    pub width: usize,
    /// Height in texels (the π of latitude, top row = +Y).
    pub height: usize,
    /// Row-major texels, top row first: linear Rec.709 RGB whose luminance is in cd/m².
    pub texels_rec709: Vec<Vec3>,
    /// Rotation of the map about +Y, degrees (map frame → world).
    pub rotation_y_deg: f32,
    /// Texels read with a negative component (a colour outside Rec.709), clipped to 0.
    pub clipped_texels: usize,
}

impl EnvironmentMap {
    /// Reads a latitude-longitude map from an OpenEXR (`.exr`) or Radiance RGBE (`.hdr`) file.
    /// OpenEXR: the main layer's R, G, B, converted to Rec.709 from the file's `chromaticities`
    /// and multiplied by its `whiteLuminance`; Radiance: RGB as linear Rec.709 (its values are
    /// relative, so `scale` sets the level). Both are then multiplied by `scale`; negative
    /// components (colours outside Rec.709) are clipped to 0.
    ///
    /// # Errors
    /// The file cannot be read or is neither format; it lacks R, G or B; it is smaller than 2×1
    /// texels; a texel is NaN, infinite or above [`super::MAX_PHOTOMETRIC`] cd/m² after
    /// scaling; `scale` is negative or not finite; the rotation is not finite.
    pub fn from_file(path: &Path, scale: f32, rotation_y_deg: f32) -> Result<Self, IoError> {
        let format = |message: String| IoError::Format {
            path: path.to_path_buf(),
            message,
        };
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(format(format!(
                "environment scale must be a finite factor ≥ 0, found {scale}"
            )));
        }
        if !rotation_y_deg.is_finite() {
            return Err(format(format!(
                "environment rotation must be a finite angle in degrees, found {rotation_y_deg}"
            )));
        }
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let (width, height, rgb, to_rec709) = match extension.as_deref() {
            Some("hdr" | "pic") => {
                let (width, height, rgb) = read_radiance_hdr(path)?;
                (width, height, rgb, glam::Mat3::IDENTITY)
            }
            _ => {
                let image = read_exr(path)?;
                let layer = image.layer("").ok_or_else(|| {
                    format(
                        "no main (unnamed) layer with R, G, B channels for the environment".into(),
                    )
                })?;
                let channel = |name: &str| {
                    layer.channel(name).ok_or_else(|| {
                        let found: Vec<&str> =
                            layer.channels.iter().map(|(n, _)| n.as_str()).collect();
                        format(format!(
                            "environment map needs R, G and B channels; found {}",
                            found.join(", ")
                        ))
                    })
                };
                let (r, g, b) = (channel("R")?, channel("G")?, channel("B")?);
                let rgb = r
                    .iter()
                    .zip(g)
                    .zip(b)
                    .map(|((&r, &g), &b)| Vec3::new(r, g, b))
                    .collect();
                let white_luminance = image.white_luminance.unwrap_or(1.0);
                let to_rec709 = conversion_matrix(&image.rgb_space(), RgbSpace::srgb(), None)
                    .as_mat3()
                    * white_luminance;
                (image.width, image.height, rgb, to_rec709)
            }
        };
        if width < 2 || height < 1 {
            return Err(format(format!(
                "an environment map needs at least 2×1 texels, found {width}×{height}"
            )));
        }
        let mut texels_rec709: Vec<Vec3> = rgb;
        let mut clipped_texels = 0;
        for (i, texel) in texels_rec709.iter_mut().enumerate() {
            let (x, y) = (i % width, i / width);
            if !texel.is_finite() {
                return Err(format(format!(
                    "texel ({x}, {y}) is not finite ({}, {}, {}); radiance must be a number",
                    texel.x, texel.y, texel.z
                )));
            }
            let rec709 = to_rec709 * *texel * scale;
            clipped_texels += usize::from(rec709.min_element() < 0.0);
            *texel = rec709.max(Vec3::ZERO);
            if texel.max_element() > super::MAX_PHOTOMETRIC {
                return Err(format(format!(
                    "texel ({x}, {y}) is {:e} cd/m² after scaling; the limit is {:e}",
                    texel.max_element(),
                    super::MAX_PHOTOMETRIC
                )));
            }
        }
        Ok(Self {
            source: path.to_path_buf(),
            width,
            height,
            texels_rec709,
            rotation_y_deg,
            clipped_texels,
        })
    }

    /// Texel (i, j), column wrapped, row clamped.
    #[inline]
    fn texel(&self, i: isize, j: isize) -> Vec3 {
        let i = i.rem_euclid(self.width as isize) as usize;
        let j = j.clamp(0, self.height as isize - 1) as usize;
        self.texels_rec709[j * self.width + i]
    }

    /// Map coordinates (u, v) ∈ [0, 1)² of a world direction (need not be unit length).
    #[inline]
    #[must_use]
    pub fn uv_of(&self, dir_world: Vec3) -> Vec2 {
        let d = self.to_map(dir_world).normalize_or(Vec3::Y);
        let mut u = d.x.atan2(-d.z) / TAU;
        if u < 0.0 {
            u += 1.0;
        }
        let v = d.y.clamp(-1.0, 1.0).acos() / PI;
        Vec2::new(u.min(1.0 - f32::EPSILON), v.min(1.0 - f32::EPSILON))
    }

    /// The world direction of map coordinates given as φ = 2πu and cos θ = cos(πv).
    #[inline]
    #[must_use]
    pub fn direction_of(&self, phi: f32, cos_theta: f32) -> Vec3 {
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let (sin_phi, cos_phi) = phi.sin_cos();
        self.to_world(Vec3::new(
            sin_phi * sin_theta,
            cos_theta,
            -cos_phi * sin_theta,
        ))
    }

    fn rotation(&self) -> (f32, f32) {
        self.rotation_y_deg.to_radians().sin_cos()
    }

    /// Rotates a map-frame direction about +Y into the world.
    #[inline]
    fn to_world(&self, d: Vec3) -> Vec3 {
        if self.rotation_y_deg == 0.0 {
            return d;
        }
        let (s, c) = self.rotation();
        Vec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z)
    }

    /// Inverse of [`Self::to_world`].
    #[inline]
    fn to_map(&self, d: Vec3) -> Vec3 {
        if self.rotation_y_deg == 0.0 {
            return d;
        }
        let (s, c) = self.rotation();
        Vec3::new(c * d.x - s * d.z, d.y, s * d.x + c * d.z)
    }

    /// Radiance (linear Rec.709, luminance in cd/m²) arriving from `dir_world`, bilinearly
    /// interpolated between texel centres.
    #[inline]
    #[must_use]
    pub fn radiance_rec709(&self, dir_world: Vec3) -> Vec3 {
        let uv = self.uv_of(dir_world);
        let x = uv.x * self.width as f32 - 0.5;
        let y = uv.y * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (i, j) = (x0 as isize, y0 as isize);
        let top = self.texel(i, j).lerp(self.texel(i + 1, j), fx);
        let bottom = self.texel(i, j + 1).lerp(self.texel(i + 1, j + 1), fx);
        top.lerp(bottom, fy)
    }

    /// Mean of the bilinearly interpolated Rec.709 luminance over texel (i, j)'s rectangle in
    /// (u, v): the 3×3 neighbourhood weighted by the tent filter's integrals (⅛, ¾, ⅛) per axis.
    /// Positive wherever the interpolated radiance is, so a sampling density built from it
    /// covers every direction that emits.
    #[must_use]
    pub fn texel_mean_luminance(&self, i: usize, j: usize) -> f32 {
        const W: [f32; 3] = [0.125, 0.75, 0.125];
        let mut sum = 0.0;
        for (b, wb) in W.iter().enumerate() {
            for (a, wa) in W.iter().enumerate() {
                let t = self.texel(i as isize + a as isize - 1, j as isize + b as isize - 1);
                sum += wa * wb * crate::spectrum::carrier::ColorContext::rec709_luminance(t);
            }
        }
        sum
    }

    /// Mean radiance over the sphere (solid-angle weighted), linear Rec.709 in cd/m².
    #[must_use]
    pub fn mean_rec709(&self) -> Vec3 {
        let mut sum = glam::DVec3::ZERO;
        let mut weight = 0.0f64;
        for j in 0..self.height {
            let (cos_top, cos_bottom) = self.row_cos_theta(j);
            let w = f64::from(cos_top - cos_bottom);
            for i in 0..self.width {
                sum += self.texels_rec709[j * self.width + i].as_dvec3() * w;
            }
            weight += w * self.width as f64;
        }
        (sum / weight).as_vec3()
    }

    /// cos θ at the top and bottom edges of row j.
    #[inline]
    #[must_use]
    pub fn row_cos_theta(&self, j: usize) -> (f32, f32) {
        let h = self.height as f32;
        ((PI * j as f32 / h).cos(), (PI * (j + 1) as f32 / h).cos())
    }
}

/// Largest Radiance .hdr file read, bytes (a 16384 × 8192 map is 512 MiB uncompressed).
const MAX_HDR_BYTES: u64 = 2 << 30;

/// Decodes a Radiance RGBE file (the `image` crate's decoder) to linear RGB texels.
///
/// Both signatures in use are accepted: `#?RADIANCE` (Greg Ward's, which the decoder requires)
/// and `#?RGBE` (written by Mitsuba, pbrt and stb_image_write among others).
fn read_radiance_hdr(path: &Path) -> Result<(usize, usize, Vec<Vec3>), IoError> {
    let mut bytes =
        crate::io::bounded::read_bounded(path, MAX_HDR_BYTES).map_err(|source| IoError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    if let Some(rest) = bytes.strip_prefix(b"#?RGBE") {
        bytes = [b"#?RADIANCE".as_slice(), rest].concat();
    }
    let reader =
        image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Hdr);
    let format = |message: String| IoError::Format {
        path: path.to_path_buf(),
        message,
    };
    // Third-party decoder fed untrusted bytes: contain any panic as an error.
    let decoded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| reader.decode()))
        .map_err(|_| format("not a readable Radiance .hdr image (the decoder failed)".into()))?
        .map_err(|e| format(format!("not a readable Radiance .hdr image: {e}")))?;
    let rgb = decoded.into_rgb32f();
    let (width, height) = (rgb.width() as usize, rgb.height() as usize);
    let texels = rgb.pixels().map(|p| Vec3::from(p.0)).collect();
    Ok((width, height, texels))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(width: usize, height: usize, f: impl Fn(usize, usize) -> Vec3) -> EnvironmentMap {
        EnvironmentMap {
            source: PathBuf::from("test.exr"),
            width,
            height,
            texels_rec709: (0..width * height)
                .map(|k| f(k % width, k / width))
                .collect(),
            rotation_y_deg: 0.0,
            clipped_texels: 0,
        }
    }

    #[test]
    fn directions_map_to_the_documented_texels() {
        // +Y is the top row, −Y the bottom, +Z the centre column, −Z the edge, +X a quarter in
        // (u = atan2(1, 0)/2π = ¼), −X three quarters in.
        let m = map(8, 4, |i, j| Vec3::new(i as f32, j as f32, 0.0));
        let cases = [
            (Vec3::Y, None, Some(0.0)),
            (Vec3::NEG_Y, None, Some(1.0)),
            (Vec3::Z, Some(0.5), Some(0.5)),
            (Vec3::X, Some(0.25), Some(0.5)),
            (Vec3::NEG_X, Some(0.75), Some(0.5)),
        ];
        for (d, u, v) in cases {
            let uv = m.uv_of(d);
            if let Some(u) = u {
                assert!((uv.x - u).abs() < 1e-6, "{d}: u {}", uv.x);
            }
            if let Some(v) = v {
                assert!((uv.y - v).abs() < 1e-6, "{d}: v {}", uv.y);
            }
        }
        let uv = m.uv_of(Vec3::NEG_Z);
        assert!(uv.x < 1e-6 || uv.x > 1.0 - 1e-6, "−Z at the seam: {}", uv.x);
    }

    #[test]
    fn direction_of_inverts_uv_of_with_rotation() {
        let mut m = map(16, 8, |_, _| Vec3::ONE);
        m.rotation_y_deg = 37.0;
        for k in 0..50 {
            let u = (k as f32 + 0.3) / 50.0;
            let v = ((k * 7 % 50) as f32 + 0.5) / 50.0;
            let d = m.direction_of(TAU * u, (PI * v).cos());
            assert!((d.length() - 1.0).abs() < 1e-5);
            let back = m.uv_of(d);
            assert!(
                (back - Vec2::new(u, v)).abs().max_element() < 1e-4,
                "{u},{v}: {back}"
            );
        }
        // A 90° rotation turns the map's +Z (image centre) to world +X.
        m.rotation_y_deg = 90.0;
        assert!((m.uv_of(Vec3::X).x - 0.5).abs() < 1e-5);
    }

    #[test]
    fn bilinear_lookup_hits_texel_centres_and_interpolates_between() {
        // A map linear in the column index reproduces it at centres and halfway between.
        let m = map(8, 4, |i, _| Vec3::splat(i as f32));
        let at = |u: f32, v: f32| m.radiance_rec709(m.direction_of(TAU * u, (PI * v).cos())).x;
        assert!((at(2.5 / 8.0, 0.4) - 2.0).abs() < 1e-4);
        assert!((at(3.0 / 8.0, 0.4) - 2.5).abs() < 1e-4);
        // Across the seam: halfway between the last column (7) and the first (0).
        assert!((at(0.0, 0.6) - 3.5).abs() < 1e-3);
        // Rows clamp at the poles.
        let rows = map(4, 4, |_, j| Vec3::splat(j as f32));
        assert!((rows.radiance_rec709(Vec3::Y).x - 0.0).abs() < 1e-6);
        assert!((rows.radiance_rec709(Vec3::NEG_Y).x - 3.0).abs() < 1e-6);
    }

    #[test]
    fn texel_mean_is_the_mean_of_the_interpolant() {
        // Average the bilinear lookup over texel (2, 1) by brute force.
        let m = map(6, 4, |i, j| Vec3::splat(((i * 5 + j * 3) % 7) as f32));
        let (i, j) = (2usize, 1usize);
        let n = 200;
        let mut sum = 0.0f64;
        for a in 0..n {
            for b in 0..n {
                let u = (i as f32 + (a as f32 + 0.5) / n as f32) / 6.0;
                let v = (j as f32 + (b as f32 + 0.5) / n as f32) / 4.0;
                let d = m.direction_of(TAU * u, (PI * v).cos());
                sum += f64::from(m.radiance_rec709(d).x);
            }
        }
        let brute = sum / f64::from(n * n);
        let mean = f64::from(m.texel_mean_luminance(i, j));
        assert!((brute - mean).abs() < 2e-3 * mean, "{brute} vs {mean}");
    }

    #[test]
    fn mean_weights_rows_by_solid_angle() {
        // Top half 1, bottom half 0: exactly half the sphere emits.
        let m = map(4, 6, |_, j| if j < 3 { Vec3::ONE } else { Vec3::ZERO });
        assert!((m.mean_rec709().x - 0.5).abs() < 1e-6);
        // One bright polar row covers (1 − cos(π/6))/2 of the sphere.
        let polar = map(4, 6, |_, j| if j == 0 { Vec3::ONE } else { Vec3::ZERO });
        let expected = (1.0 - (PI / 6.0).cos()) / 2.0;
        assert!((polar.mean_rec709().x - expected).abs() < 1e-6);
    }
}
