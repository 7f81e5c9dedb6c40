//! # unweave — a spectral path tracer with an RGB comparison mode
//!
//! `unweave` renders glTF 2.0 scenes on the CPU, either spectrally (hero-wavelength sampling,
//! Wilkie et al. 2014) or in RGB, projects the result to CIE XYZ and writes scene-referred EXR
//! whose luminance is in cd/m². The scene-to-screen transform (exposure, tone reproduction,
//! gamut mapping, LUT grading, SDR/HDR10 encoding) lives in [`display`].
//!
//! The module map follows `DESIGN.md`: wavelength domain in [`spectrum`], tristimulus domain in
//! [`color`], glTF loading in [`scene`], the BVH in [`accel`], scattering in [`bsdf`], emitters in
//! [`light`], the path tracer in [`integrator`], pixel accumulation in [`film`], and file formats
//! in [`io`].

pub mod accel;
pub mod bsdf;
pub mod color;
pub mod compare;
pub mod display;
pub mod figure;
pub mod film;
pub mod integrator;
pub mod io;
pub mod light;
pub mod metamer;
mod prefetch;
pub mod scene;
pub mod spectrum;
