//! The figures of the 'Light and Color' chapter, computed from the library and drawn with
//! `plotters` (`unweave figure`).
//!
//! Every figure's data come from the same functions the renderer uses — the CIE 1931 2°
//! observer and the other [`Observer`]s (CIE 015:2018 §7), the Stiles & Burch (1955) r̄ḡb̄
//! functions, V(λ)/V′(λ) from [`crate::color::photometry`], the derived RGB spaces of
//! [`RgbSpace`], u′v′ of [`crate::color::xyz`] (CIE 015:2018 §8.1), dominant wavelength from
//! [`crate::color::dominant`] (CIE 015:2018 §9.1), the built-in and CSV [`crate::spectrum::Spectrum`]s,
//! the tone operators of [`crate::display::tonemap`] and, for `tone-transforms`, a spectral render
//! through [`crate::display::render_to_display`]. So each figure is also a visual test of that
//! code; `tests/figure_*.rs` check the plotted series against independent references.
//!
//! How to use: pick a [`Figure`] (`Figure::from_name("chromaticity")`), build its data with the
//! module's `data` function (e.g. [`chromaticity::data`]) to inspect the numbers, or draw it
//! with [`write_figure`] to an `.svg` (text as SVG text) or `.png` (text rasterised with the
//! embedded DejaVu Sans).
//!
//! | figure | chapter | module |
//! | --- | --- | --- |
//! | `spds` | Fig. 8.3 | [`spds`] |
//! | `photometric` | Fig. 8.4 | [`photometric`] |
//! | `rgb-cmfs` | Fig. 8.5 | [`cmfs`] |
//! | `xyz-cmfs` | Fig. 8.6 | [`cmfs`] |
//! | `chromaticity` | Fig. 8.8 | [`chromaticity`] |
//! | `ucs-gamuts` | Figs. 8.9, 8.12 | [`ucs`] |
//! | `laser-screen` | Fig. 8.10 | [`spds`] |
//! | `banana` | Fig. 8.11 | [`spds`] |
//! | `tone-curves` | — | [`tone`] |
//! | `tone-transforms` | Fig. 8.15 | [`tone`] |
//! | `dominant-wavelength` | — | [`chromaticity`] |

pub mod chromaticity;
pub mod cmfs;
pub mod draw;
pub mod photometric;
pub mod spds;
pub mod tone;
pub mod ucs;

use std::path::{Path, PathBuf};

use crate::color::Observer;
use crate::io::IoError;
use crate::spectrum::SpectrumError;

pub use draw::{Curve, Drawing, ImageFormat};

/// One of the chapter's figures (a closed set).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    /// SPDs of a green laser, an RGB laser projector showing white, and D65 (Fig. 8.3).
    Spds,
    /// Photopic V(λ) and scotopic V′(λ) (Fig. 8.4).
    Photometric,
    /// Stiles & Burch 1955 r̄ḡb̄ with their negative lobes (Fig. 8.5).
    RgbCmfs,
    /// CIE x̄ȳz̄ (1931 2°, and the observer chosen with `--observer`) (Fig. 8.6).
    XyzCmfs,
    /// CIE 1931 xy diagram with locus, purple line, sRGB gamut and D65 (Fig. 8.8).
    Chromaticity,
    /// CIE 1976 u′v′ diagram with sRGB, DCI-P3, ACEScg and Rec.2020 (Figs. 8.9, 8.12).
    UcsGamuts,
    /// Screen reflectance above laser-projector and D65 SPDs (Fig. 8.10).
    LaserScreen,
    /// The banana reflectance (Fig. 8.11).
    Banana,
    /// Every tone operator on one log-x plot.
    ToneCurves,
    /// One HDR render through four tone operators, 2×2 (Fig. 8.15).
    ToneTransforms,
    /// Dominant wavelength and excitation purity on the xy diagram.
    DominantWavelength,
}

impl Figure {
    /// Every figure, in the chapter's order.
    pub const ALL: [Figure; 11] = [
        Figure::Spds,
        Figure::Photometric,
        Figure::RgbCmfs,
        Figure::XyzCmfs,
        Figure::Chromaticity,
        Figure::UcsGamuts,
        Figure::LaserScreen,
        Figure::Banana,
        Figure::ToneCurves,
        Figure::ToneTransforms,
        Figure::DominantWavelength,
    ];

    /// The command-line name, e.g. `"ucs-gamuts"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Figure::Spds => "spds",
            Figure::Photometric => "photometric",
            Figure::RgbCmfs => "rgb-cmfs",
            Figure::XyzCmfs => "xyz-cmfs",
            Figure::Chromaticity => "chromaticity",
            Figure::UcsGamuts => "ucs-gamuts",
            Figure::LaserScreen => "laser-screen",
            Figure::Banana => "banana",
            Figure::ToneCurves => "tone-curves",
            Figure::ToneTransforms => "tone-transforms",
            Figure::DominantWavelength => "dominant-wavelength",
        }
    }

    /// One line saying what the figure shows.
    #[must_use]
    pub fn summary(self) -> &'static str {
        match self {
            Figure::Spds => "Fig. 8.3: SPDs of a green laser, an RGB laser projector showing white, and D65",
            Figure::Photometric => "Fig. 8.4: photopic V(λ), scotopic V′(λ) dashed",
            Figure::RgbCmfs => "Fig. 8.5: Stiles & Burch 1955 r̄ḡb̄ colour-matching functions, negative lobes included",
            Figure::XyzCmfs => "Fig. 8.6: CIE 1931 2° x̄ȳz̄ (and the --observer, dashed)",
            Figure::Chromaticity => "Fig. 8.8: CIE 1931 xy diagram, locus in nm, purple line, sRGB gamut, D65, filled with colour",
            Figure::UcsGamuts => "Figs. 8.9/8.12: CIE 1976 u′v′ with sRGB, DCI-P3, ACEScg, Rec.2020 gamuts and whites",
            Figure::LaserScreen => "Fig. 8.10: laser-screen reflectance above laser and D65 SPDs, reflected fractions printed",
            Figure::Banana => "Fig. 8.11: the banana reflectance",
            Figure::ToneCurves => "every tone operator of the display module, scene value → display value, log x, 0.18 marked",
            Figure::ToneTransforms => "Fig. 8.15: one HDR render through clip, Reinhard, filmic (Hable) and hue-preserving (Frostbite), 2×2",
            Figure::DominantWavelength => "dominant/complementary wavelength and excitation purity on the xy diagram",
        }
    }

    /// The figure called `name`.
    ///
    /// # Errors
    /// [`FigureError::UnknownName`] listing the valid names.
    pub fn from_name(name: &str) -> Result<Figure, FigureError> {
        let key = name.trim().to_ascii_lowercase().replace('_', "-");
        Figure::ALL
            .into_iter()
            .find(|f| f.name() == key)
            .ok_or_else(|| FigureError::UnknownName {
                given: name.to_owned(),
                valid: Figure::ALL.map(Figure::name).join(", "),
            })
    }

    /// Default output size in pixels (SVG user units).
    #[must_use]
    pub fn default_size(self) -> (u32, u32) {
        match self {
            Figure::Chromaticity | Figure::UcsGamuts | Figure::DominantWavelength => (800, 800),
            Figure::LaserScreen => (900, 800),
            Figure::ToneTransforms => (760, 800),
            _ => (900, 560),
        }
    }
}

/// Inputs a figure may need beyond the library's built-in data.
#[derive(Debug, Clone)]
pub struct FigureOptions {
    /// Output size in pixels; `None` = [`Figure::default_size`].
    pub size: Option<(u32, u32)>,
    /// The second observer of `xyz-cmfs` (drawn dashed beside CIE 1931 2°) and the observer of
    /// the diagrams.
    pub observer: &'static Observer,
    /// Folder with the chapter's spectra (`laser-projector.csv`, `laser-screen.csv`,
    /// `banana.csv`); `None` = the built-in copies of `scenes/spectra/`.
    pub spectra_dir: Option<PathBuf>,
    /// `tone-transforms`: a scene-referred EXR to tone-map; `None` = render the built-in scene.
    pub hdr_image: Option<PathBuf>,
    /// `tone-transforms`: glTF scene to render when there is no `hdr_image` (`None` = the built-in
    /// Cornell box).
    pub scene: Option<PathBuf>,
    /// `tone-transforms`: render size (square) in pixels.
    pub render_size: usize,
    /// `tone-transforms`: samples per pixel of the render.
    pub spp: u64,
}

impl Default for FigureOptions {
    fn default() -> Self {
        FigureOptions {
            size: None,
            observer: Observer::cie1931_2(),
            spectra_dir: None,
            hdr_image: None,
            scene: None,
            render_size: 320,
            spp: 64,
        }
    }
}

/// An error building or writing a figure; one line naming the file or argument.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// An unknown figure name.
    #[error("unknown figure {given:?}; valid: {valid}, all")]
    UnknownName {
        /// What was given.
        given: String,
        /// The valid names.
        valid: String,
    },
    /// An output path whose extension is neither `.svg` nor `.png`.
    #[error("{}: expected an output ending in .svg or .png", .0.display())]
    Format(PathBuf),
    /// A spectrum the figure needs could not be found or read.
    #[error("{what}: {source}")]
    Spectrum {
        /// Which curve.
        what: String,
        /// The underlying error.
        source: SpectrumError,
    },
    /// A spectrum file the figure needs is missing.
    #[error("{what}: {} does not exist (--spectra names the folder with the chapter's spectra)", dir.join(file).display())]
    MissingSpectrum {
        /// Which curve.
        what: String,
        /// The file name looked for.
        file: String,
        /// The folder searched.
        dir: PathBuf,
    },
    /// Building the render or the display image for `tone-transforms` failed.
    #[error("{0}")]
    Render(String),
    /// plotters failed to draw.
    #[error("drawing {figure}: {message}")]
    Draw {
        /// The figure.
        figure: String,
        /// plotters' message.
        message: String,
    },
    /// Writing the output.
    #[error(transparent)]
    Io(#[from] IoError),
}

/// Builds `figure`'s drawing (its data, labelled) without writing anything.
///
/// # Errors
/// Missing or malformed input spectra; for `tone-transforms`, a scene or EXR that cannot be
/// loaded.
pub fn build(figure: Figure, options: &FigureOptions) -> Result<Drawing, FigureError> {
    Ok(match figure {
        Figure::Spds => spds::drawing(&spds::data(options.spectra_dir.as_deref())?),
        Figure::Photometric => photometric::drawing(&photometric::data()),
        Figure::RgbCmfs => cmfs::rgb_drawing(&cmfs::rgb_data()),
        Figure::XyzCmfs => cmfs::xyz_drawing(&cmfs::xyz_data(options.observer)),
        Figure::Chromaticity => chromaticity::drawing(&chromaticity::data(options.observer)),
        Figure::UcsGamuts => ucs::drawing(&ucs::data(options.observer)),
        Figure::LaserScreen => {
            spds::laser_screen_drawing(&spds::laser_screen_data(options.spectra_dir.as_deref())?)
        }
        Figure::Banana => spds::banana_drawing(&spds::banana_data(options.spectra_dir.as_deref())?),
        Figure::ToneCurves => tone::curves_drawing(&tone::curves_data()),
        Figure::ToneTransforms => tone::transforms_drawing(&tone::transforms_data(options)?),
        Figure::DominantWavelength => {
            chromaticity::dominant_drawing(&chromaticity::dominant_data(options.observer)?)
        }
    })
}

/// Builds `figure` and writes it to `path` (`.svg` or `.png`, chosen by the extension),
/// atomically.
///
/// # Errors
/// [`FigureError::Format`] for another extension, the errors of [`build`], drawing and I/O
/// errors naming the file.
pub fn write_figure(
    figure: Figure,
    options: &FigureOptions,
    path: &Path,
) -> Result<(), FigureError> {
    let format = ImageFormat::from_path(path)?;
    let drawing = build(figure, options)?;
    let size = options.size.unwrap_or_else(|| figure.default_size());
    draw::write(&drawing, figure.name(), format, size, path)
}
