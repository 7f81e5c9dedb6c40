//! Parser for the embedded CSV tables in `data/` (`wavelength_nm,col1,…`, one header line,
//! optional `#` comments). The tables are compiled into the binary, so a malformed one is a
//! build defect, not user input: parsing panics with the table name and line.

/// Rows of an embedded table: wavelength in nm and `N` values.
pub(crate) fn parse<const N: usize>(name: &str, text: &str) -> Vec<(f64, [f64; N])> {
    let mut rows = Vec::new();
    let mut header_seen = false;
    for (line_no, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if !header_seen {
            header_seen = true;
            continue;
        }
        let mut fields = line.split(',').map(|f| {
            f.trim().parse::<f64>().unwrap_or_else(|_| {
                panic!(
                    "embedded table {name}: line {}: '{f}' is not a number",
                    line_no + 1
                )
            })
        });
        let lambda_nm = fields.next().expect("split yields at least one field");
        let mut values = [0.0; N];
        for v in &mut values {
            *v = fields.next().unwrap_or_else(|| {
                panic!(
                    "embedded table {name}: line {}: expected {} values",
                    line_no + 1,
                    N
                )
            });
        }
        rows.push((lambda_nm, values));
    }
    rows
}

#[cfg(test)]
mod tests {
    #[test]
    fn parses_header_comments_and_values() {
        let rows = super::parse::<2>("t", "# note\nwavelength_nm,a,b\n360,1,2e-3\n\n361,3,4\n");
        assert_eq!(rows, vec![(360.0, [1.0, 2e-3]), (361.0, [3.0, 4.0])]);
    }
}
