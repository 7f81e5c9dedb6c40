//! `KHR_mesh_quantization`: the same quad written with FLOAT attributes and with 8- and 16-bit
//! integer ones (separate views, one interleaved view with `byteStride`, sparse substitutions,
//! tightly packed 3-byte normals) loads to the same geometry within the quantisation step, and
//! renders the Lambertian closed form; malformed accessors fail with one line naming them.
//!
//! References, independent of the loader:
//! - Decoding (KHR_mesh_quantization "Decoding Quantized Data", glTF 2.0 §3.11): normalized BYTE
//!   `max(c/127, −1)`, UNSIGNED_BYTE `c/255`, SHORT `max(c/32767, −1)`, UNSIGNED_SHORT
//!   `c/65535`; otherwise the integer value. The encoder here rounds `f·127` … (the extension's
//!   float-to-int column), so a decoded component is within half a step `q/2` of the source.
//! - Positions are dequantised by the node transform (translation t, uniform scale S): world =
//!   t + S·f, within `step/2` per axis of the source, step = S·(1/127, 1/255, … or 1).
//! - A unit vector n perturbed by e, |e| ≤ δ = √3·q/2, turns by at most asin(δ) (normals and
//!   tangent directions, after the renormalisation the extension's implementation note asks for).
//! - A Lambertian plane tilted θ under a directional light of E⊥ lux along −Y has luminance
//!   ρ E⊥ cos θ / π (tests/render_lights.rs measures it to 0.0001 % with FLOAT data).

mod common;

use common::*;
use glam::{Vec2, Vec3, Vec4};
use serde_json::{json, Value};
use std::path::Path;
use unweave::scene::Scene;
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

const FLOAT: u32 = 5126;
const BYTE: u32 = 5120;
const UNSIGNED_BYTE: u32 = 5121;
const SHORT: u32 = 5122;
const UNSIGNED_SHORT: u32 = 5123;
const QUANTIZATION: &str = "KHR_mesh_quantization";

/// Bytes per component.
fn size(ct: u32) -> usize {
    match ct {
        BYTE | UNSIGNED_BYTE => 1,
        SHORT | UNSIGNED_SHORT => 2,
        _ => 4,
    }
}

/// The integer range the encoder uses (signed types symmetric, as the extension's encoder
/// `round(f·127)` produces).
fn int_range(ct: u32) -> (f64, f64) {
    match ct {
        BYTE => (-127.0, 127.0),
        UNSIGNED_BYTE => (0.0, 255.0),
        SHORT => (-32767.0, 32767.0),
        UNSIGNED_SHORT => (0.0, 65535.0),
        _ => unreachable!("not an integer type"),
    }
}

/// What one integer unit decodes to: 1/127 … when normalized, else 1.
fn unit(ct: u32, normalized: bool) -> f64 {
    if normalized {
        1.0 / int_range(ct).1
    } else {
        1.0
    }
}

/// Little-endian bytes of component `c` (an integer value, or the float itself for FLOAT).
fn put(ct: u32, c: f64, out: &mut Vec<u8>) {
    match ct {
        BYTE => out.push(c as i8 as u8),
        UNSIGNED_BYTE => out.push(c as u8),
        SHORT => out.extend_from_slice(&(c as i16).to_le_bytes()),
        UNSIGNED_SHORT => out.extend_from_slice(&(c as u16).to_le_bytes()),
        _ => out.extend_from_slice(&(c as f32).to_le_bytes()),
    }
}

/// A component type and normalized flag.
#[derive(Clone, Copy, Debug)]
struct Storage {
    ct: u32,
    normalized: bool,
}

const F32: Storage = Storage {
    ct: FLOAT,
    normalized: false,
};
const fn norm(ct: u32) -> Storage {
    Storage {
        ct,
        normalized: true,
    }
}
const fn int(ct: u32) -> Storage {
    Storage {
        ct,
        normalized: false,
    }
}

/// One encoded attribute: its elements' bytes (unpadded), accessor type, storage, min/max.
struct Attr {
    name: &'static str,
    ty: &'static str,
    storage: Storage,
    elems: Vec<Vec<u8>>,
    min: Vec<f64>,
    max: Vec<f64>,
}

impl Attr {
    fn new(name: &'static str, ty: &'static str, storage: Storage, values: &[Vec<f64>]) -> Self {
        let n = values[0].len();
        let mut min = vec![f64::MAX; n];
        let mut max = vec![f64::MIN; n];
        let elems = values
            .iter()
            .map(|v| {
                let mut b = Vec::new();
                for (k, &c) in v.iter().enumerate() {
                    put(storage.ct, c, &mut b);
                    min[k] = min[k].min(c);
                    max[k] = max[k].max(c);
                }
                b
            })
            .collect();
        Self {
            name,
            ty,
            storage,
            elems,
            min,
            max,
        }
    }

    /// Element size rounded up to the 4-byte alignment of vertex attributes.
    fn aligned(&self) -> usize {
        self.elems[0].len().next_multiple_of(4)
    }

    fn accessor(&self, view: Option<usize>, offset: usize) -> Value {
        let mut a =
            json!({"componentType": self.storage.ct, "count": self.elems.len(), "type": self.ty});
        if let Some(v) = view {
            a["bufferView"] = json!(v);
            a["byteOffset"] = json!(offset);
        }
        if self.storage.normalized {
            a["normalized"] = json!(true);
        }
        if self.name == "POSITION" {
            // In the stored (integer) domain, as glTF 2.0 §5.1 asks.
            a["min"] = json!(self.min);
            a["max"] = json!(self.max);
        }
        a
    }
}

/// The source data: a square of half-size `h` centred at `c` in the plane of unit normal `n`
/// (tilted 40° from +Y toward +X), counter-clockwise seen from +n.
struct Quad {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    tangents: Vec<Vec4>,
    uvs: Vec<Vec2>,
}

const TILT_DEG: f32 = 40.0;

fn plane_normal() -> Vec3 {
    let t = TILT_DEG.to_radians();
    Vec3::new(t.sin(), t.cos(), 0.0)
}

impl Quad {
    /// `varied`: each vertex normal tilted ≈ 11° off the plane normal in its own direction (a
    /// stricter test of the decoding); otherwise every normal is the plane's (for rendering).
    fn new(c: Vec3, h: f32, varied: bool) -> Self {
        let n = plane_normal();
        let u = Vec3::Z;
        let v = n.cross(u);
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
        let positions = corners
            .iter()
            .map(|&(a, b)| c + (u * a + v * b) * h)
            .collect();
        let normals = corners
            .iter()
            .map(|&(a, b)| {
                if varied {
                    (n + (u * a + v * b * 0.5) * 0.2).normalize()
                } else {
                    n
                }
            })
            .collect();
        let tangents = corners
            .iter()
            .enumerate()
            .map(|(i, &(a, _))| {
                let t = (u + v * (0.1 * a)).normalize();
                t.extend(if i < 2 { 1.0 } else { -1.0 })
            })
            .collect();
        let uvs = corners
            .iter()
            .map(|&(a, b)| Vec2::new(0.5 + 0.4 * a, 0.5 - 0.37 * b))
            .collect();
        Self {
            positions,
            normals,
            tangents,
            uvs,
        }
    }
}

/// How each attribute is stored.
#[derive(Clone, Copy, Debug)]
struct Encoding {
    position: Storage,
    normal: Storage,
    tangent: Storage,
    uv: Storage,
}

/// How the encoded attributes are laid out in buffer views.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Layout {
    /// One view per attribute, byteStride = element size rounded up to 4 where it is not a
    /// multiple of 4 (gltfpack's layout).
    Separate,
    /// One view holding all four attributes per vertex, byteStride their sum.
    Interleaved,
    /// POSITION over a view whose vertices 1 and 3 are garbage, corrected by a sparse accessor
    /// with UNSIGNED_BYTE indices; NORMAL with no bufferView (zeros), all four given sparsely
    /// with UNSIGNED_SHORT indices.
    Sparse,
    /// NORMAL tightly packed without byteStride (3-byte elements, against §3.6.2.4's alignment).
    PackedNormals,
}

/// How the loaded values relate to the source, per attribute.
struct Expect {
    /// Largest position error per axis, world units.
    position_tol: f32,
    /// Largest angle between a loaded and a source normal / tangent direction, radians.
    normal_tol_rad: f32,
    tangent_tol_rad: f32,
    /// The loaded UV times this is the source UV (the dequantisation KHR_texture_transform would
    /// apply for non-normalized storage), within `uv_tol`.
    uv_unit: f32,
    uv_tol: f32,
}

/// Angle bound for a unit vector whose components are each within `half_step`.
fn direction_tol(half_step: f64) -> f32 {
    ((3.0f64.sqrt() * half_step).asin() * 1.0001 + 2e-7) as f32
}

/// Writes the quad into `g` with `enc` and `layout`; returns what to expect of the load.
fn add_quad(
    g: &mut GltfBuilder,
    q: &Quad,
    enc: Encoding,
    layout: Layout,
    material: usize,
) -> Expect {
    let quantized = [enc.position, enc.normal, enc.tangent, enc.uv]
        .iter()
        .any(|s| s.ct != FLOAT);
    if quantized {
        g.use_ext(QUANTIZATION);
        if !g.extensions_required.contains(&QUANTIZATION) {
            g.extensions_required.push(QUANTIZATION);
        }
    }
    // -- POSITION: c = round((p − t)/step), the node maps f = c·unit back by t + S·f --
    let lo = q.positions.iter().fold(Vec3::MAX, |a, p| a.min(*p));
    let hi = q.positions.iter().fold(Vec3::MIN, |a, p| a.max(*p));
    let (translation, scale, position_tol, pos_values) = if enc.position.ct == FLOAT {
        let v: Vec<Vec<f64>> = q
            .positions
            .iter()
            .map(|p| p.to_array().iter().map(|&x| f64::from(x)).collect())
            .collect();
        (Vec3::ZERO.as_dvec3(), 1.0, 1e-6, v)
    } else {
        let (i_lo, i_hi) = int_range(enc.position.ct);
        let step = f64::from((hi - lo).max_element()) / (i_hi - i_lo);
        let t = lo.as_dvec3() - glam::DVec3::splat(i_lo * step);
        let v: Vec<Vec<f64>> = q
            .positions
            .iter()
            .map(|p| ((p.as_dvec3() - t) / step).round().to_array().to_vec())
            .collect();
        let s = step / unit(enc.position.ct, enc.position.normalized);
        // Half a step, plus f32 rounding of t + S·f (a few ulps of the coordinates).
        let tol = 0.5 * step
            + 8.0
                * f64::from(f32::EPSILON)
                * (t.abs().max_element()
                    + s * i_hi.abs().max(i_lo.abs())
                        * unit(enc.position.ct, enc.position.normalized));
        (t, s, tol as f32, v)
    };
    // -- NORMAL, TANGENT, TEXCOORD_0: c = round(f/unit) --
    let encode = |s: Storage, v: &[f32]| -> Vec<f64> {
        v.iter()
            .map(|&x| {
                if s.ct == FLOAT {
                    f64::from(x)
                } else {
                    (f64::from(x) / unit(s.ct, s.normalized)).round()
                }
            })
            .collect()
    };
    // Non-normalized UVs are stored as round(uv · 1000) (KHR_texture_transform scale 1/1000).
    let uv_unit = if enc.uv.ct != FLOAT && !enc.uv.normalized {
        1e-3f32
    } else {
        1.0
    };
    let half = |s: Storage| {
        if s.ct == FLOAT {
            0.0
        } else {
            0.5 * unit(s.ct, s.normalized)
        }
    };
    let attrs = [
        Attr::new("POSITION", "VEC3", enc.position, &pos_values),
        Attr::new(
            "NORMAL",
            "VEC3",
            enc.normal,
            &q.normals
                .iter()
                .map(|n| encode(enc.normal, &n.to_array()))
                .collect::<Vec<_>>(),
        ),
        Attr::new(
            "TANGENT",
            "VEC4",
            enc.tangent,
            &q.tangents
                .iter()
                .map(|t| encode(enc.tangent, &t.to_array()))
                .collect::<Vec<_>>(),
        ),
        Attr::new(
            "TEXCOORD_0",
            "VEC2",
            enc.uv,
            &q.uvs
                .iter()
                .map(|t| encode(enc.uv, &(*t / uv_unit).to_array()))
                .collect::<Vec<_>>(),
        ),
    ];
    // A view of `elems`: tightly packed when the elements are a multiple of 4 bytes (or when
    // `tight`), else padded to 4 with that byteStride.
    let view = |g: &mut GltfBuilder, elems: &[Vec<u8>], tight: bool| {
        let len = elems[0].len();
        if tight || len % 4 == 0 {
            g.raw_view(&elems.concat(), None)
        } else {
            let mut bytes = Vec::new();
            for e in elems {
                bytes.extend_from_slice(e);
                bytes.resize(bytes.len().next_multiple_of(4), 0);
            }
            g.raw_view(&bytes, Some(len.next_multiple_of(4)))
        }
    };
    let mut attributes = serde_json::Map::new();
    if layout == Layout::Interleaved {
        let stride: usize = attrs.iter().map(Attr::aligned).sum();
        let mut bytes = Vec::new();
        for v in 0..4 {
            for a in &attrs {
                bytes.extend_from_slice(&a.elems[v]);
                bytes.resize(bytes.len().next_multiple_of(4), 0);
            }
        }
        let v = g.raw_view(&bytes, Some(stride));
        let mut offset = 0;
        for a in &attrs {
            let i = g.raw_accessor(a.accessor(Some(v), offset));
            attributes.insert(a.name.into(), json!(i));
            offset += a.aligned();
        }
    }
    for a in attrs.iter().filter(|_| layout != Layout::Interleaved) {
        let i = match (layout, a.name) {
            (Layout::Sparse, "POSITION") => {
                let mut base = a.elems.clone();
                for k in [1, 3] {
                    base[k] = vec![0x7f; base[k].len()];
                }
                let v = view(g, &base, false);
                let iv = g.raw_view(&[1u8, 3], None);
                let vv = g.raw_view(&[a.elems[1].clone(), a.elems[3].clone()].concat(), None);
                let mut acc = a.accessor(Some(v), 0);
                acc["sparse"] = json!({"count": 2,
                    "indices": {"bufferView": iv, "componentType": UNSIGNED_BYTE},
                    "values": {"bufferView": vv}});
                g.raw_accessor(acc)
            }
            (Layout::Sparse, "NORMAL") => {
                let idx: Vec<u8> = (0u16..4).flat_map(u16::to_le_bytes).collect();
                let iv = g.raw_view(&idx, None);
                let vv = g.raw_view(&a.elems.concat(), None);
                let mut acc = a.accessor(None, 0);
                acc["sparse"] = json!({"count": 4,
                    "indices": {"bufferView": iv, "componentType": UNSIGNED_SHORT},
                    "values": {"bufferView": vv}});
                g.raw_accessor(acc)
            }
            _ => {
                let tight = layout == Layout::PackedNormals && a.name == "NORMAL";
                let v = view(g, &a.elems, tight);
                g.raw_accessor(a.accessor(Some(v), 0))
            }
        };
        attributes.insert(a.name.into(), json!(i));
    }
    let idx: Vec<u8> = [0u16, 1, 2, 0, 2, 3]
        .iter()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let iv = g.raw_view(&idx, None);
    let ia = g.raw_accessor(
        json!({"bufferView": iv, "componentType": UNSIGNED_SHORT, "count": 6, "type": "SCALAR"}),
    );
    g.raw_mesh(
        json!({"attributes": attributes, "indices": ia, "material": material}),
        json!({"translation": translation.as_vec3().to_array(), "scale": [scale as f32, scale as f32, scale as f32]}),
    );
    Expect {
        position_tol,
        normal_tol_rad: direction_tol(half(enc.normal)),
        tangent_tol_rad: direction_tol(half(enc.tangent)),
        uv_unit,
        uv_tol: (half(enc.uv) * f64::from(uv_unit)) as f32 * 1.0001 + 1e-7,
    }
}

/// The quad alone in a document, loaded.
fn load_quad(q: &Quad, enc: Encoding, layout: Layout) -> (Scene, Expect) {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    let expect = add_quad(&mut g, q, enc, layout, m);
    (g.scene(), expect)
}

fn angle(a: Vec3, b: Vec3) -> f32 {
    a.normalize().dot(b.normalize()).clamp(-1.0, 1.0).acos()
}

const FLOATS: Encoding = Encoding {
    position: F32,
    normal: F32,
    tangent: F32,
    uv: F32,
};

/// The encodings tried: the extension's typical one (gltfpack: 16-bit positions, 8-bit normals),
/// the other normalized types, non-normalized signed storage, and FLOAT mixed with integers.
fn encodings() -> Vec<Encoding> {
    vec![
        Encoding {
            position: int(UNSIGNED_SHORT),
            normal: norm(BYTE),
            tangent: norm(SHORT),
            uv: norm(UNSIGNED_BYTE),
        },
        Encoding {
            position: norm(SHORT),
            normal: norm(SHORT),
            tangent: norm(BYTE),
            uv: norm(UNSIGNED_SHORT),
        },
        Encoding {
            position: norm(UNSIGNED_BYTE),
            normal: norm(BYTE),
            tangent: norm(BYTE),
            uv: int(SHORT),
        },
        Encoding {
            position: int(BYTE),
            normal: F32,
            tangent: F32,
            uv: int(UNSIGNED_SHORT),
        },
        Encoding {
            position: norm(UNSIGNED_SHORT),
            normal: norm(SHORT),
            tangent: norm(SHORT),
            uv: norm(BYTE),
        },
    ]
}

/// Checks the first four loaded vertices against the source, returning the largest errors
/// (position, normal angle, tangent angle, uv).
fn check(s: &Scene, q: &Quad, e: &Expect, what: &str) -> [f32; 4] {
    assert_eq!(s.stats.triangles, 2, "{what}");
    assert_eq!(s.positions.len(), 4, "{what}");
    let mut worst = [0.0f32; 4];
    for v in 0..4 {
        let dp = (s.positions[v] - q.positions[v]).abs().max_element();
        let dn = angle(s.normals[v], q.normals[v]);
        let dt = angle(s.tangents[v].truncate(), q.tangents[v].truncate());
        let duv = (s.uvs[v] * e.uv_unit - q.uvs[v]).abs().max_element();
        assert!(
            dp <= e.position_tol,
            "{what}: vertex {v} position {} vs {}: {dp} > {}",
            s.positions[v],
            q.positions[v],
            e.position_tol
        );
        assert!(
            (s.normals[v].length() - 1.0).abs() < 1e-5,
            "{what}: vertex {v} normal {} is not unit",
            s.normals[v]
        );
        assert!(
            dn <= e.normal_tol_rad,
            "{what}: vertex {v} normal {} vs {}: {dn} rad > {}",
            s.normals[v],
            q.normals[v],
            e.normal_tol_rad
        );
        assert!(
            dt <= e.tangent_tol_rad,
            "{what}: vertex {v} tangent {} vs {}: {dt} rad > {}",
            s.tangents[v],
            q.tangents[v],
            e.tangent_tol_rad
        );
        assert_eq!(
            s.tangents[v].w, q.tangents[v].w,
            "{what}: vertex {v} handedness"
        );
        assert!(
            duv <= e.uv_tol,
            "{what}: vertex {v} uv {} (× {}) vs {}: {duv} > {}",
            s.uvs[v],
            e.uv_unit,
            q.uvs[v],
            e.uv_tol
        );
        worst = [
            worst[0].max(dp),
            worst[1].max(dn),
            worst[2].max(dt),
            worst[3].max(duv),
        ];
    }
    worst
}

#[test]
fn float_attributes_load_as_written() {
    let q = Quad::new(Vec3::new(3.25, -1.5, 7.0), 2.0, true);
    let (s, e) = load_quad(&q, FLOATS, Layout::Separate);
    let worst = check(&s, &q, &e, "FLOAT");
    println!("FLOAT: worst {worst:?}");
    assert!(
        s.warnings.iter().all(|w| !w.contains(QUANTIZATION)),
        "{:?}",
        s.warnings
    );
}

#[test]
fn quantized_attributes_load_within_the_quantisation_step() {
    let q = Quad::new(Vec3::new(3.25, -1.5, 7.0), 2.0, true);
    let (float_scene, _) = load_quad(&q, FLOATS, Layout::Separate);
    let mut cases: Vec<(Encoding, Layout)> = encodings()
        .into_iter()
        .map(|e| (e, Layout::Separate))
        .collect();
    for layout in [Layout::Interleaved, Layout::Sparse, Layout::PackedNormals] {
        cases.push((encodings()[0], layout));
        cases.push((encodings()[1], layout));
    }
    for (enc, layout) in cases {
        let what = format!("{enc:?} {layout:?}");
        let (s, e) = load_quad(&q, enc, layout);
        let worst = check(&s, &q, &e, &what);
        println!("{what}: worst position {:.3e} (tol {:.3e}), normal {:.2e} rad (tol {:.2e}), tangent {:.2e} rad (tol {:.2e}), uv {:.2e} (tol {:.2e})",
            worst[0], e.position_tol, worst[1], e.normal_tol_rad, worst[2], e.tangent_tol_rad, worst[3], e.uv_tol);
        // The same geometry as the FLOAT file, within the same bounds.
        for v in 0..4 {
            assert!(
                (s.positions[v] - float_scene.positions[v])
                    .abs()
                    .max_element()
                    <= e.position_tol + 1e-6,
                "{what}"
            );
            assert!(
                angle(s.normals[v], float_scene.normals[v]) <= e.normal_tol_rad + 1e-6,
                "{what}"
            );
        }
        assert_eq!(s.triangles, float_scene.triangles, "{what}");
        let misaligned = s.warnings.iter().any(|w| w.contains("4-byte boundary"));
        // VEC3 of BYTE (3 bytes) or SHORT (6 bytes) without byteStride: not on 4-byte boundaries.
        let packed_unaligned =
            layout == Layout::PackedNormals && (3 * size(enc.normal.ct)) % 4 != 0;
        assert_eq!(misaligned, packed_unaligned, "{what}: {:?}", s.warnings);
        if packed_unaligned {
            assert!(
                s.warnings
                    .iter()
                    .any(|w| w.contains("/accessors/1") && w.contains("tightly packed")),
                "{:?}",
                s.warnings
            );
        }
    }
}

/// A quantized attribute breaks no rule of core glTF but KHR_mesh_quantization's, so the file
/// must say it uses the extension; the error says which.
#[test]
fn quantized_attributes_need_the_extension_listed() {
    let q = Quad::new(Vec3::ZERO, 1.0, false);
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    add_quad(&mut g, &q, encodings()[0], Layout::Separate, m);
    g.extensions_used.retain(|e| *e != QUANTIZATION);
    g.extensions_required.clear();
    let e = load_err(&g.to_json());
    assert!(
        // Attributes are checked in name order: NORMAL (normalized BYTE) first.
        e.contains("/meshes/0/primitives/0/attributes/NORMAL")
            && e.contains("`/accessors/1` is VEC3 of normalized BYTE")
            && e.contains("does not list that extension"),
        "{e}"
    );
    // Listed only in extensionsUsed (the extension asks for extensionsRequired too): read.
    g.use_ext(QUANTIZATION);
    let s = Scene::load_from_slice(g.to_json().as_bytes(), Path::new("q.gltf"), Path::new("."))
        .unwrap();
    assert_eq!(s.stats.triangles, 2);
}

/// Other extensions the renderer implements but the gltf crate does not know were refused when
/// listed in extensionsRequired (the crate's validation rejects every required extension it
/// does not implement itself).
#[test]
fn required_extensions_the_renderer_implements_are_accepted() {
    for ext in [
        "KHR_materials_clearcoat",
        "KHR_materials_sheen",
        "UNWEAVE_spectral",
        QUANTIZATION,
    ] {
        let mut g = GltfBuilder::default();
        let m = g.lambertian([0.5; 3], None, None);
        g.square([0.0; 3], 1.0, 1, false, m);
        g.use_ext(ext);
        g.extensions_required.push(ext);
        let s = Scene::load_from_slice(g.to_json().as_bytes(), Path::new("r.gltf"), Path::new("."))
            .unwrap_or_else(|e| panic!("{ext}: {e}"));
        assert_eq!(s.stats.triangles, 2, "{ext}");
    }
}

// -- a real file: gltfpack's output for the shared Cornell box --

/// `tests/scenes/CornellBox-gltfpack.glb` is the shared CornellBox.glb run through gltfpack
/// 1.3.0 (see the .txt beside it): 14-bit UNSIGNED_SHORT positions under a node scale, normalized
/// BYTE normals. Every loaded vertex lies within half a quantisation step (√3/2 · the node's
/// scale, read from the file) of a vertex of the original, the triangle counts and areas agree,
/// and both render alike under a uniform sky (measured ratio 1.0000 at 24², 32 spp).
#[test]
fn gltfpack_output_matches_its_float_original() {
    let packed_path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/CornellBox-gltfpack.glb");
    let original_path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gltf/CornellBox/CornellBox.glb");
    let bytes = std::fs::read(&packed_path).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let doc: Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    assert_eq!(doc["extensionsRequired"], json!([QUANTIZATION]));
    let pos = doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize;
    assert_eq!(
        doc["accessors"][pos]["componentType"],
        json!(UNSIGNED_SHORT),
        "the file is quantized"
    );
    let step = doc["nodes"][0]["scale"][0].as_f64().unwrap() as f32;
    let packed = Scene::load(&packed_path).unwrap();
    let original = Scene::load(&original_path).unwrap();
    assert_eq!(packed.stats.triangles, original.stats.triangles);
    let tol = 0.5 * 3f32.sqrt() * step * 1.001;
    let mut worst = 0.0f32;
    for p in &packed.positions {
        let d = original
            .positions
            .iter()
            .map(|o| o.distance(*p))
            .fold(f32::MAX, f32::min);
        assert!(
            d <= tol,
            "vertex {p} is {d} from the nearest original vertex (tol {tol})"
        );
        worst = worst.max(d);
    }
    let area = |s: &Scene| -> f64 {
        s.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| s.positions[i as usize].as_dvec3());
                (b - a).cross(c - a).length() * 0.5
            })
            .sum()
    };
    let (lo, hi) = original.bounds();
    // Each edge moves by at most 2·tol: the area by at most about (perimeter · 2 tol) in total.
    let area_rel = (area(&packed) / area(&original) - 1.0).abs();
    println!("gltfpack CornellBox: step {step}, worst vertex distance {worst} (tol {tol}), extent {}, area rel. difference {area_rel:.2e}", (hi - lo).max_element());
    assert!(area_rel < 1e-3, "area differs by {area_rel}");
    let o = Options {
        res: 16,
        spp: 16,
        max_depth: 3,
        ..Options::default()
    };
    let sky = Some(unweave::scene::Environment::Uniform(
        unweave::scene::ColorSpec::rgb(Vec3::splat(1000.0)),
    ));
    let mut a = original.clone();
    a.environment = sky.clone();
    let mut b = packed.clone();
    b.environment = sky;
    let (la, lb) = (
        mean_luminance(&render_scene::<Rgb>(&a, &o)),
        mean_luminance(&render_scene::<Rgb>(&b, &o)),
    );
    println!("gltfpack CornellBox: mean luminance {la:.3} (float) vs {lb:.3} cd/m² (quantized)");
    assert!((lb / la - 1.0).abs() < 0.005, "{la} vs {lb}");
}

// -- rendering: the Lambertian closed form through quantized geometry --

fn directional_plane<C: Carrier>(enc: Encoding, layout: Layout) {
    let (e_lux, rho) = (2000.0f64, 0.4f32);
    let q = Quad::new(Vec3::ZERO, 50.0, false);
    let mut g = GltfBuilder::default();
    let m = g.lambertian([rho; 3], None, None);
    let expect = add_quad(&mut g, &q, enc, layout, m);
    let n = plane_normal();
    g.camera((n * 4.0).to_array(), look_along((-n).to_array()), 0.002);
    g.light(
        json!({"type": "directional", "intensity": e_lux}),
        [0.0, 10.0, 0.0],
        LOOK_DOWN,
    );
    let o = Options {
        max_depth: 2,
        spp: 16,
        ..Options::default()
    };
    let out = render_scene::<C>(&g.scene(), &o);
    let theta = f64::from(TILT_DEG).to_radians();
    let expected = f64::from(rho) * e_lux * theta.cos() / std::f64::consts::PI;
    let measured = mean_luminance(&out);
    let rel = (measured - expected) / expected;
    // The shading normal may turn by the normal bound; cos θ then moves by tan θ · δθ. The
    // FLOAT render is within 0.014 % (tests/render_lights.rs); 0.3 % margin as there.
    let tol = theta.tan() * f64::from(expect.normal_tol_rad) + 0.003;
    println!("{:?} {enc:?} {layout:?}: measured {measured:.4}, expected {expected:.4} cd/m², rel. error {rel:+.5} (tol {tol:.5})", C::MODE);
    assert!(rel.abs() <= tol, "{enc:?} {layout:?}: measured {measured}, expected {expected} (rel. error {rel:+.5} > {tol:.5})");
}

#[test]
fn quantized_plane_renders_the_lambertian_closed_form_rgb() {
    directional_plane::<Rgb>(FLOATS, Layout::Separate);
    for enc in encodings() {
        directional_plane::<Rgb>(enc, Layout::Separate);
    }
    directional_plane::<Rgb>(encodings()[0], Layout::Interleaved);
    directional_plane::<Rgb>(encodings()[0], Layout::Sparse);
}

#[test]
fn quantized_plane_renders_the_lambertian_closed_form_spectral() {
    directional_plane::<Spectral>(encodings()[0], Layout::Separate);
    directional_plane::<Spectral>(encodings()[1], Layout::Interleaved);
}

// -- malformed accessors: one line naming the accessor, never a panic --

fn load_err(doc: &str) -> String {
    load_error(doc, "q.gltf")
}

/// The quantized quad (encoding 0, separate views) as JSON, edited by `edit`, must fail with
/// every fragment of `expected`.
#[track_caller]
fn refused(layout: Layout, edit: impl FnOnce(&mut Value), expected: &[&str]) {
    let q = Quad::new(Vec3::ZERO, 1.0, false);
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    add_quad(&mut g, &q, encodings()[0], layout, m);
    let mut doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    Scene::load_from_slice(
        doc.to_string().as_bytes(),
        Path::new("q.gltf"),
        Path::new("."),
    )
    .expect("the unedited document loads");
    edit(&mut doc);
    let e = load_err(&doc.to_string());
    for x in expected {
        assert!(e.contains(x), "expected `{x}` in: {e}");
    }
    println!("{e}");
}

/// The accessor of attribute `name` in the first primitive.
fn acc<'a>(doc: &'a mut Value, name: &str) -> &'a mut Value {
    let i = doc["meshes"][0]["primitives"][0]["attributes"][name]
        .as_u64()
        .unwrap() as usize;
    &mut doc["accessors"][i]
}

#[test]
fn malformed_quantized_accessors_are_refused_with_their_location() {
    // Accessors: 0 POSITION, 1 NORMAL, 2 TANGENT, 3 TEXCOORD_0, 4 indices; views alike.
    // UNSIGNED_BYTE normals: not in the extension's table.
    refused(
        Layout::Separate,
        |d| acc(d, "NORMAL")["componentType"] = json!(UNSIGNED_BYTE),
        &[
            "/meshes/0/primitives/0/attributes/NORMAL",
            "`/accessors/1` is VEC3 of normalized UNSIGNED_BYTE",
            "normalized BYTE",
        ],
    );
    // Non-normalized BYTE normals are not allowed either.
    refused(
        Layout::Separate,
        |d| acc(d, "NORMAL")["normalized"] = json!(false),
        &["`/accessors/1` is VEC3 of BYTE"],
    );
    // A VEC2 position.
    refused(
        Layout::Separate,
        |d| acc(d, "POSITION")["type"] = json!("VEC2"),
        &["`/accessors/0` is VEC2 of UNSIGNED_SHORT"],
    );
    // Normalized FLOAT (glTF 2.0 §5.1.4), on a position and on an attribute the renderer does
    // not read (still checked).
    refused(
        Layout::Separate,
        |d| {
            acc(d, "POSITION")["componentType"] = json!(FLOAT);
            acc(d, "POSITION")["normalized"] = json!(true);
        },
        &[
            "/attributes/POSITION",
            "`/accessors/0` is VEC3 of normalized FLOAT",
        ],
    );
    refused(
        Layout::Separate,
        |d| {
            let a = d["accessors"].as_array().unwrap().len();
            d["accessors"].as_array_mut().unwrap().push(json!({"bufferView": 2, "componentType": FLOAT, "normalized": true, "count": 4, "type": "VEC4"}));
            d["meshes"][0]["primitives"][0]["attributes"]["COLOR_1"] = json!(a);
        },
        &["/accessors/5/normalized", "must not be true"],
    );
    // Count beyond the view: 5 elements of stride 8 need 38 bytes, the view has 32.
    refused(
        Layout::Separate,
        |d| acc(d, "POSITION")["count"] = json!(5),
        &[
            "/accessors/0",
            "reads 5 elements up to byte 38",
            "(32 bytes)",
        ],
    );
    // An offset pushing the last element past the view.
    refused(
        Layout::Separate,
        |d| acc(d, "TEXCOORD_0")["byteOffset"] = json!(4),
        &["/accessors/3", "past the end of its buffer view"],
    );
    // A stride shorter than the element (8 < 6 is fine; 4 is not).
    refused(
        Layout::Separate,
        |d| d["bufferViews"][0]["byteStride"] = json!(4),
        &[
            "/bufferViews/0/byteStride",
            "4 is smaller than the 6-byte elements",
        ],
    );
    // A buffer view past its buffer.
    refused(
        Layout::Separate,
        |d| d["bufferViews"][2]["byteLength"] = json!(100_000),
        &["/bufferViews/2", "past the end of its buffer"],
    );
    // An accessor naming a view that does not exist.
    refused(
        Layout::Separate,
        |d| acc(d, "TANGENT")["bufferView"] = json!(99),
        &["/accessors/2/bufferView", "99 is not an index"],
    );
    // Interleaved: an offset beyond the interleaved stride's element.
    refused(
        Layout::Interleaved,
        |d| acc(d, "TANGENT")["byteOffset"] = json!(20),
        &["/accessors/2", "past the end of its buffer view"],
    );
}

#[test]
fn malformed_sparse_accessors_are_refused_with_their_location() {
    // Sparse layout: accessor 0 POSITION over view 0, sparse indices view 1 ([1, 3]), values
    // view 2; accessor 1 NORMAL without a view, indices view 3, values view 4.
    refused(
        Layout::Sparse,
        |d| acc(d, "POSITION")["sparse"]["count"] = json!(3),
        &[
            "/accessors/0/sparse/indices",
            "past the end of buffer view 1",
        ],
    );
    refused(
        Layout::Sparse,
        |d| acc(d, "POSITION")["sparse"]["count"] = json!(5),
        &["/accessors/0/sparse/count", "5 is not in [1, 4]"],
    );
    refused(
        Layout::Sparse,
        |d| acc(d, "POSITION")["sparse"]["values"]["byteOffset"] = json!(8),
        &[
            "/accessors/0/sparse/values",
            "past the end of buffer view 2",
        ],
    );
    // Indices that do not increase: view 3 holds 0, 1, 2, 3 as u16, read as u8 0, 0, 1, 0.
    refused(
        Layout::Sparse,
        |d| acc(d, "NORMAL")["sparse"]["indices"]["componentType"] = json!(UNSIGNED_BYTE),
        &[
            "/accessors/1/sparse/indices",
            "index 1 is 0",
            "increase strictly",
        ],
    );
    // An index reaching the count: 0, 1, 2, 3 with a count of 3 … refused by the count first;
    // a single index 3 with the count 3 is the index check.
    refused(
        Layout::Sparse,
        |d| {
            acc(d, "NORMAL")["count"] = json!(3);
            acc(d, "NORMAL")["sparse"]["count"] = json!(1);
            acc(d, "NORMAL")["sparse"]["indices"]["byteOffset"] = json!(6);
        },
        &[
            "/accessors/1/sparse/indices",
            "index 0 is 3",
            "below the accessor's count 3",
        ],
    );
    refused(
        Layout::Sparse,
        |d| acc(d, "NORMAL")["count"] = json!(3),
        &["/accessors/1/sparse/count", "4 is not in [1, 3]"],
    );
    // A view-less accessor whose count asks for more than the zero-fill limit.
    refused(
        Layout::Sparse,
        |d| acc(d, "NORMAL")["count"] = json!(1u64 << 30),
        &["/accessors/1", "has no bufferView"],
    );
}
