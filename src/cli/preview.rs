//! The quick `--png` preview of `unweave render`: log-average auto exposure (key 0.18,
//! Reinhard et al. 2002), the Reinhard curve L/(1+L) on luminance, sRGB encoding (IEC 61966-2-1).
//! The full scene-to-screen transform is `unweave display`.

use anyhow::Result;
use std::path::Path;
use unweave::color::RgbSpace;
use unweave::display::transfer::srgb_encode;
use unweave::integrator::RenderOutput;
use unweave::io::png::{write_png, PngColour};

/// Writes the preview PNG of a render.
pub fn write_preview(path: &Path, out: &RenderOutput, working: &RgbSpace) -> Result<()> {
    let to_srgb = unweave::color::space::conversion_matrix(
        working,
        RgbSpace::srgb(),
        Some(unweave::color::ChromaticAdaptation::Bradford),
    )
    .as_mat3();
    let lum = RgbSpace::srgb().luminance_coefficients().as_vec3();
    let rgb: Vec<glam::Vec3> = out.rgb.iter().map(|c| to_srgb * *c).collect();
    let mut log_sum = 0.0f64;
    for c in &rgb {
        log_sum += (1e-4 + c.dot(lum).max(0.0) as f64).ln();
    }
    let log_avg = (log_sum / rgb.len().max(1) as f64).exp();
    let scale = 0.18 / log_avg.max(1e-9);
    let mut px = Vec::with_capacity(rgb.len() * 3);
    for c in &rgb {
        let v = c.max(glam::Vec3::ZERO) * scale as f32;
        let l = v.dot(lum);
        let v = if l > 0.0 {
            v * ((l / (1.0 + l)) / l)
        } else {
            v
        };
        for k in 0..3 {
            px.push((srgb_encode(v[k].clamp(0.0, 1.0) as f64) * 255.0).round() as u16);
        }
    }
    write_png(path, out.width, out.height, &px, 8, PngColour::Srgb)?;
    Ok(())
}
