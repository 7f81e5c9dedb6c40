//! Exposure: the linear scale from scene luminance in cd/m² to the scene-referred value the tone
//! curve expects (0.18 = middle grey, 1.0 = "white").
//!
//! | syntax | scale (scene value = scale × L_cd_m2) |
//! | --- | --- |
//! | `ev:<stops>` | `2^stops` (relative to the file's cd/m² values) |
//! | `ev100:<EV>` | `1 / L_sat`, `L_sat = 1.2 · 2^EV100` cd/m² |
//! | `camera:iso=S,shutter=t,aperture=N` | `1 / L_sat`, `L_sat = 78 N² / (q S t)` with q = 0.65 |
//! | `nits:<L>` | `1 / L` (L cd/m² becomes scene value 1.0) |
//! | `auto:log-average[,key=0.18]` | `key / exp(mean ln L)` (Reinhard et al. 2002, eq. 1) |
//! | `auto:histogram[,p=50][,low=..,high=..][,key=0.18]` | `key / L_p` (p-th percentile), or the log-mean between the `low`/`high` percentiles |
//! | `auto:lighting[,key=0.18]` | `key / (0.18 · E_med)` where E = beauty / albedo (see below) |
//!
//! **Saturation-based sensitivity (ISO 12232:2019 §4.2.3.2).** A sensor of ISO speed S saturates
//! at focal-plane exposure `H_sat = 78 / S` lux·s. The focal-plane exposure from scene
//! luminance L through an f-number N for t seconds is `H = q L t / N²` with
//! `q = π/4 · T · v(θ) · cos⁴θ ≈ 0.65` (ISO 12232 Annex B, lens transmittance T = 0.9,
//! vignetting v = 0.98, on axis). So the luminance that just saturates — mapped to scene value
//! 1.0 — is `L_sat = 78 N² / (q S t)`; at S = 100 with `EV100 = log2(N²/t)` this is
//! `L_sat = 1.2 · 2^EV100` cd/m² (as in Lagarde & de Rousiers 2014, *Moving Frostbite to PBR*
//! §4.1). Every method reports its choice as EV100 = `log2(1 / (1.2 · scale))`.
//!
//! **auto:lighting** meters the incident light instead of the reflected light, as an
//! incident-light meter does: it needs the render's `albedo` layer (first-hit albedo), forms the
//! per-pixel lighting `E = Y_beauty / Y_albedo` where `Y_albedo > 0.02` (cd/m² per unit albedo,
//! i.e. the luminance a white Lambertian card would have), takes the median `E_med` (the
//! dominant lighting), and scales so that a card of albedo 0.18 under it — luminance
//! `0.18 · E_med` — lands on scene value `key` (0.18): `scale = key / (0.18 · E_med)`.
//!
//! Pixels with L ≤ 0 (e.g. rays that escaped to a black background) are left out of the
//! automatic statistics instead of Reinhard's small δ, so a constant image of value v gives
//! exactly `key / v`.

use std::fmt;
use std::str::FromStr;

use super::options::{parse_params, Params};
use super::DisplayError;

/// The luminance that saturates a sensor of ISO 100 at EV100 = 0: `L_sat = K · 2^EV100` with
/// `K = 78 / (0.65 · 100) = 1.2` cd/m² (ISO 12232 saturation-based sensitivity, q = 0.65).
pub const SATURATION_K_CD_M2: f64 = 78.0 / (LENS_Q * 100.0);
/// The lens/vignetting factor q of ISO 12232 Annex B (`π/4 · 0.9 · 0.98 · cos⁴ 0 ≈ 0.65`).
pub const LENS_Q: f64 = 0.65;
/// Albedo luminance below which `auto:lighting` ignores a pixel (too dark to divide by).
pub const MIN_ALBEDO: f64 = 0.02;
/// Middle grey, the default key of the automatic methods.
pub const MIDDLE_GREY: f64 = 0.18;

/// The usable exposure scales are `2^-MAX_SCALE_STOPS ..= 2^MAX_SCALE_STOPS` per cd/m², so that
/// `ev:<stops>` is limited to ±200 stops and EV100 to about −200.3 … 199.7. Beyond this range
/// f64 scales overflow to infinity or underflow to zero (`ev:1e30`), and even an f32 image's
/// whole range (about 2^±149 cd/m²) is mapped far off the tone curve.
pub const MAX_SCALE_STOPS: f64 = 200.0;

/// `Ok` when `scale` (per cd/m²) is within `2^±MAX_SCALE_STOPS`, else what it means and the range.
fn check_scale(scale: f64) -> Result<(), String> {
    let max = MAX_SCALE_STOPS.exp2();
    if scale.is_finite() && (1.0 / max..=max).contains(&scale) {
        return Ok(());
    }
    let ev100 = |scale: f64| (1.0 / (SATURATION_K_CD_M2 * scale)).log2();
    Err(format!(
        "gives a scale of {scale:.3e} per cd/m² (scene value 1.0 at {:.3e} cd/m²); expected a scale of \
         2^-{MAX_SCALE_STOPS} to 2^{MAX_SCALE_STOPS} per cd/m² (ev:-{MAX_SCALE_STOPS} to \
         ev:{MAX_SCALE_STOPS}, EV100 {:.2} to {:.2}, 1.0 at {:.3e} to {:.3e} cd/m²)",
        1.0 / scale,
        ev100(max),
        ev100(1.0 / max),
        1.0 / max,
        max,
    ))
}

/// How the exposure is chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum Exposure {
    /// `ev:<stops>`: scale 2^stops.
    Ev {
        /// Stops relative to the file values.
        stops: f64,
    },
    /// `ev100:<EV>`: photographic exposure value at ISO 100.
    Ev100(f64),
    /// `camera:iso=..,shutter=..,aperture=..`.
    Camera {
        /// ISO speed S (saturation-based).
        iso: f64,
        /// Exposure time t in seconds.
        shutter_s: f64,
        /// f-number N.
        aperture: f64,
    },
    /// `nits:<L>`: L cd/m² becomes scene value 1.0.
    Nits(f64),
    /// `auto:log-average[,key=]`.
    LogAverage {
        /// Value the log-average luminance maps to.
        key: f64,
    },
    /// `auto:histogram[,p=][,low=,high=][,key=]`.
    Histogram {
        /// Percentile 0–100 (50 = median).
        percentile: f64,
        /// Optional (low, high) percentile band whose log-mean is used instead.
        band: Option<(f64, f64)>,
        /// Value the chosen luminance maps to.
        key: f64,
    },
    /// `auto:lighting[,key=]`, from the `albedo` layer.
    Lighting {
        /// Value an 18 % card in the dominant lighting maps to.
        key: f64,
    },
}

/// Names listed in errors.
pub const EXPOSURE_SYNTAX: &str = "ev:<stops>, ev100:<EV>, camera:iso=<ISO>,shutter=<s>,aperture=<f-number>, nits:<cd/m²>, auto:log-average[,key=0.18], auto:histogram[,p=50][,low=..,high=..], auto:lighting[,key=0.18]";

impl Default for Exposure {
    fn default() -> Self {
        Exposure::LogAverage { key: MIDDLE_GREY }
    }
}

/// The exposure finally applied, with how it was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExposureChoice {
    /// scene value = scale × luminance in cd/m².
    pub scale: f64,
    /// An automatic method met an image with no pixel of positive luminance: it had nothing to
    /// meter, and `scale` is [`BLACK_IMAGE_SCALE`] (any scale shows such an image black).
    pub nothing_to_meter: bool,
}

/// The scale an automatic exposure falls back to on a black image: EV100 0, the exposure of a
/// dimly lit interior at night (1 / 1.2 per cd/m²).
pub const BLACK_IMAGE_SCALE: f64 = 1.0 / SATURATION_K_CD_M2;

impl ExposureChoice {
    /// The equivalent EV100 under the saturation-based relation: `log2(1 / (1.2 · scale))`.
    #[must_use]
    pub fn ev100(&self) -> f64 {
        (1.0 / (SATURATION_K_CD_M2 * self.scale)).log2()
    }
}

impl fmt::Display for ExposureChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "EV100 {:.3} (scale {:.6e} per cd/m²; repeat with --exposure ev100:{:.4})",
            self.ev100(),
            self.scale,
            self.ev100()
        )
    }
}

fn positive(name: &str, v: f64, what: &str) -> Result<f64, DisplayError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(DisplayError::option(
            "--exposure",
            name,
            format!("{what} must be a positive number, got {v}"),
        ))
    }
}

/// `v` as it would be typed: `0.18`, `-3`, `1e300` (not 300 digits).
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a != 0.0 && !(1e-4..1e16).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// The option syntax, which [`FromStr`] reads back (`ev:1.5`, `auto:histogram,p=50,key=0.18`).
impl fmt::Display for Exposure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Exposure::Ev { stops } => write!(f, "ev:{}", Num(stops)),
            Exposure::Ev100(ev) => write!(f, "ev100:{}", Num(ev)),
            Exposure::Camera {
                iso,
                shutter_s,
                aperture,
            } => write!(
                f,
                "camera:iso={},shutter={},aperture={}",
                Num(iso),
                Num(shutter_s),
                Num(aperture)
            ),
            Exposure::Nits(l) => write!(f, "nits:{}", Num(l)),
            Exposure::LogAverage { key } => write!(f, "auto:log-average,key={}", Num(key)),
            Exposure::Histogram {
                percentile,
                band,
                key,
            } => {
                write!(f, "auto:histogram,p={}", Num(percentile))?;
                if let Some((low, high)) = band {
                    write!(f, ",low={},high={}", Num(low), Num(high))?;
                }
                write!(f, ",key={}", Num(key))
            }
            Exposure::Lighting { key } => write!(f, "auto:lighting,key={}", Num(key)),
        }
    }
}

impl FromStr for Exposure {
    type Err = DisplayError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |msg: String| DisplayError::option("--exposure", s, msg);
        let (kind, rest) = s.split_once(':').unwrap_or((s, ""));
        let number = |what: &str| -> Result<f64, DisplayError> {
            rest.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(format!(
                        "{what}: expected a number after '{kind}:', got {rest:?}"
                    ))
                })
        };
        let e = match kind.trim() {
            "ev" => Ok(Exposure::Ev {
                stops: number("ev")?,
            }),
            "ev100" => Ok(Exposure::Ev100(number("ev100")?)),
            "nits" => Ok(Exposure::Nits(positive(s, number("nits")?, "nits")?)),
            "camera" => {
                let mut p = parse_params("--exposure", s, rest)?;
                let iso = p.required("iso")?;
                let shutter_s = p.required("shutter")?;
                let aperture = p.required("aperture")?;
                p.finish()?;
                Ok(Exposure::Camera {
                    iso: positive(s, iso, "iso")?,
                    shutter_s: positive(s, shutter_s, "shutter (exposure time in seconds)")?,
                    aperture: positive(s, aperture, "aperture (f-number)")?,
                })
            }
            "auto" => {
                let (method, params) = rest.split_once(',').unwrap_or((rest, ""));
                let mut p: Params = parse_params("--exposure", s, params)?;
                let key = positive(s, p.optional("key")?.unwrap_or(MIDDLE_GREY), "key")?;
                let e = match method.trim() {
                    "log-average" | "" => Exposure::LogAverage { key },
                    "histogram" => {
                        let percentile = p.optional("p")?.unwrap_or(50.0);
                        if !(0.0..=100.0).contains(&percentile) {
                            return Err(bad(format!("p={percentile} is outside 0..100")));
                        }
                        let band = match (p.optional("low")?, p.optional("high")?) {
                            (None, None) => None,
                            (Some(low), Some(high)) if (0.0..high).contains(&low) && high <= 100.0 => {
                                Some((low, high))
                            }
                            (low, high) => {
                                return Err(bad(format!(
                                    "low and high must both be given with 0 <= low < high <= 100, got low={low:?} high={high:?}"
                                )))
                            }
                        };
                        Exposure::Histogram { percentile, band, key }
                    }
                    "lighting" => Exposure::Lighting { key },
                    other => {
                        return Err(bad(format!(
                            "unknown automatic method {other:?}; valid: log-average, histogram, lighting"
                        )))
                    }
                };
                p.finish()?;
                Ok(e)
            }
            other => Err(bad(format!(
                "unknown exposure kind {other:?}; valid: {EXPOSURE_SYNTAX}"
            ))),
        }?;
        // The fixed methods do not depend on the image: refuse an unusable one before any work.
        if let Some(scale) = e.fixed_scale() {
            check_scale(scale).map_err(bad)?;
        }
        Ok(e)
    }
}

/// Per-pixel data the automatic methods need.
pub struct ExposureInput<'a> {
    /// Pixel luminance in cd/m².
    pub luminance_cd_m2: &'a [f64],
    /// Pixel albedo luminance (from the `albedo` layer), if the image has one.
    pub albedo_luminance: Option<&'a [f64]>,
}

/// `q`-quantile (0–1) of sorted data, linear interpolation between order statistics.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    let t = pos - i as f64;
    sorted[i] * (1.0 - t) + sorted[j] * t
}

fn positive_values(values: impl Iterator<Item = f64>) -> Vec<f64> {
    values.filter(|v| v.is_finite() && *v > 0.0).collect()
}

impl Exposure {
    /// Whether this method needs the `albedo` layer.
    #[must_use]
    pub fn needs_albedo(&self) -> bool {
        matches!(self, Exposure::Lighting { .. })
    }

    /// The scale of the methods that do not look at the image (`ev`, `ev100`, `camera`,
    /// `nits`), per cd/m²; `None` for the automatic ones.
    #[must_use]
    pub fn fixed_scale(&self) -> Option<f64> {
        match *self {
            Exposure::Ev { stops } => Some(stops.exp2()),
            Exposure::Ev100(ev) => Some(1.0 / (SATURATION_K_CD_M2 * ev.exp2())),
            Exposure::Camera {
                iso,
                shutter_s,
                aperture,
            } => Some(1.0 / (78.0 * aperture * aperture / (LENS_Q * iso * shutter_s))),
            Exposure::Nits(l) => Some(1.0 / l),
            Exposure::LogAverage { .. }
            | Exposure::Histogram { .. }
            | Exposure::Lighting { .. } => None,
        }
    }

    /// Resolves the exposure scale for an image.
    ///
    /// # Errors
    /// [`DisplayError::MissingLayer`] for `auto:lighting` without albedo;
    /// [`DisplayError::Exposure`] if an automatic method finds no usable pixel in an image that
    /// is not black (a black image gives [`ExposureChoice::nothing_to_meter`]).
    pub fn resolve(&self, input: &ExposureInput<'_>) -> Result<ExposureChoice, DisplayError> {
        let black = !input
            .luminance_cd_m2
            .iter()
            .any(|v| v.is_finite() && *v > 0.0);
        if black && self.fixed_scale().is_none() {
            if self.needs_albedo() && input.albedo_luminance.is_none() {
                return Err(DisplayError::MissingLayer {
                    layer: "albedo".into(),
                    needed_by: "--exposure auto:lighting (render with the albedo AOV)".into(),
                });
            }
            return Ok(ExposureChoice {
                scale: BLACK_IMAGE_SCALE,
                nothing_to_meter: true,
            });
        }
        let scale = match *self {
            Exposure::Ev { .. }
            | Exposure::Ev100(_)
            | Exposure::Camera { .. }
            | Exposure::Nits(_) => self.fixed_scale().expect("a fixed method"),
            Exposure::LogAverage { key } => {
                // Not empty: the image is not black.
                let v = positive_values(input.luminance_cd_m2.iter().copied());
                let mean_ln = v.iter().map(|l| l.ln()).sum::<f64>() / v.len() as f64;
                key / mean_ln.exp()
            }
            Exposure::Histogram {
                percentile,
                band,
                key,
            } => {
                let mut v = positive_values(input.luminance_cd_m2.iter().copied());
                v.sort_by(f64::total_cmp);
                let l = match band {
                    None => quantile(&v, percentile / 100.0),
                    Some((low, high)) => {
                        let n = v.len();
                        let a = ((low / 100.0) * n as f64).floor() as usize;
                        let b = (((high / 100.0) * n as f64).ceil() as usize).clamp(a + 1, n);
                        let slice = &v[a.min(n - 1)..b];
                        (slice.iter().map(|l| l.ln()).sum::<f64>() / slice.len() as f64).exp()
                    }
                };
                key / l
            }
            Exposure::Lighting { key } => {
                let albedo = input
                    .albedo_luminance
                    .ok_or_else(|| DisplayError::MissingLayer {
                        layer: "albedo".into(),
                        needed_by: "--exposure auto:lighting (render with the albedo AOV)".into(),
                    })?;
                let mut e = positive_values(
                    input
                        .luminance_cd_m2
                        .iter()
                        .zip(albedo)
                        .filter(|(_, &a)| a > MIN_ALBEDO)
                        .map(|(&l, &a)| l / a),
                );
                if e.is_empty() {
                    return Err(DisplayError::Exposure(format!(
                        "auto:lighting: no pixel has albedo above {MIN_ALBEDO} and positive luminance"
                    )));
                }
                e.sort_by(f64::total_cmp);
                let dominant = quantile(&e, 0.5);
                key / (MIDDLE_GREY * dominant)
            }
        };
        check_scale(scale)
            .map_err(|e| DisplayError::Exposure(format!("--exposure {self}: {e}")))?;
        Ok(ExposureChoice {
            scale,
            nothing_to_meter: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resolve(e: &str, lum: &[f64], albedo: Option<&[f64]>) -> f64 {
        let e: Exposure = e.parse().unwrap();
        e.resolve(&ExposureInput {
            luminance_cd_m2: lum,
            albedo_luminance: albedo,
        })
        .unwrap()
        .scale
    }

    #[test]
    fn log_average_of_constant_image() {
        // Issue 4: constant image v gives scale 0.18 / v.
        for v in [0.01, 1.0, 37.5, 12_000.0] {
            let lum = vec![v; 1000];
            let s = resolve("auto:log-average", &lum, None);
            assert!((s - 0.18 / v).abs() <= 1e-12 * s, "{v}: {s}");
            let s = resolve("auto:log-average,key=0.5", &lum, None);
            assert!((s - 0.5 / v).abs() <= 1e-12 * s);
        }
    }

    #[test]
    fn histogram_ignores_a_few_bright_pixels() {
        // 99 % of pixels spread around 10 cd/m², 1 % at 1000× brighter.
        let mut lum: Vec<f64> = (0..9900)
            .map(|i| 10.0 * (1.0 + 0.1 * ((i % 7) as f64 - 3.0) / 3.0))
            .collect();
        let mut sorted = lum.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        lum.extend(std::iter::repeat_n(10_000.0, 100));
        let s = resolve("auto:histogram", &lum, None);
        assert!(
            (s * median / 0.18 - 1.0).abs() < 0.02,
            "scale {s}, median {median}"
        );
        // The log-average is pulled up by the bright 1 % (by 1000^0.01 ≈ 7 %).
        let la = resolve("auto:log-average", &lum, None);
        assert!(la < s * 0.95);
        // A band that excludes the top 2 % is also robust.
        let band = resolve("auto:histogram,low=10,high=98", &lum, None);
        assert!((band * 10.0 / 0.18 - 1.0).abs() < 0.05, "{band}");
        let p90 = resolve("auto:histogram,p=90", &lum, None);
        assert!(p90 < s);
    }

    #[test]
    fn black_image_has_nothing_to_meter() {
        let black = vec![0.0, -1.0, f64::NAN, 0.0];
        for e in ["auto:log-average", "auto:histogram,p=90", "auto:lighting"] {
            let e: Exposure = e.parse().unwrap();
            let choice = e
                .resolve(&ExposureInput {
                    luminance_cd_m2: &black,
                    albedo_luminance: Some(&[0.5; 4]),
                })
                .unwrap();
            assert!(choice.nothing_to_meter, "{e}");
            assert!((choice.ev100()).abs() < 1e-12, "{e}: {choice}");
        }
        // auto:lighting without its layer is still a wrong command, black or not.
        let lighting: Exposure = "auto:lighting".parse().unwrap();
        assert!(lighting
            .resolve(&ExposureInput {
                luminance_cd_m2: &black,
                albedo_luminance: None,
            })
            .is_err());
        // One lit pixel is metered.
        let s = resolve("auto:log-average", &[0.0, 0.0, 2.0, 0.0], None);
        assert!((s - 0.09).abs() < 1e-12, "{s}");
        // A fixed exposure is never a fallback.
        let fixed: Exposure = "ev100:3".parse().unwrap();
        let choice = fixed
            .resolve(&ExposureInput {
                luminance_cd_m2: &black,
                albedo_luminance: None,
            })
            .unwrap();
        assert!(!choice.nothing_to_meter && (choice.ev100() - 3.0).abs() < 1e-9);
    }

    #[test]
    fn lighting_puts_grey_card_at_018() {
        // Every surface lit by E = 250 cd/m² per unit albedo; albedos vary widely.
        let e = 250.0;
        let albedo: Vec<f64> = (0..400)
            .map(|i| [0.05, 0.9, 0.18, 0.6, 0.01][i % 5])
            .collect();
        let lum: Vec<f64> = albedo.iter().map(|a| a * e).collect();
        let s = resolve("auto:lighting", &lum, Some(&albedo));
        let card = 0.18 * e * s;
        assert!((card - 0.18).abs() < 1e-12, "grey card at {card}");
        // Same lighting, different surroundings (mostly dark): the card still lands at 0.18.
        let albedo2: Vec<f64> = (0..400)
            .map(|i| if i % 10 == 0 { 0.18 } else { 0.03 })
            .collect();
        let lum2: Vec<f64> = albedo2.iter().map(|a| a * e).collect();
        let s2 = resolve("auto:lighting", &lum2, Some(&albedo2));
        assert!((0.18 * e * s2 - 0.18).abs() < 1e-12);
        // Missing albedo is an error naming the layer.
        let err = "auto:lighting"
            .parse::<Exposure>()
            .unwrap()
            .resolve(&ExposureInput {
                luminance_cd_m2: &lum,
                albedo_luminance: None,
            })
            .unwrap_err()
            .to_string();
        assert!(err.contains("albedo"), "{err}");
    }

    #[test]
    fn photographic_exposure() {
        // Sunny-16 (ISO 12232 / common practice): ISO 100, 1/100 s, f/16 → EV100 = log2(256·100) = 14.64.
        let camera = resolve("camera:iso=100,shutter=0.01,aperture=16", &[], None);
        let ev = ExposureChoice {
            scale: camera,
            nothing_to_meter: false,
        }
        .ev100();
        assert!((ev - (25_600f64).log2()).abs() < 1e-9, "{ev}");
        // ev100 and camera agree; L_sat = 1.2 · 2^EV100 → 30 720 cd/m² at EV100 = log2 25 600.
        let ev100 = resolve(&format!("ev100:{}", (25_600f64).log2()), &[], None);
        assert!((ev100 / camera - 1.0).abs() < 1e-12);
        assert!((1.0 / camera - 30_720.0).abs() < 1e-6);
        // Doubling ISO doubles the scale; ev:+1 doubles.
        let iso200 = resolve("camera:iso=200,shutter=0.01,aperture=16", &[], None);
        assert!((iso200 / camera - 2.0).abs() < 1e-12);
        assert_eq!(resolve("ev:1", &[], None), 2.0);
        assert_eq!(resolve("ev:-2", &[], None), 0.25);
        assert_eq!(resolve("nits:250", &[], None), 1.0 / 250.0);
    }

    #[test]
    fn bad_exposures_are_clear_errors() {
        for (s, needle) in [
            ("camera:iso=100,shutter=-0.01,aperture=8", "shutter"),
            ("camera:iso=100,aperture=8", "shutter"),
            ("camera:iso=100,shutter=1,aperture=8,foo=1", "foo"),
            ("nits:0", "positive"),
            ("ev:abc", "number"),
            ("flash:1", "ev100"),
            ("auto:magic", "log-average"),
            ("auto:histogram,p=150", "0..100"),
            ("auto:histogram,low=5", "low and high"),
        ] {
            let err = s.parse::<Exposure>().unwrap_err().to_string();
            assert!(
                err.contains(needle) && err.contains("--exposure"),
                "{s}: {err}"
            );
        }
    }

    #[test]
    fn the_option_syntax_round_trips() {
        for s in [
            "ev:1.5",
            "ev100:-3",
            "camera:iso=400,shutter=0.02,aperture=2.8",
            "nits:250",
            "auto:log-average,key=0.18",
            "auto:histogram,p=50,key=0.2",
            "auto:histogram,p=50,low=10,high=90,key=0.18",
            "auto:lighting,key=0.18",
            "auto:log-average,key=1e300",
            "nits:1e-5",
        ] {
            let e: Exposure = s.parse().unwrap();
            assert_eq!(e.to_string(), s);
            assert_eq!(e.to_string().parse::<Exposure>().unwrap(), e);
        }
    }

    /// 2^200 = 1.606938e60 and 2^-200 = 6.223015e-61 (exact powers of two); EV100 of a scale
    /// s is log2(1 / (1.2 s)), so the EV100 limits are ∓200 − log2 1.2 = ∓200 − 0.263.
    #[test]
    fn scales_beyond_two_to_the_200_are_refused_in_words() {
        assert_eq!(resolve("ev:200", &[], None), 1.606_938_044_258_990_3e60);
        assert_eq!(resolve("ev:-200", &[], None), 6.223_015_277_861_142e-61);
        for (s, needle) in [
            ("ev:1e30", "gives a scale of inf per cd/m²"),
            ("ev:200.5", "expected a scale of 2^-200 to 2^200 per cd/m²"),
            ("ev100:-1e30", "EV100 -200.26 to 199.74"),
            ("nits:1e-300", "scene value 1.0 at 1.000e-300 cd/m²"),
            (
                "camera:iso=1e300,shutter=1,aperture=1",
                "1.0 at 6.223e-61 to 1.607e60 cd/m²",
            ),
        ] {
            let err = s.parse::<Exposure>().unwrap_err().to_string();
            assert!(err.contains(needle), "{s}: {err}");
            assert!(!err.contains('{') && !err.contains('\n'), "{s}: {err}");
        }
        // An automatic method can only fail on the image: key 0.18 over 1e-80 cd/m².
        let err = "auto:log-average"
            .parse::<Exposure>()
            .unwrap()
            .resolve(&ExposureInput {
                luminance_cd_m2: &[1e-80],
                albedo_luminance: None,
            })
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with(
                "--exposure auto:log-average,key=0.18: gives a scale of 1.800e79 per cd/m²"
            ),
            "{err}"
        );
    }
}
