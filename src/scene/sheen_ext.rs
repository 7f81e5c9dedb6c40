//! The `KHR_materials_sheen` glTF extension (Khronos, ratified; `extensions/2.0/Khronos/
//! KHR_materials_sheen/README.md`), read from the material's raw extension JSON because the
//! `gltf` crate does not expose it.
//!
//! Properties (all optional): `sheenColorFactor` (three numbers in [0, 1], default [0, 0, 0]),
//! `sheenColorTexture` (`textureInfo`, RGB, sRGB-encoded), `sheenRoughnessFactor` (default 0, in
//! [0, 1]), `sheenRoughnessTexture` (`textureInfo`, A channel, linear). A colour factor of zero
//! disables the layer, so it gives `None`. Texture infos may carry `KHR_texture_transform`.

use super::ext_json::{number, ExtObject};
use super::material::Sheen;
use super::SceneError;
use glam::Vec3;
use serde_json::Value;
use std::path::Path;

/// Extension name.
pub const NAME: &str = "KHR_materials_sheen";

/// Parses the extension object `ext` found at JSON pointer `pointer` of `file`, whose glTF has
/// `texture_count` textures.
///
/// # Errors
/// A [`SceneError`] naming the JSON path when the object, the colour (not three numbers in
/// [0, 1]), the roughness (not a number in [0, 1]) or a texture info is malformed.
pub fn parse(
    ext: &Value,
    pointer: &str,
    file: &Path,
    texture_count: usize,
) -> Result<Option<Sheen>, SceneError> {
    let o = ExtObject::new(ext, pointer, file, texture_count)?;
    let color = match o.get("sheenColorFactor") {
        None => Vec3::ZERO,
        Some(v) => {
            let key = "sheenColorFactor";
            let Some(a) = v.as_array().filter(|a| a.len() == 3) else {
                return Err(o.err(key, format!("expected three numbers, found {v}")));
            };
            let mut c = [0.0; 3];
            for (i, x) in a.iter().enumerate() {
                c[i] = number(x, &format!("{}/{i}", o.at(key)), file, 0.0, 1.0, "[0, 1]")?;
            }
            Vec3::from_array(c)
        }
    };
    let sheen = Sheen {
        color,
        color_texture: o.texture("sheenColorTexture")?,
        roughness: o.unit("sheenRoughnessFactor", 0.0)?,
        roughness_texture: o.texture("sheenRoughnessTexture")?,
    };
    Ok((sheen.color.max_element() > 0.0).then_some(sheen))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn parse_str(v: Value) -> Result<Option<Sheen>, String> {
        parse(
            &v,
            "/materials/0/extensions/KHR_materials_sheen",
            Path::new("s.gltf"),
            2,
        )
        .map_err(|e| e.to_string())
    }

    #[test]
    fn reads_every_property_and_defaults() {
        let s = parse_str(json!({
            "sheenColorFactor": [0.5, 0.25, 1],
            "sheenColorTexture": { "index": 1, "texCoord": 1 },
            "sheenRoughnessFactor": 0.75,
            "sheenRoughnessTexture": { "index": 0,
                "extensions": { "KHR_texture_transform": { "offset": [0.5, 0] } } }
        }))
        .unwrap()
        .unwrap();
        assert_eq!(s.color, Vec3::new(0.5, 0.25, 1.0));
        assert_eq!(s.roughness, 0.75);
        let t = s.color_texture.unwrap();
        assert_eq!((t.texture, t.tex_coord), (1, 1));
        let r = s.roughness_texture.unwrap();
        assert_eq!(r.texture, 0);
        assert_eq!(r.transform, [[1.0, 0.0, 0.5], [0.0, 1.0, 0.0]]);
        // sheenColorFactor defaults to [0, 0, 0], which disables the layer (the README).
        assert_eq!(
            parse_str(json!({ "sheenRoughnessFactor": 0.3 })).unwrap(),
            None
        );
        assert_eq!(
            parse_str(json!({ "sheenColorFactor": [0, 0, 0] })).unwrap(),
            None
        );
        // Roughness defaults to 0.
        let s = parse_str(json!({ "sheenColorFactor": [0, 0.1, 0] }))
            .unwrap()
            .unwrap();
        assert_eq!(s.roughness, 0.0);
    }

    #[test]
    fn bad_values_name_their_json_path() {
        let p = "s.gltf: /materials/0/extensions/KHR_materials_sheen";
        let cases = [
            (json!([1]), format!("{p}: expected an object, found [1]")),
            (
                json!({ "sheenColorFactor": [1, 1] }),
                format!("{p}/sheenColorFactor: expected three numbers, found [1,1]"),
            ),
            (
                json!({ "sheenColorFactor": [1, 1.5, 0] }),
                format!("{p}/sheenColorFactor/1: 1.5 is outside [0, 1]"),
            ),
            (
                json!({ "sheenColorFactor": [1, "x", 0] }),
                format!("{p}/sheenColorFactor/1: expected a number, found \"x\""),
            ),
            (
                json!({ "sheenColorFactor": [1, 1, 1], "sheenRoughnessFactor": -0.5 }),
                format!("{p}/sheenRoughnessFactor: -0.5 is outside [0, 1]"),
            ),
            (
                json!({ "sheenColorFactor": [1, 1, 1], "sheenColorTexture": { "index": 2 } }),
                format!("{p}/sheenColorTexture/index: 2 is not a texture index (the file has 2 textures)"),
            ),
            (
                json!({ "sheenColorFactor": [1, 1, 1], "sheenRoughnessTexture": 4 }),
                format!("{p}/sheenRoughnessTexture: expected a textureInfo object, found 4"),
            ),
        ];
        for (v, want) in cases {
            assert_eq!(parse_str(v).unwrap_err(), want);
        }
    }
}
