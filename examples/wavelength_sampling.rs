//! Nanoseconds per `WavelengthPdf::sample_wavelengths` call (the four wavelengths of one path),
//! on one thread, for the visible-wavelength pdf and for one guided by a narrow line. The u of
//! each call is random, as a scrambled sampler dimension is from one pixel to the next.
//!
//!     cargo run --release --example wavelength_sampling

use std::time::Instant;
use unweave::spectrum::WavelengthPdf;

fn main() {
    let line = |l: f32| {
        if (530.0..540.0).contains(&l) {
            50.0
        } else {
            1.0
        }
    };
    let sensitivity = |l: f32| (-(l - 555.0f32).powi(2) / 5000.0).exp();
    let pdfs = [
        ("visible", WavelengthPdf::visible()),
        ("guided by a line", WavelengthPdf::guided(line, sensitivity)),
    ];
    let calls = 20_000_000;
    for (name, pdf) in &pdfs {
        // xorshift32 (Marsaglia 2003): reproducible u without a dependency.
        let mut state = 0x1234_5678u32;
        let mut checksum = 0.0f64;
        let start = Instant::now();
        for _ in 0..calls {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            let u = (state >> 8) as f32 / (1u32 << 24) as f32;
            let wl = pdf.sample_wavelengths(u);
            checksum += f64::from(wl.lambda_nm.x + wl.pdf.w);
        }
        let ns = start.elapsed().as_secs_f64() / f64::from(calls) * 1e9;
        println!("{name}: {ns:.1} ns per call (checksum {checksum:.6e})");
    }
}
