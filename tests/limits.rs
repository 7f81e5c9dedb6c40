//! Limits on hostile or mistaken input, through the real binary: each refused input gets a
//! clear one-line error naming the argument or file and the limit, before any rendering, and
//! leaves no output file.
//!
//! Covered: `--res` (1–16384 per side), `--spp` (1–2²⁴), `--sample-range`, texture size
//! (2²⁷ texels), node-graph cycles and depth (256 levels), scene file size (2 GiB, with a sparse
//! file), an output directory that does not exist or is not writable, a film beyond the memory
//! available. The triangle-count vs
//! memory estimate is checked before the loader allocates.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("unweave-limits-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn unweave(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_unweave"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs `unweave render ARGS -o DIR/out.exr`, expects failure whose stderr contains every
/// `expected` fragment, on one `error:` line, quickly, with no output file.
fn assert_render_refused(dir: &Path, args: &[&str], expected: &[&str]) -> String {
    let out = dir.join("out.exr");
    let t0 = Instant::now();
    let result = Command::new(env!("CARGO_BIN_EXE_unweave"))
        .arg("render")
        .args(args)
        .arg("--quiet")
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let elapsed = t0.elapsed();
    let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
    assert!(!result.status.success(), "accepted {args:?}: {stderr}");
    let error_lines: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(error_lines.len(), 1, "one error line expected: {stderr}");
    for e in expected {
        assert!(error_lines[0].contains(e), "expected `{e}` in: {stderr}");
    }
    assert!(!out.exists(), "{args:?} left an output file");
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("out.exr"))
        .collect();
    assert!(leftovers.is_empty(), "partial files: {leftovers:?}");
    assert!(
        elapsed < Duration::from_secs(20),
        "{args:?} took {elapsed:?} to be refused"
    );
    stderr
}

#[test]
fn resolution_limit() {
    let dir = scratch("res");
    assert_render_refused(
        &dir,
        &["--res", "100000x100000"],
        &["--res 100000x100000", "1–16384 pixels"],
    );
    assert_render_refused(&dir, &["--res", "0x10"], &["--res 0x10", "1–16384"]);
    assert_render_refused(&dir, &["--res", "640"], &["--res 640", "expected WxH"]);
    assert_render_refused(
        &dir,
        &["--res", "16385x1"],
        &["--res 16385x1", "1–16384 pixels"],
    );
}

/// A film larger than the memory available is refused before it is allocated; the allocation
/// used to abort the process with "memory allocation of 23622320128 bytes failed" and a
/// backtrace (`--res 16384x16384`, 88 B per film pixel on a 24 GB machine). The case here needs
/// ≈ 1.6 TB (470 spectral bands: 8 B each in the film, 4 B in the EXR), beyond any test machine.
#[test]
fn film_beyond_memory_is_refused_before_allocating() {
    let dir = scratch("film-memory");
    let stderr = assert_render_refused(
        &dir,
        &[
            "--res",
            "16384x16384",
            "--spectral-bands",
            "470",
            "--spp",
            "1",
        ],
        &[
            "--res 16384x16384: 16384x16384 pixels need about",
            "GB of memory available; lower --res or --spectral-bands",
        ],
    );
    assert!(!stderr.contains("memory allocation"), "{stderr}");
}

#[test]
fn spp_and_sample_range_limits() {
    let dir = scratch("spp");
    assert_render_refused(&dir, &["--spp", "0"], &["--spp 0", "1–16777216"]);
    assert_render_refused(
        &dir,
        &["--spp", "100000000"],
        &["--spp 100000000", "1–16777216"],
    );
    assert_render_refused(
        &dir,
        &["--sample-range", "8..4"],
        &["--sample-range 8..4", "END must be greater than START"],
    );
    assert_render_refused(
        &dir,
        &["--sample-range", "0-4"],
        &["--sample-range 0-4", "expected START..END"],
    );
    // The range sets the spp; a --spp beside it was silently ignored.
    assert_render_refused(
        &dir,
        &["--sample-range", "0..4", "--spp", "8"],
        &["'--sample-range <START..END>' cannot be used with '--spp <SPP>'"],
    );
}

#[test]
fn output_directory_missing_or_unwritable() {
    let dir = scratch("out");
    let missing = dir.join("no/such/dir/out.exr");
    let t0 = Instant::now();
    let r = unweave(&[
        "render",
        "--quiet",
        "--spp",
        "4096",
        "-o",
        missing.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(
        stderr.contains(&format!(
            "{}: the output directory {} does not exist",
            missing.display(),
            missing.parent().unwrap().display()
        )),
        "{stderr}"
    );
    // Refused before rendering (4096 spp of the default 512² frame would take minutes).
    assert!(t0.elapsed() < Duration::from_secs(10));
    assert!(!missing.parent().unwrap().exists());

    // /proc accepts no new files, even for root (chmod does not stop root).
    let r = unweave(&[
        "render",
        "--quiet",
        "--spp",
        "4096",
        "-o",
        "/proc/unweave-out.exr",
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(
        stderr.contains("/proc/unweave-out.exr: the output directory is not writable"),
        "{stderr}"
    );
    assert!(!Path::new("/proc/unweave-out.exr").exists());
}

/// A minimal glTF: one triangle with texture coordinates, external buffer `tri.bin`, optional
/// material JSON and node list.
fn write_scene(
    dir: &Path,
    name: &str,
    material: Option<&str>,
    nodes: &str,
    scene_nodes: &str,
) -> PathBuf {
    let mut bin = Vec::new();
    for p in [[-1.0f32, -1.0, -3.0], [1.0, -1.0, -3.0], [0.0, 1.0, -3.0]] {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for uv in [[0.0f32, 0.0], [1.0, 0.0], [0.5, 1.0]] {
        for c in uv {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    std::fs::write(dir.join("tri.bin"), &bin).unwrap();
    let material_json = material.map_or(String::new(), |m| format!(",{m}"));
    let prim_material = if material.is_some() {
        ", \"material\": 0"
    } else {
        ""
    };
    let json = format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": {scene_nodes}}}],
  "nodes": {nodes},
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}{prim_material}}}]}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [-1, -1, -3], "max": [1, 1, -3]}},
    {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}}
  ],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 36}},
    {{"buffer": 0, "byteOffset": 36, "byteLength": 24}}
  ],
  "buffers": [{{"uri": "tri.bin", "byteLength": 60}}]
  {material_json}
}}"#
    );
    let path = dir.join(name);
    std::fs::write(&path, json).unwrap();
    path
}

/// The JSON `nodes` array of a chain of `levels` nodes: node i lists node i + 1 `repeats` times
/// among its children; the last holds mesh 0.
fn node_chain(levels: usize, repeats: usize) -> String {
    let nodes: Vec<String> = (0..levels)
        .map(|i| {
            if i + 1 < levels {
                let child = (i + 1).to_string();
                format!(r#"{{"children": [{}]}}"#, vec![child; repeats].join(", "))
            } else {
                r#"{"mesh": 0}"#.to_owned()
            }
        })
        .collect();
    format!("[{}]", nodes.join(","))
}

#[test]
fn node_that_is_its_own_child_is_refused() {
    let dir = scratch("cycle");
    let scene = write_scene(
        &dir,
        "cycle.gltf",
        None,
        r#"[{"mesh": 0, "children": [0]}]"#,
        "[0]",
    );
    let s = scene.to_str().unwrap();
    let stderr = assert_render_refused(&dir, &[s, "--res", "8x8", "--spp", "1"], &[s, "/nodes/0"]);
    eprintln!("cycle: {stderr}");

    // Two nodes that are each other's child.
    let scene = write_scene(
        &dir,
        "cycle2.gltf",
        None,
        r#"[{"mesh": 0, "children": [1]}, {"children": [0]}]"#,
        "[0]",
    );
    let s = scene.to_str().unwrap();
    assert_render_refused(
        &dir,
        &[s, "--res", "8x8", "--spp", "1"],
        &[s, "/nodes/1/children/0", "node 0 is its own ancestor"],
    );

    // A cycle of three (each node has one parent, so nothing else is wrong).
    let scene = write_scene(
        &dir,
        "cycle3.gltf",
        None,
        r#"[{"mesh": 0, "children": [1]}, {"children": [2]}, {"children": [0]}]"#,
        "[0]",
    );
    let s = scene.to_str().unwrap();
    assert_render_refused(
        &dir,
        &[s, "--res", "8x8", "--spp", "1"],
        &[s, "/nodes/2/children/0", "node 0 is its own ancestor"],
    );
}

/// glTF nodes form strict trees (§3.5.3). A node listed as a child twice made every walk of
/// the hierarchy multiply: found by `tests/fuzz_gltf.rs`, a node that was 17 times its own
/// child kept the memory estimate busy for 17²⁵⁶ steps. Now refused at once, by the JSON path
/// of the second listing.
#[test]
fn node_listed_twice_as_a_child_is_refused() {
    let dir = scratch("dag");
    let scene = write_scene(
        &dir,
        "self17.gltf",
        None,
        &format!(r#"[{{"mesh": 0, "children": [{}]}}]"#, ["0"; 17].join(",")),
        "[0]",
    );
    let s = scene.to_str().unwrap();
    assert_render_refused(
        &dir,
        &[s, "--res", "8x8", "--spp", "1"],
        &[s, "/nodes/0/children/0", "node 0 is its own child"],
    );
    // Forty levels whose every node lists the next twice: 2⁴⁰ instances of the mesh.
    let scene = write_scene(&dir, "doubling.gltf", None, &node_chain(40, 2), "[0]");
    let s = scene.to_str().unwrap();
    assert_render_refused(
        &dir,
        &[s, "--res", "8x8", "--spp", "1"],
        &[
            s,
            "/nodes/0/children/1",
            "node 1 is already a child of node 0",
        ],
    );
    // Two parents of one node.
    let scene = write_scene(
        &dir,
        "two-parents.gltf",
        None,
        r#"[{"children": [2]}, {"children": [2]}, {"mesh": 0}]"#,
        "[0, 1]",
    );
    let s = scene.to_str().unwrap();
    assert_render_refused(
        &dir,
        &[s, "--res", "8x8", "--spp", "1"],
        &[
            s,
            "/nodes/1/children/0",
            "node 2 is already a child of node 0",
        ],
    );
}

#[test]
fn node_hierarchy_deeper_than_the_limit_is_refused() {
    let dir = scratch("deep");
    // A chain of 300 nodes (no cycle): node i's child is i + 1; the last holds the mesh.
    let scene = write_scene(&dir, "deep.gltf", None, &node_chain(300, 1), "[0]");
    let s = scene.to_str().unwrap();
    assert_render_refused(
        &dir,
        &[s, "--res", "8x8", "--spp", "1"],
        &[s, "/nodes/", "node hierarchy deeper than 256"],
    );
}

#[test]
fn scene_file_larger_than_the_limit_is_refused() {
    let dir = scratch("size");
    // A sparse file of 2 GiB + 1 byte: no disk space is used.
    let path = dir.join("huge.gltf");
    let f = std::fs::File::create(&path).unwrap();
    f.set_len((2u64 << 30) + 1).unwrap();
    drop(f);
    let s = path.to_str().unwrap();
    assert_render_refused(
        &dir,
        &[s, "--res", "8x8", "--spp", "1"],
        &[s, "file is 2147483649 bytes; the limit is 2147483648"],
    );
}

/// A greyscale PNG of `width × height` zero texels (compresses to a few hundred kB).
fn write_png(path: &Path, width: u32, height: u32) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut encoder = png::Encoder::new(file, width, height);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header().unwrap();
    let mut stream = writer.stream_writer().unwrap();
    let row = vec![0u8; width as usize];
    use std::io::Write;
    for _ in 0..height {
        stream.write_all(&row).unwrap();
    }
    stream.finish().unwrap();
}

#[test]
fn texture_larger_than_the_limit_is_refused() {
    let dir = scratch("texture");
    // 16384 × 8193 = 134 234 112 texels > 2²⁷ = 134 217 728.
    write_png(&dir.join("big.png"), 16384, 8193);
    let material = r#""materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
  "textures": [{"source": 0}],
  "images": [{"uri": "big.png"}]"#;
    let scene = write_scene(
        &dir,
        "textured.gltf",
        Some(material),
        r#"[{"mesh": 0}]"#,
        "[0]",
    );
    let s = scene.to_str().unwrap();
    assert_render_refused(
        &dir,
        &[s, "--res", "8x8", "--spp", "1"],
        &[
            s,
            "/images/0",
            "16384×8193 texels exceeds the limit of 134217728",
        ],
    );
}

/// The loader should estimate the memory of the flattened triangles before allocating and
/// refuse a scene that cannot fit. Here one 20 000-triangle mesh is instanced by 50 000 nodes
/// (10⁹ triangles, ≈ 256 GB at the loader's 256 B per triangle): it is refused before any
/// allocation. Run under `ulimit -v` so that a regression fails fast instead of exhausting the machine.
#[test]
fn triangle_count_beyond_memory_is_refused_before_allocating() {
    let dir = scratch("triangles");
    let n_tris = 20_000usize;
    let mut bin = Vec::new();
    for t in 0..n_tris {
        // Small right triangles on a 200 × 100 grid at z = −3.
        let (x, y) = ((t % 200) as f32 * 1e-2, (t / 200) as f32 * 1e-2);
        for p in [[x, y], [x + 5e-3, y], [x, y + 5e-3]] {
            for c in [p[0], p[1], -3.0f32] {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    std::fs::write(dir.join("mesh.bin"), &bin).unwrap();
    let nodes: Vec<String> = (0..50_000)
        .map(|i| {
            format!(
                r#"{{"mesh": 0, "translation": [0, 0, {}]}}"#,
                -(i as f32) * 1e-3
            )
        })
        .collect();
    let scene_nodes: Vec<String> = (0..50_000).map(|i| i.to_string()).collect();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [{}]}}], "nodes": [{}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": {}, "type": "VEC3", "min": [0, 0, -3], "max": [1, 1, -3]}}],
  "bufferViews": [{{"buffer": 0, "byteLength": {}}}],
  "buffers": [{{"uri": "mesh.bin", "byteLength": {}}}]}}"#,
        scene_nodes.join(","),
        nodes.join(","),
        n_tris * 3,
        bin.len(),
        bin.len()
    );
    let scene = dir.join("instanced.gltf");
    std::fs::write(&scene, json).unwrap();
    let out = dir.join("out.exr");
    let r = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 4000000; exec '{}' render '{}' --res 8x8 --spp 1 --quiet -o '{}'",
            env!("CARGO_BIN_EXE_unweave"),
            scene.display(),
            out.display()
        ))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(
        stderr.starts_with("error: ") && stderr.contains("triangles"),
        "expected a clear error about the triangle count: {stderr}"
    );
    assert!(!out.exists());
}
