//! Errors of the tristimulus domain.

/// What can go wrong in `color`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ColorError {
    /// A name (observer, colour space, adaptation method) is not known.
    #[error("unknown {kind} '{name}'; nearest: {}", .nearest.join(", "))]
    UnknownName {
        /// What kind of thing was looked up, e.g. "observer".
        kind: &'static str,
        /// The name as given.
        name: String,
        /// The closest known names, best first.
        nearest: Vec<&'static str>,
    },
    /// The chromaticity coincides with the white point, so it has no hue direction.
    #[error("chromaticity ({x}, {y}) is the white point: no dominant wavelength")]
    AtWhitePoint {
        /// CIE 1931 x.
        x: f64,
        /// CIE 1931 y.
        y: f64,
    },
    /// A value outside the domain where the formula is defined.
    #[error("{what}: {value} is outside {expected}")]
    OutOfDomain {
        /// What the value is.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The valid range, in words.
        expected: &'static str,
    },
}

impl ColorError {
    /// A [`ColorError::UnknownName`] listing the up to three `known` names nearest to `name`
    /// (case-insensitive edit distance).
    pub fn unknown(kind: &'static str, name: &str, known: &[&'static str]) -> Self {
        let wanted = name.to_ascii_lowercase();
        let mut scored: Vec<(usize, &'static str)> = known
            .iter()
            .map(|k| (edit_distance(&wanted, &k.to_ascii_lowercase()), *k))
            .collect();
        scored.sort();
        ColorError::UnknownName {
            kind,
            name: name.to_owned(),
            nearest: scored.into_iter().take(3).map(|(_, k)| k).collect(),
        }
    }
}

/// Levenshtein distance between two strings (by chars).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_known_cases() {
        // Classic textbook example: kitten → sitting needs 3 edits.
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("srgb", "srgb"), 0);
    }

    #[test]
    fn unknown_lists_nearest_first() {
        let e = ColorError::unknown("colour space", "srbg", &["acescg", "srgb", "rec2020"]);
        let text = e.to_string();
        assert!(
            text.starts_with("unknown colour space 'srbg'; nearest: srgb"),
            "{text}"
        );
    }
}
