//! Transfer functions (OETFs, EOTFs and their inverses) for SDR and HDR display encoding.
//!
//! | function | standard | domain → range |
//! | --- | --- | --- |
//! | [`srgb_encode`] / [`srgb_decode`] | IEC 61966-2-1:1999 §5.2 / §5.3 (piecewise, 12.92 toe) | relative linear 0–1 ↔ signal 0–1 |
//! | [`bt709_oetf`] / [`bt709_inverse_oetf`] | ITU-R BT.709-6 Part 1 §1.2 (camera OETF) | scene-linear 0–1 ↔ signal 0–1 |
//! | [`bt1886_eotf`] / [`bt1886_inverse_eotf`] | ITU-R BT.1886 Annex 1 (gamma 2.4 with black lift) | signal 0–1 ↔ cd/m² (L_B–L_W) |
//! | [`gamma_encode`] / [`gamma_decode`] | pure power law (e.g. "gamma 2.2" monitors) | relative 0–1 ↔ signal 0–1 |
//! | [`pq_eotf`] / [`pq_inverse_eotf`] | SMPTE ST 2084:2014 / ITU-R BT.2100-2 Table 4 | signal 0–1 ↔ 0–10 000 cd/m² |
//! | [`hlg_oetf`] / [`hlg_inverse_oetf`] | ITU-R BT.2100-2 Table 5 (ARIB STD-B67) | scene-linear 0–1 ↔ signal 0–1 |
//! | [`hlg_system_gamma`], [`hlg_ootf`], [`hlg_inverse_ootf`], [`hlg_eotf`], [`hlg_inverse_eotf`] | ITU-R BT.2100-2 Table 5, and its Note 5e extended gamma formula | RGB triples; display light in cd/m² |
//!
//! All functions are scalar `f64`; out-of-range inputs are clamped where the standard defines the
//! function only on [0, 1] (documented per function), so they never return NaN.

/// sRGB encoding (the inverse EOTF) of IEC 61966-2-1:1999 §5.2: `12.92 L` for `L ≤ 0.0031308`,
/// else `1.055 L^(1/2.4) − 0.055`. `linear` is relative display light, 0–1 (1 = reference white,
/// 80 cd/m²). Negative input is mirrored (odd extension, as scRGB uses); values above 1 follow the curve.
#[inline]
#[must_use]
pub fn srgb_encode(linear: f64) -> f64 {
    if linear < 0.0 {
        return -srgb_encode(-linear);
    }
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// sRGB decoding (the EOTF) of IEC 61966-2-1:1999 §5.3: `V / 12.92` for `V ≤ 0.04045`, else
/// `((V + 0.055) / 1.055)^2.4`. Returns relative display light (1 = reference white).
/// Negative input is mirrored. The break point used is `12.92 × 0.0031308 = 0.040449936` (the
/// encoder's break, as colour-science does) so decode exactly inverts [`srgb_encode`]; the two
/// branches differ there by 2·10⁻⁹.
#[inline]
#[must_use]
pub fn srgb_decode(encoded: f64) -> f64 {
    if encoded < 0.0 {
        return -srgb_decode(-encoded);
    }
    if encoded <= 12.92 * 0.003_130_8 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// ITU-R BT.709-6 camera OETF: `4.5 L` for `L < 0.018`, else `1.099 L^0.45 − 0.099`.
/// `scene_linear` is relative scene light 0–1; negative input is clamped to 0.
#[inline]
#[must_use]
pub fn bt709_oetf(scene_linear: f64) -> f64 {
    let l = scene_linear.max(0.0);
    if l < 0.018 {
        4.5 * l
    } else {
        1.099 * l.powf(0.45) - 0.099
    }
}

/// Inverse of [`bt709_oetf`] (ITU-R BT.709-6). Signal below 0 is clamped to 0.
#[inline]
#[must_use]
pub fn bt709_inverse_oetf(signal: f64) -> f64 {
    let v = signal.max(0.0);
    if v < 4.5 * 0.018 {
        v / 4.5
    } else {
        ((v + 0.099) / 1.099).powf(1.0 / 0.45)
    }
}

/// The `a` (gain) and `b` (black lift) constants of ITU-R BT.1886 Annex 1 for a display with
/// white luminance `lw_cd_m2` and black luminance `lb_cd_m2`.
#[inline]
fn bt1886_constants(lw_cd_m2: f64, lb_cd_m2: f64) -> (f64, f64) {
    let w = lw_cd_m2.powf(1.0 / 2.4);
    let k = lb_cd_m2.max(0.0).powf(1.0 / 2.4);
    ((w - k).powf(2.4), k / (w - k))
}

/// ITU-R BT.1886 Annex 1 reference EOTF: `L = a · max(V + b, 0)^2.4` with
/// `a = (L_W^(1/2.4) − L_B^(1/2.4))^2.4` and `b = L_B^(1/2.4) / (L_W^(1/2.4) − L_B^(1/2.4))`.
/// `v` is the normalised signal 0–1; returns screen luminance in cd/m² (in the units of `lw`, `lb`).
#[inline]
#[must_use]
pub fn bt1886_eotf(v: f64, lw_cd_m2: f64, lb_cd_m2: f64) -> f64 {
    let (a, b) = bt1886_constants(lw_cd_m2, lb_cd_m2);
    a * (v + b).max(0.0).powf(2.4)
}

/// Inverse of [`bt1886_eotf`] (ITU-R BT.1886 Annex 1): `V = (L / a)^(1/2.4) − b`, for screen
/// luminance `l_cd_m2` ≥ `lb`; luminance below the black level gives 0.
#[inline]
#[must_use]
pub fn bt1886_inverse_eotf(l_cd_m2: f64, lw_cd_m2: f64, lb_cd_m2: f64) -> f64 {
    let (a, b) = bt1886_constants(lw_cd_m2, lb_cd_m2);
    ((l_cd_m2.max(0.0) / a).powf(1.0 / 2.4) - b).max(0.0)
}

/// Pure power-law encoding `V = L^(1/gamma)` (e.g. gamma 2.2 for "gamma 2.2" displays).
/// Negative input is mirrored.
#[inline]
#[must_use]
pub fn gamma_encode(linear: f64, gamma: f64) -> f64 {
    linear.signum() * linear.abs().powf(1.0 / gamma)
}

/// Pure power-law decoding `L = V^gamma`. Negative input is mirrored.
#[inline]
#[must_use]
pub fn gamma_decode(encoded: f64, gamma: f64) -> f64 {
    encoded.signum() * encoded.abs().powf(gamma)
}

/// SMPTE ST 2084 peak luminance, cd/m².
pub const PQ_PEAK_CD_M2: f64 = 10_000.0;
const PQ_M1: f64 = 2610.0 / 16384.0;
const PQ_M2: f64 = 2523.0 / 4096.0 * 128.0;
const PQ_C1: f64 = 3424.0 / 4096.0;
const PQ_C2: f64 = 2413.0 / 4096.0 * 32.0;
const PQ_C3: f64 = 2392.0 / 4096.0 * 32.0;

/// PQ inverse EOTF (SMPTE ST 2084:2014 eq. 5.2; ITU-R BT.2100-2 Table 4): display luminance
/// `l_cd_m2` (0–10 000 cd/m²) → non-linear signal N in [0, 1]:
/// `N = ((c1 + c2 Y^m1) / (1 + c3 Y^m1))^m2`, `Y = L / 10 000`. Input is clamped to [0, 10 000]
/// (note N(0) = 7.3·10⁻⁷, not 0, per the formula).
#[inline]
#[must_use]
pub fn pq_inverse_eotf(l_cd_m2: f64) -> f64 {
    let y = (l_cd_m2 / PQ_PEAK_CD_M2).clamp(0.0, 1.0);
    let ym = y.powf(PQ_M1);
    ((PQ_C1 + PQ_C2 * ym) / (1.0 + PQ_C3 * ym)).powf(PQ_M2)
}

/// PQ EOTF (SMPTE ST 2084:2014 eq. 5.1; ITU-R BT.2100-2 Table 4): signal `n` in [0, 1] →
/// display luminance in cd/m² (0–10 000): `L = 10 000 · (max(N^(1/m2) − c1, 0) / (c2 − c3 N^(1/m2)))^(1/m1)`.
/// Input is clamped to [0, 1].
#[inline]
#[must_use]
pub fn pq_eotf(n: f64) -> f64 {
    let np = n.clamp(0.0, 1.0).powf(1.0 / PQ_M2);
    let y = ((np - PQ_C1).max(0.0) / (PQ_C2 - PQ_C3 * np)).powf(1.0 / PQ_M1);
    PQ_PEAK_CD_M2 * y
}

/// `x^p` with the sign of `x` (colour-science's `spow`): the PQ curve continued through 0.
fn signed_pow(x: f64, p: f64) -> f64 {
    x.abs().powf(p).copysign(x)
}

/// The PQ inverse EOTF without its clamp to 0–10 000 cd/m²: the curve continued below 0 (odd
/// powers) and above 10 000, as colour-science's `eotf_inverse_ST2084` and the ICtCp of
/// out-of-range or negative LMS need it (BT.2100's ICtCp is defined by this formula on LMS).
#[must_use]
pub fn pq_inverse_eotf_extended(l_cd_m2: f64) -> f64 {
    let ym = signed_pow(l_cd_m2 / PQ_PEAK_CD_M2, PQ_M1);
    signed_pow((PQ_C1 + PQ_C2 * ym) / (1.0 + PQ_C3 * ym), PQ_M2)
}

/// The inverse of [`pq_inverse_eotf_extended`] for signals whose luminance is ≥ 0 (colour-
/// science's `eotf_ST2084`: a signal below PQ(0) decodes to 0 cd/m²), without the clamp of the
/// signal to 0–1.
#[must_use]
pub fn pq_eotf_extended(n: f64) -> f64 {
    let np = signed_pow(n, 1.0 / PQ_M2);
    PQ_PEAK_CD_M2 * signed_pow((np - PQ_C1).max(0.0) / (PQ_C2 - PQ_C3 * np), 1.0 / PQ_M1)
}

const HLG_A: f64 = 0.178_832_77;
const HLG_B: f64 = 1.0 - 4.0 * HLG_A;
// c = 0.5 − a ln(4a)  (BT.2100-2 Table 5: 0.55991073)
fn hlg_c() -> f64 {
    0.5 - HLG_A * (4.0 * HLG_A).ln()
}

/// HLG OETF (ITU-R BT.2100-2 Table 5): scene-linear `e` in [0, 1] → signal E′ in [0, 1]:
/// `√(3E)` for `E ≤ 1/12`, else `a ln(12E − b) + c`. Negative input is clamped to 0.
#[inline]
#[must_use]
pub fn hlg_oetf(e: f64) -> f64 {
    let e = e.max(0.0);
    if e <= 1.0 / 12.0 {
        (3.0 * e).sqrt()
    } else {
        HLG_A * (12.0 * e - HLG_B).ln() + hlg_c()
    }
}

/// Inverse HLG OETF (ITU-R BT.2100-2 Table 5): signal E′ → scene-linear E in [0, 1]:
/// `E′²/3` for `E′ ≤ 1/2`, else `(exp((E′ − c)/a) + b)/12`. Negative input is clamped to 0.
#[inline]
#[must_use]
pub fn hlg_inverse_oetf(signal: f64) -> f64 {
    let v = signal.max(0.0);
    if v <= 0.5 {
        v * v / 3.0
    } else {
        (((v - hlg_c()) / HLG_A).exp() + HLG_B) / 12.0
    }
}

/// HLG system gamma for a display of nominal peak `lw_cd_m2` (ITU-R BT.2100-2 Table 5, note 5f):
/// `γ = 1.2 + 0.42 · log10(L_W / 1000)`; 1.2 at 1000 cd/m². BT.2100 gives it for 400–2000 cd/m²;
/// outside that range it is used as is (ITU-R BT.2390 §6.2 discusses an alternative extension).
#[inline]
#[must_use]
pub fn hlg_system_gamma(lw_cd_m2: f64) -> f64 {
    1.2 + 0.42 * (lw_cd_m2 / 1000.0).log10()
}

/// BT.2100 luminance weights of Rec.2020 RGB (ITU-R BT.2100-2 Table 5, Y_S).
const BT2100_LUMA: [f64; 3] = [0.2627, 0.6780, 0.0593];

/// HLG OOTF (ITU-R BT.2100-2 Table 5): scene-linear Rec.2020 RGB `e` (each 0–1) → display light
/// in cd/m²: `F_D = α · Y_S^(γ−1) · E`, with `α = L_W − L_B` (the nominal peak above black),
/// `γ` = [`hlg_system_gamma`]`(lw)`, plus the black level `L_B`.
#[must_use]
pub fn hlg_ootf(e: [f64; 3], lw_cd_m2: f64, lb_cd_m2: f64) -> [f64; 3] {
    let gamma = hlg_system_gamma(lw_cd_m2);
    let alpha = lw_cd_m2 - lb_cd_m2;
    let e = e.map(|c| c.max(0.0));
    let ys = BT2100_LUMA[0] * e[0] + BT2100_LUMA[1] * e[1] + BT2100_LUMA[2] * e[2];
    let gain = if ys > 0.0 {
        alpha * ys.powf(gamma - 1.0)
    } else {
        0.0
    };
    e.map(|c| gain * c + lb_cd_m2)
}

/// Inverse HLG OOTF (ITU-R BT.2100-2 Table 5, Note 5i): display light `f_d` in cd/m² →
/// scene-linear Rec.2020 RGB 0–1: `E = (Y_D/α)^((1−γ)/γ) · F_D / α` (after removing `L_B`).
#[must_use]
pub fn hlg_inverse_ootf(f_d: [f64; 3], lw_cd_m2: f64, lb_cd_m2: f64) -> [f64; 3] {
    let gamma = hlg_system_gamma(lw_cd_m2);
    let alpha = lw_cd_m2 - lb_cd_m2;
    let f = f_d.map(|c| (c - lb_cd_m2).max(0.0));
    let yd = BT2100_LUMA[0] * f[0] + BT2100_LUMA[1] * f[1] + BT2100_LUMA[2] * f[2];
    if yd <= 0.0 {
        return [0.0; 3];
    }
    let gain = (yd / alpha).powf((1.0 - gamma) / gamma) / alpha;
    f.map(|c| gain * c)
}

/// HLG reference EOTF (ITU-R BT.2100-2 Table 5): signal RGB E′ → display light in cd/m²,
/// `F_D = OOTF(OETF⁻¹(max(0, (1 − β)E′ + β)))` with `β = √(3 (L_B/L_W)^(1/γ))`.
#[must_use]
pub fn hlg_eotf(signal: [f64; 3], lw_cd_m2: f64, lb_cd_m2: f64) -> [f64; 3] {
    let gamma = hlg_system_gamma(lw_cd_m2);
    let beta = (3.0 * (lb_cd_m2 / lw_cd_m2).max(0.0).powf(1.0 / gamma)).sqrt();
    let e = signal.map(|v| hlg_inverse_oetf(((1.0 - beta) * v + beta).max(0.0)));
    hlg_ootf(e, lw_cd_m2, lb_cd_m2)
}

/// Inverse HLG EOTF: display light in cd/m² → signal RGB E′ (the inverse of [`hlg_eotf`]).
#[must_use]
pub fn hlg_inverse_eotf(f_d: [f64; 3], lw_cd_m2: f64, lb_cd_m2: f64) -> [f64; 3] {
    let gamma = hlg_system_gamma(lw_cd_m2);
    let beta = (3.0 * (lb_cd_m2 / lw_cd_m2).max(0.0).powf(1.0 / gamma)).sqrt();
    let e = hlg_inverse_ootf(f_d, lw_cd_m2, lb_cd_m2);
    e.map(|c| ((hlg_oetf(c) - beta) / (1.0 - beta)).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> serde_json::Value {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/data/reference_values.json"
        ))
        .expect("reference_values.json");
        serde_json::from_str(&text).expect("valid JSON")
    }

    fn pairs(v: &serde_json::Value) -> Vec<(f64, f64)> {
        v.as_object()
            .expect("object")
            .iter()
            .map(|(k, v)| (k.parse().expect("numeric key"), v.as_f64().expect("number")))
            .collect()
    }

    // Oracle: colour-science 0.4.7 eotf_inverse_ST2084 (reference_values.json `pq_st2084`).
    #[test]
    fn pq_matches_reference_and_codes() {
        let r = reference();
        let table = r["pq_st2084"]["inverse_eotf"].as_object().unwrap();
        assert_eq!(table.len(), 8);
        for (l, entry) in table {
            let l: f64 = l.parse().unwrap();
            let n = pq_inverse_eotf(l);
            let expected = entry["N"].as_f64().unwrap();
            assert!(
                (n - expected).abs() < 1e-9,
                "PQ({l}) = {n}, expected {expected}"
            );
            // BT.2100 Table 9 quantisation.
            assert_eq!(
                (1023.0 * n).round() as i64,
                entry["code_10bit_full"].as_i64().unwrap()
            );
            assert_eq!(
                (64.0 + 876.0 * n).round() as i64,
                entry["code_10bit_narrow"].as_i64().unwrap()
            );
            assert_eq!(
                (256.0 + 3504.0 * n).round() as i64,
                entry["code_12bit_narrow"].as_i64().unwrap()
            );
            let back = pq_eotf(n);
            assert!(
                (back - l).abs() <= 1e-6 * l.max(1.0),
                "PQ round trip {l} → {back}"
            );
        }
    }

    #[test]
    fn pq_inverts_across_range() {
        for i in 0..=1000 {
            let n = i as f64 / 1000.0;
            let back = pq_inverse_eotf(pq_eotf(n));
            assert!((back - n).abs() < 1e-6, "N {n} → {back}");
        }
    }

    // Oracle: colour-science oetf_BT2100_HLG / oetf_inverse_BT2100_HLG.
    #[test]
    fn hlg_matches_reference() {
        let r = reference();
        for (e, v) in pairs(&r["hlg_bt2100"]["oetf"]) {
            assert!(
                (hlg_oetf(e) - v).abs() < 1e-7,
                "HLG OETF({e}) = {}, expected {v}",
                hlg_oetf(e)
            );
            assert!((hlg_inverse_oetf(hlg_oetf(e)) - e).abs() < 1e-6);
        }
        for (v, e) in pairs(&r["hlg_bt2100"]["oetf_inverse"]) {
            assert!((hlg_inverse_oetf(v) - e).abs() < 1e-7, "HLG OETF⁻¹({v})");
        }
    }

    #[test]
    fn hlg_system_gamma_and_eotf() {
        // BT.2100-2 Table 5: γ = 1.2 at 1000 cd/m²; BT.2390 Table 5 lists 1.033 at 400 and 1.326 at 2000 cd/m².
        assert!((hlg_system_gamma(1000.0) - 1.2).abs() < 1e-12);
        assert!((hlg_system_gamma(400.0) - 1.033).abs() < 5e-4);
        assert!((hlg_system_gamma(2000.0) - 1.326).abs() < 5e-4);
        // Signal 1.0 (all channels) reaches the peak; signal 0.75 with γ 1.2 → E=0.26496, L = 1000·E^1.2.
        let white = hlg_eotf([1.0; 3], 1000.0, 0.0);
        assert!((white[1] - 1000.0).abs() < 1e-3, "{white:?}");
        let grey = hlg_eotf([0.75; 3], 1000.0, 0.0);
        let expected = 1000.0 * 0.264_962_560_421_007_24f64.powf(1.2);
        assert!((grey[0] - expected).abs() < 1e-6 * expected);
        for rgb in [[0.1, 0.5, 0.9], [0.75, 0.2, 0.3], [0.02, 0.02, 0.6]] {
            for (lw, lb) in [(1000.0, 0.0), (400.0, 0.05), (2000.0, 0.01)] {
                let back = hlg_inverse_eotf(hlg_eotf(rgb, lw, lb), lw, lb);
                for c in 0..3 {
                    assert!(
                        (back[c] - rgb[c]).abs() < 1e-6,
                        "{rgb:?} {lw} {lb} → {back:?}"
                    );
                }
            }
        }
    }

    // Oracle: IEC 61966-2-1 via colour-science eotf_inverse_sRGB / eotf_sRGB.
    #[test]
    fn srgb_matches_reference() {
        let r = reference();
        for (l, v) in pairs(&r["srgb_transfer"]["encode"]) {
            assert!((srgb_encode(l) - v).abs() < 1e-9, "sRGB({l})");
            assert!((srgb_decode(srgb_encode(l)) - l).abs() < 1e-6);
        }
        for (l, code) in pairs(&r["srgb_transfer"]["encode_8bit"]) {
            assert_eq!((srgb_encode(l) * 255.0).round(), code, "sRGB 8-bit({l})");
        }
        for (v, l) in pairs(&r["srgb_transfer"]["decode"]) {
            assert!((srgb_decode(v) - l).abs() < 1e-9, "sRGB⁻¹({v})");
        }
    }

    // Oracle: colour-science eotf_BT1886 / eotf_inverse_BT1886 / oetf_BT709.
    #[test]
    fn bt1886_matches_reference() {
        let r = reference();
        let b = &r["bt1886"];
        for (l, v) in pairs(&b["inverse_eotf_LB0_LW1"]) {
            assert!((bt1886_inverse_eotf(l, 1.0, 0.0) - v).abs() < 1e-9);
        }
        for (v, l) in pairs(&b["eotf_LB0_LW1"]) {
            assert!((bt1886_eotf(v, 1.0, 0.0) - l).abs() < 1e-9);
        }
        for (v, l) in pairs(&b["eotf_LB0.1_LW100_cd_m2"]) {
            assert!((bt1886_eotf(v, 100.0, 0.1) - l).abs() < 1e-9 * 100.0);
            assert!((bt1886_inverse_eotf(bt1886_eotf(v, 100.0, 0.1), 100.0, 0.1) - v).abs() < 1e-6);
        }
        for (l, v) in pairs(&b["inverse_eotf_LB0.1_LW100_cd_m2"]) {
            assert!((bt1886_inverse_eotf(l, 100.0, 0.1) - v).abs() < 1e-9);
        }
        for (l, v) in pairs(&b["bt709_oetf"]) {
            assert!((bt709_oetf(l) - v).abs() < 1e-9);
            assert!((bt709_inverse_oetf(v) - l).abs() < 1e-6);
        }
    }

    #[test]
    fn gamma_round_trip() {
        assert!((gamma_encode(0.5f64.powf(2.2), 2.2) - 0.5).abs() < 1e-12);
        assert!((gamma_decode(gamma_encode(0.3, 2.2), 2.2) - 0.3).abs() < 1e-12);
    }
}
