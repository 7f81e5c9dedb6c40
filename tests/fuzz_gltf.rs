//! Property test of the glTF/GLB loader on hostile input: real scenes (Khronos sample models
//! from `../shared/data/gltf/` and the project's own `scenes/`, `tests/scenes/`) mutated at the
//! byte level (bit flips, overwrites, insertions, deletions, duplicated runs, truncation,
//! extreme u32 lengths) and at the JSON level (hostile values: −1, 2³², 2⁵³+1, ±1e308, wrong
//! types; deleted members; subtrees copied over others, which makes nodes their own children,
//! shared and out-of-range indices). For GLB files the JSON chunk is mutated and the file
//! rebuilt with the original BIN chunk.
//!
//! Asserted for every case: `Scene::load_from_slice` returns (no panic, caught with
//! `catch_unwind` — neither here nor inside the loader, which reports one it caught as an
//! "internal error"), and every error names the source (`fuzz.gltf`) on one line. Exception,
//! until the loader is fixed: the panics inside the `gltf` crates listed in
//! [`KNOWN_GLTF_CRATE_PANICS`] (found by this test; reduced in `tests/fuzz_gltf_regressions.rs`)
//! are counted and printed instead of failing (≈ 0.3 % of cases).
//! Deterministic (fixed seeds, see `fuzz_common`); 10 000 cases by default, measured ≈ 5 s with
//! the optimised test profile on this 2-core machine; `UNWEAVE_FUZZ_SCALE=N` runs N× as many
//! (a 20× run, 200 000 cases in 87 s, found no panic outside the known sites below; later 8× and
//! 40× runs found a hang — a node 17 times its own child — and a crate panic behind invalid UTF-8,
//! both now refused, see `tests/limits.rs` and `tests/fuzz_gltf_regressions.rs`; a 40× run,
//! 400 000 cases, passes in 107 s). A case that hangs never ends the test: find it with
//! `UNWEAVE_FUZZ_TRACE=1 … -- --nocapture` and write its input with `UNWEAVE_FUZZ_DUMP=N`.

mod fuzz_common;

use fuzz_common::{case_count, mutate_bytes, mutate_json, names_source, run_cases, Outcome, Rng};
use serde_json::Value;
use std::path::{Path, PathBuf};
use unweave::scene::Scene;

/// Panic sites inside the `gltf` crates that the loader may still reach with hostile input (counted
/// and printed, not failed on; any other panic fails). Empty: the eight found by this test are
/// refused by `src/scene/precheck.rs` (regression tests in `tests/fuzz_gltf_regressions.rs`).
const KNOWN_GLTF_CRATE_PANICS: &[&str] = &[];

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/gltf");
const OWN: &str = env!("CARGO_MANIFEST_DIR");

/// Seed files: small enough that a load takes milliseconds.
fn seeds() -> Vec<(PathBuf, Vec<u8>)> {
    let files = [
        format!("{SHARED}/Box/Box.glb"),
        format!("{SHARED}/BoxTextured/BoxTextured.glb"),
        format!("{SHARED}/CornellBox/CornellBox.glb"),
        format!("{SHARED}/EmissiveStrengthTest/EmissiveStrengthTest.glb"),
        format!("{SHARED}/TextureEncodingTest/TextureEncodingTest.glb"),
        format!("{SHARED}/AttenuationTest/AttenuationTest.glb"),
        format!("{OWN}/scenes/cornell-box.gltf"),
        format!("{OWN}/scenes/laser-screen.gltf"),
        format!("{OWN}/tests/scenes/punctual.gltf"),
        format!("{OWN}/tests/scenes/conductor.gltf"),
        // KHR_mesh_quantization (16-bit positions, 8-bit normals), as gltfpack writes it.
        format!("{OWN}/tests/scenes/CornellBox-gltfpack.glb"),
        // Morph target, two-joint skin with inverse bind matrices, an animation
        // (tests/scene_skin_morph.rs writes it).
        format!("{OWN}/tests/scenes/skin-morph.gltf"),
        // EXT_mesh_gpu_instancing: a quad drawn twice (tests/scene_gpu_instancing.rs writes it).
        format!("{OWN}/tests/scenes/gpu-instancing.gltf"),
    ];
    files
        .iter()
        .map(|f| {
            let path = PathBuf::from(f);
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{f}: {e}"));
            (path, bytes)
        })
        .collect()
}

/// A GLB split into its JSON document and its BIN chunk (glTF 2.0 §4.4).
fn split_glb(bytes: &[u8]) -> Option<(Value, Option<Vec<u8>>)> {
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
    if bytes.len() < 20 || &bytes[0..4] != b"glTF" {
        return None;
    }
    let json_len = u32_at(12);
    let json: Value = serde_json::from_slice(bytes.get(20..20 + json_len)?).ok()?;
    let bin_start = 20 + json_len;
    let bin = if bytes.len() >= bin_start + 8 {
        let len = u32_at(bin_start);
        bytes
            .get(bin_start + 8..bin_start + 8 + len)
            .map(<[u8]>::to_vec)
    } else {
        None
    };
    Some((json, bin))
}

fn build_glb(json: &Value, bin: Option<&[u8]>) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let mut out = Vec::new();
    let bin_len = bin.map_or(0, |b| 8 + b.len().div_ceil(4) * 4);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + j.len() + bin_len) as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    if let Some(b) = bin {
        let mut b = b.to_vec();
        while b.len() % 4 != 0 {
            b.push(0);
        }
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&b);
    }
    out
}

fn mutate_document(rng: &mut Rng, bytes: &[u8]) -> Option<Vec<u8>> {
    let rounds = 1 + rng.below(3);
    if let Some((mut json, bin)) = split_glb(bytes) {
        for _ in 0..rounds {
            mutate_json(rng, &mut json);
        }
        return Some(build_glb(&json, bin.as_deref()));
    }
    let mut json: Value = serde_json::from_slice(bytes).ok()?;
    for _ in 0..rounds {
        mutate_json(rng, &mut json);
    }
    Some(serde_json::to_vec_pretty(&json).unwrap())
}

fn load(bytes: &[u8], dir: &Path) -> Outcome {
    match Scene::load_from_slice(bytes, Path::new("fuzz.gltf"), dir) {
        Ok(_) => Outcome::Accepted,
        // The loader turns a panic into this error (so the process survives); for the test it
        // is a panic all the same.
        Err(e) if e.message.contains("internal error") => {
            panic!("the loader panicked (caught by its catch_unwind): {e}")
        }
        Err(e) => Outcome::Refused(e.to_string()),
    }
}

#[test]
fn seeds_load_unmutated() {
    // The mutations start from valid scenes, so they reach the loader's deeper checks.
    for (path, bytes) in seeds() {
        let dir = path.parent().unwrap();
        if let Outcome::Refused(e) = load(&bytes, dir) {
            panic!("{}: seed does not load: {e}", path.display());
        }
    }
}

#[test]
fn gltf_loader_survives_mutated_scenes() {
    let seeds = seeds();
    let trace = std::env::var_os("UNWEAVE_FUZZ_TRACE").is_some();
    let dirs: Vec<PathBuf> = seeds
        .iter()
        .map(|(p, _)| p.parent().unwrap().to_path_buf())
        .collect();
    let current_dir = std::cell::Cell::new(0usize);
    let (accepted, refused) = run_cases(
        "gltf",
        case_count(10_000),
        |rng, case| {
            let k = rng.below(seeds.len());
            current_dir.set(k);
            let (path, original) = &seeds[k];
            let mut bytes = original.clone();
            let kind = match rng.below(6) {
                0..=2 => {
                    if let Some(m) = mutate_document(rng, &bytes) {
                        bytes = m;
                    }
                    "json"
                }
                3 => {
                    for _ in 0..1 + rng.below(4) {
                        mutate_bytes(rng, &mut bytes);
                    }
                    "bytes"
                }
                4 => {
                    bytes.truncate(rng.below(bytes.len()));
                    "truncated"
                }
                _ => {
                    if let Some(m) = mutate_document(rng, &bytes) {
                        bytes = m;
                    }
                    mutate_bytes(rng, &mut bytes);
                    "json+bytes"
                }
            };
            let label = format!("{kind} mutation of {}", path.display());
            if trace {
                eprintln!("case {case}: {label}");
            }
            (bytes, label)
        },
        |bytes| load(bytes, &dirs[current_dir.get()]),
        names_source("fuzz.gltf"),
        KNOWN_GLTF_CRATE_PANICS,
    );
    // The mutations must exercise both paths, or the test checks little.
    assert!(accepted > 100, "only {accepted} mutated scenes loaded");
    assert!(refused > 1000, "only {refused} mutated scenes were refused");
}
