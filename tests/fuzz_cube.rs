//! Property test of the Adobe `.cube` LUT parser (`display::lut::CubeFile::parse`) on hostile
//! input. Seeds: tables written by the project's own writer (`CubeFile::to_text`: identity and
//! graded 3D tables of size 2–17, a 1D shaper + 3D table with Resolve `*_INPUT_RANGE` lines)
//! and hand-written files with `TITLE`, `DOMAIN_MIN/MAX`, comments, CRLF and blank lines.
//! Mutations: byte level (as the other fuzz tests), and line/token level (a number replaced by
//! `NaN`, `inf`, `1e39`, `-0`, a 400-digit number; a size replaced by 0, 1, 257, 65 537,
//! 2⁶⁴; lines duplicated, deleted, swapped; keywords moved after the data; extra or missing
//! numbers on a line).
//!
//! Asserted for every case: `parse` returns (no panic, caught with `catch_unwind`); every error
//! names the file (`fuzz.cube`) on one line; an accepted table has finite entries, as many as
//! its size needs, and `apply` (both interpolations) on hostile colours (NaN, ±inf, ±1e30, the
//! domain corners) does not panic and maps finite colours to finite colours.
//! Deterministic (fixed seeds); 20 000 cases by default, measured ≈ 3 s with the optimised test
//! profile on this 2-core machine; `UNWEAVE_FUZZ_SCALE=N` runs N× as many (a 20×
//! run, 400 000 cases in 56 s, was clean; so was a 60 s `cargo fuzz` run, 1.19 M inputs).

mod fuzz_common;

use fuzz_common::{case_count, mutate_bytes, names_source, run_cases, Outcome, Rng};
use glam::DVec3;
use std::path::Path;
use unweave::display::lut::{CubeFile, Interpolation, Lut1d, Lut3d};

fn seeds() -> Vec<String> {
    let path = Path::new("seed.cube");
    let graded = |size: usize| {
        Lut3d::from_fn(size, |c| {
            DVec3::new(c.x.powf(0.8), 0.9 * c.y + 0.05, c.z * c.z)
        })
    };
    let mut out: Vec<String> = [2, 3, 5, 17]
        .iter()
        .map(|&n| {
            CubeFile {
                title: Some(format!("identity {n}")),
                lut1d: None,
                lut3d: Some(if n == 5 {
                    graded(n)
                } else {
                    Lut3d::identity(n)
                }),
            }
            .to_text(path)
            .unwrap()
        })
        .collect();
    let shaper = Lut1d {
        domain_min: [-0.5; 3],
        domain_max: [4.0; 3],
        data: (0..16)
            .map(|i| {
                let v = (i as f32 / 15.0).sqrt();
                [v, v, v]
            })
            .collect(),
    };
    out.push(
        CubeFile {
            title: None,
            lut1d: Some(shaper.clone()),
            lut3d: Some(graded(3)),
        }
        .to_text(path)
        .unwrap(),
    );
    out.push(
        CubeFile {
            title: Some("1D only".into()),
            lut1d: Some(shaper),
            lut3d: None,
        }
        .to_text(path)
        .unwrap(),
    );
    out.push(
        "# hand-written, Adobe Cube LUT Specification 1.0\r\nTITLE \"domain\"\r\n\r\n\
         DOMAIN_MIN -0.1 0 0\r\nDOMAIN_MAX 1.5 1 2\r\nLUT_3D_SIZE 2\r\n\
         0 0 0\r\n1 0 0\r\n0 1 0\r\n1 1 0\r\n0 0 1\r\n1 0 1\r\n0 1 1\r\n1 1 1\r\n"
            .into(),
    );
    out.push(
        "LUT_1D_SIZE 2\nLUT_3D_SIZE 2\n# both, 1D first\n0 0 0\n1 1 1\n\
         0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
            .into(),
    );
    out
}

const HOSTILE_NUMBERS: &[&str] = &[
    "NaN",
    "inf",
    "-inf",
    "1e39",
    "-1e39",
    "3.4028236e38",
    "-0",
    "1e-46",
    "0x1",
    "1,5",
    "",
    "+",
    "-",
    ".",
    "1e",
    "٣",
];
const HOSTILE_SIZES: &[&str] = &[
    "0",
    "1",
    "2",
    "256",
    "257",
    "65536",
    "65537",
    "-2",
    "18446744073709551616",
    "2.5",
    "3e2",
];

fn mutate_lines(rng: &mut Rng, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    if lines.is_empty() {
        return "LUT_3D_SIZE 2".into();
    }
    let i = rng.below(lines.len());
    match rng.below(7) {
        0 | 1 => {
            // A token replaced: sizes get hostile sizes, other numbers hostile numbers.
            let mut tokens: Vec<String> = lines[i].split_whitespace().map(str::to_owned).collect();
            if !tokens.is_empty() {
                let t = rng.below(tokens.len());
                let is_size = tokens[0].ends_with("_SIZE");
                tokens[t] = if is_size && t == 1 {
                    (*rng.pick(HOSTILE_SIZES)).to_owned()
                } else if rng.chance(0.05) {
                    "9".repeat(400)
                } else {
                    (*rng.pick(HOSTILE_NUMBERS)).to_owned()
                };
                lines[i] = tokens.join(" ");
            }
        }
        2 => {
            let l = lines[i].clone();
            lines.insert(rng.below(lines.len() + 1), l);
        }
        3 => {
            lines.remove(i);
        }
        4 => {
            let j = rng.below(lines.len());
            lines.swap(i, j);
        }
        5 => {
            if rng.chance(0.5) {
                lines[i].push_str(" 0.5");
            } else if let Some(cut) = lines[i].rfind(' ') {
                lines[i].truncate(cut);
            }
        }
        _ => {
            let keyword = *rng.pick(&[
                "LUT_3D_SIZE 2",
                "LUT_1D_SIZE 3",
                "DOMAIN_MIN 1 1 1",
                "DOMAIN_MAX 0 0 0",
                "LUT_3D_INPUT_RANGE 1 0",
                "LUT_1D_INPUT_RANGE 0 0",
                "TITLE",
                "TITLE \"unterminated",
                "LUT_3D_SIZE 256",
            ]);
            lines.insert(rng.below(lines.len() + 1), keyword.to_owned());
        }
    }
    lines.join("\n")
}

fn check(text: &str) -> Outcome {
    match CubeFile::parse(text, Path::new("fuzz.cube")) {
        Err(e) => Outcome::Refused(e.to_string()),
        Ok(cube) => {
            assert!(
                cube.lut1d.is_some() || cube.lut3d.is_some(),
                "accepted a file without tables"
            );
            if let Some(l) = &cube.lut3d {
                assert_eq!(l.data.len(), l.size.pow(3), "3D entry count");
                assert!(l.data.iter().flatten().all(|v| v.is_finite()), "3D entries");
            }
            if let Some(l) = &cube.lut1d {
                assert!(l.data.len() >= 2, "1D entry count");
                assert!(l.data.iter().flatten().all(|v| v.is_finite()), "1D entries");
            }
            let probes = [
                DVec3::splat(f64::NAN),
                DVec3::new(f64::INFINITY, f64::NEG_INFINITY, 0.5),
                DVec3::new(1e30, -1e30, 0.0),
                DVec3::ZERO,
                DVec3::ONE,
                DVec3::new(-0.5, 4.0, 2.0),
                DVec3::new(0.25, 0.5, 0.75),
            ];
            for rgb in probes {
                for interpolation in [Interpolation::Trilinear, Interpolation::Tetrahedral] {
                    let out = cube.apply(rgb, interpolation);
                    if rgb.is_finite() {
                        assert!(out.is_finite(), "apply({rgb}) = {out}");
                    }
                }
            }
            Outcome::Accepted
        }
    }
}

#[test]
fn seeds_parse_unmutated() {
    for text in seeds() {
        if let Outcome::Refused(e) = check(&text) {
            panic!("seed does not parse: {e}\n{text}");
        }
    }
}

#[test]
fn cube_parser_survives_mutated_files() {
    let seeds = seeds();
    let (accepted, refused) = run_cases(
        "cube",
        case_count(20_000),
        |rng, _| {
            let text = rng.pick(&seeds);
            let (bytes, kind) = match rng.below(4) {
                0 | 1 => (mutate_lines(rng, text).into_bytes(), "lines"),
                2 => {
                    let mut b = text.clone().into_bytes();
                    for _ in 0..1 + rng.below(4) {
                        mutate_bytes(rng, &mut b);
                    }
                    (b, "bytes")
                }
                _ => {
                    let mut b = mutate_lines(rng, text).into_bytes();
                    mutate_bytes(rng, &mut b);
                    (b, "lines+bytes")
                }
            };
            (bytes, format!("{kind} mutation"))
        },
        |bytes| check(&String::from_utf8_lossy(bytes)),
        names_source("fuzz.cube"),
        &[],
    );
    assert!(
        accepted > 1000 && refused > 1000,
        "{accepted} accepted, {refused} refused"
    );
}
