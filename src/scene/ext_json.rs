//! Reading glTF extension objects from their raw JSON (for extensions the `gltf` crate does not
//! expose): numbers in a range and `textureInfo`s, each error naming the file and JSON path.

use super::texture::TextureRef;
use super::SceneError;
use serde_json::{Map, Value};
use std::path::Path;

/// A glTF extension object read from its raw JSON: each property by key, every error naming
/// `pointer/key` in `file`. Shared by the material extensions the `gltf` crate does not expose.
pub(super) struct ExtObject<'a> {
    obj: &'a Map<String, Value>,
    pointer: &'a str,
    file: &'a Path,
    texture_count: usize,
}

impl<'a> ExtObject<'a> {
    /// `ext` at `pointer` of `file`, whose glTF has `texture_count` textures.
    pub(super) fn new(
        ext: &'a Value,
        pointer: &'a str,
        file: &'a Path,
        texture_count: usize,
    ) -> Result<Self, SceneError> {
        let obj = ext.as_object().ok_or_else(|| {
            SceneError::new(file, pointer, format!("expected an object, found {ext}"))
        })?;
        Ok(Self {
            obj,
            pointer,
            file,
            texture_count,
        })
    }

    /// The raw value of `key`, if present.
    pub(super) fn get(&self, key: &str) -> Option<&'a Value> {
        self.obj.get(key)
    }

    /// The JSON path of `key`.
    pub(super) fn at(&self, key: &str) -> String {
        format!("{}/{key}", self.pointer)
    }

    /// An error at `key`.
    pub(super) fn err(&self, key: &str, message: String) -> SceneError {
        SceneError::new(self.file, &self.at(key), message)
    }

    /// The number `key` within `lo..=hi` (`range` says so in the error), `default` if absent.
    pub(super) fn number(
        &self,
        key: &str,
        default: f32,
        lo: f64,
        hi: f64,
        range: &str,
    ) -> Result<f32, SceneError> {
        self.get(key).map_or(Ok(default), |v| {
            number(v, &self.at(key), self.file, lo, hi, range)
        })
    }

    /// The number `key` in [0, 1], `default` if absent.
    pub(super) fn unit(&self, key: &str, default: f32) -> Result<f32, SceneError> {
        self.number(key, default, 0.0, 1.0, "[0, 1]")
    }

    /// The `textureInfo` `key`, if present.
    pub(super) fn texture(&self, key: &str) -> Result<Option<TextureRef>, SceneError> {
        Ok(self.texture_with_scale(key, false)?.map(|t| t.0))
    }

    /// The `normalTextureInfo` `key` with its `scale`, if present.
    pub(super) fn normal_texture(
        &self,
        key: &str,
    ) -> Result<Option<(TextureRef, f32)>, SceneError> {
        self.texture_with_scale(key, true)
    }

    fn texture_with_scale(
        &self,
        key: &str,
        normal: bool,
    ) -> Result<Option<(TextureRef, f32)>, SceneError> {
        self.get(key)
            .map(|v| texture_info(v, &self.at(key), self.file, self.texture_count, normal))
            .transpose()
    }
}

/// A JSON number at `at` within `lo..=hi` (`range` says so in the error, e.g. "[0, 1]").
pub(super) fn number(
    v: &Value,
    at: &str,
    file: &Path,
    lo: f64,
    hi: f64,
    range: &str,
) -> Result<f32, SceneError> {
    let x = v
        .as_f64()
        .ok_or_else(|| SceneError::new(file, at, format!("expected a number, found {v}")))?;
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(x as f32)
    } else {
        Err(SceneError::new(file, at, format!("{x} is outside {range}")))
    }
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
