//! libFuzzer target: the Adobe `.cube` parser must return, never panic; errors name the file;
//! an accepted table can be applied to any colour without panicking.
#![no_main]

use glam::DVec3;
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use unweave::display::lut::{CubeFile, Interpolation};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match CubeFile::parse(&text, Path::new("fuzz.cube")) {
        Ok(cube) => {
            for rgb in [
                DVec3::splat(f64::NAN),
                DVec3::splat(-1e30),
                DVec3::splat(0.5),
                DVec3::ONE,
            ] {
                let _ = cube.apply(rgb, Interpolation::Tetrahedral);
                let _ = cube.apply(rgb, Interpolation::Trilinear);
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.cube"), "{e}"),
    }
});
