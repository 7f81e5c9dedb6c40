//! Spectral CSV tables: `wavelength_nm,<column>[,<column>...]`, one header row, `#` comments.
//!
//! The format of `../shared/data/` and of user spectra referenced from glTF. Wavelengths must be
//! strictly increasing, in nm; values are plain decimal numbers. Every error names the file and
//! the 1-based line.

use super::SpectrumError;

/// A parsed multi-column spectral table.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectralTable {
    /// Strictly increasing wavelengths, in nm.
    pub wavelengths_nm: Vec<f32>,
    /// Named columns, each as long as `wavelengths_nm`.
    pub columns: Vec<(String, Vec<f32>)>,
}

impl SpectralTable {
    /// The column called `name`, if present.
    #[must_use]
    pub fn column(&self, name: &str) -> Option<&[f32]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// Parses a spectral CSV. `source` names the file in error messages.
///
/// # Errors
/// [`SpectrumError::Csv`] with the file and line for: no header, a row whose column count differs
/// from the header's, a value that is not a finite number, a wavelength outside 1–100 000 nm, a
/// wavelength not greater than the one before, or fewer than one data row.
pub fn parse_spectral_csv(text: &str, source: &str) -> Result<SpectralTable, SpectrumError> {
    let err = |line: usize, message: String| SpectrumError::Csv {
        file: source.to_owned(),
        line,
        message,
    };
    let mut header: Option<Vec<String>> = None;
    let mut wavelengths_nm = Vec::new();
    let mut columns: Vec<Vec<f32>> = Vec::new();
    // Lines end in LF, CR LF or (classic Mac OS, some instrument software) a lone CR.
    for (index, raw) in text
        .split('\n')
        .flat_map(|l| l.strip_suffix('\r').unwrap_or(l).split('\r'))
        .enumerate()
    {
        let line_no = index + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let Some(names) = &header else {
            if fields.len() < 2 {
                return Err(err(
                    line_no,
                    format!("expected a header `wavelength_nm,value`, found `{line}`"),
                ));
            }
            // A numeric first row means the header is missing.
            if fields[0].parse::<f64>().is_ok() {
                return Err(err(
                    line_no,
                    "expected a header row such as `wavelength_nm,value` before the data".into(),
                ));
            }
            header = Some(fields.iter().map(|s| s.to_string()).collect());
            columns = vec![Vec::new(); fields.len() - 1];
            continue;
        };
        if fields.len() != names.len() {
            return Err(err(
                line_no,
                format!(
                    "expected {} columns ({}), found {}",
                    names.len(),
                    names.join(","),
                    fields.len()
                ),
            ));
        }
        let mut parsed = Vec::with_capacity(fields.len());
        for (field, name) in fields.iter().zip(names) {
            // Quoted in errors at most 40 characters long.
            let shown = match field.char_indices().nth(40) {
                Some((cut, _)) => format!("{}…", &field[..cut]),
                None => (*field).to_string(),
            };
            let value: f64 = field.parse().map_err(|_| {
                err(
                    line_no,
                    format!("column `{name}`: `{shown}` is not a number"),
                )
            })?;
            if !value.is_finite() || value.abs() > f64::from(super::MAX_SPECTRUM_VALUE) {
                return Err(err(
                    line_no,
                    format!(
                        "column `{name}`: `{shown}` is not a finite number within ±{:e}",
                        super::MAX_SPECTRUM_VALUE
                    ),
                ));
            }
            parsed.push(value as f32);
        }
        let lambda = parsed[0];
        if !super::WAVELENGTH_RANGE_NM.contains(&lambda) {
            return Err(err(
                line_no,
                format!(
                    "wavelength {lambda} nm is outside {}–{} nm (wavelengths must be in nm)",
                    super::WAVELENGTH_RANGE_NM.start(),
                    super::WAVELENGTH_RANGE_NM.end()
                ),
            ));
        }
        if let Some(&prev) = wavelengths_nm.last() {
            if lambda <= prev {
                return Err(err(
                    line_no,
                    format!("wavelengths must increase: {lambda} nm follows {prev} nm"),
                ));
            }
        }
        wavelengths_nm.push(lambda);
        for (column, value) in columns.iter_mut().zip(&parsed[1..]) {
            column.push(*value);
        }
    }
    let Some(names) = header else {
        return Err(err(
            0,
            "empty file: expected a header `wavelength_nm,value` and data rows".into(),
        ));
    };
    if wavelengths_nm.is_empty() {
        return Err(err(0, "no data rows after the header".into()));
    }
    Ok(SpectralTable {
        wavelengths_nm,
        columns: names[1..].iter().cloned().zip(columns).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_comments_header_and_columns() {
        let t = parse_spectral_csv(
            "# source: test\nwavelength_nm,a,b\n400,0.1,1\n500,0.2,2 # inline\n\n600,0.3,3\n",
            "t.csv",
        )
        .unwrap();
        assert_eq!(t.wavelengths_nm, vec![400.0, 500.0, 600.0]);
        assert_eq!(t.column("b").unwrap(), &[1.0, 2.0, 3.0]);
    }

    #[test]
    fn lf_crlf_and_lone_cr_line_endings_read_alike() {
        let lf = "wavelength_nm,v\n400,0.1\n500,0.2\n";
        let want = parse_spectral_csv(lf, "t.csv").unwrap();
        for text in [lf.replace('\n', "\r\n"), lf.replace('\n', "\r")] {
            let t = parse_spectral_csv(&text, "t.csv").unwrap();
            assert_eq!(t.wavelengths_nm, want.wavelengths_nm);
            assert_eq!(t.column("v"), want.column("v"));
        }
        // Line numbers count lone CRs as line ends too.
        assert!(message("wavelength_nm,v\r400,0.1\r500\r").contains("bad.csv:3"));
    }

    fn message(text: &str) -> String {
        parse_spectral_csv(text, "bad.csv").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_file_line_and_problem() {
        assert!(message("wavelength_nm,v\n400,0.1\n500\n").contains("bad.csv:3"));
        assert!(message("wavelength_nm,v\n400,abc\n").contains("`abc` is not a number"));
        assert!(message("wavelength_nm,v\n500,1\n400,1\n").contains("must increase"));
        assert!(message("400,0.1\n").contains("header"));
        // Whole-file problems name the file without a line (it used to print `bad.csv:0:`).
        assert_eq!(
            message("wavelength_nm,v\n"),
            "bad.csv: no data rows after the header"
        );
        assert!(message("").starts_with("bad.csv: empty file"));
        // A 100 000-digit value is quoted by its first 40 characters, not echoed whole.
        let long = message(&format!("wavelength_nm,v\n400,{}\n", "5".repeat(100_000)));
        assert!(
            long.contains(&format!("`{}…` is not a finite number", "5".repeat(40))),
            "{}",
            &long[..200]
        );
        assert!(long.len() < 200, "{} bytes", long.len());
    }
}
