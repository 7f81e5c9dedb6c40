//! The `KHR_materials_variants` glTF extension (Khronos, ratified; `extensions/2.0/Khronos/
//! KHR_materials_variants/README.md`): named alternative materials for the same geometry — a shoe
//! in three colourways, a sofa in velvet or leather.
//!
//! The root object lists the variants (`variants: [{ "name": … }]`); a mesh primitive's
//! `mappings: [{ "material": m, "variants": [v, …] }]` says which material it takes in which
//! variant. Without a selected variant every primitive keeps its own `material` (the extension's
//! default). [`Scene::select_variant`](super::Scene::select_variant) re-points the triangles of
//! each mapped primitive instance; all materials are loaded either way.

use super::SceneError;
use serde_json::Value;
use std::ops::Range;
use std::path::Path;

/// Extension name.
pub const NAME: &str = "KHR_materials_variants";

/// The triangles one instanced primitive contributed and its variant mappings.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantMapping {
    /// The primitive instance's triangles (indices into `Scene::triangles`).
    pub triangles: Range<u32>,
    /// `(material index, variant indices)` per mapping of the primitive.
    pub choices: Vec<(u32, Vec<u32>)>,
}

/// The variant names of the root extension object `ext` (at `/extensions/KHR_materials_variants`).
///
/// # Errors
/// A [`SceneError`] naming the JSON path when `variants` is missing, not an array, or a variant
/// has no string `name`.
pub fn variant_names(ext: &Value, file: &Path) -> Result<Vec<String>, SceneError> {
    let pointer = format!("/extensions/{NAME}/variants");
    let list = ext
        .get("variants")
        .and_then(Value::as_array)
        .ok_or_else(|| {
            SceneError::new(file, &pointer, "expected an array of variants".to_owned())
        })?;
    list.iter()
        .enumerate()
        .map(|(i, v)| {
            v.get("name")
                .and_then(Value::as_str)
                .map(str::to_owned)
                .ok_or_else(|| {
                    SceneError::new(
                        file,
                        &format!("{pointer}/{i}/name"),
                        format!("expected a variant name (a string), found {v}"),
                    )
                })
        })
        .collect()
}

/// The `(material, variants)` mappings of a primitive's extension object `ext` at `pointer`, in
/// a file with `material_count` materials and `variant_count` variants.
///
/// # Errors
/// A [`SceneError`] naming the JSON path when `mappings` is not an array of objects with a
/// material index and a non-empty array of variant indices in range.
pub fn mappings(
    ext: &Value,
    pointer: &str,
    file: &Path,
    material_count: usize,
    variant_count: usize,
) -> Result<Vec<(u32, Vec<u32>)>, SceneError> {
    let err = |at: &str, msg: String| SceneError::new(file, at, msg);
    let at = format!("{pointer}/mappings");
    let list = ext
        .get("mappings")
        .and_then(Value::as_array)
        .ok_or_else(|| err(&at, "expected an array of mappings".to_owned()))?;
    let index = |v: Option<&Value>, at: &str, count: usize, what: &str| {
        v.and_then(Value::as_u64)
            .filter(|&i| (i as usize) < count)
            .map(|i| i as u32)
            .ok_or_else(|| {
                err(
                    at,
                    format!(
                        "expected {what} index below {count}, found {}",
                        v.map_or_else(|| "nothing".to_owned(), Value::to_string)
                    ),
                )
            })
    };
    list.iter()
        .enumerate()
        .map(|(k, m)| {
            let at = format!("{at}/{k}");
            let material = index(
                m.get("material"),
                &format!("{at}/material"),
                material_count,
                "a material",
            )?;
            let variants = m
                .get("variants")
                .and_then(Value::as_array)
                .filter(|a| !a.is_empty())
                .ok_or_else(|| {
                    err(
                        &format!("{at}/variants"),
                        "expected a non-empty array of variant indices".to_owned(),
                    )
                })?
                .iter()
                .enumerate()
                .map(|(j, v)| {
                    index(
                        Some(v),
                        &format!("{at}/variants/{j}"),
                        variant_count,
                        "a variant",
                    )
                })
                .collect::<Result<Vec<u32>, _>>()?;
            Ok((material, variants))
        })
        .collect()
}
