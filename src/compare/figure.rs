//! The `compare.png` figure: the renders side by side (top row, each through the same display
//! transform), and under each RGB render its ΔE2000 map against the spectral render (bottom row),
//! with a labelled colour bar in the bottom-left cell.
//!
//! The heat map's colour scale runs from 0 to a "nice" maximum (1, 2 or 5 × 10ᵏ, at least 1)
//! above the 99th percentile of all maps, so that a few outliers do not wash the map out; values
//! above it are drawn in the top colour. Colours are piecewise linear through six samples of
//! matplotlib's perceptually uniform `inferno` map (van der Walt & Smith 2015) at 0, 0.2, …, 1.

use super::font::{draw_text, GLYPH_H};

/// Six samples of `inferno` at t = 0, 0.2, 0.4, 0.6, 0.8, 1 (sRGB 8-bit).
const INFERNO: [[f64; 3]; 6] = [
    [0.0, 0.0, 4.0],
    [66.0, 10.0, 104.0],
    [147.0, 38.0, 103.0],
    [221.0, 81.0, 58.0],
    [252.0, 165.0, 10.0],
    [252.0, 255.0, 164.0],
];

/// Colour of `t` ∈ [0, 1] on the heat-map scale (clamped).
#[must_use]
pub fn heat_colour(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let x = t * 5.0;
    let i = (x.floor() as usize).min(4);
    let f = x - i as f64;
    let c = |k: usize| (INFERNO[i][k] * (1.0 - f) + INFERNO[i + 1][k] * f).round() as u8;
    [c(0), c(1), c(2)]
}

/// The smallest of 1, 2, 5 × 10ᵏ that is ≥ `v`, and at least 1.
#[must_use]
pub fn nice_ceiling(v: f64) -> f64 {
    if !(v.is_finite() && v > 1.0) {
        return 1.0;
    }
    let k = v.log10().floor();
    let base = 10f64.powf(k);
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * base >= v * (1.0 - 1e-12) {
            return m * base;
        }
    }
    10.0 * base
}

/// A labelled image tile (interleaved RGB8, `width`×`height` of the figure's tile size).
pub struct Tile<'a> {
    /// Caption above the tile.
    pub label: String,
    /// Pixels, RGB8 interleaved, row-major, top row first.
    pub rgb8: &'a [u8],
}

/// A labelled ΔE map.
pub struct HeatMap<'a> {
    /// Caption above the map.
    pub label: String,
    /// ΔE per pixel.
    pub delta_e: &'a [f64],
}

/// An RGB8 figure.
pub struct Figure {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// Interleaved RGB8, row-major.
    pub rgb8: Vec<u8>,
    /// The top of the colour scale (ΔE00).
    pub scale_max: f64,
}

const MARGIN: usize = 8;
const BACKGROUND: [u8; 3] = [24, 24, 24];
const TEXT: [u8; 3] = [235, 235, 235];

fn blit(canvas: &mut [u8], cw: usize, x0: usize, y0: usize, w: usize, h: usize, src: &[u8]) {
    for y in 0..h {
        let dst = 3 * ((y0 + y) * cw + x0);
        canvas[dst..dst + 3 * w].copy_from_slice(&src[3 * y * w..3 * (y + 1) * w]);
    }
}

/// Lays out `tiles` (top row) and `maps` (bottom row, one per tile after the first) of
/// `w`×`h` pixels each, with the colour bar in the bottom-left cell.
#[must_use]
pub fn compose(w: usize, h: usize, tiles: &[Tile<'_>], maps: &[HeatMap<'_>]) -> Figure {
    let scale = if w >= 160 { 2 } else { 1 };
    let label_h = GLYPH_H * scale + 6;
    let cols = tiles.len().max(maps.len() + 1);
    let width = MARGIN + cols * (w + MARGIN);
    let height = MARGIN + 2 * (label_h + h + MARGIN);
    let mut canvas = vec![0u8; 3 * width * height];
    for px in canvas.chunks_exact_mut(3) {
        px.copy_from_slice(&BACKGROUND);
    }
    let col_x = |c: usize| MARGIN + c * (w + MARGIN);
    let row_y = |r: usize| MARGIN + r * (label_h + h + MARGIN);

    for (c, t) in tiles.iter().enumerate() {
        draw_text(
            &mut canvas,
            width,
            col_x(c),
            row_y(0),
            &t.label,
            scale,
            TEXT,
        );
        blit(
            &mut canvas,
            width,
            col_x(c),
            row_y(0) + label_h,
            w,
            h,
            t.rgb8,
        );
    }

    // Colour scale above the 99th percentile of all maps.
    let mut all: Vec<f64> = maps
        .iter()
        .flat_map(|m| m.delta_e.iter().copied())
        .filter(|v| v.is_finite())
        .collect();
    all.sort_by(f64::total_cmp);
    let p99 = if all.is_empty() {
        0.0
    } else {
        all[((all.len() - 1) as f64 * 0.99).round() as usize]
    };
    let scale_max = nice_ceiling(p99);

    for (k, m) in maps.iter().enumerate() {
        let c = k + 1;
        draw_text(
            &mut canvas,
            width,
            col_x(c),
            row_y(1),
            &m.label,
            scale,
            TEXT,
        );
        let img: Vec<u8> = m
            .delta_e
            .iter()
            .flat_map(|d| heat_colour(d / scale_max))
            .collect();
        blit(&mut canvas, width, col_x(c), row_y(1) + label_h, w, h, &img);
    }

    // -- colour bar in the bottom-left cell --
    let x0 = col_x(0);
    let y0 = row_y(1) + label_h;
    draw_text(&mut canvas, width, x0, row_y(1), "ΔE2000", scale, TEXT);
    let bar_w = (w / 8).clamp(6, 24);
    let bar_x = x0 + 4;
    for y in 0..h {
        let t = 1.0 - y as f64 / (h.max(2) - 1) as f64;
        let colour = heat_colour(t);
        for x in bar_x..bar_x + bar_w {
            let i = 3 * ((y0 + y) * width + x);
            canvas[i..i + 3].copy_from_slice(&colour);
        }
    }
    let ticks = 5;
    for k in 0..ticks {
        let v = scale_max * k as f64 / (ticks - 1) as f64;
        let y = y0 + ((1.0 - k as f64 / (ticks - 1) as f64) * (h - 1) as f64).round() as usize;
        let label = if scale_max >= 10.0 || v.fract() == 0.0 {
            format!("{v:.0}")
        } else {
            format!("{v:.2}")
        };
        let label = if k == ticks - 1 {
            format!("{label}+")
        } else {
            label
        };
        let tick_x = bar_x + bar_w;
        for x in tick_x..(tick_x + 3).min(width) {
            let i = 3 * (y * width + x);
            canvas[i..i + 3].copy_from_slice(&TEXT);
        }
        let text_y = y
            .saturating_sub(GLYPH_H * scale / 2)
            .max(y0)
            .min(y0 + h - GLYPH_H * scale);
        draw_text(
            &mut canvas,
            width,
            tick_x + 3 + 2 * scale,
            text_y,
            &label,
            scale,
            TEXT,
        );
    }
    Figure {
        width,
        height,
        rgb8: canvas,
        scale_max,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ceilings() {
        assert_eq!(nice_ceiling(0.3), 1.0);
        assert_eq!(nice_ceiling(1.0), 1.0);
        assert_eq!(nice_ceiling(1.2), 2.0);
        assert_eq!(nice_ceiling(3.0), 5.0);
        assert_eq!(nice_ceiling(7.0), 10.0);
        assert_eq!(nice_ceiling(20.0), 20.0);
        assert_eq!(nice_ceiling(21.0), 50.0);
    }

    #[test]
    fn heat_scale_ends_at_inferno_ends() {
        assert_eq!(heat_colour(0.0), [0, 0, 4]);
        assert_eq!(heat_colour(1.0), [252, 255, 164]);
        assert_eq!(heat_colour(2.0), [252, 255, 164]);
        // Halfway between the samples at 0.4 and 0.6.
        assert_eq!(heat_colour(0.5), [184, 60, 81]);
    }

    #[test]
    fn layout_places_maps_under_rgb_tiles() {
        let (w, h) = (20, 10);
        let red = [255u8, 0, 0].repeat(w * h);
        let green = [0u8, 255, 0].repeat(w * h);
        let de = vec![1000.0; w * h];
        let f = compose(
            w,
            h,
            &[
                Tile {
                    label: "s".into(),
                    rgb8: &red,
                },
                Tile {
                    label: "r".into(),
                    rgb8: &green,
                },
            ],
            &[HeatMap {
                label: "d".into(),
                delta_e: &de,
            }],
        );
        assert_eq!(f.width, MARGIN + 2 * (w + MARGIN));
        let px = |x: usize, y: usize| &f.rgb8[3 * (y * f.width + x)..3 * (y * f.width + x) + 3];
        let label_h = GLYPH_H + 6;
        assert_eq!(px(MARGIN + 1, MARGIN + label_h + 1), &[255, 0, 0]);
        assert_eq!(px(2 * MARGIN + w + 1, MARGIN + label_h + 1), &[0, 255, 0]);
        let y1 = MARGIN + label_h + h + MARGIN + label_h + 1;
        // ΔE far above the scale is drawn in the top colour.
        assert_eq!(px(2 * MARGIN + w + 1, y1), &[252, 255, 164]);
    }
}
