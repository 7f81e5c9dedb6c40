//! Tristimulus domain: everything after a spectrum has been seen by an observer.
//!
//! How to use: get an [`Observer`] (`Observer::cie1931_2()`), turn a spectrum into XYZ with
//! [`Observer::spectrum_to_xyz`] (or the normalised [`Observer::reflectance_to_xyz`]), then
//! convert with the free functions of [`xyz`], [`lab`], [`ictcp`], [`jzazbz`], or into an RGB
//! space with [`RgbSpace`]. Differences are in [`delta_e`], photometric quantities in
//! [`photometry`], CCT in [`temperature`], dominant wavelength and purity in [`dominant`].
//!
//! Conventions: f64 throughout (f32 accessors exist for the renderer's hot loop); wavelengths in
//! nm, integrals are plain Riemann sums at Δλ = 1 nm over 360–830 nm; relative XYZ has Y = 100
//! for the perfect diffuser unless a function says otherwise; absolute XYZ (ICtCp, Jzazbz) is in
//! cd/m². Matrices are glam column-major `DMat3`, acting on column vectors (`M * rgb = xyz`).
//!
//! | module | implements |
//! | --- | --- |
//! | [`observer`] | CIE colour-matching functions (CIE 015:2018 §7), Stiles & Burch 1955 r̄ḡb̄ |
//! | [`photometry`] | V(λ), V′(λ), K_m, luminous quantities (CIE 015:2018 §7.2, ISO 23539) |
//! | [`xyz`] | xyY, CIE 1960 uv, CIE 1976 u′v′ (CIE 015:2018 §7.3, §8.1) |
//! | [`space`] | RGB spaces derived from primaries + white (SMPTE RP 177) |
//! | [`adaptation`] | von Kries / Bradford / CAT02 chromatic adaptation |
//! | [`lab`] | CIELAB and CIELUV (CIE 015:2018 §8.2) |
//! | [`ictcp`] | ICtCp (ITU-R BT.2100) |
//! | [`jzazbz`] | Jzazbz (Safdar et al. 2017) |
//! | [`delta_e`] | ΔE*ab 1976, ΔE94, CIEDE2000 (Sharma, Wu & Dalal 2005) |
//! | [`temperature`] | CCT and Duv (minimum distance to the Planckian locus, CIE 015:2018 §9.5) |
//! | [`dominant`] | dominant/complementary wavelength, excitation and colorimetric purity (CIE 015:2018 §9.1) |

pub mod adaptation;
pub mod delta_e;
pub mod dominant;
mod error;
pub mod ictcp;
pub mod jzazbz;
pub mod lab;
pub mod observer;
pub mod photometry;
pub mod space;
mod table;
pub mod temperature;
pub mod xyz;

pub use adaptation::{adaptation_matrix, ChromaticAdaptation};
pub use dominant::{dominant_wavelength, spectral_locus, DominantWavelength};
pub use error::ColorError;
pub use observer::Observer;
pub use space::RgbSpace;
pub use temperature::{cct_duv, Cct};
