//! The `KHR_materials_clearcoat` glTF extension (Khronos, ratified; `extensions/2.0/Khronos/
//! KHR_materials_clearcoat/README.md`), read from the material's raw extension JSON because the
//! `gltf` crate does not expose it.
//!
//! Properties (all optional): `clearcoatFactor` (default 0, in [0, 1]), `clearcoatTexture`
//! (`textureInfo`, R channel), `clearcoatRoughnessFactor` (default 0, in [0, 1]),
//! `clearcoatRoughnessTexture` (`textureInfo`, G channel), `clearcoatNormalTexture`
//! (`normalTextureInfo`). A factor of 0 disables the layer, so it gives `None`. Texture infos may
//! carry `KHR_texture_transform`.

use super::ext_json::ExtObject;
use super::material::Clearcoat;
use super::SceneError;
use serde_json::Value;
use std::path::Path;

/// Extension name.
pub const NAME: &str = "KHR_materials_clearcoat";

/// Parses the extension object `ext` found at JSON pointer `pointer` of `file`, whose glTF has
/// `texture_count` textures.
///
/// # Errors
/// A [`SceneError`] naming the JSON path when the object, a factor (not a number in [0, 1]) or a
/// texture info (index not one of the file's textures, bad `texCoord`, `scale` or transform) is
/// malformed.
pub fn parse(
    ext: &Value,
    pointer: &str,
    file: &Path,
    texture_count: usize,
) -> Result<Option<Clearcoat>, SceneError> {
    let o = ExtObject::new(ext, pointer, file, texture_count)?;
    let cc = Clearcoat {
        factor: o.unit("clearcoatFactor", 0.0)?,
        texture: o.texture("clearcoatTexture")?,
        roughness: o.unit("clearcoatRoughnessFactor", 0.0)?,
        roughness_texture: o.texture("clearcoatRoughnessTexture")?,
        normal_texture: o.normal_texture("clearcoatNormalTexture")?,
    };
    Ok((cc.factor > 0.0).then_some(cc))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn parse_str(v: Value) -> Result<Option<Clearcoat>, String> {
        parse(
            &v,
            "/materials/0/extensions/KHR_materials_clearcoat",
            Path::new("s.gltf"),
            2,
        )
        .map_err(|e| e.to_string())
    }

    #[test]
    fn reads_every_property_and_defaults() {
        let cc = parse_str(json!({
            "clearcoatFactor": 0.5,
            "clearcoatTexture": { "index": 1, "texCoord": 1 },
            "clearcoatRoughnessFactor": 0.25,
            "clearcoatRoughnessTexture": { "index": 0 },
            "clearcoatNormalTexture": { "index": 1, "scale": 0.5,
                "extensions": { "KHR_texture_transform": { "scale": [2, 3] } } }
        }))
        .unwrap()
        .unwrap();
        assert_eq!(cc.factor, 0.5);
        assert_eq!(cc.roughness, 0.25);
        let t = cc.texture.unwrap();
        assert_eq!((t.texture, t.tex_coord), (1, 1));
        assert_eq!(cc.roughness_texture.unwrap().texture, 0);
        let (n, scale) = cc.normal_texture.unwrap();
        assert_eq!((n.texture, scale), (1, 0.5));
        assert_eq!(n.transform, [[2.0, 0.0, 0.0], [0.0, 3.0, 0.0]]);
        // clearcoatFactor defaults to 0, which disables the layer (the extension's README).
        assert_eq!(
            parse_str(json!({ "clearcoatRoughnessFactor": 0.3 })).unwrap(),
            None
        );
    }

    #[test]
    fn bad_values_name_their_json_path() {
        let p = "s.gltf: /materials/0/extensions/KHR_materials_clearcoat";
        let cases = [
            (json!(3), format!("{p}: expected an object, found 3")),
            (json!({ "clearcoatFactor": 1.5 }), format!("{p}/clearcoatFactor: 1.5 is outside [0, 1]")),
            (
                json!({ "clearcoatFactor": 1, "clearcoatRoughnessFactor": -0.1 }),
                format!("{p}/clearcoatRoughnessFactor: -0.1 is outside [0, 1]"),
            ),
            (
                json!({ "clearcoatFactor": "x" }),
                format!("{p}/clearcoatFactor: expected a number, found \"x\""),
            ),
            (
                json!({ "clearcoatFactor": 1, "clearcoatTexture": { "index": 2 } }),
                format!("{p}/clearcoatTexture/index: 2 is not a texture index (the file has 2 textures)"),
            ),
            (
                json!({ "clearcoatFactor": 1, "clearcoatRoughnessTexture": {} }),
                format!("{p}/clearcoatRoughnessTexture/index: a texture index is required"),
            ),
            (
                json!({ "clearcoatFactor": 1, "clearcoatNormalTexture": { "index": -1 } }),
                format!("{p}/clearcoatNormalTexture/index: -1 is not a texture index (the file has 2 textures)"),
            ),
            (
                json!({ "clearcoatFactor": 1, "clearcoatNormalTexture": { "index": 0, "scale": "big" } }),
                format!("{p}/clearcoatNormalTexture/scale: expected a finite number, found \"big\""),
            ),
            (
                json!({ "clearcoatFactor": 1, "clearcoatTexture": { "index": 0, "texCoord": 0.5 } }),
                format!("{p}/clearcoatTexture/texCoord: expected a non-negative integer, found 0.5"),
            ),
        ];
        for (v, want) in cases {
            assert_eq!(parse_str(v).unwrap_err(), want);
        }
    }
}
