//! `auto:lighting` on a real render (issue 4): an 18 % grey card lit by the scene's light lands
//! at scene value 0.18 whatever the albedos around it, using the renderer's `albedo` AOV —
//! while a reflected-light meter (`auto:log-average`) moves with the surroundings.

mod common;

use common::*;
use serde_json::json;
use unweave::display::exposure::{Exposure, ExposureInput};
use unweave::spectrum::carrier::Spectral;

/// A 6×6 checkerboard of Lambertian tiles with `albedo(i)`, the centre tile an 18 % grey card,
/// lit head-on by a directional light of 800 lux, seen from above.
fn board(albedo: impl Fn(usize) -> f32) -> (GltfBuilder, Vec<usize>) {
    let mut g = GltfBuilder::default();
    let mut card_material = Vec::new();
    for i in 0..36 {
        let (cx, cz) = ((i % 6) as f32 - 2.5, (i / 6) as f32 - 2.5);
        let a = if i == 14 { 0.18 } else { albedo(i) };
        let m = g.lambertian(
            [a; 3],
            None,
            Some(json!({ "reflectance": format!("constant:{a}") })),
        );
        if i == 14 {
            card_material.push(m);
        }
        g.square([cx, 0.0, cz], 0.5, 1, false, m);
    }
    g.light(
        json!({"type": "directional", "intensity": 800.0}),
        [0.0, 5.0, 0.0],
        LOOK_DOWN,
    );
    g.camera([0.0, 12.0, 0.0], LOOK_DOWN, 0.5);
    (g, card_material)
}

fn luminance(c: glam::Vec3) -> f64 {
    c.dot(glam::Vec3::new(0.212_639, 0.715_169, 0.072_192)) as f64
}

/// (card's scene value under auto:lighting, under auto:log-average).
fn card_values(albedo: impl Fn(usize) -> f32) -> (f64, f64) {
    let (g, card) = board(albedo);
    let out = render_scene::<Spectral>(
        &g.scene(),
        &Options {
            res: 48,
            spp: 16,
            max_depth: 2,
            ..Options::default()
        },
    );
    let lum: Vec<f64> = out.rgb.iter().map(|c| luminance(*c)).collect();
    let alb: Vec<f64> = out.albedo.iter().map(|c| luminance(*c)).collect();
    let input = ExposureInput {
        luminance_cd_m2: &lum,
        albedo_luminance: Some(&alb),
    };
    let lighting = "auto:lighting"
        .parse::<Exposure>()
        .unwrap()
        .resolve(&input)
        .unwrap()
        .scale;
    let log_avg = "auto:log-average"
        .parse::<Exposure>()
        .unwrap()
        .resolve(&input)
        .unwrap()
        .scale;
    // Mean luminance of the card's pixels (material id of the centre tile), leaving out the
    // pixels on its border, whose samples also see the neighbouring tiles.
    let card_px: Vec<f64> = out
        .material_id
        .iter()
        .zip(&lum)
        .zip(&alb)
        .filter(|((m, _), a)| **m as usize == card[0] && (**a / 0.18 - 1.0).abs() < 1e-3)
        .map(|((_, l), _)| *l)
        .collect();
    assert!(card_px.len() > 20, "the card is in view");
    let l_card = card_px.iter().sum::<f64>() / card_px.len() as f64;
    (lighting * l_card, log_avg * l_card)
}

#[test]
fn auto_lighting_puts_a_rendered_grey_card_at_018_whatever_its_surroundings() {
    let (bright_l, bright_r) = card_values(|i| [0.9, 0.6, 0.75][i % 3]);
    let (dark_l, dark_r) = card_values(|i| [0.03, 0.06, 0.1][i % 3]);
    for v in [bright_l, dark_l] {
        assert!(
            (v / 0.18 - 1.0).abs() < 0.02,
            "auto:lighting put the card at {v}"
        );
    }
    // A reflected-light meter is fooled by the surroundings: the card moves by several ×.
    assert!(
        dark_r / bright_r > 3.0,
        "log-average: {bright_r} vs {dark_r}"
    );
}
