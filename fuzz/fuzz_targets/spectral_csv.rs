//! libFuzzer target: the spectral CSV parser and `Spectrum::from_csv_text` must return, never
//! panic; errors name the source; accepted tables hold finite values.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match unweave::spectrum::csv::parse_spectral_csv(&text, "fuzz.csv") {
        Ok(table) => {
            for (_, column) in &table.columns {
                assert!(column.iter().all(|v| v.is_finite()));
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.csv"), "{e}"),
    }
    if let Err(e) = unweave::spectrum::Spectrum::from_csv_text(&text, "fuzz.csv") {
        assert!(e.to_string().starts_with("fuzz.csv"), "{e}");
    }
});
