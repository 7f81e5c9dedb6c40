//! The `UNWEAVE_spectral` glTF extension (`DESIGN.md`): measured reflectance, emission,
//! dispersive IOR and conductor η/k on materials, and SPDs on lights.
//!
//! A spectrum reference is a built-in name, a CSV path relative to the glTF file, or an inline
//! `{ "wavelengths": [...], "values": [...] }` (nm). Sellmeier coefficients take λ in µm (C in
//! µm²), Cauchy `{ "A", "B" }` with B in µm², as glass catalogues publish them.
//!
//! A `reflectance` replaces the base colour factor's spectrum only: the base colour texture and
//! `COLOR_0` still multiply it (their RGB product uplifted per lane, `integrator::surface`), for
//! every `model` that has a base colour (`lambertian` albedo, `dielectric` transmission tint, the
//! glTF BRDF); `conductor` has none and ignores both.

use super::material::{Ior, MaterialModel};
use super::{ColorSpec, SceneError};
use crate::spectrum::Spectrum;
use serde_json::Value;
use std::path::Path;

/// Extension name.
pub const NAME: &str = "UNWEAVE_spectral";

/// Largest IOR accepted (as for `KHR_materials_ior`; diamond is 2.42).
const IOR_MAX: f32 = 10.0;

/// What `UNWEAVE_spectral` says about a material.
#[derive(Debug, Default)]
pub struct MaterialSpectral {
    pub model: Option<String>,
    pub reflectance: Option<Spectrum>,
    pub emission: Option<Spectrum>,
    pub ior: Option<Ior>,
    pub conductor: Option<(Spectrum, Spectrum)>,
}

pub struct Context<'a> {
    pub file: &'a Path,
    pub base_dir: &'a Path,
    pub warnings: &'a mut Vec<String>,
}

/// The largest reflectance accepted (with a warning above 1): fluorescent whiteners measure a
/// little above 1, and a surface that returns more than twice the light it receives makes a
/// path's throughput grow without bound — it is refused.
const MAX_REFLECTANCE: f32 = 2.0;

impl Context<'_> {
    fn err(&self, pointer: &str, message: impl Into<String>) -> SceneError {
        SceneError::new(self.file, pointer, message)
    }

    /// Parses a spectrum reference at `pointer`.
    pub fn spectrum(&mut self, value: &Value, pointer: &str) -> Result<Spectrum, SceneError> {
        match value {
            Value::String(reference) => Spectrum::from_reference(reference, self.base_dir)
                .map_err(|e| self.err(pointer, e.to_string())),
            Value::Object(map) => {
                let numbers = |key: &str| -> Result<Vec<f32>, SceneError> {
                    let arr = map.get(key).and_then(Value::as_array).ok_or_else(|| {
                        self.err(pointer, format!("expected an array `{key}` of numbers"))
                    })?;
                    arr.iter()
                        .enumerate()
                        .map(|(i, v)| {
                            v.as_f64().map(|x| x as f32).ok_or_else(|| {
                                self.err(&format!("{pointer}/{key}/{i}"), format!("expected a number, found {v}"))
                            })
                        })
                        .collect()
                };
                let wavelengths = numbers("wavelengths")?;
                let values = numbers("values")?;
                Spectrum::tabulated(wavelengths, values).map_err(|e| self.err(pointer, e.to_string()))
            }
            other => Err(self.err(
                pointer,
                format!(
                    "expected a spectrum: a built-in name, a CSV path or {{\"wavelengths\": [...], \"values\": [...]}}, found {other}"
                ),
            )),
        }
    }

    /// A spectrum that gives the shape of an emission (a material's `emission`, a light's
    /// `spd`): non-negative over 360–830 nm and not zero there, since it is scaled to carry the
    /// glTF luminance (cd/m²), intensity (cd) or illuminance (lux) — a negative spectrum would be
    /// scaled to a positive luminance and a zero one cannot be scaled at all.
    fn emission_spectrum(&mut self, value: &Value, pointer: &str) -> Result<Spectrum, SceneError> {
        let s = self.spectrum(value, pointer)?;
        s.check_emission_shape()
            .map_err(|e| self.err(pointer, e.to_string()))?;
        Ok(s)
    }

    fn coefficients<const N: usize>(
        &self,
        map: &serde_json::Map<String, Value>,
        key: &str,
        pointer: &str,
    ) -> Result<[f32; N], SceneError> {
        let p = format!("{pointer}/{key}");
        let arr = map
            .get(key)
            .and_then(Value::as_array)
            .ok_or_else(|| self.err(&p, format!("expected an array of {N} numbers")))?;
        if arr.len() != N {
            return Err(self.err(&p, format!("expected {N} numbers, found {}", arr.len())));
        }
        let mut out = [0.0; N];
        for (o, v) in out.iter_mut().zip(arr) {
            *o = v
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| self.err(&p, format!("expected a number, found {v}")))?
                as f32;
        }
        Ok(out)
    }

    fn ior(&mut self, value: &Value, pointer: &str) -> Result<Ior, SceneError> {
        if let Some(n) = value.as_f64() {
            if !(1.0..=f64::from(IOR_MAX)).contains(&n) {
                return Err(self.err(pointer, format!("IOR {n} is outside [1, {IOR_MAX}]")));
            }
            return Ok(Ior::Constant(n as f32));
        }
        if let Some(map) = value.as_object() {
            if map.contains_key("sellmeier") && map.contains_key("cauchy") {
                return Err(self.err(pointer, "give one of `sellmeier` and `cauchy`, not both"));
            }
            let formula = |ior: Ior, p: &str| -> Result<Ior, SceneError> {
                match ior.first_outside(1.0, IOR_MAX) {
                    Some((l, n)) => Err(self.err(
                        p,
                        format!("gives IOR {n} at {l} nm; expected 1–{IOR_MAX} over 360–830 nm"),
                    )),
                    None => Ok(ior),
                }
            };
            if let Some(s) = map.get("sellmeier").and_then(Value::as_object) {
                let p = format!("{pointer}/sellmeier");
                let ior = Ior::Sellmeier {
                    b: self.coefficients::<3>(s, "B", &p)?,
                    c_um2: self.coefficients::<3>(s, "C", &p)?,
                };
                return formula(ior, &p);
            }
            if let Some(c) = map.get("cauchy").and_then(Value::as_object) {
                let p = format!("{pointer}/cauchy");
                let a = self.coefficients::<1>(c, "A", &p).or_else(|_| {
                    c.get("A")
                        .and_then(Value::as_f64)
                        .map(|x| [x as f32])
                        .ok_or_else(|| self.err(&p, "expected a number `A`"))
                })?[0];
                let b = c
                    .get("B")
                    .and_then(Value::as_f64)
                    .ok_or_else(|| self.err(&p, "expected a number `B` (µm²)"))?
                    as f32;
                return formula(Ior::Cauchy { a, b_um2: b }, &p);
            }
        }
        let s = self.spectrum(value, pointer)?;
        let (lo, _) = s.range_on_domain();
        if lo < 1.0 {
            return Err(self.err(
                pointer,
                format!("tabulated IOR has values below 1 (min {lo})"),
            ));
        }
        Ok(Ior::Tabulated(s))
    }

    /// Parses the extension object of material `index`.
    pub fn material(&mut self, ext: &Value, index: usize) -> Result<MaterialSpectral, SceneError> {
        let pointer = format!("/materials/{index}/extensions/{NAME}");
        let map = ext
            .as_object()
            .ok_or_else(|| self.err(&pointer, "expected an object"))?;
        let mut out = MaterialSpectral::default();
        for (key, value) in map {
            let p = format!("{pointer}/{key}");
            match key.as_str() {
                "model" => {
                    let m = value.as_str().unwrap_or_default();
                    if !["lambertian", "conductor", "dielectric", "gltf"].contains(&m) {
                        return Err(self.err(
                            &p,
                            format!("unknown model {value}; expected \"lambertian\", \"conductor\", \"dielectric\" or \"gltf\""),
                        ));
                    }
                    out.model = Some(m.to_owned());
                }
                "reflectance" => {
                    let s = self.spectrum(value, &p)?;
                    let (_, highest) = s.range_on_domain();
                    if highest > MAX_REFLECTANCE {
                        return Err(self.err(
                            &p,
                            format!("reflectance reaches {highest}; a reflectance factor is 0–1 (above {MAX_REFLECTANCE} it is no measurement: given in per cent? divide by 100)"),
                        ));
                    }
                    let w = s.reflectance_warnings(&format!("{}: {p}", self.file.display()));
                    self.warnings.extend(w);
                    // As the warning says: negative reflectance is clamped to 0.
                    out.reflectance = Some(s.clamped_below(0.0));
                }
                "emission" => out.emission = Some(self.emission_spectrum(value, &p)?),
                "ior" => out.ior = Some(self.ior(value, &p)?),
                "conductor" => {
                    let c = value
                        .as_object()
                        .ok_or_else(|| self.err(&p, "expected an object with `eta` and `k`"))?;
                    let eta = c
                        .get("eta")
                        .ok_or_else(|| self.err(&p, "missing `eta` (real part of the IOR)"))?;
                    let k = c
                        .get("k")
                        .ok_or_else(|| self.err(&p, "missing `k` (extinction coefficient)"))?;
                    let eta = self.spectrum(eta, &format!("{p}/eta"))?;
                    let k = self.spectrum(k, &format!("{p}/k"))?;
                    // A conductor's complex IOR η + ik has η > 0 and k ≥ 0 (η = k = 0 makes
                    // the Fresnel equations 0/0).
                    let (eta_min, _) = eta.range_on_domain();
                    if eta_min.is_nan() || eta_min <= 0.0 {
                        return Err(self.err(
                            &format!("{p}/eta"),
                            format!("η must be positive over 360–830 nm (min {eta_min})"),
                        ));
                    }
                    let (k_min, _) = k.range_on_domain();
                    if k_min.is_nan() || k_min < 0.0 {
                        return Err(self.err(
                            &format!("{p}/k"),
                            format!("k must be non-negative over 360–830 nm (min {k_min})"),
                        ));
                    }
                    out.conductor = Some((eta, k));
                }
                other => self.warnings.push(format!(
                    "{}: {p}: unknown property `{other}` ignored",
                    self.file.display()
                )),
            }
        }
        if out.model.as_deref() == Some("conductor") && out.conductor.is_none() {
            return Err(self.err(
                &pointer,
                "model \"conductor\" needs `conductor: { eta, k }`",
            ));
        }
        Ok(out)
    }

    /// Parses the extension object of light `index` (its `spd`).
    pub fn light(&mut self, ext: &Value, index: usize) -> Result<Option<Spectrum>, SceneError> {
        let pointer = format!("/extensions/KHR_lights_punctual/lights/{index}/extensions/{NAME}");
        match ext.get("spd") {
            Some(v) => Ok(Some(self.emission_spectrum(v, &format!("{pointer}/spd"))?)),
            None => Ok(None),
        }
    }
}

/// The material model named by the extension, with its conductor data.
pub fn model(spectral: &MaterialSpectral) -> MaterialModel {
    match spectral.model.as_deref() {
        Some("lambertian") => MaterialModel::Lambertian,
        Some("dielectric") => MaterialModel::Dielectric,
        Some("conductor") => {
            let (eta, k) = spectral
                .conductor
                .clone()
                .expect("checked in Context::material");
            MaterialModel::Conductor {
                eta: ColorSpec {
                    rgb: at_rgb_wavelengths(&eta),
                    spectrum: Some(eta),
                },
                k: ColorSpec {
                    rgb: at_rgb_wavelengths(&k),
                    spectrum: Some(k),
                },
            }
        }
        _ => MaterialModel::MetalRough,
    }
}

/// Representative wavelengths of R, G, B for optical constants in RGB mode, nm (the dominant
/// wavelengths of the Rec.709 primaries, rounded: 611, 549, 464 nm).
pub const RGB_REPRESENTATIVE_NM: [f32; 3] = [611.0, 549.0, 464.0];

fn at_rgb_wavelengths(s: &Spectrum) -> glam::Vec3 {
    glam::Vec3::from_array(RGB_REPRESENTATIVE_NM.map(|l| s.eval(l)))
}
