//! The `KHR_materials_clearcoat` glTF extension (Khronos, ratified; `extensions/2.0/Khronos/
//! KHR_materials_clearcoat/README.md`), read from the material's raw extension JSON because the
//! `gltf` crate does not expose it.
//!
//! Properties (all optional): `clearcoatFactor` (default 0, in [0, 1]), `clearcoatTexture`
//! (`textureInfo`, R channel), `clearcoatRoughnessFactor` (default 0, in [0, 1]),
//! `clearcoatRoughnessTexture` (`textureInfo`, G channel), `clearcoatNormalTexture`
//! (`normalTextureInfo`). A factor of 0 disables the layer, so it gives `None`. Texture infos may
//! carry `KHR_texture_transform`.

use super::material::Clearcoat;
use super::texture::TextureRef;
use super::SceneError;
use serde_json::{Map, Value};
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
    let err = |at: &str, msg: String| SceneError::new(file, at, msg);
    let Some(obj) = ext.as_object() else {
        return Err(err(pointer, format!("expected an object, found {ext}")));
    };
    let factor = |key: &str| -> Result<f32, SceneError> {
        match obj.get(key) {
            None => Ok(0.0),
            Some(v) => {
                let at = format!("{pointer}/{key}");
                let x = v
                    .as_f64()
                    .ok_or_else(|| err(&at, format!("expected a number, found {v}")))?;
                if (0.0..=1.0).contains(&x) {
                    Ok(x as f32)
                } else {
                    Err(err(&at, format!("{x} is outside [0, 1]")))
                }
            }
        }
    };
    let texture = |key: &str, normal: bool| -> Result<Option<(TextureRef, f32)>, SceneError> {
        obj.get(key)
            .map(|v| texture_info(v, &format!("{pointer}/{key}"), file, texture_count, normal))
            .transpose()
    };
    let cc = Clearcoat {
        factor: factor("clearcoatFactor")?,
        texture: texture("clearcoatTexture", false)?.map(|t| t.0),
        roughness: factor("clearcoatRoughnessFactor")?,
        roughness_texture: texture("clearcoatRoughnessTexture", false)?.map(|t| t.0),
        normal_texture: texture("clearcoatNormalTexture", true)?,
    };
    Ok((cc.factor > 0.0).then_some(cc))
}

/// A glTF `textureInfo` (or `normalTextureInfo` when `normal`, with its `scale`, default 1).
pub(super) fn texture_info(
    v: &Value,
    pointer: &str,
    file: &Path,
    texture_count: usize,
    normal: bool,
) -> Result<(TextureRef, f32), SceneError> {
    let err = |at: &str, msg: String| SceneError::new(file, at, msg);
    let Some(obj) = v.as_object() else {
        return Err(err(
            pointer,
            format!("expected a textureInfo object, found {v}"),
        ));
    };
    let index_at = format!("{pointer}/index");
    let index = match obj.get("index") {
        None => return Err(err(&index_at, "a texture index is required".into())),
        Some(i) => i
            .as_u64()
            .filter(|&i| (i as usize) < texture_count)
            .ok_or_else(|| {
                err(
                    &index_at,
                    format!(
                        "{i} is not a texture index (the file has {texture_count} texture{})",
                        if texture_count == 1 { "" } else { "s" }
                    ),
                )
            })?,
    };
    let mut r = TextureRef {
        texture: index as usize,
        tex_coord: tex_coord(obj.get("texCoord"), &format!("{pointer}/texCoord"), file)?,
        transform: TextureRef::IDENTITY,
    };
    let scale = match obj.get("scale") {
        Some(s) if normal => s.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
            err(
                &format!("{pointer}/scale"),
                format!("expected a finite number, found {s}"),
            )
        })? as f32,
        _ => 1.0,
    };
    if let Some(t) = obj
        .get("extensions")
        .and_then(Value::as_object)
        .and_then(|e| e.get("KHR_texture_transform"))
    {
        let tp = format!("{pointer}/extensions/KHR_texture_transform");
        let Some(t) = t.as_object() else {
            return Err(err(&tp, format!("expected an object, found {t}")));
        };
        let offset = pair(t, "offset", [0.0, 0.0], &tp, file)?;
        let scale_uv = pair(t, "scale", [1.0, 1.0], &tp, file)?;
        let rotation = match t.get("rotation") {
            None => 0.0,
            Some(x) => x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                err(
                    &format!("{tp}/rotation"),
                    format!("expected a finite number, found {x}"),
                )
            })? as f32,
        };
        r.transform = TextureRef::transform_from(offset, rotation, scale_uv);
        if let Some(tc) = t.get("texCoord") {
            r.tex_coord = tex_coord(Some(tc), &format!("{tp}/texCoord"), file)?;
        }
    }
    Ok((r, scale))
}

/// `texCoord`: a non-negative integer (default 0).
fn tex_coord(v: Option<&Value>, pointer: &str, file: &Path) -> Result<u32, SceneError> {
    match v {
        None => Ok(0),
        Some(v) => v
            .as_u64()
            .and_then(|x| u32::try_from(x).ok())
            .ok_or_else(|| {
                SceneError::new(
                    file,
                    pointer,
                    format!("expected a non-negative integer, found {v}"),
                )
            }),
    }
}

/// A two-number array property of `KHR_texture_transform`.
fn pair(
    t: &Map<String, Value>,
    key: &str,
    default: [f32; 2],
    pointer: &str,
    file: &Path,
) -> Result<[f32; 2], SceneError> {
    let Some(v) = t.get(key) else {
        return Ok(default);
    };
    let xs: Option<Vec<f32>> = v.as_array().and_then(|a| {
        a.iter()
            .map(|x| x.as_f64().filter(|x| x.is_finite()).map(|x| x as f32))
            .collect()
    });
    match xs.as_deref() {
        Some(&[a, b]) => Ok([a, b]),
        _ => Err(SceneError::new(
            file,
            &format!("{pointer}/{key}"),
            format!("expected two finite numbers, found {v}"),
        )),
    }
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
