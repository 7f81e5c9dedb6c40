//! Built-in spectra, embedded in the binary (sources in `data/README.md`).
//!
//! | name | what | source |
//! | --- | --- | --- |
//! | `D65`, `D50`, `A`, `E` | CIE standard illuminants, relative SPD (100 at 560 nm) | CIE 015:2018 Tables |
//! | `D55`, `D75` | CIE daylight at 5503 K / 7504 K, from the S₀S₁S₂ basis | CIE 015:2018 §4.1.2 |
//! | `F1` … `F12`, `FL3.1` … `FL3.15` | CIE fluorescent illuminants | CIE 015:2018 Table T.6/T.7 |
//! | `LED-B1` … `LED-V2` | CIE LED illuminants | CIE 015:2018 Table T.8 |
//! | `blackbody:<K>` | Planck's law, 1 at its maximum over 360–830 nm | CIE 015:2018 §3.1 |
//! | `daylight:<K>` | CIE daylight of CCT K (4000–25 000 K) | CIE 015:2018 §4.1.2 |
//! | `constant:<v>` | the value v at every wavelength | — |
//! | `colorchecker:<patch>` | ColorChecker Classic reflectances, N. Ohta (1997) = ISO 17321-1 | RIT MCSL |
//!
//! Patch names are the chart's names in snake case: `dark_skin`, `light_skin`, `blue_sky`, …,
//! `white_9_5`, `neutral_8`, `neutral_6_5`, `neutral_5`, `neutral_3_5`, `black_2`.

use super::{csv::parse_spectral_csv, daylight, Spectrum, SpectrumError, Tabulated};
use std::sync::{Arc, OnceLock};

struct Table {
    file: &'static str,
    text: &'static str,
    /// Prefix added to each column name.
    prefix: &'static str,
    /// Maps a CSV column name to the built-in name (after the prefix).
    rename: fn(&str) -> String,
}

fn keep(name: &str) -> String {
    name.to_owned()
}

/// `white 9.5 (.05 D)` → `white_9_5`, `dark skin` → `dark_skin`.
fn patch_name(name: &str) -> String {
    let base = name.split('(').next().unwrap_or(name).trim();
    base.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

const TABLES: &[Table] = &[
    Table {
        file: "cie_d65.csv",
        text: include_str!("../../data/illuminants/cie_d65.csv"),
        prefix: "",
        rename: |_| "D65".into(),
    },
    Table {
        file: "cie_d50.csv",
        text: include_str!("../../data/illuminants/cie_d50.csv"),
        prefix: "",
        rename: |_| "D50".into(),
    },
    Table {
        file: "cie_a.csv",
        text: include_str!("../../data/illuminants/cie_a.csv"),
        prefix: "",
        rename: |_| "A".into(),
    },
    Table {
        file: "cie_e.csv",
        text: include_str!("../../data/illuminants/cie_e.csv"),
        prefix: "",
        rename: |_| "E".into(),
    },
    Table {
        file: "cie_fl1-fl12.csv",
        text: include_str!("../../data/illuminants/cie_fl1-fl12.csv"),
        prefix: "",
        rename: keep,
    },
    Table {
        file: "cie_fl3.1-fl3.15.csv",
        text: include_str!("../../data/illuminants/cie_fl3.1-fl3.15.csv"),
        prefix: "",
        rename: keep,
    },
    Table {
        file: "cie_led_series.csv",
        text: include_str!("../../data/illuminants/cie_led_series.csv"),
        prefix: "",
        rename: keep,
    },
    Table {
        file: "colorchecker_n_ohta.csv",
        text: include_str!("../../data/reflectances/colorchecker_n_ohta.csv"),
        prefix: "colorchecker:",
        rename: patch_name,
    },
];

fn registry() -> &'static Vec<(String, Arc<Tabulated>)> {
    static REGISTRY: OnceLock<Vec<(String, Arc<Tabulated>)>> = OnceLock::new();
    REGISTRY.get_or_init(|| {
        let mut out = Vec::new();
        for table in TABLES {
            let parsed =
                parse_spectral_csv(table.text, table.file).expect("embedded table is valid");
            for (column, values) in parsed.columns {
                let name = format!("{}{}", table.prefix, (table.rename)(&column));
                let t = Tabulated::new(parsed.wavelengths_nm.clone(), values)
                    .expect("embedded table is valid");
                out.push((name, Arc::new(t)));
            }
        }
        for (name, cct_k) in [("D55", 5503.0), ("D75", 7504.0)] {
            out.push((
                name.to_owned(),
                Arc::new(daylight::cie_daylight(cct_k).expect("in range")),
            ));
        }
        out
    })
}

/// Every built-in spectrum name (parametric families shown as `family:<parameter>`).
#[must_use]
pub fn names() -> Vec<String> {
    let mut n: Vec<String> = registry().iter().map(|(name, _)| name.clone()).collect();
    n.extend(["blackbody:<K>", "daylight:<K>", "constant:<value>"].map(String::from));
    n
}

/// Names of the built-in illuminants (everything that is not a reflectance).
#[must_use]
pub fn illuminant_names() -> Vec<String> {
    names()
        .into_iter()
        .filter(|n| !n.starts_with("colorchecker:"))
        .collect()
}

/// Names of the built-in reflectances.
#[must_use]
pub fn reflectance_names() -> Vec<String> {
    names()
        .into_iter()
        .filter(|n| n.starts_with("colorchecker:"))
        .collect()
}

fn parameter(name: &str, family: &str, value: &str, unit: &str) -> Result<f64, SpectrumError> {
    let v: f64 = value.trim().parse().map_err(|_| {
        SpectrumError::OutOfRange(format!(
            "`{name}`: expected `{family}:<number>` ({unit}), `{value}` is not a number"
        ))
    })?;
    if !v.is_finite() {
        return Err(SpectrumError::OutOfRange(format!(
            "`{name}`: {value} is not finite"
        )));
    }
    Ok(v)
}

/// The built-in spectrum called `name`, `Ok(None)` when no built-in has that name.
///
/// Names are matched exactly first, then ignoring ASCII case.
///
/// # Errors
/// A parametric name with a bad parameter (`blackbody:-5`, `daylight:3000`).
pub fn lookup(name: &str) -> Result<Option<Spectrum>, SpectrumError> {
    if let Some((family, value)) = name.split_once(':') {
        match family.to_ascii_lowercase().as_str() {
            "blackbody" => {
                let t = parameter(name, "blackbody", value, "temperature in K")?;
                if !(1.0..=1.0e6).contains(&t) {
                    return Err(SpectrumError::OutOfRange(format!(
                        "`{name}`: blackbody temperature must be 1–1000000 K"
                    )));
                }
                return Ok(Some(Spectrum::blackbody(t as f32)));
            }
            "daylight" => {
                let t = parameter(name, "daylight", value, "CCT in K")?;
                return Ok(Some(Spectrum::Tabulated(Arc::new(daylight::cie_daylight(
                    t,
                )?))));
            }
            "constant" => {
                let v = parameter(name, "constant", value, "value")?;
                if v.abs() > f64::from(super::MAX_SPECTRUM_VALUE) {
                    return Err(SpectrumError::OutOfRange(format!(
                        "`{name}`: the value must be within ±{:e}",
                        super::MAX_SPECTRUM_VALUE
                    )));
                }
                return Ok(Some(Spectrum::Constant(v as f32)));
            }
            _ => {}
        }
    }
    let reg = registry();
    let found = reg
        .iter()
        .find(|(n, _)| n == name)
        .or_else(|| reg.iter().find(|(n, _)| n.eq_ignore_ascii_case(name)));
    Ok(found.map(|(_, t)| Spectrum::Tabulated(Arc::clone(t))))
}

/// The `count` built-in names nearest to `name` by (case-insensitive) edit distance.
#[must_use]
pub fn nearest_names(name: &str, count: usize) -> Vec<String> {
    let target = name.to_ascii_lowercase();
    let mut scored: Vec<(usize, String)> = names()
        .into_iter()
        .map(|n| (edit_distance(&target, &n.to_ascii_lowercase()), n))
        .collect();
    scored.sort();
    scored.into_iter().take(count).map(|(_, n)| n).collect()
}

/// Levenshtein distance between two strings, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_advertised_illuminants_exist() {
        for n in [
            "D65", "D50", "A", "E", "F2", "F7", "F11", "LED-B1", "D55", "FL3.1",
        ] {
            assert!(lookup(n).unwrap().is_some(), "{n}");
        }
        assert_eq!(reflectance_names().len(), 24);
        assert!(lookup("colorchecker:dark_skin").unwrap().is_some());
        assert!(lookup("colorchecker:white_9_5").unwrap().is_some());
        assert!(lookup("colorchecker:neutral_6_5").unwrap().is_some());
        assert!(lookup("d65").unwrap().is_some());
    }

    #[test]
    fn d65_value_at_560_is_100() {
        let d65 = lookup("D65").unwrap().unwrap();
        assert!((d65.eval(560.0) - 100.0).abs() < 1e-3);
    }

    #[test]
    fn unknown_names_suggest_neighbours() {
        assert!(lookup("D56").unwrap().is_none());
        let near = nearest_names("F111", 3);
        assert!(near.contains(&"F11".to_string()), "{near:?}");
        let e = Spectrum::from_reference("colorchecker:dark_skn", std::path::Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("colorchecker:dark_skin"), "{e}");
    }

    #[test]
    fn parametric_names_validate() {
        assert!(lookup("blackbody:abc").is_err());
        assert!(lookup("blackbody:-5").is_err());
        assert!(lookup("daylight:2000").is_err());
        assert_eq!(lookup("constant:0.18").unwrap().unwrap().eval(500.0), 0.18);
    }
}
