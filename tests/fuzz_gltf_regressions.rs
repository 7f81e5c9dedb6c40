//! Crashing inputs found by `tests/fuzz_gltf.rs`, reduced to one JSON edit of a Khronos sample
//! model (`Box.glb`, `BoxTextured.glb` from `../shared/data/gltf/`). Each panics inside the
//! `gltf` / `gltf-json` 1.4.1 crates, reached from `src/scene/gltf_loader.rs`; the loader must
//! refuse them with an error naming the file (and the JSON path), e.g. by checking the indices
//! and types before calling the crate, or by containing the crate's panics with
//! `catch_unwind` as `io::exr::read_exr` does for the EXR decoder.
//!
//! The loader now refuses all of them (`src/scene/precheck.rs` checks the references and types
//! first, and `load_slice` contains any panic left); the last three panicked only with debug
//! assertions (`cargo test`, not `--release`).

use serde_json::{json, Value};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use unweave::scene::Scene;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/gltf");

fn glb_parts(name: &str) -> (Value, Vec<u8>) {
    let bytes = std::fs::read(format!("{SHARED}/{name}/{name}.glb")).unwrap();
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
    let json_len = u32_at(12);
    let json = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin_start = 20 + json_len;
    let bin = bytes[bin_start + 8..bin_start + 8 + u32_at(bin_start)].to_vec();
    (json, bin)
}

fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while b.len() % 4 != 0 {
        b.push(0);
    }
    let mut out = b"glTF".to_vec();
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + j.len() + 8 + b.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b);
    out
}

/// `model` with one edit of its JSON must be refused, naming the file.
fn assert_refused(model: &str, edit: impl FnOnce(&mut Value)) {
    let (mut json, bin) = glb_parts(model);
    edit(&mut json);
    assert_bytes_refused(&glb(&json, &bin));
}

fn assert_bytes_refused(bytes: &[u8]) {
    let dir = Path::new(SHARED);
    let result = catch_unwind(AssertUnwindSafe(|| {
        Scene::load_from_slice(bytes, Path::new("fuzz.gltf"), dir)
    }));
    match result {
        Err(_) => panic!("the loader panicked instead of refusing the file"),
        Ok(Ok(_)) => panic!("the loader accepted an invalid file"),
        Ok(Err(e)) => {
            let e = e.to_string();
            assert!(e.starts_with("fuzz.gltf: "), "{e}");
        }
    }
}

/// gltf-json-1.4.1/src/mesh.rs:151 (validation indexes `root.accessors` unchecked): index out of bounds.
#[test]
fn position_accessor_out_of_range() {
    assert_refused("Box", |j| {
        j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99);
    });
}

/// gltf-1.4.1/src/image.rs:128 (`uri.unwrap()`): an image with neither bufferView nor uri.
#[test]
fn image_without_buffer_view_or_uri() {
    assert_refused("BoxTextured", |j| {
        j["images"][0].as_object_mut().unwrap().remove("bufferView");
    });
}

/// gltf-1.4.1/src/image.rs:125 (`mime_type.unwrap()`): a bufferView image without mimeType.
#[test]
fn buffer_view_image_without_mime_type() {
    assert_refused("BoxTextured", |j| {
        j["images"][0].as_object_mut().unwrap().remove("mimeType");
    });
}

/// gltf-1.4.1/src/import.rs:196 (slices the buffer unchecked): an image bufferView past the buffer.
#[test]
fn image_buffer_view_past_the_buffer() {
    assert_refused("BoxTextured", |j| {
        j["bufferViews"][3]["byteLength"] = json!(100_000);
    });
}

/// gltf-1.4.1/src/mesh/mod.rs:396 (`unreachable!()` in `read_indices`): float indices.
#[test]
fn float_index_accessor() {
    assert_refused("Box", |j| {
        j["meshes"][0]["primitives"][0]["indices"] = json!(1);
    });
}

/// gltf-1.4.1/src/accessor/util.rs:371 (debug assertion on the element size): TEXCOORD_0 given
/// the u16 SCALAR index accessor.
#[test]
fn texcoord_accessor_of_the_wrong_type() {
    assert_refused("BoxTextured", |j| {
        j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(0);
    });
}

/// gltf-1.4.1/src/accessor/util.rs:384 (`count - 1` overflows, debug assertions): an empty
/// POSITION accessor. (Accepting an empty mesh with a warning is fine too; change this test.)
#[test]
fn empty_position_accessor() {
    let dir = Path::new(SHARED);
    let (mut json, bin) = glb_parts("Box");
    json["accessors"][2]["count"] = json!(0);
    let bytes = glb(&json, &bin);
    let result = catch_unwind(AssertUnwindSafe(|| {
        Scene::load_from_slice(&bytes, Path::new("fuzz.gltf"), dir).map(|_| ())
    }));
    assert!(result.is_ok(), "the loader panicked on an empty accessor");
}

/// gltf-1.4.1/src/binary.rs:252 (`header.length - 12` overflows, debug assertions): a GLB
/// header whose total length is 0.
#[test]
fn glb_header_length_zero() {
    let mut bytes = std::fs::read(format!("{SHARED}/Box/Box.glb")).unwrap();
    bytes[8..12].copy_from_slice(&0u32.to_le_bytes());
    assert_bytes_refused(&bytes);
}

/// gltf-1.4.1/src/image.rs:125 again, past the precheck (found at 40× the fuzzer's default
/// scale): invalid UTF-8 in the string of a member the crate ignores failed the precheck's JSON
/// parse, which was then skipped, while the crate, which does not decode ignored strings, read
/// the document and met an image without `mimeType`. The loader's own `catch_unwind` turned that
/// into an "internal error"; now invalid JSON is refused as such, with its position.
#[test]
fn invalid_utf8_in_an_ignored_member_does_not_skip_the_precheck() {
    let (mut json, bin) = glb_parts("BoxTextured");
    let image = json["images"][0].as_object_mut().unwrap();
    image.remove("mimeType");
    image.insert("mimeTyp".into(), json!("@@@@"));
    let mut bytes = glb(&json, &bin);
    let at = bytes.windows(4).position(|w| w == b"@@@@").unwrap();
    bytes[at..at + 4].copy_from_slice(b"\xff\xfe\xff\xfe");
    let Err(e) = Scene::load_from_slice(&bytes, Path::new("fuzz.gltf"), Path::new(SHARED)) else {
        panic!("the loader accepted invalid JSON");
    };
    let e = e.to_string();
    assert!(
        e.starts_with("fuzz.gltf: not a valid glTF 2.0 file: invalid JSON at line 1, column "),
        "{e}"
    );
}
