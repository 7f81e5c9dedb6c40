//! Property test of the spectral CSV parser on hostile input: the real tables in
//! `../shared/data/illuminants/`, `../shared/data/reflectances/` and `scenes/spectra/` mutated at
//! the byte level (bit flips, inserted quotes/commas/`#`/CR, deletions, duplicated runs,
//! truncation; invalid UTF-8 is decoded lossily, as a reader of a user's file would have to) and
//! at the token level (a field replaced by `NaN`, `inf`, `-0`, `1e39`, `1e-46`, a 400-digit
//! number, an empty field, a duplicated or reordered row, an extra or missing column).
//!
//! Asserted for every case: `parse_spectral_csv` and `Spectrum::from_csv_text` return (no
//! panic, caught with `catch_unwind`); every error names the source (`fuzz.csv`) and a line on
//! one line; an accepted table has strictly increasing finite wavelengths and columns as long as
//! them, and an accepted spectrum evaluates to finite values across 360–830 nm and beyond.
//! Deterministic (fixed seeds); 20 000 cases by default, measured ≈ 2 s with the optimised test
//! profile on this 2-core machine; `UNWEAVE_FUZZ_SCALE=N` runs N× as many (a 20×
//! run, 600 000 cases in 39 s, found nothing beyond the two defects whose regression tests are at
//! the bottom: a value beyond f32 stored as infinity, and errors of `Spectrum::from_csv_text`
//! that did not name the source; both are fixed, so a case hitting either now fails).

mod fuzz_common;

use fuzz_common::{case_count, mutate_bytes, run_cases, Outcome, Rng};
use unweave::spectrum::csv::parse_spectral_csv;
use unweave::spectrum::Spectrum;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data");
const OWN: &str = env!("CARGO_MANIFEST_DIR");

fn seeds() -> Vec<(String, String)> {
    let files = [
        format!("{SHARED}/illuminants/cie_d65.csv"),
        format!("{SHARED}/illuminants/cie_a.csv"),
        format!("{SHARED}/illuminants/cie_fl3.1-fl3.15.csv"),
        format!("{SHARED}/illuminants/cie_e.csv"),
        format!("{SHARED}/reflectances/colorchecker_babelcolor_average.csv"),
        format!("{SHARED}/reflectances/pmc_memory_colour_chart_luo2024.csv"),
        format!("{OWN}/scenes/spectra/banana.csv"),
        format!("{OWN}/scenes/spectra/laser-screen.csv"),
    ];
    files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{f}: {e}"));
            (f.clone(), text)
        })
        .collect()
}

const HOSTILE_TOKENS: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "infinity",
    "-0",
    "0",
    "1e39",
    "-1e39",
    "1e-46",
    "3.4028236e38",
    "",
    " ",
    "\"380\"",
    "0x17c",
    "1,5",
    "1.2.3",
    "+",
    "-",
    "e5",
    "380nm",
    "٣٨٠",
    "\u{feff}380",
    "99999999999999999999999999999999999999999999999999999999999999999999999999999999",
];

/// A token-level mutation of a CSV: one field, one row, or one column.
fn mutate_tokens(rng: &mut Rng, text: &str) -> String {
    let mut rows: Vec<Vec<String>> = text
        .lines()
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    if rows.is_empty() {
        return (*rng.pick(HOSTILE_TOKENS)).to_owned();
    }
    let r = rng.below(rows.len());
    match rng.below(6) {
        0 | 1 => {
            let c = rng.below(rows[r].len());
            rows[r][c] = if rng.chance(0.1) {
                "9".repeat(400)
            } else {
                (*rng.pick(HOSTILE_TOKENS)).to_owned()
            };
        }
        2 => {
            let row = rows[r].clone();
            let at = rng.below(rows.len() + 1);
            rows.insert(at, row);
        }
        3 => {
            let s = rng.below(rows.len());
            rows.swap(r, s);
        }
        4 => {
            if rng.chance(0.5) {
                rows[r].push((*rng.pick(HOSTILE_TOKENS)).to_owned());
            } else {
                rows[r].pop();
            }
        }
        _ => {
            rows.remove(r);
        }
    }
    rows.iter()
        .map(|r| r.join(","))
        .collect::<Vec<_>>()
        .join(if rng.chance(0.1) { "\r\n" } else { "\n" })
}

fn check_table(text: &str) -> Outcome {
    match parse_spectral_csv(text, "fuzz.csv") {
        Err(e) => Outcome::Refused(e.to_string()),
        Ok(table) => {
            let w = &table.wavelengths_nm;
            assert!(!w.is_empty(), "accepted a table without rows");
            assert!(w.iter().all(|x| x.is_finite()), "non-finite wavelength");
            assert!(
                w.windows(2).all(|p| p[0] < p[1]),
                "wavelengths not increasing"
            );
            for (name, column) in &table.columns {
                assert_eq!(column.len(), w.len(), "column {name:?} length");
                assert!(
                    column.iter().all(|v| v.is_finite()),
                    "non-finite value in {name:?}"
                );
            }
            Outcome::Accepted
        }
    }
}

fn check_spectrum(text: &str) -> Outcome {
    match Spectrum::from_csv_text(text, "fuzz.csv") {
        Err(e) => Outcome::Refused(e.to_string()),
        Ok(s) => {
            for lambda_nm in [0.0, 359.0, 360.0, 555.5, 830.0, 831.0, 1e6, f32::MAX] {
                let v = s.eval(lambda_nm);
                assert!(v.is_finite(), "eval({lambda_nm}) = {v}");
            }
            Outcome::Accepted
        }
    }
}

/// Names `fuzz.csv` with a line number (`fuzz.csv:12: ...`) or the whole file, on one line.
fn names_file_and_line(message: &str) -> Result<(), String> {
    if !message.starts_with("fuzz.csv") {
        return Err("error does not start with the source `fuzz.csv`".into());
    }
    if message.contains('\n') {
        return Err("error is not one line".into());
    }
    if message.trim_end().ends_with(':') {
        return Err("error says nothing after the location".into());
    }
    Ok(())
}

fn make_input(seeds: &[(String, String)], rng: &mut Rng) -> (Vec<u8>, String) {
    let (path, text) = rng.pick(seeds);
    let (bytes, kind) = match rng.below(4) {
        0 | 1 => (mutate_tokens(rng, text).into_bytes(), "tokens"),
        2 => {
            let mut b = text.clone().into_bytes();
            for _ in 0..1 + rng.below(4) {
                mutate_bytes(rng, &mut b);
            }
            (b, "bytes")
        }
        _ => {
            let mut t = mutate_tokens(rng, text).into_bytes();
            mutate_bytes(rng, &mut t);
            (t, "tokens+bytes")
        }
    };
    (bytes, format!("{kind} mutation of {path}"))
}

#[test]
fn seeds_parse_unmutated() {
    for (path, text) in seeds() {
        if let Outcome::Refused(e) = check_table(&text) {
            panic!("{path}: seed does not parse: {e}");
        }
    }
}

#[test]
fn spectral_csv_parser_survives_mutated_tables() {
    let seeds = seeds();
    let (accepted, refused) = run_cases(
        "spectral_csv",
        case_count(20_000),
        |rng, _| make_input(&seeds, rng),
        |bytes| check_table(&String::from_utf8_lossy(bytes)),
        names_file_and_line,
        &[],
    );
    assert!(
        accepted > 1000 && refused > 1000,
        "{accepted} accepted, {refused} refused"
    );
}

#[test]
fn spectrum_from_csv_text_survives_mutated_tables() {
    // One-column seeds only, so that accepted cases reach the Spectrum constructor.
    let seeds: Vec<(String, String)> = seeds()
        .into_iter()
        .filter(|(_, t)| {
            t.lines()
                .find(|l| !l.starts_with('#'))
                .map(|h| h.split(',').count())
                == Some(2)
        })
        .collect();
    assert!(seeds.len() >= 3);
    let (accepted, refused) = run_cases(
        "spectrum_from_csv_text",
        case_count(10_000),
        |rng, _| make_input(&seeds, rng),
        |bytes| check_spectrum(&String::from_utf8_lossy(bytes)),
        names_file_and_line,
        &[],
    );
    assert!(
        accepted > 500 && refused > 500,
        "{accepted} accepted, {refused} refused"
    );
}

/// Reduced from case 44 of `spectral_csv`: a value beyond the f32 range must be refused with
/// the file and line, not stored as infinity.
#[test]
fn value_beyond_f32_is_refused_with_file_and_line() {
    let e = parse_spectral_csv("wavelength_nm,value\n400,1e39\n500,1\n", "fuzz.csv")
        .expect_err("1e39 is not representable as f32");
    assert!(e.to_string().starts_with("fuzz.csv:2:"), "{e}");
}

/// Reduced from case 175 of `spectrum_from_csv_text`: every error names the source.
#[test]
fn from_csv_text_errors_name_the_source() {
    let e = Spectrum::from_csv_text("wavelength_nm,value\n400,1e39\n500,1\n", "fuzz.csv")
        .expect_err("1e39 is not representable as f32");
    assert!(e.to_string().starts_with("fuzz.csv"), "{e}");
}
