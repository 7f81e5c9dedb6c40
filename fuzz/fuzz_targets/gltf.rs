//! libFuzzer target: the glTF/GLB loader (`Scene::load_from_slice`) must return, never panic,
//! and every error must name the source. Relative URIs resolve against `../shared/data/gltf`
//! (so mutated copies of its .gltf files find their buffers); external files are only read.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/data/gltf"
    ));
    if let Err(e) = unweave::scene::Scene::load_from_slice(data, Path::new("fuzz.gltf"), dir) {
        assert!(e.to_string().starts_with("fuzz.gltf: "), "{e}");
    }
});
