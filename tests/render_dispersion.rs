//! Dispersion: a white emitter strip seen through a dense-flint wedge prism (Schott N-SF11, Sellmeier) splits
//! into colours in spectral mode — the secondaries are terminated at the dispersive interface and
//! each wavelength takes its own path — and stays white in RGB mode, which refracts all three
//! channels with n at 589.3 nm.

mod common;

use common::*;
use serde_json::json;
use unweave::spectrum::carrier::{Rgb, Spectral};

fn prism_scene() -> GltfBuilder {
    let mut g = GltfBuilder::default();
    g.use_ext("UNWEAVE_spectral");
    g.materials.push(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {"UNWEAVE_spectral": {"model": "dielectric", "ior": {"sellmeier": {
            "B": [1.737_596_95, 0.313_747_346, 1.898_781_01], "C": [0.013_188_707, 0.062_306_814_2, 155.236_29]}}}}
    }));
    let glass = g.materials.len() - 1;
    // A 30° wedge: front face z = 1 facing the camera, back face z = −1 + x·tan 30° (so light
    // leaves it at θ = asin(n sin 30°), about 62° for n = 1.77 and 65° for n = 1.81), extruded
    // along y. Vertices: front 0..3, back 4..7.
    let t = 30f32.to_radians().tan();
    let back = |x: f32| -1.0 + x * t;
    let pos = [
        [-1.5, -2.0, 1.0],
        [1.5, -2.0, 1.0],
        [1.5, 2.0, 1.0],
        [-1.5, 2.0, 1.0],
        [-1.5, -2.0, back(-1.5)],
        [1.5, -2.0, back(1.5)],
        [1.5, 2.0, back(1.5)],
        [-1.5, 2.0, back(-1.5)],
    ];
    let tris = [
        [0, 1, 2],
        [0, 2, 3], // front (+z)
        [4, 6, 5],
        [4, 7, 6], // back
        [0, 4, 5],
        [0, 5, 1], // bottom (−y)
        [3, 2, 6],
        [3, 6, 7], // top (+y)
        [0, 3, 7],
        [0, 7, 4], // left (−x)
        [1, 5, 6],
        [1, 6, 2], // right (+x)
    ];
    g.mesh(&pos, &tris, glass);
    // A white emitter strip behind the wedge, facing +z, where the deviated view lands.
    let lamp = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], 100.0)), None);
    g.mesh(
        &[
            [-2.3, -1.0, -7.0],
            [-1.7, -1.0, -7.0],
            [-1.7, 1.0, -7.0],
            [-2.3, 1.0, -7.0],
        ],
        &[[0, 1, 2], [0, 2, 3]],
        lamp,
    );
    g.camera([0.0, 0.0, 8.0], IDENTITY, 0.6);
    g
}

/// Horizontal centroids (pixels) of the red and blue channels over the image.
fn red_blue_centroids(out: &unweave::integrator::RenderOutput) -> (f64, f64) {
    let (mut r, mut rx, mut b, mut bx) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (i, c) in out.rgb.iter().enumerate() {
        let x = (i % out.width) as f64;
        r += c.x.max(0.0) as f64;
        rx += c.x.max(0.0) as f64 * x;
        b += c.z.max(0.0) as f64;
        bx += c.z.max(0.0) as f64 * x;
    }
    (rx / r, bx / b)
}

#[test]
fn a_prism_splits_white_light_only_in_spectral_mode() {
    let scene = prism_scene();
    let scene = scene.scene();
    let o = Options {
        res: 96,
        spp: 256,
        max_depth: 12,
        ..Options::default()
    };
    let spectral = render_scene::<Spectral>(&scene, &o);
    let rgb = render_scene::<Rgb>(&scene, &o);
    assert!(
        mean_luminance(&rgb) > 0.0 && mean_luminance(&spectral) > 0.0,
        "the strip is visible through the prism"
    );
    // Blue is refracted more than red (n_F > n_C): its image of the strip sits elsewhere.
    let (sr, sb) = red_blue_centroids(&spectral);
    let (rr, rb) = red_blue_centroids(&rgb);
    assert!(
        (rr - rb).abs() < 0.05,
        "RGB mode cannot disperse: red at {rr} px, blue at {rb} px"
    );
    assert!(
        (sr - sb).abs() > 1.0,
        "spectral mode separates red ({sr} px) from blue ({sb} px)"
    );
}
