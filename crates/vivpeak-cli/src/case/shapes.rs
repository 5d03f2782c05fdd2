//! The shapes a case-file value may take, read by serde: a number or a list of numbers, a
//! list or a range of Scruton numbers, a number of terms or "auto", and the keyword values.
//! A value of another shape is refused while the file is read, with the key's path, its line
//! and what was expected; the ranges of the values are checked afterwards, in `case`.

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

/// A number or a list of numbers (`stiffness = 2e12` or `stiffness = [2e12, 1e12]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Numbers(pub Vec<f64>);

impl<'de> Deserialize<'de> for Numbers {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Numbers;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a list of numbers (one per span)")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Numbers, E> {
                Ok(Numbers(vec![v]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Numbers, E> {
                Ok(Numbers(vec![v as f64]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Numbers, E> {
                Ok(Numbers(vec![v as f64]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Numbers, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    out.push(x);
                }
                Ok(Numbers(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// How the points of a range are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// Equal steps (the default).
    #[default]
    Linear,
    /// Equal ratios.
    Log,
}

/// A range of Scruton numbers: `{ from, to, count, spacing }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values.
    pub count: i64,
    /// "linear" (default) or "log".
    #[serde(default)]
    pub spacing: Spacing,
}

/// `[sectional] scruton`: a list of numbers or a range.
#[derive(Debug, Clone, PartialEq)]
pub enum Scruton {
    /// The values as listed.
    List(Vec<f64>),
    /// A range.
    Range(Range),
}

impl<'de> Deserialize<'de> for Scruton {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Scruton;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of numbers or a range { from, to, count }")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Scruton, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    out.push(x);
                }
                Ok(Scruton::List(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Scruton, A::Error> {
                Range::deserialize(de::value::MapAccessDeserializer::new(map)).map(Scruton::Range)
            }
        }
        d.deserialize_any(V)
    }
}

/// `[aero] terms`: a number of Eq. 12 terms, or "auto".
#[derive(Debug, Clone, PartialEq)]
pub enum TermsKey {
    /// A number (checked to be 1 to 4 afterwards).
    Fixed(i64),
    /// A word (checked to be "auto" afterwards).
    Word(String),
}

impl<'de> Deserialize<'de> for TermsKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = TermsKey;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("1, 2, 3 or \"auto\"")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<TermsKey, E> {
                Ok(TermsKey::Fixed(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<TermsKey, E> {
                Ok(TermsKey::Fixed(i64::try_from(v).unwrap_or(i64::MAX)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<TermsKey, E> {
                Ok(TermsKey::Word(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

/// `[aero] fit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitKey {
    /// Eq. 12 by least squares.
    LeastSquares,
    /// Eq. 12 nowhere below the data's boundary.
    OneSided,
    /// No Eq. 12: the boundary itself.
    None,
}

/// `[bridge] below_data`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BelowDataKey {
    /// Hold H1*max at its value at the data's smallest amplitude.
    Hold,
    /// Use Eq. 12 as it is.
    Extrapolate,
}

/// A serde key path (`aero.signal[0].mass`) as the case file's messages name keys
/// (`[[aero.signal]] #1 mass`, `[bridge.girder] stiffness`).
pub fn key_name(path: &str) -> String {
    let parts: Vec<&str> = path.split('.').filter(|p| !p.is_empty()).collect();
    let Some((key, tables)) = parts.split_last() else {
        return "case file".into();
    };
    if tables.is_empty() {
        return key.to_string();
    }
    let table = tables.join(".");
    match table.rsplit_once('[') {
        Some((name, index)) if index.ends_with(']') => {
            let n: usize = index.trim_end_matches(']').parse().unwrap_or(0);
            format!("[[{name}]] #{} {key}", n + 1)
        }
        _ => format!("[{table}] {key}"),
    }
}

/// A serde message in the case file's words: "missing key", "unknown key `x`, did you mean
/// `y`?", "must be \"a\", \"b\" or \"c\", got \"x\"".
pub fn reword(message: &str) -> String {
    let message = message.replace("missing field", "missing key");
    // "invalid type: string \"long\", expected f64"
    if let Some(got) = message
        .strip_prefix("invalid type: ")
        .and_then(|m| m.strip_suffix(", expected f64"))
    {
        return format!("must be a finite number, got {got}");
    }
    if let Some(got) = message
        .strip_prefix("invalid type: ")
        .and_then(|m| m.strip_suffix(", expected i64"))
    {
        return format!("must be a whole number, got {got}");
    }
    if let Some(got) = message
        .strip_prefix("invalid type: ")
        .and_then(|m| m.strip_suffix(", expected a boolean"))
    {
        return format!("must be true or false, got {got}");
    }
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        if let Some((got, tail)) = rest.split_once('`') {
            let allowed: Vec<String> = tail
                .split('`')
                .skip(1)
                .step_by(2)
                .map(|v| format!("\"{v}\""))
                .collect();
            let list = match allowed.split_last() {
                Some((last, [])) => last.clone(),
                Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
                None => String::new(),
            };
            return format!("must be {list}, got \"{}\"", got.escape_debug());
        }
    }
    crate::diag::reword_unknown_field(&message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_named_as_the_case_file_names_them() {
        assert_eq!(key_name("section.width"), "[section] width");
        assert_eq!(
            key_name("bridge.girder.stiffness"),
            "[bridge.girder] stiffness"
        );
        assert_eq!(key_name("aero.signal[1].mass"), "[[aero.signal]] #2 mass");
        assert_eq!(key_name("aero"), "aero");
        assert_eq!(key_name(""), "case file");
    }

    #[test]
    fn unknown_keywords_list_the_allowed_ones() {
        assert_eq!(
            reword("unknown variant `best`, expected one of `least-squares`, `one-sided`, `none`"),
            "must be \"least-squares\", \"one-sided\" or \"none\", got \"best\""
        );
        assert_eq!(
            reword("unknown variant `clamp`, expected `hold` or `extrapolate`"),
            "must be \"hold\" or \"extrapolate\", got \"clamp\""
        );
    }
}
