//! Outputs of `unweave metamer`: spectral CSVs (the format `Spectrum::from_csv_file` reads), an
//! SVG plot of the two curves, the table rows, and a two-patch glTF 2.0 scene
//! (`KHR_lights_punctual` spots with `UNWEAVE_spectral` SPDs, Lambertian patches).

use super::{grid_nm, GRID_LEN};
use serde::Serialize;
use serde_json::json;

/// One row of the metamer table: the pair under one illuminant.
#[derive(Clone, Debug, Serialize)]
pub struct IlluminantRow {
    /// Illuminant name.
    pub illuminant: String,
    /// `reference` or `test`.
    pub role: String,
    /// Chromaticity of the first curve.
    pub xy_first: [f64; 2],
    /// Chromaticity of the second curve.
    pub xy_second: [f64; 2],
    /// CIELAB of the first curve (this illuminant's white).
    pub lab_first: [f64; 3],
    /// CIELAB of the second curve.
    pub lab_second: [f64; 3],
    /// CIEDE2000 between them.
    pub delta_e_2000: f64,
}

/// A spectral CSV (`wavelength_nm,<column>`) with `#` comment lines first.
#[must_use]
pub fn spectrum_csv(comments: &[String], column: &str, values: &[f64]) -> String {
    let mut s = String::new();
    for c in comments {
        s.push_str("# ");
        s.push_str(c);
        s.push('\n');
    }
    s.push_str(&format!("wavelength_nm,{column}\n"));
    for (i, v) in values.iter().enumerate() {
        s.push_str(&format!("{},{:.6}\n", grid_nm(i), v));
    }
    s
}

/// An SVG line plot of the two curves over 380–780 nm, reflectance 0–1.
#[must_use]
pub fn curves_svg(title: &str, first: (&str, &[f64]), second: (&str, &[f64])) -> String {
    let (w, h) = (640.0, 400.0);
    let (l, r, t, b) = (60.0, 20.0, 40.0, 50.0);
    let x = |nm: f64| l + (nm - 380.0) / 400.0 * (w - l - r);
    let y = |v: f64| t + (1.0 - v) * (h - t - b);
    let path = |vals: &[f64]| {
        (0..GRID_LEN.min(vals.len()))
            .map(|i| format!("{:.1},{:.1}", x(grid_nm(i)), y(vals[i])))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
        w / 2.0,
        xml_escape(title)
    );
    for k in 0..=10 {
        let v = k as f64 / 10.0;
        s.push_str(&format!(
            "<line x1=\"{l}\" x2=\"{}\" y1=\"{yy:.1}\" y2=\"{yy:.1}\" stroke=\"#ddd\"/>\n",
            w - r,
            yy = y(v)
        ));
        if k % 2 == 0 {
            s.push_str(&format!(
                "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{v:.1}</text>\n",
                l - 6.0,
                y(v) + 4.0
            ));
        }
    }
    for nm in (400..=780).step_by(50) {
        let xx = x(f64::from(nm));
        s.push_str(&format!(
            "<line x1=\"{xx:.1}\" x2=\"{xx:.1}\" y1=\"{t}\" y2=\"{}\" stroke=\"#ddd\"/>\n<text x=\"{xx:.1}\" y=\"{}\" text-anchor=\"middle\">{nm}</text>\n",
            h - b,
            h - b + 16.0
        ));
    }
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">wavelength (nm)</text>\n<text x=\"16\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">reflectance factor</text>\n",
        (l + w - r) / 2.0,
        h - 12.0,
        (t + h - b) / 2.0,
        (t + h - b) / 2.0
    ));
    s.push_str(&format!(
        "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"2\" points=\"{}\"/>\n<polyline fill=\"none\" stroke=\"#d62728\" stroke-width=\"2\" stroke-dasharray=\"6 3\" points=\"{}\"/>\n",
        path(first.1),
        path(second.1)
    ));
    s.push_str(&format!(
        "<line x1=\"{}\" x2=\"{}\" y1=\"{t2}\" y2=\"{t2}\" stroke=\"#1f77b4\" stroke-width=\"2\"/><text x=\"{}\" y=\"{}\">{}</text>\n<line x1=\"{}\" x2=\"{}\" y1=\"{t3}\" y2=\"{t3}\" stroke=\"#d62728\" stroke-width=\"2\" stroke-dasharray=\"6 3\"/><text x=\"{}\" y=\"{}\">{}</text>\n</svg>\n",
        l + 10.0,
        l + 40.0,
        l + 46.0,
        t + 14.0,
        xml_escape(first.0),
        l + 10.0,
        l + 40.0,
        l + 46.0,
        t + 32.0,
        xml_escape(second.0),
        t2 = t + 10.0,
        t3 = t + 28.0
    ));
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A two-patch scene: the pair side by side under `lights[0]` (left) and `lights[1]` (right),
/// each pair lit by its own spot 10 m above it (100 lux, uniform to 0.2 % over the patches).
/// `first_csv`/`second_csv` and the light SPD references are written as given (relative to the
/// glTF file, or built-in names). Patches 0.35 × 0.5 m; camera straight down.
#[must_use]
pub fn two_patch_scene(
    first_csv: &str,
    second_csv: &str,
    lights: [(&str, &str); 2],
    rgb_fallback: [[f64; 3]; 2],
) -> String {
    let mut blob: Vec<u8> = Vec::new();
    let mut accessors = Vec::new();
    let mut views = Vec::new();
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    let mut materials = Vec::new();
    let mut push = |bytes: &[u8],
                    count: usize,
                    kind: &str,
                    ctype: u32,
                    target: u32,
                    mm: Option<([f32; 3], [f32; 3])>,
                    blob: &mut Vec<u8>| {
        while blob.len() % 4 != 0 {
            blob.push(0);
        }
        let off = blob.len();
        blob.extend_from_slice(bytes);
        views.push(
            json!({"buffer": 0, "byteOffset": off, "byteLength": bytes.len(), "target": target}),
        );
        let mut a = json!({"bufferView": views.len() - 1, "componentType": ctype, "count": count, "type": kind});
        if let Some((lo, hi)) = mm {
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let mut quads = Vec::new();
    for (side, (label, _)) in lights.iter().enumerate() {
        let cx = if side == 0 { -0.75f32 } else { 0.75 };
        for (k, (csv, rgb)) in [(first_csv, rgb_fallback[0]), (second_csv, rgb_fallback[1])]
            .iter()
            .enumerate()
        {
            materials.push(json!({
                "name": format!("metamer {} under {}", k + 1, label),
                "pbrMetallicRoughness": {"baseColorFactor": [rgb[0], rgb[1], rgb[2], 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
                "extensions": {"UNWEAVE_spectral": {"model": "lambertian", "reflectance": csv}}
            }));
            let x = cx + if k == 0 { -0.2 } else { 0.2 };
            quads.push((
                format!("metamer {} ({label})", k + 1),
                x,
                materials.len() - 1,
            ));
        }
    }
    for (name, x, material) in &quads {
        let (hw, hd) = (0.175f32, 0.25f32);
        let p = [
            [x - hw, 0.0, -hd],
            [x - hw, 0.0, hd],
            [x + hw, 0.0, hd],
            [x + hw, 0.0, -hd],
        ];
        let pb: Vec<u8> = p.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let pa = push(
            &pb,
            4,
            "VEC3",
            5126,
            34962,
            Some(([x - hw, 0.0, -hd], [x + hw, 0.0, hd])),
            &mut blob,
        );
        let nb: Vec<u8> = [[0.0f32, 1.0, 0.0]; 4]
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let na = push(&nb, 4, "VEC3", 5126, 34962, None, &mut blob);
        let ib: Vec<u8> = [0u32, 1, 2, 0, 2, 3]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let ia = push(&ib, 6, "SCALAR", 5125, 34963, None, &mut blob);
        meshes.push(json!({"name": name, "primitives": [{"attributes": {"POSITION": pa, "NORMAL": na}, "indices": ia, "material": material}]}));
        nodes.push(json!({"name": name, "mesh": meshes.len() - 1}));
    }
    let look_down = [
        -std::f64::consts::FRAC_1_SQRT_2,
        0.0,
        0.0,
        std::f64::consts::FRAC_1_SQRT_2,
    ];
    let mut light_list = Vec::new();
    for (side, (label, spd)) in lights.iter().enumerate() {
        let cx = if side == 0 { -0.75 } else { 0.75 };
        light_list.push(json!({
            "name": format!("{label} light"), "type": "spot", "color": [1.0, 1.0, 1.0], "intensity": 10000.0,
            "spot": {"innerConeAngle": 4f64.to_radians(), "outerConeAngle": 5f64.to_radians()},
            "extensions": {"UNWEAVE_spectral": {"spd": spd}}
        }));
        nodes.push(json!({"name": format!("{label} light"), "translation": [cx, 10.0, 0.0], "rotation": look_down,
            "extensions": {"KHR_lights_punctual": {"light": light_list.len() - 1}}}));
    }
    nodes.push(
        json!({"name": "top", "translation": [0.0, 3.0, 0.0], "rotation": look_down, "camera": 0}),
    );
    let doc = json!({
        "asset": {"version": "2.0", "generator": "unweave metamer", "extras": {"description": format!("A metamer pair under {} (left) and {} (right), 100 lux each.", lights[0].0, lights[1].0)}},
        "extensionsUsed": ["KHR_lights_punctual", "UNWEAVE_spectral"],
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "cameras": [{"name": "top", "type": "perspective", "perspective": {"yfov": 2.0 * (0.6f64 / 3.0).atan(), "znear": 0.01, "aspectRatio": 2.0}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": blob.len(), "uri": format!("data:application/octet-stream;base64,{}", crate::io::base64::encode(&blob))}],
        "extensions": {"KHR_lights_punctual": {"lights": light_list}},
    });
    serde_json::to_string_pretty(&doc).expect("serialisable") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_through_the_spectrum_parser() {
        let v: Vec<f64> = (0..GRID_LEN).map(|i| i as f64 / 100.0).collect();
        let text = spectrum_csv(&["made by a test".into()], "r", &v);
        let s = crate::spectrum::Spectrum::from_csv_text(&text, "t.csv").unwrap();
        assert!((s.eval(382.5) - 0.005).abs() < 1e-6);
        assert!((s.eval(780.0) - 0.8).abs() < 1e-6);
    }
}
