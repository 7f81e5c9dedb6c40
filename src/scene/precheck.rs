//! Structural checks of a glTF document's JSON before the `gltf` crate reads it.
//!
//! The `gltf` crate (1.4) trusts some references and types that its validation does not cover
//! and panics on them (an attribute naming a missing accessor, float indices, an image with
//! neither `uri` nor `bufferView`, a truncated GLB header; found by `tests/fuzz_gltf.rs`). Every
//! such reference is checked here first, so a malformed file gets a one-line error with its JSON
//! path instead.

use super::SceneError;
use serde_json::Value;
use std::path::Path;

const FLOAT: u64 = 5126;
const UNSIGNED_BYTE: u64 = 5121;
const UNSIGNED_SHORT: u64 = 5123;
const UNSIGNED_INT: u64 = 5125;
const BYTE: u64 = 5120;
const SHORT: u64 = 5122;
const QUANTIZATION: &str = super::gltf_loader::MESH_QUANTIZATION;

/// Largest |‖q‖ − 1| of a rotation quaternion (a node's `rotation`, an instance's ROTATION):
/// a quaternion off unit length by δ scales what it rotates by about 1 + 2δ.
pub(super) const UNIT_QUATERNION_TOLERANCE: f64 = 1e-3;

/// `n` and `noun`, plural unless n = 1 (`2 weights`, `1 joint`, `3 matrices`).
pub(super) fn counted(n: usize, noun: &str) -> String {
    match (n, noun) {
        (1, _) => format!("1 {noun}"),
        (_, "matrix") => format!("{n} matrices"),
        _ => format!("{n} {noun}s"),
    }
}

/// glTF's name of a component type.
fn component_name(ct: u64) -> String {
    match ct {
        BYTE => "BYTE".into(),
        UNSIGNED_BYTE => "UNSIGNED_BYTE".into(),
        SHORT => "SHORT".into(),
        UNSIGNED_SHORT => "UNSIGNED_SHORT".into(),
        UNSIGNED_INT => "UNSIGNED_INT".into(),
        FLOAT => "FLOAT".into(),
        other => format!("component type {other}"),
    }
}

/// The (type, componentType, normalized) an attribute the renderer reads may have: glTF 2.0
/// §3.7.2.1, or with `quantized` the table of `KHR_mesh_quantization` ("Extending Mesh
/// Attributes"). None for attributes the renderer does not read.
fn attribute_types(name: &str, quantized: bool) -> Option<Vec<(&'static str, u64, bool)>> {
    let float = |t| vec![(t, FLOAT, false)];
    let integers = |t, normalized: &[bool]| {
        let mut v = float(t);
        for ct in [BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT] {
            for &n in normalized {
                v.push((t, ct, n));
            }
        }
        v
    };
    let signed_normalized = |t| vec![(t, FLOAT, false), (t, BYTE, true), (t, SHORT, true)];
    Some(match (name, quantized) {
        ("POSITION", false) | ("NORMAL", false) => float("VEC3"),
        ("TANGENT", false) => float("VEC4"),
        ("POSITION", true) => integers("VEC3", &[false, true]),
        ("NORMAL", true) => signed_normalized("VEC3"),
        ("TANGENT", true) => signed_normalized("VEC4"),
        (n, false) if n.starts_with("TEXCOORD_") => vec![
            ("VEC2", FLOAT, false),
            ("VEC2", UNSIGNED_BYTE, true),
            ("VEC2", UNSIGNED_SHORT, true),
        ],
        (n, true) if n.starts_with("TEXCOORD_") => integers("VEC2", &[false, true]),
        // §3.7.2.1; KHR_mesh_quantization does not extend it. COLOR_1… are not read.
        ("COLOR_0", _) => ["VEC3", "VEC4"]
            .into_iter()
            .flat_map(|t| {
                [
                    (t, FLOAT, false),
                    (t, UNSIGNED_BYTE, true),
                    (t, UNSIGNED_SHORT, true),
                ]
            })
            .collect(),
        // §3.7.3.3; KHR_mesh_quantization does not extend them.
        (n, _) if n.starts_with("JOINTS_") => {
            vec![
                ("VEC4", UNSIGNED_BYTE, false),
                ("VEC4", UNSIGNED_SHORT, false),
            ]
        }
        (n, _) if n.starts_with("WEIGHTS_") => vec![
            ("VEC4", FLOAT, false),
            ("VEC4", UNSIGNED_BYTE, true),
            ("VEC4", UNSIGNED_SHORT, true),
        ],
        _ => return None,
    })
}

/// The glTF 2.0 section that lists the types of attribute `name`.
fn attribute_section(name: &str) -> &'static str {
    if name.starts_with("JOINTS_") || name.starts_with("WEIGHTS_") {
        "§3.7.3.3"
    } else {
        "§3.7.2.1"
    }
}

/// The (type, componentType, normalized) a morph target displacement the renderer applies may
/// have: glTF 2.0 §3.7.2.2, or with `quantized` the "Extending Morph Target Attributes" table of
/// `KHR_mesh_quantization` (which extends POSITION, NORMAL and TANGENT only). None for target
/// attributes the renderer does not apply (TEXCOORD_2…, COLOR_1…, custom `_` ones).
fn target_types(name: &str, quantized: bool) -> Option<Vec<(&'static str, u64, bool)>> {
    let mut v = vec![("VEC3", FLOAT, false)];
    // TEXCOORD_n and COLOR_n deltas: float, or any normalized 8- or 16-bit integer (§3.7.2.2).
    let deltas = |ty: &'static str| {
        [
            (ty, FLOAT, false),
            (ty, BYTE, true),
            (ty, SHORT, true),
            (ty, UNSIGNED_BYTE, true),
            (ty, UNSIGNED_SHORT, true),
        ]
    };
    match name {
        "POSITION" | "NORMAL" | "TANGENT" if quantized => {
            v.extend([("VEC3", BYTE, true), ("VEC3", SHORT, true)]);
            if name == "POSITION" {
                v.extend([("VEC3", BYTE, false), ("VEC3", SHORT, false)]);
            }
        }
        "POSITION" | "NORMAL" | "TANGENT" => {}
        "TEXCOORD_0" | "TEXCOORD_1" => v = deltas("VEC2").to_vec(),
        "COLOR_0" => v = [deltas("VEC3"), deltas("VEC4")].concat(),
        _ => return None,
    }
    Some(v)
}

/// For each primitive (by mesh and primitive index) with morph targets, per target the accessors
/// of its TEXCOORD_0, TEXCOORD_1 and COLOR_0 displacements (the `gltf` crate's `MorphTarget`
/// names only POSITION, NORMAL and TANGENT). Indices are checked by [`check`].
#[must_use]
pub fn extra_target_accessors(
    root: &Value,
) -> std::collections::HashMap<(usize, usize), Vec<[Option<usize>; 3]>> {
    let mut out = std::collections::HashMap::new();
    for (m, mesh) in each(root, "meshes") {
        for (k, prim) in each(mesh, "primitives") {
            let targets: Vec<[Option<usize>; 3]> = each(prim, "targets")
                .map(|(_, t)| {
                    ["TEXCOORD_0", "TEXCOORD_1", "COLOR_0"]
                        .map(|name| t.get(name).and_then(Value::as_u64).map(|i| i as usize))
                })
                .collect();
            if targets.iter().flatten().any(Option::is_some) {
                out.insert((m, k), targets);
            }
        }
    }
    out
}

/// `(type, componentType, normalized)` as glTF names it, e.g. `VEC3 normalized BYTE`.
pub(super) fn type_name(ty: &str, ct: u64, normalized: bool) -> String {
    format!(
        "{ty} {}{}",
        if normalized { "normalized " } else { "" },
        component_name(ct)
    )
}

/// The JSON chunk of a GLB, after checking its header and chunk lengths (glTF 2.0 §4.4).
///
/// # Errors
/// A message for a header or chunk that does not fit the file.
pub fn glb_json<'a>(bytes: &'a [u8], file: &Path) -> Result<&'a [u8], SceneError> {
    let err = |m: String| SceneError::new(file, "", format!("not a valid GLB file: {m}"));
    let u32_at = |o: usize| {
        bytes
            .get(o..o + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    if bytes.len() < 20 {
        return Err(err(format!(
            "{} bytes is shorter than the 12-byte header and a chunk",
            bytes.len()
        )));
    }
    if u32_at(4) != Some(2) {
        return Err(err(format!(
            "version {} (expected 2)",
            u32_at(4).unwrap_or(0)
        )));
    }
    let length = u32_at(8).unwrap_or(0);
    if length < 20 || length > bytes.len() {
        return Err(err(format!(
            "the header says {length} bytes but the file has {}",
            bytes.len()
        )));
    }
    let chunk = u32_at(12).unwrap_or(0);
    if u32_at(16) != Some(0x4E4F_534A) || 20 + chunk > length {
        return Err(err(format!(
            "the first chunk must be JSON and fit the file ({chunk} bytes declared)"
        )));
    }
    if chunk % 4 != 0 && 20 + chunk < length {
        return Err(err(format!(
            "the JSON chunk is {chunk} bytes, not a multiple of 4, and chunks follow it; glTF 2.0 §4.4.3 pads every chunk to a 4-byte boundary (the JSON chunk with spaces), so the next chunk cannot be found"
        )));
    }
    let mut offset = 20 + ((chunk + 3) & !3);
    let mut bin_chunks = 0;
    while offset + 8 <= length {
        let n = u32_at(offset).unwrap_or(0);
        if offset + 8 + n > length {
            return Err(err(format!(
                "a chunk at byte {offset} declares {n} bytes past the end of the file"
            )));
        }
        // glTF 2.0 §4.4.3: one JSON chunk, first; at most one BIN chunk.
        match bytes.get(offset + 4..offset + 8) {
            Some(b"JSON") => {
                return Err(err(format!(
                    "a second JSON chunk at byte {offset} (a GLB has exactly one)"
                )))
            }
            Some(b"BIN\0") if bin_chunks > 0 => {
                return Err(err(format!(
                    "a second BIN chunk at byte {offset} (a GLB has at most one)"
                )))
            }
            Some(b"BIN\0") => bin_chunks += 1,
            _ => {}
        }
        offset += 8 + ((n + 3) & !3);
    }
    Ok(&bytes[20..20 + chunk])
}

/// The declared length of a GLB's first BIN chunk, bytes; None for a file that is not a GLB or
/// has none. Call after [`glb_json`], which checks the header and the chunk lengths.
#[must_use]
pub fn glb_bin_length(bytes: &[u8]) -> Option<usize> {
    if !bytes.starts_with(b"glTF") {
        return None;
    }
    let u32_at = |o: usize| {
        bytes
            .get(o..o + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    let length = u32_at(8)?.min(bytes.len());
    let mut offset = 12;
    while offset + 8 <= length {
        let n = u32_at(offset)?;
        if bytes.get(offset + 4..offset + 8) == Some(b"BIN\0") {
            return Some(n);
        }
        offset += 8 + ((n + 3) & !3);
    }
    None
}

/// A GLB the `gltf` crate can read: when the chunk after JSON is of a type other than BIN
/// (glTF 2.0 §4.4.3.1: "client implementations MUST ignore chunks with unknown types"; the crate
/// fails with "unknown chunk type" on one there), the file rebuilt from its JSON chunk and its
/// first BIN chunk, if any; otherwise the bytes as they are (the crate already ignores chunks
/// after BIN). Call after [`glb_json`], which checks the header and the chunk lengths.
#[must_use]
pub fn glb_known_chunks(bytes: &[u8]) -> std::borrow::Cow<'_, [u8]> {
    const BIN: &[u8] = b"BIN\0";
    let u32_at = |o: usize| {
        bytes
            .get(o..o + 4)
            .map_or(0, |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    let length = u32_at(8).min(bytes.len());
    // (offset, padded size incl. the 8-byte chunk header, type) of every chunk.
    let mut chunks = Vec::new();
    let mut offset = 12;
    while offset + 8 <= length {
        let size = (8 + ((u32_at(offset) + 3) & !3)).min(length - offset);
        chunks.push((offset, size, &bytes[offset + 4..offset + 8]));
        offset += size;
    }
    if chunks.len() < 2 || chunks[1].2 == BIN {
        return std::borrow::Cow::Borrowed(bytes);
    }
    let mut out = bytes[..12].to_vec();
    let keep = std::iter::once(chunks[0]).chain(chunks[1..].iter().copied().find(|c| c.2 == BIN));
    for (offset, size, _) in keep {
        out.extend_from_slice(&bytes[offset..offset + size]);
    }
    let total = u32::try_from(out.len()).expect("smaller than the input");
    out[8..12].copy_from_slice(&total.to_le_bytes());
    std::borrow::Cow::Owned(out)
}

/// Refuses a `.glb` file that does not start with the GLB magic, before it is parsed as JSON
/// (which would report a meaningless "invalid JSON at line 1").
///
/// # Errors
/// For a file named `*.glb` whose first four bytes are not `glTF`.
pub fn not_glb_binary(bytes: &[u8], file: &Path) -> Result<(), SceneError> {
    let is_glb = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    if is_glb && bytes.is_empty() {
        return Err(SceneError::new(
            file,
            "",
            "not a valid GLB file: the file is empty",
        ));
    }
    if is_glb {
        let magic: String = bytes
            .iter()
            .take(4)
            .map(|&b| {
                if b.is_ascii_graphic() {
                    char::from(b).to_string()
                } else {
                    format!("\\x{b:02x}")
                }
            })
            .collect();
        return Err(SceneError::new(
            file,
            "",
            format!("not a valid GLB file: starts with `{magic}`, expected the magic `glTF`"),
        ));
    }
    Ok(())
}

struct Check<'a> {
    file: &'a Path,
    root: &'a Value,
}

impl Check<'_> {
    fn len(&self, key: &str) -> usize {
        self.root
            .get(key)
            .and_then(Value::as_array)
            .map_or(0, Vec::len)
    }

    fn err(&self, pointer: &str, message: String) -> SceneError {
        SceneError::new(self.file, pointer, message)
    }

    /// `value` at `pointer`, when present, must index into the top-level array `target`.
    fn index(
        &self,
        value: Option<&Value>,
        pointer: &str,
        target: &str,
    ) -> Result<Option<usize>, SceneError> {
        let Some(v) = value else { return Ok(None) };
        let n = self.len(target);
        match v.as_u64() {
            Some(i) if (i as usize) < n => Ok(Some(i as usize)),
            _ => Err(self.err(
                pointer,
                format!(
                    "{v} is not an index into `{target}` ({n} {})",
                    if n == 1 { "entry" } else { "entries" }
                ),
            )),
        }
    }

    /// glTF 2.0 §3.5.3: the node hierarchy is a set of disjoint strict trees, so no node is a
    /// child twice (of one node or of two) and none is its own ancestor. Checked here because
    /// every walk of the hierarchy (instancing, the memory estimate) is only linear in a forest:
    /// a node listed many times as a child of nodes listed many times multiplies its subtree.
    /// Child indices are already checked.
    fn node_trees(&self) -> Result<(), SceneError> {
        let n = self.len("nodes");
        // parent[c] = (parent, position in its `children`).
        let mut parent: Vec<Option<(usize, usize)>> = vec![None; n];
        for (i, node) in each(self.root, "nodes") {
            for (k, ch) in each(node, "children") {
                let c = ch.as_u64().unwrap_or(0) as usize;
                let pointer = format!("/nodes/{i}/children/{k}");
                if c == i {
                    return Err(self.err(&pointer, format!("node {c} is its own child")));
                }
                if let Some((first, _)) = parent[c] {
                    return Err(self.err(
                        &pointer,
                        format!(
                            "node {c} is already a child of node {first}; glTF nodes form strict \
                             trees (one parent at most)"
                        ),
                    ));
                }
                parent[c] = Some((i, k));
            }
        }
        // With one parent each, a cycle is a parent chain that comes back to itself.
        // state: 0 unvisited, 1 on the chain being walked, 2 known to end at a root.
        let mut state = vec![0u8; n];
        let mut chain = Vec::new();
        for start in 0..n {
            let mut at = start;
            while state[at] == 0 {
                state[at] = 1;
                chain.push(at);
                match parent[at] {
                    Some((p, _)) => at = p,
                    None => break,
                }
            }
            if state[at] == 1 && parent[at].is_some() {
                let (p, k) = parent[at].expect("checked");
                return Err(self.err(
                    &format!("/nodes/{p}/children/{k}"),
                    format!("node {at} is its own ancestor (a cycle in the node hierarchy)"),
                ));
            }
            for &c in &chain {
                state[c] = 2;
            }
            chain.clear();
        }
        Ok(())
    }

    /// glTF 2.0 §5.12 (camera): `type` names which of `perspective` and `orthographic` the
    /// camera has, and it has exactly that one. (The `gltf` crate panics on a camera whose type
    /// names the object it lacks.)
    fn cameras(&self) -> Result<(), SceneError> {
        for (i, cam) in each(self.root, "cameras") {
            let p = format!("/cameras/{i}");
            let ty = cam.get("type");
            let Some(ty) = ty
                .and_then(Value::as_str)
                .filter(|t| ["perspective", "orthographic"].contains(t))
            else {
                return Err(self.err(
                    &format!("{p}/type"),
                    format!(
                        "expected \"perspective\" or \"orthographic\", found {}",
                        ty.map_or("nothing".into(), Value::to_string)
                    ),
                ));
            };
            let other = if ty == "perspective" {
                "orthographic"
            } else {
                "perspective"
            };
            if !cam.get(ty).is_some_and(Value::is_object) {
                return Err(self.err(
                    &p,
                    format!("a camera of type \"{ty}\" needs a `{ty}` object"),
                ));
            }
            if cam.get(other).is_some() {
                return Err(self.err(
                    &format!("{p}/{other}"),
                    format!(
                        "a camera of type \"{ty}\" must not also have `{other}` (glTF 2.0 §5.12)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// glTF 2.0 §3.6 and §5.11 (bufferView): a view lies inside its buffer's `byteLength`, and
    /// its `byteStride`, when given, is 4–252 and a multiple of 4.
    fn buffer_views(&self) -> Result<(), SceneError> {
        for (i, v) in each(self.root, "bufferViews") {
            let p = format!("/bufferViews/{i}");
            let b = v.get("buffer").and_then(Value::as_u64).unwrap_or(0) as usize;
            let buffer_len = self.root["buffers"][b]
                .get("byteLength")
                .and_then(Value::as_u64);
            let offset = v.get("byteOffset").and_then(Value::as_u64).unwrap_or(0);
            let len = v.get("byteLength").and_then(Value::as_u64).unwrap_or(0);
            if let Some(buffer_len) = buffer_len {
                if offset.saturating_add(len) > buffer_len {
                    return Err(self.err(
                        &p,
                        format!(
                            "bytes {offset}..{} lie past the end of its buffer (buffer {b}, byteLength {buffer_len})",
                            offset.saturating_add(len)
                        ),
                    ));
                }
            }
            if let Some(stride) = v.get("byteStride") {
                let ok = stride
                    .as_u64()
                    .is_some_and(|s| (4..=252).contains(&s) && s % 4 == 0);
                if !ok {
                    return Err(self.err(
                        &format!("{p}/byteStride"),
                        format!("expected a multiple of 4 from 4 to 252 bytes, found {stride}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// glTF 2.0 §3.6.2.4 and §5.1 (accessor): `count` ≥ 1, and the accessor's offset into its
    /// view and into its buffer are multiples of its component size.
    fn accessor_layout(&self, i: usize, a: &Value, component_type: u64) -> Result<(), SceneError> {
        let p = format!("/accessors/{i}");
        // (A count that is not an integer is the deserialiser's type error, reported later.)
        if a.get("count").and_then(Value::as_u64) == Some(0) {
            return Err(self.err(
                &format!("{p}/count"),
                "expected a count of at least 1, found 0".into(),
            ));
        }
        let size = match component_type {
            BYTE | UNSIGNED_BYTE => 1,
            SHORT | UNSIGNED_SHORT => 2,
            _ => 4,
        };
        let offset = a.get("byteOffset").and_then(Value::as_u64).unwrap_or(0);
        let view_offset = a
            .get("bufferView")
            .and_then(Value::as_u64)
            .and_then(|v| self.root["bufferViews"][v as usize].get("byteOffset"))
            .and_then(Value::as_u64)
            .unwrap_or(0);
        if offset % size != 0 || (offset + view_offset) % size != 0 {
            return Err(self.err(
                &format!("{p}/byteOffset"),
                format!(
                    "{} starts at byte {offset} of its bufferView and byte {} of its buffer; both must be multiples of its {size}-byte component",
                    component_name(component_type),
                    offset + view_offset
                ),
            ));
        }
        Ok(())
    }

    /// glTF 2.0 §3.5.2 (scene): a scene's `nodes` are distinct root nodes.
    fn scene_roots(&self) -> Result<(), SceneError> {
        let mut is_child = vec![false; self.len("nodes")];
        for (_, node) in each(self.root, "nodes") {
            for (_, c) in each(node, "children") {
                if let Some(flag) = c.as_u64().and_then(|c| is_child.get_mut(c as usize)) {
                    *flag = true;
                }
            }
        }
        for (i, scene) in each(self.root, "scenes") {
            let mut seen = std::collections::HashSet::new();
            for (k, n) in each(scene, "nodes") {
                let p = format!("/scenes/{i}/nodes/{k}");
                let n = n.as_u64().unwrap_or(0) as usize;
                if !seen.insert(n) {
                    return Err(self.err(
                        &p,
                        format!("node {n} is listed twice (a scene's nodes are distinct)"),
                    ));
                }
                if is_child[n] {
                    return Err(self.err(
                        &p,
                        format!("node {n} is a child of another node; a scene lists root nodes only (glTF 2.0 §3.5.2)"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn accessor(&self, i: usize) -> &Value {
        &self.root["accessors"][i]
    }

    /// glTF 2.0 §3.2 / `asset`: `version` (and `minVersion`, when given) name glTF 2.x.
    fn asset_version(&self) -> Result<(), SceneError> {
        let asset = self.root.get("asset");
        for key in ["version", "minVersion"] {
            let Some(v) = asset.and_then(|a| a.get(key)) else {
                continue;
            };
            let major = v
                .as_str()
                .and_then(|t| t.split_once('.'))
                .and_then(|(major, minor)| {
                    minor.parse::<u32>().ok()?;
                    major.parse::<u32>().ok()
                });
            let minor = v
                .as_str()
                .and_then(|t| t.split_once('.'))
                .and_then(|(_, m)| m.parse::<u32>().ok());
            match major {
                Some(2) if key == "minVersion" && minor != Some(0) => {
                    return Err(self.err(
                        &format!("/asset/{key}"),
                        format!(
                            "the file needs glTF {} (unweave reads glTF 2.0)",
                            v.as_str().unwrap_or_default()
                        ),
                    ))
                }
                Some(2) => {}
                Some(m) => {
                    return Err(self.err(
                        &format!("/asset/{key}"),
                        format!("glTF {m}.x is not supported (unweave reads glTF 2.x), found {v}"),
                    ))
                }
                None => {
                    return Err(self.err(
                        &format!("/asset/{key}"),
                        format!("expected a version string such as \"2.0\", found {v}"),
                    ))
                }
            }
        }
        Ok(())
    }

    /// glTF 2.0 §5.25 (node): `matrix` excludes `translation`/`rotation`/`scale`, and `rotation`
    /// is a unit quaternion. A quaternion off unit length by more than 10⁻³ would scale the node
    /// by twice that, so it is refused rather than silently distorting the geometry.
    fn node_transforms(&self) -> Result<(), SceneError> {
        for (i, node) in each(self.root, "nodes") {
            let has = |k: &str| node.get(k).is_some();
            if has("matrix") && (has("translation") || has("rotation") || has("scale")) {
                return Err(self.err(
                    &format!("/nodes/{i}"),
                    "has both `matrix` and `translation`/`rotation`/`scale`; glTF allows one or the other".into(),
                ));
            }
            if let Some(q) = node.get("rotation").and_then(Value::as_array) {
                let length = q
                    .iter()
                    .filter_map(Value::as_f64)
                    .map(|x| x * x)
                    .sum::<f64>()
                    .sqrt();
                if q.len() == 4 && (length - 1.0).abs() > UNIT_QUATERNION_TOLERANCE {
                    return Err(self.err(
                        &format!("/nodes/{i}/rotation"),
                        format!("must be a unit quaternion (x, y, z, w), found length {length:.6}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `count` of accessor `i`.
    fn count(&self, i: usize) -> u64 {
        self.accessor(i)["count"].as_u64().unwrap_or(0)
    }

    /// The `targets` of primitive `prim` (at `p`): each attribute an accessor index, each
    /// displacement the renderer applies of a type glTF 2.0 §3.7.2.2 (or `KHR_mesh_quantization`)
    /// allows, for an attribute the primitive has, with as many elements. Returns their number.
    fn targets(&self, prim: &Value, p: &str, quantized: bool) -> Result<usize, SceneError> {
        let Some(targets) = prim.get("targets") else {
            return Ok(0);
        };
        let Some(targets) = targets.as_array() else {
            return Err(self.err(
                &format!("{p}/targets"),
                "must be an array of morph targets".into(),
            ));
        };
        let attributes = prim.get("attributes").and_then(Value::as_object);
        let base = |name: &str| {
            attributes
                .and_then(|a| a.get(name))
                .and_then(Value::as_u64)
                .map(|i| i as usize)
                .filter(|&i| i < self.len("accessors"))
        };
        for (t, target) in targets.iter().enumerate() {
            let tp = format!("{p}/targets/{t}");
            let Some(target) = target.as_object() else {
                return Err(self.err(
                    &tp,
                    "must be an object mapping attributes to accessors".into(),
                ));
            };
            for (name, v) in target {
                let ap = format!("{tp}/{name}");
                let Some(i) = self.index(Some(v), &ap, "accessors")? else {
                    continue;
                };
                let Some(allowed) = target_types(name, quantized) else {
                    continue;
                };
                let Some(original) = base(name) else {
                    return Err(self.err(
                        &ap,
                        format!(
                            "the primitive has no {name} attribute to displace (glTF 2.0 §3.7.2.2)"
                        ),
                    ));
                };
                let a = self.accessor(i);
                let (ct, ty, normalized) = (
                    a["componentType"].as_u64().unwrap_or(0),
                    a["type"].as_str().unwrap_or(""),
                    a["normalized"].as_bool().unwrap_or(false),
                );
                if !allowed.contains(&(ty, ct, normalized)) {
                    let expected: Vec<String> = allowed
                        .iter()
                        .map(|&(t, ct, n)| type_name(t, ct, n))
                        .collect();
                    return Err(self.err(
                        &ap,
                        format!(
                            "`/accessors/{i}` is {}; a {name} displacement must be one of {} (glTF 2.0 §3.7.2.2{})",
                            type_name(ty, ct, normalized),
                            expected.join(", "),
                            if quantized && matches!(name.as_str(), "POSITION" | "NORMAL" | "TANGENT") {
                                ", KHR_mesh_quantization"
                            } else {
                                ""
                            }
                        ),
                    ));
                }
                let (have, want) = (self.count(i), self.count(original));
                if have != want {
                    return Err(self.err(
                        &ap,
                        format!(
                            "`/accessors/{i}` has {have} elements but the primitive's {name} has {want}"
                        ),
                    ));
                }
            }
        }
        Ok(targets.len())
    }

    /// `weights` (at `p`), when present, must hold one number per morph target.
    fn weights(
        &self,
        weights: Option<&Value>,
        p: &str,
        targets: usize,
        whose: &str,
    ) -> Result<(), SceneError> {
        let Some(w) = weights else { return Ok(()) };
        match w.as_array().filter(|a| a.iter().all(Value::is_number)) {
            None => Err(self.err(p, format!("is {w}, not an array of numbers"))),
            Some(a) if a.len() != targets => Err(self.err(
                p,
                format!(
                    "has {} but the mesh has {}{whose}; one weight per target is expected (glTF 2.0 §3.7.2.2)",
                    counted(a.len(), "weight"),
                    counted(targets, "morph target")
                ),
            )),
            Some(_) => Ok(()),
        }
    }

    /// glTF 2.0 §3.6.2.4 and the Khronos validator's link errors
    /// (`MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE`, `SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE`):
    /// only vertex attributes are interleaved, so the view of an index or inverse-bind-matrix
    /// accessor (`what`, referenced at `pointer`) defines no `byteStride`.
    fn tightly_packed(&self, accessor: usize, pointer: &str, what: &str) -> Result<(), SceneError> {
        let view = self
            .accessor(accessor)
            .get("bufferView")
            .and_then(Value::as_u64);
        let Some(v) = view else { return Ok(()) };
        match self.root["bufferViews"][v as usize].get("byteStride") {
            Some(stride) => Err(self.err(
                pointer,
                format!(
                    "`/accessors/{accessor}` lies in `/bufferViews/{v}`, which defines byteStride {stride}; {what} are tightly packed and their view must not define byteStride (glTF 2.0 §3.6.2.4)"
                ),
            )),
            None => Ok(()),
        }
    }

    /// Skin `i`: at least one joint, each a node; `inverseBindMatrices`, when present, a FLOAT
    /// MAT4 accessor with an element per joint (glTF 2.0 §3.7.3.1).
    fn skin(&self, s: &Value, i: usize) -> Result<(), SceneError> {
        let p = format!("/skins/{i}");
        let joints = s.get("joints").and_then(Value::as_array);
        let n = joints.map_or(0, Vec::len);
        if n == 0 {
            return Err(self.err(
                &format!("{p}/joints"),
                "must list at least one joint node".into(),
            ));
        }
        for (k, j) in joints.into_iter().flatten().enumerate() {
            self.index(Some(j), &format!("{p}/joints/{k}"), "nodes")?;
        }
        self.index(s.get("skeleton"), &format!("{p}/skeleton"), "nodes")?;
        let ibm = format!("{p}/inverseBindMatrices");
        if let Some(a) = self.index(s.get("inverseBindMatrices"), &ibm, "accessors")? {
            let acc = self.accessor(a);
            let (ct, ty, normalized) = (
                acc["componentType"].as_u64().unwrap_or(0),
                acc["type"].as_str().unwrap_or(""),
                acc["normalized"].as_bool().unwrap_or(false),
            );
            if (ty, ct, normalized) != ("MAT4", FLOAT, false) {
                return Err(self.err(
                    &ibm,
                    format!(
                        "`/accessors/{a}` is {}; inverse bind matrices must be MAT4 FLOAT (glTF 2.0 §3.7.3.1)",
                        type_name(ty, ct, normalized)
                    ),
                ));
            }
            self.tightly_packed(a, &ibm, "inverse bind matrices")?;
            let count = self.count(a);
            if count < n as u64 {
                return Err(self.err(
                    &ibm,
                    format!(
                        "`/accessors/{a}` has {} for {}; at least one per joint is required (glTF 2.0 §3.7.3.1)",
                        counted(count as usize, "matrix"),
                        counted(n, "joint")
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The elements of the array `object[key]`, numbered (none when absent or not an array).
fn each<'a>(object: &'a Value, key: &str) -> impl Iterator<Item = (usize, &'a Value)> {
    object
        .get(key)
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .enumerate()
}

/// JSON pointers of the morph target attributes the renderer does not apply (glTF 2.0 §3.7.2.2:
/// clients MAY support morphed TEXCOORD_n and COLOR_n; unweave applies TEXCOORD_0, TEXCOORD_1
/// and COLOR_0, the sets it reads), in document order.
#[must_use]
pub fn unapplied_target_attributes(root: &Value) -> Vec<String> {
    let mut out = Vec::new();
    for (m, mesh) in each(root, "meshes") {
        for (k, prim) in each(mesh, "primitives") {
            for (t, target) in each(prim, "targets") {
                for name in target.as_object().into_iter().flat_map(|o| o.keys()) {
                    if target_types(name, true).is_none() {
                        out.push(format!("/meshes/{m}/primitives/{k}/targets/{t}/{name}"));
                    }
                }
            }
        }
    }
    out
}

/// Checks references and accessor types that the `gltf` crate would otherwise panic on.
///
/// # Errors
/// The first problem, with its JSON pointer.
pub fn check(root: &Value, file: &Path) -> Result<(), SceneError> {
    let c = Check { file, root };
    let lists = |key: &str| {
        root.get(key)
            .and_then(Value::as_array)
            .is_some_and(|a| a.iter().any(|e| e == QUANTIZATION))
    };
    let quantized = lists("extensionsUsed") || lists("extensionsRequired");
    c.asset_version()?;
    c.node_transforms()?;
    for (i, a) in each(root, "accessors") {
        let p = format!("/accessors/{i}");
        c.index(
            a.get("bufferView"),
            &format!("{p}/bufferView"),
            "bufferViews",
        )?;
        let ct = a.get("componentType").and_then(Value::as_u64).unwrap_or(0);
        if ![5120, 5121, 5122, 5123, 5125, 5126].contains(&ct) {
            return Err(c.err(
                &format!("{p}/componentType"),
                format!("{ct} is not a glTF component type"),
            ));
        }
        c.accessor_layout(i, a, ct)?;
    }
    for (i, v) in each(root, "bufferViews") {
        c.index(
            v.get("buffer"),
            &format!("/bufferViews/{i}/buffer"),
            "buffers",
        )?;
        if v.get("buffer").is_none() {
            return Err(c.err(&format!("/bufferViews/{i}"), "has no `buffer`".into()));
        }
    }
    c.buffer_views()?;
    c.cameras()?;
    for (i, img) in each(root, "images") {
        let p = format!("/images/{i}");
        let view = c.index(
            img.get("bufferView"),
            &format!("{p}/bufferView"),
            "bufferViews",
        )?;
        if view.is_some() && img.get("mimeType").and_then(Value::as_str).is_none() {
            return Err(c.err(&p, "an image in a bufferView needs a `mimeType`".into()));
        }
        if view.is_none() && img.get("uri").and_then(Value::as_str).is_none() {
            return Err(c.err(&p, "has neither a `uri` nor a `bufferView`".into()));
        }
        // glTF 2.0 §5.18: "bufferView MUST NOT be defined when uri is defined".
        if view.is_some() && img.get("uri").is_some() {
            return Err(c.err(
                &p,
                "has both a `uri` and a `bufferView`; an image's data is in one of them (glTF 2.0 §5.18)".into(),
            ));
        }
    }
    for (i, t) in each(root, "textures") {
        c.index(t.get("source"), &format!("/textures/{i}/source"), "images")?;
        let webp = super::images::WEBP;
        c.index(
            t.pointer(&format!("/extensions/{webp}/source")),
            &format!("/textures/{i}/extensions/{webp}/source"),
            "images",
        )?;
        c.index(
            t.get("sampler"),
            &format!("/textures/{i}/sampler"),
            "samplers",
        )?;
    }
    // Morph targets per mesh (every primitive has as many), for the nodes' `weights`.
    let mut mesh_targets = Vec::new();
    for (m, mesh) in each(root, "meshes") {
        let mut target_counts = Vec::new();
        if each(mesh, "primitives").next().is_none() {
            return Err(c.err(
                &format!("/meshes/{m}/primitives"),
                "expected at least one primitive".into(),
            ));
        }
        for (k, prim) in each(mesh, "primitives") {
            let p = format!("/meshes/{m}/primitives/{k}");
            if let Some(mode) = prim.get("mode") {
                if mode.as_u64().is_none_or(|m| m > 6) {
                    return Err(c.err(
                        &format!("{p}/mode"),
                        format!("expected a topology 0–6 (POINTS … TRIANGLE_FAN), found {mode}"),
                    ));
                }
            }
            c.index(prim.get("material"), &format!("{p}/material"), "materials")?;
            if let Some(i) = c.index(prim.get("indices"), &format!("{p}/indices"), "accessors")? {
                let a = c.accessor(i);
                let ct = a["componentType"].as_u64().unwrap_or(0);
                if ![UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT].contains(&ct)
                    || a["type"] != "SCALAR"
                {
                    return Err(c.err(
                        &format!("{p}/indices"),
                        format!("accessor {i} must be SCALAR unsigned byte/short/int"),
                    ));
                }
                c.tightly_packed(i, &format!("{p}/indices"), "indices")?;
            }
            for (name, v) in prim
                .get("attributes")
                .and_then(Value::as_object)
                .into_iter()
                .flatten()
            {
                let ap = format!("{p}/attributes/{name}");
                let Some(i) = c.index(Some(v), &ap, "accessors")? else {
                    continue;
                };
                let a = c.accessor(i);
                let (ct, ty, normalized) = (
                    a["componentType"].as_u64().unwrap_or(0),
                    a["type"].as_str().unwrap_or(""),
                    a["normalized"].as_bool().unwrap_or(false),
                );
                let Some(allowed) = attribute_types(name, quantized) else {
                    continue;
                };
                if !allowed.contains(&(ty, ct, normalized)) {
                    let found = format!(
                        "{ty} of {}{}",
                        if normalized { "normalized " } else { "" },
                        component_name(ct)
                    );
                    let expected: Vec<String> = allowed
                        .iter()
                        .map(|(t, ct, n)| {
                            format!(
                                "{t} {}{}",
                                if *n { "normalized " } else { "" },
                                component_name(*ct)
                            )
                        })
                        .collect();
                    let hint = if quantized {
                        String::new()
                    } else if attribute_types(name, true)
                        .is_some_and(|q| q.contains(&(ty, ct, normalized)))
                    {
                        format!(" (`{QUANTIZATION}` allows it, but the file does not list that extension)")
                    } else {
                        String::new()
                    };
                    return Err(c.err(
                        &ap,
                        format!(
                            "`/accessors/{i}` is {found}; {name} must be one of {} (glTF 2.0 {}{}){hint}",
                            expected.join(", "),
                            attribute_section(name),
                            if quantized
                                && attribute_section(name) == "§3.7.2.1"
                                && !name.starts_with("COLOR_")
                            {
                                ", KHR_mesh_quantization"
                            } else {
                                ""
                            }
                        ),
                    ));
                }
            }
            let targets = c.targets(prim, &p, quantized)?;
            match target_counts.first() {
                Some(&first) if first != targets => {
                    return Err(c.err(
                        &format!("{p}/targets"),
                        format!(
                            "{}, but primitive 0 of the mesh has {first}; every primitive of a mesh must have the same number (glTF 2.0 §3.7.2.2)",
                            counted(targets, "morph target")
                        ),
                    ));
                }
                _ => target_counts.push(targets),
            }
        }
        let targets = target_counts.first().copied().unwrap_or(0);
        c.weights(
            mesh.get("weights"),
            &format!("/meshes/{m}/weights"),
            targets,
            "",
        )?;
        mesh_targets.push(targets);
    }
    for (i, s) in each(root, "skins") {
        c.skin(s, i)?;
    }
    for (i, n) in each(root, "nodes") {
        let p = format!("/nodes/{i}");
        let mesh = c.index(n.get("mesh"), &format!("{p}/mesh"), "meshes")?;
        c.index(n.get("skin"), &format!("{p}/skin"), "skins")?;
        if let Some(m) = mesh {
            c.weights(
                n.get("weights"),
                &format!("{p}/weights"),
                mesh_targets[m],
                &format!(" (those of /meshes/{m})"),
            )?;
        }
        c.index(n.get("camera"), &format!("{p}/camera"), "cameras")?;
        for (k, ch) in each(n, "children") {
            c.index(Some(ch), &format!("{p}/children/{k}"), "nodes")?;
        }
    }
    c.node_trees()?;
    for (i, s) in each(root, "scenes") {
        for (k, n) in each(s, "nodes") {
            c.index(Some(n), &format!("/scenes/{i}/nodes/{k}"), "nodes")?;
        }
    }
    c.scene_roots()?;
    c.index(root.get("scene"), "/scene", "scenes")?;
    super::instancing_ext::check(root, file)?;
    Ok(())
}
