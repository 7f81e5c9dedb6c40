//! Textures: decoded glTF images with bilinear filtering, wrap modes and `KHR_texture_transform`.
//!
//! Texels are kept as 8- or 16-bit integers (or f32) and decoded at lookup; colour textures
//! (baseColor, emissive) are sRGB-encoded (glTF 2.0 §3.8.4, decoded with the IEC 61966-2-1
//! curve), data textures (metallic-roughness, normal, transmission) are linear. Filtering is
//! bilinear in linear light, so the decode happens per texel before the blend.

use glam::{Vec2, Vec3, Vec4, Vec4Swizzles};

/// glTF sampler wrap mode (glTF 2.0 §5.26).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// `REPEAT` (10497).
    Repeat,
    /// `CLAMP_TO_EDGE` (33071).
    Clamp,
    /// `MIRRORED_REPEAT` (33648).
    Mirror,
}

impl Wrap {
    #[inline]
    fn apply(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        match self {
            Self::Repeat => i.rem_euclid(n) as usize,
            Self::Clamp => i.clamp(0, n - 1) as usize,
            Self::Mirror => {
                let period = 2 * n;
                let m = i.rem_euclid(period);
                (if m < n { m } else { period - 1 - m }) as usize
            }
        }
    }
}

/// Texel storage.
#[derive(Clone, Debug, PartialEq)]
pub enum Texels {
    /// 8 bits per channel, RGBA.
    U8(Vec<[u8; 4]>),
    /// 16 bits per channel, RGBA.
    U16(Vec<[u16; 4]>),
    /// 32-bit float RGBA.
    F32(Vec<[f32; 4]>),
}

/// A decoded image with its sampler.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Width in texels.
    pub width: usize,
    /// Height in texels.
    pub height: usize,
    /// Texels, row-major, top row first (glTF's UV origin is the top-left).
    pub texels: Texels,
    /// Wrap mode along u.
    pub wrap_u: Wrap,
    /// Wrap mode along v.
    pub wrap_v: Wrap,
    /// Nearest-neighbour magnification requested by the sampler.
    pub nearest: bool,
}

/// A material's use of a texture: which texture, which UV set and its transform.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into `Scene::textures`.
    pub texture: usize,
    /// UV set (`TEXCOORD_n`).
    pub tex_coord: u32,
    /// `KHR_texture_transform` as a 2×3 affine map, rows (a, b, c), (d, e, f): u′ = a u + b v + c.
    pub transform: [[f32; 3]; 2],
}

impl TextureRef {
    /// The identity transform.
    pub const IDENTITY: [[f32; 3]; 2] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    /// `KHR_texture_transform`: T(offset) · R(rotation) · S(scale), rotation in radians
    /// counter-clockwise in UV space as the extension defines it.
    #[must_use]
    pub fn transform_from(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> [[f32; 3]; 2] {
        let (s, c) = rotation.sin_cos();
        [
            [c * scale[0], s * scale[1], offset[0]],
            [-s * scale[0], c * scale[1], offset[1]],
        ]
    }

    /// The UV after the transform.
    #[inline]
    #[must_use]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let m = &self.transform;
        Vec2::new(
            m[0][0] * uv.x + m[0][1] * uv.y + m[0][2],
            m[1][0] * uv.x + m[1][1] * uv.y + m[1][2],
        )
    }
}

/// sRGB decode table for 8-bit values (IEC 61966-2-1).
fn srgb_u8_table() -> &'static [f32; 256] {
    static TABLE: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [0.0; 256];
        for (i, v) in t.iter_mut().enumerate() {
            *v = srgb_decode(i as f32 / 255.0);
        }
        t
    })
}

/// sRGB electro-optical decode of one channel, IEC 61966-2-1 §5.2.
#[inline]
#[must_use]
pub fn srgb_decode(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

impl Texture {
    /// The texel in column `x`, row `y` (top row 0) as RGBA, the RGB sRGB-decoded to linear light
    /// when `srgb` (alpha is always linear); unfiltered.
    #[inline]
    #[must_use]
    pub fn texel(&self, x: usize, y: usize, srgb: bool) -> Vec4 {
        let i = y * self.width + x;
        let decode = |c: Vec4| {
            if srgb {
                Vec4::new(srgb_decode(c.x), srgb_decode(c.y), srgb_decode(c.z), c.w)
            } else {
                c
            }
        };
        match &self.texels {
            Texels::U8(t) => {
                let p = t[i];
                if srgb {
                    let lut = srgb_u8_table();
                    Vec4::new(
                        lut[p[0] as usize],
                        lut[p[1] as usize],
                        lut[p[2] as usize],
                        p[3] as f32 / 255.0,
                    )
                } else {
                    Vec4::new(p[0] as f32, p[1] as f32, p[2] as f32, p[3] as f32) / 255.0
                }
            }
            Texels::U16(t) => {
                let p = t[i];
                decode(Vec4::new(p[0] as f32, p[1] as f32, p[2] as f32, p[3] as f32) / 65535.0)
            }
            Texels::F32(t) => decode(Vec4::from_array(t[i])),
        }
    }

    /// Bilinearly filtered RGBA at `uv` (linear light when `srgb`; alpha is always linear).
    #[must_use]
    pub fn sample(&self, uv: Vec2, srgb: bool, wrap: (Wrap, Wrap)) -> Vec4 {
        let x = uv.x * self.width as f32 - 0.5;
        let y = uv.y * self.height as f32 - 0.5;
        if !x.is_finite() || !y.is_finite() {
            return self.texel(0, 0, srgb);
        }
        if self.nearest {
            let xi = wrap.0.apply((x + 0.5).floor() as i64, self.width);
            let yi = wrap.1.apply((y + 0.5).floor() as i64, self.height);
            return self.texel(xi, yi, srgb);
        }
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let xa = wrap.0.apply(x0, self.width);
        let xb = wrap.0.apply(x0 + 1, self.width);
        let ya = wrap.1.apply(y0, self.height);
        let yb = wrap.1.apply(y0 + 1, self.height);
        let top = self.texel(xa, ya, srgb).lerp(self.texel(xb, ya, srgb), fx);
        let bottom = self.texel(xa, yb, srgb).lerp(self.texel(xb, yb, srgb), fx);
        top.lerp(bottom, fy)
    }

    /// Mean RGB over all texels (linear light when `srgb`): what the texture multiplies into its
    /// factor on average, e.g. for an emitter's power.
    #[must_use]
    pub fn mean_rgb(&self, srgb: bool) -> Vec3 {
        let n = self.width * self.height;
        if n == 0 {
            return Vec3::ZERO;
        }
        let mut sum = glam::DVec3::ZERO;
        for y in 0..self.height {
            for x in 0..self.width {
                sum += self.texel(x, y, srgb).xyz().as_dvec3();
            }
        }
        (sum / n as f64).as_vec3()
    }

    /// Filtered RGBA for a material's texture reference.
    #[inline]
    #[must_use]
    pub fn lookup(&self, r: &TextureRef, uv: Vec2, srgb: bool) -> Vec4 {
        self.sample(r.apply(uv), srgb, (self.wrap_u, self.wrap_v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_rgb_averages_decoded_texels() {
        // Texels 128 and 0: code-value mean 64/255; in linear light half the sRGB decode of
        // 128/255, 0.2158605 (IEC 61966-2-1).
        let t = Texture {
            texels: Texels::U8(vec![[128, 128, 128, 255], [0, 0, 0, 255]]),
            ..checker()
        };
        assert!(
            (t.mean_rgb(false) - Vec3::splat(64.0 / 255.0))
                .abs()
                .max_element()
                < 1e-6
        );
        assert!(
            (t.mean_rgb(true) - Vec3::splat(0.2158605 / 2.0))
                .abs()
                .max_element()
                < 1e-5
        );
    }

    fn checker() -> Texture {
        Texture {
            width: 2,
            height: 1,
            texels: Texels::U8(vec![[0, 0, 0, 255], [255, 255, 255, 255]]),
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            nearest: false,
        }
    }

    #[test]
    fn bilinear_blends_in_linear_light() {
        let t = checker();
        // Half-way between texel centres: mean of decoded values (0 and 1) = 0.5 linear.
        let v = t.sample(Vec2::new(0.5, 0.5), true, (Wrap::Clamp, Wrap::Clamp));
        assert!((v.x - 0.5).abs() < 1e-6);
        // At a texel centre: exactly that texel.
        let c = t.sample(Vec2::new(0.25, 0.5), true, (Wrap::Clamp, Wrap::Clamp));
        assert_eq!(c.x, 0.0);
    }

    #[test]
    fn srgb_decode_reference_values() {
        // IEC 61966-2-1: 0.5 encoded → 0.2140 linear; 8-bit 128 → 0.21586.
        assert!((srgb_decode(0.5) - 0.214_041).abs() < 1e-5);
        assert!((srgb_u8_table()[128] - 0.215_861).abs() < 1e-5);
    }

    #[test]
    fn wrap_modes() {
        assert_eq!(Wrap::Repeat.apply(-1, 4), 3);
        assert_eq!(Wrap::Clamp.apply(7, 4), 3);
        assert_eq!(Wrap::Mirror.apply(4, 4), 3);
        assert_eq!(Wrap::Mirror.apply(-1, 4), 0);
    }

    #[test]
    fn texture_transform_rotates_and_offsets() {
        let r = TextureRef {
            texture: 0,
            tex_coord: 0,
            transform: TextureRef::transform_from(
                [0.5, 0.0],
                std::f32::consts::FRAC_PI_2,
                [1.0, 1.0],
            ),
        };
        // KHR_texture_transform: rotating (1, 0) by +90° gives (0, -1) before the offset.
        let uv = r.apply(Vec2::new(1.0, 0.0));
        assert!((uv - Vec2::new(0.5, -1.0)).length() < 1e-6, "{uv}");
    }
}
