//! Lengths with unit suffixes (`"300m"`, `"2km"`, `"10um"`).

use serde::Deserialize;

/// Parses a length with an optional unit suffix (`km`, `m`, `cm`, `mm`, `um`/`µm`, `nm`;
/// bare numbers are metres), e.g. `"300m"`, `"2km"`, `"10um"`. Returns metres (finite).
pub fn parse_length(text: &str) -> Result<f32, String> {
    let t = text.trim();
    // f64 arithmetic, so "20mm" is exactly the f32 nearest 0.02 (as "0.02" would be).
    const UNITS: &[(&str, f64)] = &[
        ("km", 1e3),
        ("cm", 1e-2),
        ("mm", 1e-3),
        ("um", 1e-6),
        ("µm", 1e-6),
        ("μm", 1e-6),
        ("nm", 1e-9),
        ("m", 1.0),
    ];
    let (num, factor) = UNITS
        .iter()
        .find_map(|(u, f)| t.strip_suffix(u).map(|n| (n.trim_end(), *f)))
        .unwrap_or((t, 1.0));
    let v: f64 = num.parse().map_err(|_| {
        format!("`{text}` is not a length (a number with optional unit km, m, cm, mm, um, nm)")
    })?;
    let m = (v * factor) as f32;
    if m.is_finite() { Ok(m) } else { Err(format!("`{text}` must be finite")) }
}

/// A length as written in TOML: a number (metres) or a string with a unit (`"300m"`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged, expecting = "expected a length: a number of metres or a string such as \"300m\"")]
pub enum LengthValue {
    /// Metres.
    Metres(f32),
    /// Number with unit suffix, see [`parse_length`].
    Text(String),
}

impl LengthValue {
    /// Metres.
    pub fn metres(&self) -> Result<f32, String> {
        match self {
            LengthValue::Metres(m) => Ok(*m),
            LengthValue::Text(t) => parse_length(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_with_units() {
        assert_eq!(parse_length("300m"), Ok(300.0), "metres");
        assert_eq!(parse_length("2km"), Ok(2000.0), "kilometres");
        assert_eq!(parse_length("2.5"), Ok(2.5), "bare = metres");
        assert_eq!(parse_length(" 5 m "), Ok(5.0), "spaces");
        assert!(parse_length("10um").is_ok_and(|m| (m - 1e-5).abs() < 1e-12), "micrometres");
        assert!(parse_length("10µm").is_ok_and(|m| (m - 1e-5).abs() < 1e-12), "µ sign");
        assert!(parse_length("3 furlongs").is_err(), "unknown unit");
        assert!(parse_length("inf").is_err(), "infinite");
        assert!(parse_length("").is_err(), "empty");
    }
}
