//! The `KHR_materials_iridescence` glTF extension (Khronos, ratified; `extensions/2.0/Khronos/
//! KHR_materials_iridescence/README.md`), read from the material's raw extension JSON because the
//! `gltf` crate does not expose it.
//!
//! Properties (all optional): `iridescenceFactor` (default 0, in [0, 1]), `iridescenceTexture`
//! (`textureInfo`, R channel), `iridescenceIor` (default 1.3, ≥ 1), `iridescenceThicknessMinimum`
//! (default 100 nm, ≥ 0), `iridescenceThicknessMaximum` (default 400 nm, ≥ 0),
//! `iridescenceThicknessTexture` (`textureInfo`, G channel interpolating minimum → maximum; without
//! it the thickness is the maximum). A factor of 0 disables the film, so it gives `None`.

use super::ext_json::ExtObject;
use super::material::Iridescence;
use super::SceneError;
use serde_json::Value;
use std::path::Path;

/// Extension name.
pub const NAME: &str = "KHR_materials_iridescence";

/// Parses the extension object `ext` found at JSON pointer `pointer` of `file`, whose glTF has
/// `texture_count` textures.
///
/// # Errors
/// A [`SceneError`] naming the JSON path when the object, a number (factor outside [0, 1], IOR
/// below 1, a negative or non-finite thickness) or a texture info is malformed.
pub fn parse(
    ext: &Value,
    pointer: &str,
    file: &Path,
    texture_count: usize,
) -> Result<Option<Iridescence>, SceneError> {
    let o = ExtObject::new(ext, pointer, file, texture_count)?;
    // A film thicker than 100 µm interferes at no visible wavelength a renderer could resolve.
    let thickness = |key: &str, default: f32| o.number(key, default, 0.0, 1e5, "[0, 100000] nm");
    let ir = Iridescence {
        factor: o.unit("iridescenceFactor", 0.0)?,
        texture: o.texture("iridescenceTexture")?,
        ior: o.number("iridescenceIor", 1.3, 1.0, 10.0, "[1, 10]")?,
        thickness_min_nm: thickness("iridescenceThicknessMinimum", 100.0)?,
        thickness_max_nm: thickness("iridescenceThicknessMaximum", 400.0)?,
        thickness_texture: o.texture("iridescenceThicknessTexture")?,
    };
    Ok((ir.factor > 0.0).then_some(ir))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn parse_json(v: Value) -> Result<Option<Iridescence>, SceneError> {
        parse(
            &v,
            "/materials/0/extensions/KHR_materials_iridescence",
            Path::new("s.gltf"),
            2,
        )
    }

    #[test]
    fn defaults_follow_the_extension() {
        let ir = parse_json(json!({"iridescenceFactor": 1.0}))
            .unwrap()
            .unwrap();
        assert_eq!(ir.ior, 1.3);
        assert_eq!((ir.thickness_min_nm, ir.thickness_max_nm), (100.0, 400.0));
        assert!(ir.texture.is_none() && ir.thickness_texture.is_none());
        // No factor (default 0): no film.
        assert!(parse_json(json!({"iridescenceIor": 1.8}))
            .unwrap()
            .is_none());
        let t = parse_json(json!({"iridescenceFactor": 0.5, "iridescenceThicknessTexture": {"index": 1, "texCoord": 1}}))
            .unwrap()
            .unwrap();
        let tex = t.thickness_texture.unwrap();
        assert_eq!((tex.texture, tex.tex_coord), (1, 1));
    }

    #[test]
    fn bad_values_name_their_json_path() {
        let cases = [
            (
                json!({"iridescenceFactor": 1.5}),
                "/iridescenceFactor: 1.5 is outside [0, 1]",
            ),
            (
                json!({"iridescenceFactor": 1, "iridescenceIor": 0.5}),
                "/iridescenceIor: 0.5 is outside [1, 10]",
            ),
            (
                json!({"iridescenceFactor": 1, "iridescenceThicknessMaximum": -3}),
                "/iridescenceThicknessMaximum: -3 is outside [0, 100000] nm",
            ),
            (
                json!({"iridescenceFactor": "x"}),
                "/iridescenceFactor: expected a number",
            ),
            (
                json!({"iridescenceFactor": 1, "iridescenceTexture": {"index": 7}}),
                "/iridescenceTexture/index: 7 is not a texture index",
            ),
            (json!([1]), "KHR_materials_iridescence: expected an object"),
        ];
        for (v, expected) in cases {
            let e = parse_json(v).unwrap_err().to_string();
            assert!(
                e.starts_with("s.gltf: /materials/0/extensions/KHR_materials_iridescence"),
                "{e}"
            );
            assert!(e.contains(expected), "{e} lacks {expected}");
        }
    }
}
