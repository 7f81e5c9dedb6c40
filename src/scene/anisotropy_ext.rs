//! The `KHR_materials_anisotropy` glTF extension (Khronos; `extensions/2.0/Khronos/
//! KHR_materials_anisotropy/README.md`), read from the material's raw extension JSON because the
//! `gltf` crate does not expose it.
//!
//! Properties (all optional): `anisotropyStrength` (default 0, in [0, 1]), `anisotropyRotation`
//! (radians counter-clockwise from the tangent, any finite number, default 0) and
//! `anisotropyTexture` (`textureInfo`, linear: RG the direction in tangent–bitangent space mapped
//! [0, 1] → [−1, 1], rotated by `anisotropyRotation`; B multiplies the strength). A strength of 0
//! leaves the lobes isotropic, so it gives `None`. The texture info may carry
//! `KHR_texture_transform`.

use super::ext_json::ExtObject;
use super::material::Anisotropy;
use super::SceneError;
use serde_json::Value;
use std::path::Path;

/// Extension name.
pub const NAME: &str = "KHR_materials_anisotropy";

/// Parses the extension object `ext` found at JSON pointer `pointer` of `file`, whose glTF has
/// `texture_count` textures.
///
/// # Errors
/// A [`SceneError`] naming the JSON path when the object, the strength (not a number in
/// [0, 1]), the rotation (not a number) or the texture info is malformed.
pub fn parse(
    ext: &Value,
    pointer: &str,
    file: &Path,
    texture_count: usize,
) -> Result<Option<Anisotropy>, SceneError> {
    let o = ExtObject::new(ext, pointer, file, texture_count)?;
    let a = Anisotropy {
        strength: o.unit("anisotropyStrength", 0.0)?,
        rotation_rad: o.number(
            "anisotropyRotation",
            0.0,
            -f64::from(f32::MAX),
            f64::from(f32::MAX),
            "the finite f32 range",
        )?,
        texture: o.texture("anisotropyTexture")?,
    };
    Ok((a.strength > 0.0).then_some(a))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn parse_str(v: Value) -> Result<Option<Anisotropy>, String> {
        parse(
            &v,
            "/materials/0/extensions/KHR_materials_anisotropy",
            Path::new("s.gltf"),
            2,
        )
        .map_err(|e| e.to_string())
    }

    #[test]
    fn reads_every_property_and_defaults() {
        // The README's sample values.
        let a = parse_str(json!({
            "anisotropyStrength": 0.6,
            "anisotropyRotation": 1.57,
            "anisotropyTexture": { "index": 1, "texCoord": 1,
                "extensions": { "KHR_texture_transform": { "rotation": 0.5 } } }
        }))
        .unwrap()
        .unwrap();
        assert_eq!(a.strength, 0.6);
        assert_eq!(a.rotation_rad, 1.57);
        let t = a.texture.unwrap();
        assert_eq!((t.texture, t.tex_coord), (1, 1));
        assert_ne!(t.transform, crate::scene::TextureRef::IDENTITY);
        // Rotation defaults to 0 and may be negative or beyond 2π.
        let a = parse_str(json!({ "anisotropyStrength": 1 }))
            .unwrap()
            .unwrap();
        assert_eq!((a.strength, a.rotation_rad, a.texture), (1.0, 0.0, None));
        let a = parse_str(json!({ "anisotropyStrength": 0.1, "anisotropyRotation": -7.5 }))
            .unwrap()
            .unwrap();
        assert_eq!(a.rotation_rad, -7.5);
        // anisotropyStrength defaults to 0: isotropic, so no layer (the README's table).
        assert_eq!(parse_str(json!({})).unwrap(), None);
        assert_eq!(
            parse_str(json!({ "anisotropyRotation": 1.0, "anisotropyTexture": { "index": 0 } }))
                .unwrap(),
            None
        );
        assert_eq!(
            parse_str(json!({ "anisotropyStrength": 0.0 })).unwrap(),
            None
        );
    }

    #[test]
    fn bad_values_name_their_json_path() {
        let p = "s.gltf: /materials/0/extensions/KHR_materials_anisotropy";
        let cases = [
            (json!("x"), format!("{p}: expected an object, found \"x\"")),
            (
                json!({ "anisotropyStrength": 1.5 }),
                format!("{p}/anisotropyStrength: 1.5 is outside [0, 1]"),
            ),
            (
                json!({ "anisotropyStrength": -0.25 }),
                format!("{p}/anisotropyStrength: -0.25 is outside [0, 1]"),
            ),
            (
                json!({ "anisotropyStrength": [0.5] }),
                format!("{p}/anisotropyStrength: expected a number, found [0.5]"),
            ),
            (
                json!({ "anisotropyStrength": 0.5, "anisotropyRotation": "90deg" }),
                format!("{p}/anisotropyRotation: expected a number, found \"90deg\""),
            ),
            (
                json!({ "anisotropyStrength": 0.5, "anisotropyRotation": 4e38 }),
                format!("{p}/anisotropyRotation: 400000000000000000000000000000000000000 is outside the finite f32 range"),
            ),
            (
                json!({ "anisotropyStrength": 0.5, "anisotropyTexture": { "index": 2 } }),
                format!("{p}/anisotropyTexture/index: 2 is not a texture index (the file has 2 textures)"),
            ),
            (
                json!({ "anisotropyStrength": 0.5, "anisotropyTexture": {} }),
                format!("{p}/anisotropyTexture/index: a texture index is required"),
            ),
            (
                json!({ "anisotropyStrength": 0.5, "anisotropyTexture": 0 }),
                format!("{p}/anisotropyTexture: expected a textureInfo object, found 0"),
            ),
            (
                json!({ "anisotropyStrength": 0.5, "anisotropyTexture": { "index": 0, "texCoord": -1 } }),
                format!("{p}/anisotropyTexture/texCoord: expected a non-negative integer, found -1"),
            ),
            (
                json!({ "anisotropyStrength": 0.5, "anisotropyTexture": { "index": 0,
                    "extensions": { "KHR_texture_transform": { "offset": [1] } } } }),
                format!("{p}/anisotropyTexture/extensions/KHR_texture_transform/offset: expected two finite numbers, found [1]"),
            ),
        ];
        for (v, want) in cases {
            assert_eq!(parse_str(v).unwrap_err(), want);
        }
    }
}
