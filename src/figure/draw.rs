//! Drawing a figure's data with `plotters`: line plots (linear or log₁₀ x), chromaticity
//! diagrams (line plots with a colour-filled region), stacks of plots and grids of images, to
//! SVG or PNG.
//!
//! SVG: text stays SVG `<text>` (no font needed to view it); a colour fill or an image panel is
//! a PNG embedded as a `data:` URI `<image>` placed right above the background, so it lies under
//! every line and label. PNG: plotters' RGB bitmap backend, text rasterised by `ab_glyph` with
//! the embedded DejaVu Sans 2.37 (Bitstream Vera licence, `font/LICENSE`), written with the
//! crate's own PNG writer (tagged sRGB). Both are written atomically.

use std::path::Path;
use std::sync::Once;

use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::FigureError;
use crate::io::{write_atomically, write_png, PngColour};

/// Output file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Scalable vector graphics.
    Svg,
    /// 8-bit sRGB PNG.
    Png,
}

impl ImageFormat {
    /// The format named by `path`'s extension.
    ///
    /// # Errors
    /// [`FigureError::Format`] when the extension is not `svg` or `png`.
    pub fn from_path(path: &Path) -> Result<ImageFormat, FigureError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("svg") => Ok(ImageFormat::Svg),
            Some("png") => Ok(ImageFormat::Png),
            _ => Err(FigureError::Format(path.to_path_buf())),
        }
    }

    /// The file extension, without the dot.
    #[must_use]
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Svg => "svg",
            ImageFormat::Png => "png",
        }
    }
}

/// A plotted polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text; empty = not in the legend.
    pub label: String,
    /// (x, y) in data units; for a log-x plot, x is the value itself (not its logarithm).
    pub points: Vec<(f64, f64)>,
    /// sRGB colour.
    pub color: [u8; 3],
    /// Drawn dashed.
    pub dashed: bool,
    /// Line width, pixels.
    pub width: u32,
}

impl Curve {
    /// A solid curve 2 px wide.
    #[must_use]
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: [u8; 3]) -> Curve {
        Curve {
            label: label.into(),
            points,
            color,
            dashed: false,
            width: 2,
        }
    }

    /// This curve, dashed.
    #[must_use]
    pub fn dashed(mut self) -> Curve {
        self.dashed = true;
        self
    }

    /// This curve with line width `width` px.
    #[must_use]
    pub fn width(mut self, width: u32) -> Curve {
        self.width = width;
        self
    }

    /// The curve's y at `x`, interpolated linearly between its points (which must be sorted by
    /// x); `None` outside them.
    #[must_use]
    pub fn y_at(&self, x: f64) -> Option<f64> {
        self.points.windows(2).find_map(|w| {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            if (x0..=x1).contains(&x) {
                let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
                Some(y0 + t * (y1 - y0))
            } else {
                None
            }
        })
    }
}

/// A point marked with a dot and a label.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Position in data units.
    pub at: (f64, f64),
    /// Text beside the dot (may be empty).
    pub label: String,
    /// sRGB colour.
    pub color: [u8; 3],
    /// Offset of the label from the dot, pixels (x right, y down).
    pub offset_px: (i32, i32),
}

/// Text at a position in data units, centred there.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Position in data units.
    pub at: (f64, f64),
    /// The text.
    pub text: String,
    /// Font size, pixels.
    pub size: u32,
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendAt {
    /// Upper right corner of the plotting area.
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower right corner.
    LowerRight,
    /// Middle of the right side.
    MiddleRight,
}

/// A region filled with the colour of each chromaticity: a polygon in plot coordinates and the
/// map from plot coordinates to CIE 1931 xy.
#[derive(Debug, Clone)]
pub struct Fill {
    /// The region (closed implicitly).
    pub polygon: Vec<(f64, f64)>,
    /// Plot coordinates → xy.
    pub to_xy: fn((f64, f64)) -> DVec2,
    /// xy → 8-bit sRGB of the fill (see [`super::chromaticity::display_colour`]).
    pub colour: fn(DVec2) -> [u8; 3],
}

/// A line plot: axes with units, curves with a legend, markers, vertical marks, notes.
#[derive(Debug, Clone)]
pub struct LinePlot {
    /// Caption above the plot.
    pub title: String,
    /// x-axis description with unit.
    pub x_label: String,
    /// y-axis description with unit.
    pub y_label: String,
    /// x range in data units (the values, also for a log axis).
    pub x_range: (f64, f64),
    /// y range.
    pub y_range: (f64, f64),
    /// Logarithmic x axis (base 10).
    pub log_x: bool,
    /// The curves, drawn in order.
    pub curves: Vec<Curve>,
    /// Points with labels.
    pub markers: Vec<Marker>,
    /// Vertical lines at x with a label.
    pub vlines: Vec<(f64, String)>,
    /// Free labels.
    pub labels: Vec<Label>,
    /// Lines of text printed in a corner of the plotting area.
    pub notes: Vec<String>,
    /// The corner for the notes (`UpperLeft` or `LowerRight`).
    pub notes_at: LegendAt,
    /// Legend position.
    pub legend: LegendAt,
    /// Optional colour fill.
    pub fill: Option<Fill>,
    /// Draw the grid.
    pub grid: bool,
}

impl LinePlot {
    /// An empty plot with titles and ranges; legend upper right, grid on.
    #[must_use]
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        x_range: (f64, f64),
        y_range: (f64, f64),
    ) -> LinePlot {
        LinePlot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_range,
            y_range,
            log_x: false,
            curves: Vec::new(),
            markers: Vec::new(),
            vlines: Vec::new(),
            labels: Vec::new(),
            notes: Vec::new(),
            notes_at: LegendAt::UpperLeft,
            legend: LegendAt::UpperRight,
            fill: None,
            grid: true,
        }
    }

    /// The curve whose label is `label`.
    #[must_use]
    pub fn curve(&self, label: &str) -> Option<&Curve> {
        self.curves.iter().find(|c| c.label == label)
    }
}

/// One image of an [`ImageGrid`].
#[derive(Debug, Clone, PartialEq)]
pub struct ImagePanel {
    /// Caption above the image.
    pub caption: String,
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// 8-bit sRGB, interleaved, row-major, top row first.
    pub rgb: Vec<u8>,
}

/// Images in a grid with captions.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageGrid {
    /// Title above the grid.
    pub title: String,
    /// Images per row.
    pub columns: usize,
    /// The images.
    pub panels: Vec<ImagePanel>,
    /// Lines of text under the grid.
    pub notes: Vec<String>,
}

/// What a figure draws.
#[derive(Debug, Clone)]
pub enum Drawing {
    /// One plot.
    Plot(LinePlot),
    /// Plots stacked vertically, same width.
    Stack(Vec<LinePlot>),
    /// A grid of images.
    Images(ImageGrid),
}

/// Pixels to place at an absolute position of the output.
struct Raster {
    x: i32,
    y: i32,
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

/// What differs between the two backends: where images go.
trait FigureBackend: DrawingBackend + Sized {
    /// True when images are collected and inserted after drawing (SVG), false when they are
    /// blitted at once (bitmap).
    const DEFERS_IMAGES: bool;
}

impl FigureBackend for SVGBackend<'_> {
    const DEFERS_IMAGES: bool = true;
}

impl FigureBackend for BitMapBackend<'_> {
    const DEFERS_IMAGES: bool = false;
}

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Places `raster` at `(x, y)` relative to `area`'s top-left pixel.
fn place<DB: FigureBackend>(
    area: &DrawingArea<DB, Shift>,
    x: i32,
    y: i32,
    width: u32,
    height: u32,
    rgb: Vec<u8>,
    deferred: &mut Vec<Raster>,
) -> DrawResult {
    if DB::DEFERS_IMAGES {
        let (bx, by) = area.get_base_pixel();
        deferred.push(Raster {
            x: bx + x,
            y: by + y,
            width,
            height,
            rgb,
        });
        Ok(())
    } else {
        let element = BitMapElement::with_owned_buffer((x, y), (width, height), rgb)
            .ok_or("image buffer has the wrong size")?;
        area.draw(&element).map_err(err)
    }
}

const FONT: &str = "sans-serif";
static DEJAVU_SANS: &[u8] = include_bytes!("font/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is a valid TrueType file (checked by the tests that draw PNGs).
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS);
    });
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Formats a tick of a log₁₀ axis: the value 10^v with up to three significant digits.
fn log_tick(v: f64) -> String {
    let x = 10f64.powf(v);
    if (v - v.round()).abs() < 1e-9 && v.round() >= 0.0 {
        format!("{x:.0}")
    } else {
        let digits = (2.0 - x.log10().floor()).max(0.0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    }
}

fn point_in_polygon(p: (f64, f64), polygon: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let n = polygon.len();
    for i in 0..n {
        let (xi, yi) = polygon[i];
        let (xj, yj) = polygon[(i + n - 1) % n];
        if (yi > p.1) != (yj > p.1) && p.0 < (xj - xi) * (p.1 - yi) / (yj - yi) + xi {
            inside = !inside;
        }
    }
    inside
}

fn draw_plot<DB: FigureBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &LinePlot,
    deferred: &mut Vec<Raster>,
) -> DrawResult {
    let fx = |x: f64| if plot.log_x { x.log10() } else { x };
    let (x0, x1) = (fx(plot.x_range.0), fx(plot.x_range.1));
    let (y0, y1) = plot.y_range;
    let mut chart = ChartBuilder::on(area)
        .caption(&plot.title, (FONT, 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;

    if let Some(fill) = &plot.fill {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let (w, h) = ((xr.end - xr.start).max(1), (yr.end - yr.start).max(1));
        let mut pixels = vec![255u8; (w * h * 3) as usize];
        for j in 0..h {
            let y = y1 - (f64::from(j) + 0.5) / f64::from(h) * (y1 - y0);
            for i in 0..w {
                let x = x0 + (f64::from(i) + 0.5) / f64::from(w) * (x1 - x0);
                if point_in_polygon((x, y), &fill.polygon) {
                    let c = (fill.colour)((fill.to_xy)((x, y)));
                    let k = ((j * w + i) * 3) as usize;
                    pixels[k..k + 3].copy_from_slice(&c);
                }
            }
        }
        let (bx, by) = area.get_base_pixel();
        place(
            area,
            xr.start - bx,
            yr.start - by,
            w as u32,
            h as u32,
            pixels,
            deferred,
        )?;
    }

    let log_x = plot.log_x;
    let formatter = move |v: &f64| {
        if log_x {
            log_tick(*v)
        } else {
            format!("{}", (v * 1e6).round() / 1e6)
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&plot.x_label)
        .y_desc(&plot.y_label)
        .axis_desc_style((FONT, 17))
        .label_style((FONT, 14))
        .x_label_formatter(&formatter)
        .x_labels(if log_x {
            (x1 - x0).round() as usize + 1
        } else {
            10
        });
    if plot.grid && plot.fill.is_some() {
        // Over a colour fill only the major lines, faint.
        mesh.light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(200, 200, 200).mix(0.5));
    } else if plot.grid {
        mesh.light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(210, 210, 210));
    } else {
        mesh.disable_mesh();
    }
    mesh.draw().map_err(err)?;

    for (k, (x, label)) in plot.vlines.iter().enumerate() {
        let x = fx(*x);
        let style = ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(vec![(x, y0), (x, y1)], 6, 4, style))
            .map_err(err)?;
        let top = y1 - (0.04 + 0.06 * k as f64) * (y1 - y0);
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (x, top),
                TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center)),
            )))
            .map_err(err)?;
    }

    for curve in &plot.curves {
        let color = rgb(curve.color);
        let style = ShapeStyle::from(&color).stroke_width(curve.width);
        let points: Vec<(f64, f64)> = curve.points.iter().map(|&(x, y)| (fx(x), y)).collect();
        let legend_style = style;
        let dashed = curve.dashed;
        let anno = if curve.dashed {
            chart
                .draw_series(DashedLineSeries::new(points, 8, 5, style))
                .map_err(err)?
        } else {
            chart
                .draw_series(LineSeries::new(points, style))
                .map_err(err)?
        };
        if !curve.label.is_empty() {
            anno.label(curve.label.clone()).legend(move |(x, y)| {
                if dashed {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (8, 0)], legend_style)
                        + PathElement::new(vec![(13, 0), (21, 0)], legend_style)
                } else {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (10, 0)], legend_style)
                        + PathElement::new(vec![(10, 0), (21, 0)], legend_style)
                }
            });
        }
    }

    for m in &plot.markers {
        let color = rgb(m.color);
        let at = (fx(m.at.0), m.at.1);
        let (dx, dy) = m.offset_px;
        let label = m.label.clone();
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(at)
                    + Circle::new((0, 0), 5, ShapeStyle::from(&color).filled())
                    + Circle::new((0, 0), 5, ShapeStyle::from(&BLACK).stroke_width(1))
                    + Text::new(
                        label,
                        (dx, dy),
                        TextStyle::from((FONT, 15).into_font())
                            .pos(Pos::new(HPos::Left, VPos::Center)),
                    ),
            ))
            .map_err(err)?;
    }

    for l in &plot.labels {
        chart
            .draw_series(std::iter::once(Text::new(
                l.text.clone(),
                (fx(l.at.0), l.at.1),
                TextStyle::from((FONT, l.size).into_font())
                    .pos(Pos::new(HPos::Center, VPos::Center)),
            )))
            .map_err(err)?;
    }

    if plot.curves.iter().any(|c| !c.label.is_empty()) {
        let position = match plot.legend {
            LegendAt::UpperRight => SeriesLabelPosition::UpperRight,
            LegendAt::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendAt::LowerRight => SeriesLabelPosition::LowerRight,
            LegendAt::MiddleRight => SeriesLabelPosition::MiddleRight,
        };
        chart
            .configure_series_labels()
            .position(position)
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(120, 120, 120))
            .margin(10)
            .draw()
            .map_err(err)?;
    }

    if !plot.notes.is_empty() {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let (bx, by) = area.get_base_pixel();
        let n = plot.notes.len() as i32;
        for (k, line) in plot.notes.iter().enumerate() {
            let k = k as i32;
            let (x, y, h) = match plot.notes_at {
                LegendAt::LowerRight => (
                    xr.end - bx - 12,
                    yr.end - by - 14 - 20 * (n - 1 - k),
                    HPos::Right,
                ),
                _ => (xr.start - bx + 12, yr.start - by + 14 + 20 * k, HPos::Left),
            };
            area.draw(&Text::new(
                line.clone(),
                (x, y),
                TextStyle::from((FONT, 15).into_font()).pos(Pos::new(h, VPos::Center)),
            ))
            .map_err(err)?;
        }
    }
    Ok(())
}

fn draw_images<DB: FigureBackend>(
    root: &DrawingArea<DB, Shift>,
    grid: &ImageGrid,
    deferred: &mut Vec<Raster>,
) -> DrawResult {
    let body = root.titled(&grid.title, (FONT, 22)).map_err(err)?;
    let (_, total_h) = body.dim_in_pixel();
    let notes_h = 22 * grid.notes.len() as u32 + if grid.notes.is_empty() { 0 } else { 8 };
    let (cells_area, notes_area) = body.split_vertically(total_h.saturating_sub(notes_h));
    let columns = grid.columns.max(1);
    let rows = grid.panels.len().div_ceil(columns).max(1);
    let cells = cells_area.split_evenly((rows, columns));
    for (panel, cell) in grid.panels.iter().zip(cells.iter()) {
        let (cw, ch) = cell.dim_in_pixel();
        let caption_h = 28i32;
        cell.draw(&Text::new(
            panel.caption.clone(),
            (cw as i32 / 2, caption_h / 2),
            TextStyle::from((FONT, 17).into_font()).pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(err)?;
        // Scale the image down (nearest neighbour) if it does not fit the cell.
        let room_w = cw.saturating_sub(8).max(1) as usize;
        let room_h = (ch as i32 - caption_h - 6).max(1) as usize;
        let scale = (room_w as f64 / panel.width as f64)
            .min(room_h as f64 / panel.height as f64)
            .min(1.0);
        let (w, h) = (
            ((panel.width as f64 * scale) as usize).max(1),
            ((panel.height as f64 * scale) as usize).max(1),
        );
        let mut pixels = vec![0u8; w * h * 3];
        for j in 0..h {
            let sj = ((j as f64 + 0.5) / scale) as usize;
            for i in 0..w {
                let si = ((i as f64 + 0.5) / scale) as usize;
                let s = (sj.min(panel.height - 1) * panel.width + si.min(panel.width - 1)) * 3;
                pixels[(j * w + i) * 3..(j * w + i) * 3 + 3].copy_from_slice(&panel.rgb[s..s + 3]);
            }
        }
        let x = (cw as i32 - w as i32) / 2;
        place(cell, x, caption_h, w as u32, h as u32, pixels, deferred)?;
    }
    for (k, line) in grid.notes.iter().enumerate() {
        notes_area
            .draw(&Text::new(
                line.clone(),
                (12, 4 + 11 + 22 * k as i32),
                TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(err)?;
    }
    Ok(())
}

fn draw_all<DB: FigureBackend>(
    root: &DrawingArea<DB, Shift>,
    drawing: &Drawing,
    deferred: &mut Vec<Raster>,
) -> DrawResult {
    root.fill(&WHITE).map_err(err)?;
    match drawing {
        Drawing::Plot(plot) => draw_plot(root, plot, deferred)?,
        Drawing::Stack(plots) => {
            let areas = root.split_evenly((plots.len().max(1), 1));
            for (plot, area) in plots.iter().zip(areas.iter()) {
                draw_plot(area, plot, deferred)?;
            }
        }
        Drawing::Images(grid) => draw_images(root, grid, deferred)?,
    }
    root.present().map_err(err)
}

fn encode_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut writer = encoder.write_header().map_err(err)?;
        writer.write_image_data(rgb).map_err(err)?;
    }
    Ok(bytes)
}

/// Inserts the deferred images into the SVG text right after the background rectangle.
fn insert_images(svg: &mut String, rasters: &[Raster]) -> Result<(), String> {
    if rasters.is_empty() {
        return Ok(());
    }
    let mut images = String::new();
    for r in rasters {
        let png = encode_png(r.width, r.height, &r.rgb)?;
        images.push_str(&format!(
            "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" href=\"data:image/png;base64,{}\"/>\n",
            r.x,
            r.y,
            r.width,
            r.height,
            crate::io::base64::encode(&png)
        ));
    }
    let svg_start = svg.find("<svg").ok_or("plotters wrote no <svg> element")?;
    let after_open = svg_start + svg[svg_start..].find('>').ok_or("unterminated <svg>")? + 1;
    let at = match svg[after_open..].find("<rect") {
        Some(r) => {
            let rect = after_open + r;
            rect + svg[rect..].find("/>").ok_or("unterminated <rect>")? + 2
        }
        None => after_open,
    };
    let at = if svg[at..].starts_with('\n') {
        at + 1
    } else {
        at
    };
    svg.insert_str(at, &images);
    Ok(())
}

/// Draws `drawing` at `size` and writes it to `path` as `format`, atomically.
///
/// # Errors
/// [`FigureError::Draw`] if plotters fails (naming `figure`), [`FigureError::Io`] naming the
/// file if it cannot be written.
pub fn write(
    drawing: &Drawing,
    figure: &str,
    format: ImageFormat,
    size: (u32, u32),
    path: &Path,
) -> Result<(), FigureError> {
    let bytes = render(drawing, figure, format, size)?;
    match format {
        ImageFormat::Svg => write_atomically(path, |w| std::io::Write::write_all(w, &bytes))?,
        ImageFormat::Png => {
            let rgb: Vec<u16> = bytes.iter().map(|&b| u16::from(b)).collect();
            write_png(
                path,
                size.0 as usize,
                size.1 as usize,
                &rgb,
                8,
                PngColour::Srgb,
            )?;
        }
    }
    Ok(())
}

/// Draws `drawing` in memory: the SVG text as bytes, or the PNG's interleaved 8-bit RGB
/// pixels (`size.0 × size.1 × 3`).
///
/// # Errors
/// [`FigureError::Draw`] if plotters fails or `size` is zero.
pub fn render(
    drawing: &Drawing,
    figure: &str,
    format: ImageFormat,
    size: (u32, u32),
) -> Result<Vec<u8>, FigureError> {
    let fail = |message: String| FigureError::Draw {
        figure: figure.to_owned(),
        message,
    };
    if size.0 < 50 || size.1 < 50 || size.0 > 16384 || size.1 > 16384 {
        return Err(fail(format!(
            "size {}×{} px is outside 50–16384 px per side",
            size.0, size.1
        )));
    }
    register_font();
    let mut deferred = Vec::new();
    match format {
        ImageFormat::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                draw_all(&root, drawing, &mut deferred).map_err(fail)?;
            }
            insert_images(&mut svg, &deferred).map_err(fail)?;
            Ok(svg.into_bytes())
        }
        ImageFormat::Png => {
            let mut pixels = vec![255u8; size.0 as usize * size.1 as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
                draw_all(&root, drawing, &mut deferred).map_err(fail)?;
            }
            Ok(pixels)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_read_as_values() {
        assert_eq!(log_tick(-3.0), "0.001");
        assert_eq!(log_tick(0.0), "1");
        assert_eq!(log_tick(2.0), "100");
        assert_eq!(log_tick(-1.0), "0.1");
    }

    #[test]
    fn polygon_contains_its_inside_only() {
        let square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        assert!(point_in_polygon((0.5, 0.5), &square));
        assert!(!point_in_polygon((1.5, 0.5), &square));
        assert!(!point_in_polygon((0.5, -0.1), &square));
    }
}
