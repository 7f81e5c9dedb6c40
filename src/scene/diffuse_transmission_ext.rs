//! The `KHR_materials_diffuse_transmission` glTF extension (Khronos; `extensions/2.0/Khronos/
//! KHR_materials_diffuse_transmission/README.md`, 2024), read from the material's raw extension
//! JSON because the `gltf` crate does not expose it.
//!
//! Properties (all optional): `diffuseTransmissionFactor` (default 0, in [0, 1]),
//! `diffuseTransmissionTexture` (`textureInfo`, A channel, linear),
//! `diffuseTransmissionColorFactor` (three numbers in [0, 1], default [1, 1, 1]),
//! `diffuseTransmissionColorTexture` (`textureInfo`, RGB, sRGB-encoded). A factor of 0 disables
//! the effect (`diffuseTransmission = factor × texture.a`), so it gives `None`. Texture infos may
//! carry `KHR_texture_transform`.

use super::ext_json::{number, ExtObject};
use super::material::DiffuseTransmission;
use super::SceneError;
use glam::Vec3;
use serde_json::Value;
use std::path::Path;

/// Extension name.
pub const NAME: &str = "KHR_materials_diffuse_transmission";

/// Parses the extension object `ext` found at JSON pointer `pointer` of `file`, whose glTF has
/// `texture_count` textures.
///
/// # Errors
/// A [`SceneError`] naming the JSON path when the object, the factor (not a number in [0, 1]),
/// the colour (not three numbers in [0, 1]) or a texture info is malformed.
pub fn parse(
    ext: &Value,
    pointer: &str,
    file: &Path,
    texture_count: usize,
) -> Result<Option<DiffuseTransmission>, SceneError> {
    let o = ExtObject::new(ext, pointer, file, texture_count)?;
    let key = "diffuseTransmissionColorFactor";
    let color = match o.get(key) {
        None => Vec3::ONE,
        Some(v) => {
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
    let dt = DiffuseTransmission {
        factor: o.unit("diffuseTransmissionFactor", 0.0)?,
        texture: o.texture("diffuseTransmissionTexture")?,
        color,
        color_texture: o.texture("diffuseTransmissionColorTexture")?,
    };
    Ok((dt.factor > 0.0).then_some(dt))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn parse_str(v: Value) -> Result<Option<DiffuseTransmission>, String> {
        parse(
            &v,
            "/materials/0/extensions/KHR_materials_diffuse_transmission",
            Path::new("s.gltf"),
            2,
        )
        .map_err(|e| e.to_string())
    }

    #[test]
    fn reads_every_property_and_defaults() {
        let dt = parse_str(json!({
            "diffuseTransmissionFactor": 0.25,
            "diffuseTransmissionTexture": { "index": 1, "texCoord": 1 },
            "diffuseTransmissionColorFactor": [1.0, 0.9, 0.85],
            "diffuseTransmissionColorTexture": { "index": 0,
                "extensions": { "KHR_texture_transform": { "offset": [0.5, 0] } } }
        }))
        .unwrap()
        .unwrap();
        assert_eq!(dt.factor, 0.25);
        assert_eq!(dt.color, Vec3::new(1.0, 0.9, 0.85));
        let t = dt.texture.unwrap();
        assert_eq!((t.texture, t.tex_coord), (1, 1));
        let c = dt.color_texture.unwrap();
        assert_eq!(c.texture, 0);
        assert_eq!(c.transform, [[1.0, 0.0, 0.5], [0.0, 1.0, 0.0]]);
        // The colour defaults to white (the README's table).
        let dt = parse_str(json!({ "diffuseTransmissionFactor": 1 }))
            .unwrap()
            .unwrap();
        assert_eq!(dt.color, Vec3::ONE);
        assert!(dt.texture.is_none() && dt.color_texture.is_none());
        // The factor defaults to 0, which disables the effect.
        assert_eq!(
            parse_str(json!({ "diffuseTransmissionColorFactor": [1, 0, 0] })).unwrap(),
            None
        );
        assert_eq!(
            parse_str(json!({ "diffuseTransmissionFactor": 0 })).unwrap(),
            None
        );
    }

    #[test]
    fn bad_values_name_their_json_path() {
        let p = "s.gltf: /materials/0/extensions/KHR_materials_diffuse_transmission";
        let cases = [
            (json!(0.5), format!("{p}: expected an object, found 0.5")),
            (
                json!({ "diffuseTransmissionFactor": 1.5 }),
                format!("{p}/diffuseTransmissionFactor: 1.5 is outside [0, 1]"),
            ),
            (
                json!({ "diffuseTransmissionFactor": -0.25 }),
                format!("{p}/diffuseTransmissionFactor: -0.25 is outside [0, 1]"),
            ),
            (
                json!({ "diffuseTransmissionFactor": "half" }),
                format!("{p}/diffuseTransmissionFactor: expected a number, found \"half\""),
            ),
            (
                json!({ "diffuseTransmissionFactor": 1, "diffuseTransmissionColorFactor": [1, 1] }),
                format!("{p}/diffuseTransmissionColorFactor: expected three numbers, found [1,1]"),
            ),
            (
                json!({ "diffuseTransmissionFactor": 1, "diffuseTransmissionColorFactor": 0.5 }),
                format!("{p}/diffuseTransmissionColorFactor: expected three numbers, found 0.5"),
            ),
            (
                json!({ "diffuseTransmissionFactor": 1, "diffuseTransmissionColorFactor": [1, 2, 0] }),
                format!("{p}/diffuseTransmissionColorFactor/1: 2 is outside [0, 1]"),
            ),
            (
                json!({ "diffuseTransmissionFactor": 1, "diffuseTransmissionColorFactor": [1, null, 0] }),
                format!("{p}/diffuseTransmissionColorFactor/1: expected a number, found null"),
            ),
            (
                json!({ "diffuseTransmissionFactor": 1, "diffuseTransmissionTexture": { "index": 2 } }),
                format!("{p}/diffuseTransmissionTexture/index: 2 is not a texture index (the file has 2 textures)"),
            ),
            (
                json!({ "diffuseTransmissionFactor": 1, "diffuseTransmissionColorTexture": { "texCoord": 0 } }),
                format!("{p}/diffuseTransmissionColorTexture/index: a texture index is required"),
            ),
            (
                json!({ "diffuseTransmissionFactor": 1, "diffuseTransmissionColorTexture": [0] }),
                format!("{p}/diffuseTransmissionColorTexture: expected a textureInfo object, found [0]"),
            ),
        ];
        for (v, want) in cases {
            assert_eq!(parse_str(v).unwrap_err(), want);
        }
    }
}
