//! Parsing of `name[:key=value,...]` option strings shared by `--exposure`, `--tonemap`,
//! `--gamut-map`, `--shaper` and `--display`; unknown keys and malformed numbers are errors
//! naming the option, the string and the valid keys.

use super::DisplayError;

/// `key=value` pairs of one option string, consumed by name; [`Params::finish`] rejects leftovers.
#[derive(Debug)]
pub struct Params {
    option: &'static str,
    text: String,
    pairs: Vec<(String, String)>,
    consumed: Vec<String>,
}

/// Parses `k=v,k=v` (empty allowed) for `option` (e.g. `--tonemap`) given as `text`.
///
/// # Errors
/// [`DisplayError::BadOption`] for an item without `=` or a repeated key.
pub fn parse_params(
    option: &'static str,
    text: &str,
    params: &str,
) -> Result<Params, DisplayError> {
    let mut pairs: Vec<(String, String)> = Vec::new();
    for item in params.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (k, v) = item.split_once('=').ok_or_else(|| {
            DisplayError::option(option, text, format!("expected key=value, got {item:?}"))
        })?;
        let k = k.trim().to_ascii_lowercase().replace('_', "-");
        if pairs.iter().any(|(p, _)| *p == k) {
            return Err(DisplayError::option(
                option,
                text,
                format!("{k} is given twice"),
            ));
        }
        pairs.push((k, v.trim().to_string()));
    }
    Ok(Params {
        option,
        text: text.to_string(),
        pairs,
        consumed: Vec::new(),
    })
}

impl Params {
    /// The number for `key`, if given.
    ///
    /// # Errors
    /// [`DisplayError::BadOption`] if the value is not a finite number.
    pub fn optional(&mut self, key: &str) -> Result<Option<f64>, DisplayError> {
        self.consumed.push(key.to_string());
        match self.pairs.iter().find(|(k, _)| k == key) {
            None => Ok(None),
            Some((_, v)) => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| {
                    DisplayError::option(
                        self.option,
                        &self.text,
                        format!("{key}={v} is not a number"),
                    )
                }),
        }
    }

    /// The text value for `key`, if given.
    pub fn optional_text(&mut self, key: &str) -> Option<String> {
        self.consumed.push(key.to_string());
        self.pairs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.clone())
    }

    /// The number for `key`, or `default`.
    ///
    /// # Errors
    /// As [`Params::optional`].
    pub fn get(&mut self, key: &str, default: f64) -> Result<f64, DisplayError> {
        Ok(self.optional(key)?.unwrap_or(default))
    }

    /// The number for `key`, which must be given.
    ///
    /// # Errors
    /// [`DisplayError::BadOption`] if absent or not a number.
    pub fn required(&mut self, key: &str) -> Result<f64, DisplayError> {
        self.optional(key)?.ok_or_else(|| {
            DisplayError::option(
                self.option,
                &self.text,
                format!("{key}=<number> is required"),
            )
        })
    }

    /// A number for `key` (default `default`) that must lie in `range`.
    ///
    /// # Errors
    /// [`DisplayError::BadOption`] if it is outside.
    pub fn in_range(
        &mut self,
        key: &str,
        default: f64,
        range: std::ops::RangeInclusive<f64>,
    ) -> Result<f64, DisplayError> {
        let v = self.get(key, default)?;
        if range.contains(&v) {
            Ok(v)
        } else {
            Err(DisplayError::option(
                self.option,
                &self.text,
                format!("{key}={v} is outside [{}, {}]", range.start(), range.end()),
            ))
        }
    }

    /// Rejects keys nobody asked for.
    ///
    /// # Errors
    /// [`DisplayError::BadOption`] listing the valid keys.
    pub fn finish(self) -> Result<(), DisplayError> {
        if let Some((k, _)) = self.pairs.iter().find(|(k, _)| !self.consumed.contains(k)) {
            let valid = if self.consumed.is_empty() {
                "none".to_string()
            } else {
                self.consumed.join(", ")
            };
            return Err(DisplayError::option(
                self.option,
                &self.text,
                format!("unknown parameter {k:?}; valid: {valid}"),
            ));
        }
        Ok(())
    }
}

/// Splits `name[:params]`, lower-casing the name.
#[must_use]
pub fn split_name(text: &str) -> (String, &str) {
    let (name, rest) = text.split_once(':').unwrap_or((text, ""));
    (name.trim().to_ascii_lowercase().replace('_', "-"), rest)
}
