//! The `EXT_mesh_gpu_instancing` glTF extension (Khronos vendor extension, ratified;
//! `extensions/2.0/Vendor/EXT_mesh_gpu_instancing/README.md` in the Khronos glTF repository):
//! one node draws its mesh N times, each instance placed by its own translation, rotation and
//! scale.
//!
//! - A node with a mesh carries `extensions.EXT_mesh_gpu_instancing.attributes`, a map from
//!   `TRANSLATION` (VEC3 FLOAT), `ROTATION` (VEC4 FLOAT, normalized BYTE or normalized SHORT; a
//!   unit quaternion x, y, z, w) and `SCALE` (VEC3 FLOAT) — each optional — and from
//!   application-specific attributes prefixed with `_` to accessors. "All attribute accessors in
//!   a given node **must** have the same `count`", N.
//! - Instance i's transform is `Tᵢ · Rᵢ · Sᵢ` (an absent attribute is the identity), applied in
//!   the node's space: `WorldPosition = NodeWorldXform · InstanceXform · VertexPosition`
//!   (column vectors). "When instancing is used on the node, the non-instanced version of the
//!   mesh should not be rendered": the mesh appears N times, never N + 1.
//! - Only the mesh is instanced: the node's light, camera and children are placed once, by the
//!   node's own transform.
//!
//! unweave flattens every instance to world-space triangles exactly as it does a separately
//! placed node (normals by the inverse transpose, tangents by the 3×3, winding flipped under a
//! mirroring instance, the primitive's `KHR_materials_variants` mappings for every instance),
//! so the memory check and the triangle counts see N × the mesh's triangles. Custom `_`
//! attributes are checked (an accessor, the common count) but not read.
//!
//! Decisions where the extension is silent:
//! - "There is no defined behavior for a node with this extension that doesn't also have a
//!   mesh": such a node is loaded as if it had no extension, with a warning.
//! - Skinned and instanced: the extension does not say whether the instance transform applies
//!   before or after the joints (a skinned mesh ignores its node's transform, glTF 2.0
//!   §3.7.3.2), and engines differ; such a node is refused rather than drawn one way silently.
//! - ROTATION must be a unit quaternion like a node's `rotation`: |‖q‖ − 1| up to
//!   [`super::precheck::UNIT_QUATERNION_TOLERANCE`] for FLOAT; a normalized integer quaternion
//!   rounded to the nearest code is off by at most half a step per component, so by 1/s in length
//!   (s = 127 for BYTE, 32767 for SHORT), which is added to the tolerance. Each quaternion is
//!   renormalised before use, so rounding never scales an instance.

use super::accessor::{self, Buffers};
use super::precheck::{type_name, UNIT_QUATERNION_TOLERANCE};
use super::SceneError;
use glam::{Mat4, Quat, Vec3};
use gltf::accessor::DataType;
use serde_json::Value;
use std::path::Path;

/// Extension name.
pub const NAME: &str = "EXT_mesh_gpu_instancing";

/// An accessor's (type, componentType, normalized).
type AccessorType = (&'static str, u64, bool);

/// The instance transform attributes and the accessor types each may have (the extension's
/// table).
const TRANSFORM_ATTRIBUTES: [(&str, &[AccessorType]); 3] = [
    ("TRANSLATION", &[("VEC3", FLOAT, false)]),
    (
        "ROTATION",
        &[
            ("VEC4", FLOAT, false),
            ("VEC4", BYTE, true),
            ("VEC4", SHORT, true),
        ],
    ),
    ("SCALE", &[("VEC3", FLOAT, false)]),
];
const FLOAT: u64 = 5126;
const BYTE: u64 = 5120;
const SHORT: u64 = 5122;

/// The JSON pointer of node `node`'s extension object.
fn pointer(node: usize) -> String {
    format!("/nodes/{node}/extensions/{NAME}")
}

/// Checks every node's extension object in the document `root` before the `gltf` crate reads
/// it: an object whose `attributes` map at least one name to an accessor, the transform
/// attributes of the types the extension allows, every accessor with the same count, and no
/// skin on the node.
///
/// # Errors
/// The first problem, with its JSON pointer.
pub(super) fn check(root: &Value, file: &Path) -> Result<(), SceneError> {
    let err = |at: &str, m: String| SceneError::new(file, at, m);
    let accessors = root.get("accessors").and_then(Value::as_array);
    let accessor_count = accessors.map_or(0, Vec::len);
    let nodes = root.get("nodes").and_then(Value::as_array);
    for (i, node) in nodes.into_iter().flatten().enumerate() {
        let Some(ext) = node.pointer(&format!("/extensions/{NAME}")) else {
            continue;
        };
        let p = pointer(i);
        let Some(ext) = ext.as_object() else {
            return Err(err(&p, format!("expected an object, found {ext}")));
        };
        let ap = format!("{p}/attributes");
        let attributes = match ext.get("attributes") {
            None => {
                return Err(err(
                    &ap,
                    "is required: an object mapping TRANSLATION, ROTATION and SCALE to accessors"
                        .into(),
                ))
            }
            Some(a) => a.as_object().filter(|a| !a.is_empty()).ok_or_else(|| {
                err(
                    &ap,
                    format!("expected an object mapping at least one of TRANSLATION, ROTATION and SCALE to an accessor, found {a}"),
                )
            })?,
        };
        if node.get("skin").is_some() {
            return Err(err(
                &p,
                format!(
                    "the node is skinned (/nodes/{i}/skin); {NAME} does not define whether instance transforms apply before or after the joints, so instanced skinned meshes are not supported"
                ),
            ));
        }
        // (name, accessor, count) of the first attribute, for the common count.
        let mut first: Option<(&str, usize, u64)> = None;
        for (name, v) in attributes {
            let at = format!("{ap}/{name}");
            let a = v
                .as_u64()
                .filter(|&a| (a as usize) < accessor_count)
                .ok_or_else(|| {
                    err(
                        &at,
                        format!(
                            "{v} is not an index into `accessors` ({accessor_count} {})",
                            if accessor_count == 1 {
                                "entry"
                            } else {
                                "entries"
                            }
                        ),
                    )
                })? as usize;
            let acc = &root["accessors"][a];
            let (ct, ty, normalized) = (
                acc["componentType"].as_u64().unwrap_or(0),
                acc["type"].as_str().unwrap_or(""),
                acc["normalized"].as_bool().unwrap_or(false),
            );
            if let Some((_, allowed)) = TRANSFORM_ATTRIBUTES.iter().find(|(n, _)| n == name) {
                if !allowed.contains(&(ty, ct, normalized)) {
                    let expected: Vec<String> = allowed
                        .iter()
                        .map(|&(t, ct, n)| type_name(t, ct, n))
                        .collect();
                    return Err(err(
                        &at,
                        format!(
                            "`/accessors/{a}` is {}; {name} must be {} ({NAME})",
                            type_name(ty, ct, normalized),
                            expected.join(" or ")
                        ),
                    ));
                }
            }
            let count = acc["count"].as_u64().unwrap_or(0);
            match first {
                None => first = Some((name, a, count)),
                Some((first_name, fa, fc)) if fc != count => {
                    return Err(err(
                        &at,
                        format!(
                            "`/accessors/{a}` has {count} elements but {first_name} (`/accessors/{fa}`) has {fc}; all instance attributes of a node must have the same count ({NAME})"
                        ),
                    ))
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}

/// The number of instances `node` draws its mesh with: the common count of its attributes
/// (checked by [`check`]), or 1 without the extension.
#[must_use]
pub(super) fn instance_count(node: &gltf::Node<'_>, document: &gltf::Document) -> u64 {
    node.extension_value(NAME)
        .and_then(|ext| ext.get("attributes"))
        .and_then(Value::as_object)
        .and_then(|a| a.values().next())
        .and_then(Value::as_u64)
        .and_then(|a| document.accessors().nth(a as usize))
        .map_or(1, |a| a.count() as u64)
}

/// The elements of one instance attribute.
struct Elements<const N: usize> {
    /// Its accessor's index.
    accessor: usize,
    values: Vec<[f32; N]>,
    component: DataType,
}

/// The elements of the `name` accessor of `attributes` (at `at`) as `N`-vectors, or None when
/// the node has no such attribute.
fn read<const N: usize>(
    attributes: &serde_json::Map<String, Value>,
    name: &str,
    at: &str,
    document: &gltf::Document,
    buffers: Buffers<'_>,
) -> Result<Option<Elements<N>>, SceneError> {
    let Some(index) = attributes.get(name).and_then(Value::as_u64) else {
        return Ok(None);
    };
    let a = document.accessors().nth(index as usize).ok_or_else(|| {
        SceneError::new(
            buffers.file,
            at,
            format!("{index} is not an index into `accessors`"),
        )
    })?;
    let flat = accessor::read_f32(&a, buffers)?;
    let values: Vec<[f32; N]> = flat
        .chunks_exact(N)
        .map(|c| std::array::from_fn(|k| c[k]))
        .collect();
    if let Some(k) = values.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
        return Err(SceneError::new(
            buffers.file,
            at,
            format!(
                "instance {k} of `/accessors/{index}` is not finite ({:?})",
                values[k]
            ),
        ));
    }
    Ok(Some(Elements {
        accessor: index as usize,
        values,
        component: a.data_type(),
    }))
}

/// The instance transforms `Tᵢ · Rᵢ · Sᵢ` of `node` (in the node's space), or None when it has
/// no `EXT_mesh_gpu_instancing` (whose structure [`check`] has checked).
///
/// # Errors
/// An accessor that does not read (see `accessor`), a non-finite element, or a ROTATION that is
/// not a unit quaternion, each naming `/nodes/N/extensions/EXT_mesh_gpu_instancing/attributes/…`.
pub(super) fn transforms(
    node: &gltf::Node<'_>,
    document: &gltf::Document,
    buffers: Buffers<'_>,
) -> Result<Option<Vec<Mat4>>, SceneError> {
    let Some(ext) = node.extension_value(NAME) else {
        return Ok(None);
    };
    let ap = format!("{}/attributes", pointer(node.index()));
    let empty = serde_json::Map::new();
    let attributes = ext
        .get("attributes")
        .and_then(Value::as_object)
        .unwrap_or(&empty);
    let at = |name: &str| format!("{ap}/{name}");
    let translations = read::<3>(
        attributes,
        "TRANSLATION",
        &at("TRANSLATION"),
        document,
        buffers,
    )?;
    let rotations = read::<4>(attributes, "ROTATION", &at("ROTATION"), document, buffers)?;
    let scales = read::<3>(attributes, "SCALE", &at("SCALE"), document, buffers)?;
    let count = instance_count(node, document) as usize;
    let mut quats = Vec::new();
    if let Some(r) = &rotations {
        let (index, values) = (r.accessor, &r.values);
        let step = match r.component {
            DataType::I8 => 1.0 / 127.0,
            DataType::I16 => 1.0 / 32767.0,
            _ => 0.0,
        };
        let tolerance = UNIT_QUATERNION_TOLERANCE + step;
        quats.reserve(values.len());
        for (k, q) in values.iter().enumerate() {
            let length = q
                .iter()
                .map(|&x| f64::from(x) * f64::from(x))
                .sum::<f64>()
                .sqrt();
            if (length - 1.0).abs() > tolerance {
                return Err(SceneError::new(
                    buffers.file,
                    &at("ROTATION"),
                    format!(
                        "instance {k} of `/accessors/{index}` is {q:?}, of length {length:.6}; a unit quaternion (x, y, z, w) is expected (|length − 1| ≤ {tolerance:.6})"
                    ),
                ));
            }
            quats.push(Quat::from_array(*q).normalize());
        }
    }
    let element = |v: &Option<Elements<3>>, k: usize, default: Vec3| {
        v.as_ref()
            .and_then(|e| e.values.get(k))
            .map_or(default, |&e| Vec3::from_array(e))
    };
    Ok(Some(
        (0..count)
            .map(|k| {
                Mat4::from_scale_rotation_translation(
                    element(&scales, k, Vec3::ONE),
                    quats.get(k).copied().unwrap_or(Quat::IDENTITY),
                    element(&translations, k, Vec3::ZERO),
                )
            })
            .collect(),
    ))
}
