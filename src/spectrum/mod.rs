//! Wavelength domain (placeholder).
