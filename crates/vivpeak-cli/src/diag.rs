//! Error messages that name the file, the line and the key: the location helpers shared by
//! the case-file and CSV readers.

use std::ops::Range;
use std::path::Path;

/// An input error, already worded for the user: `file: line N: key: problem`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// A library error that is a defect, not bad input ([`vivpeak::error::Error::is_internal`]),
/// worded with the case it happened in. `main` exits with status 3 for these (the message
/// says what to send in); every other error is bad input (status 2).
pub fn internal(case: &Path, e: vivpeak::error::Error) -> InputError {
    InputError(format!("{}: {e}", case.display()))
}

/// Whether the error message is that of an internal error (see [`internal`]).
pub fn is_internal(message: &str) -> bool {
    message.contains("internal error: ")
}

/// The cause of an I/O error as a message ends: "no space left on device", "permission
/// denied", … (the system's words, lower case, without the error number).
pub fn io_cause(e: &std::io::Error) -> String {
    use std::io::ErrorKind as K;
    match e.kind() {
        K::StorageFull => "no space left on device".into(),
        K::NotFound => "no such file or folder".into(),
        K::PermissionDenied => "permission denied".into(),
        K::ReadOnlyFilesystem => "read-only file system".into(),
        K::IsADirectory => "it is a folder".into(),
        K::QuotaExceeded => "disk quota exceeded".into(),
        _ => {
            let s = e.to_string();
            let s = s.split(" (os error").next().unwrap_or(&s).to_string();
            let mut c = s.chars();
            match c.next() {
                Some(f) => f.to_lowercase().chain(c).collect(),
                None => s,
            }
        }
    }
}

/// What kind of thing `m` is, for messages: "a device", "a FIFO", "a folder", …
pub fn file_kind(m: &std::fs::Metadata) -> &'static str {
    let t = m.file_type();
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else if t.is_file() {
        "a file"
    } else {
        "not a regular file"
    }
}

/// `s` as a message shows it: characters one cannot see (controls such as NUL, zero-width
/// and other format characters, a no-break space, a byte-order mark) escaped as `\u{..}`,
/// so that "'0.06545\u{0}' is not a number" says why.
pub fn shown(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        let invisible = c.is_control()
            || matches!(c, '\u{a0}' | '\u{ad}' | '\u{2000}'..='\u{200f}' | '\u{2028}'..='\u{202f}'
                | '\u{205f}'..='\u{206f}' | '\u{feff}');
        if invisible {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

/// A source text with its path, to turn byte spans into line numbers.
#[derive(Debug, Clone)]
pub struct Source<'a> {
    /// The path as the user gave it (or as resolved against the case file).
    pub path: &'a Path,
    /// The text.
    pub text: &'a str,
}

impl Source<'_> {
    /// 1-based line of byte offset `at`.
    pub fn line_of(&self, at: usize) -> usize {
        self.text.as_bytes()[..at.min(self.text.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// Where `key` at `span` is, as messages begin: `file: line N: key`.
    pub fn locate(&self, span: Option<Range<usize>>, key: &str) -> String {
        match span {
            Some(s) => format!(
                "{}: line {}: {key}",
                self.path.display(),
                self.line_of(s.start)
            ),
            None => format!("{}: {key}", self.path.display()),
        }
    }

    /// An error at `span`, about `key`.
    pub fn error(
        &self,
        span: Option<Range<usize>>,
        key: &str,
        problem: impl std::fmt::Display,
    ) -> InputError {
        InputError(format!("{}: {problem}", self.locate(span, key)))
    }
}

/// The value of `v` if it is a positive, finite number; else an error at its line naming `key`.
pub fn positive(src: &Source, v: &toml::Spanned<f64>, key: &str) -> Result<f64, InputError> {
    let x = *v.get_ref();
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(src.error(
            Some(v.span()),
            key,
            format!("must be a positive number, got {x}"),
        ))
    }
}

/// The value of `v` if it is finite; else an error at its line naming `key`.
pub fn finite(src: &Source, v: &toml::Spanned<f64>, key: &str) -> Result<f64, InputError> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(src.error(
            Some(v.span()),
            key,
            format!("must be a finite number, got {x}"),
        ))
    }
}

/// The value of `v` if it is a whole number in `range`; else an error at its line naming
/// `key`.
pub fn whole(
    src: &Source,
    v: &toml::Spanned<i64>,
    key: &str,
    range: std::ops::RangeInclusive<i64>,
) -> Result<i64, InputError> {
    let n = *v.get_ref();
    if range.contains(&n) {
        Ok(n)
    } else {
        Err(src.error(
            Some(v.span()),
            key,
            format!(
                "must be a whole number from {} to {}, got {n}",
                range.start(),
                range.end()
            ),
        ))
    }
}

/// The candidate closest to `word` by edit distance, when it is close enough to be a typo.
pub fn did_you_mean<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| {
            (
                strsim::damerau_levenshtein(&word.to_lowercase(), &c.to_lowercase()),
                c,
            )
        })
        .filter(|(d, c)| *d <= (c.len() / 3).max(1) + 1)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Rewords serde's "unknown field `x`, expected one of `a`, `b`" with a did-you-mean.
pub fn reword_unknown_field(message: &str) -> String {
    let Some(rest) = message.strip_prefix("unknown field `") else {
        return message.to_string();
    };
    let Some((field, tail)) = rest.split_once('`') else {
        return message.to_string();
    };
    let expected: Vec<&str> = tail.split('`').skip(1).step_by(2).collect();
    let mut out = format!("unknown key `{field}`");
    if let Some(best) = did_you_mean(field, expected.iter().copied()) {
        out.push_str(&format!(", did you mean `{best}`?"));
    }
    if !expected.is_empty() {
        out.push_str(&format!(" (allowed here: {})", expected.join(", ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_the_nearest_key() {
        assert_eq!(
            did_you_mean("widht", ["width", "depth", "strouhal"]),
            Some("width")
        );
        assert_eq!(did_you_mean("zzzzzz", ["width", "depth"]), None);
        let m = reword_unknown_field(
            "unknown field `dept`, expected one of `width`, `depth`, `strouhal`",
        );
        assert!(m.contains("did you mean `depth`?"), "{m}");
    }

    #[test]
    fn invisible_characters_are_shown_escaped() {
        assert_eq!(shown("0.06545\u{0}"), "0.06545\\u{0}");
        assert_eq!(shown("1\u{200b}2\u{feff}"), "1\\u{200b}2\\u{feff}");
        assert_eq!(shown("ξ0 = 0.3 %"), "ξ0 = 0.3 %");
    }

    #[test]
    fn lines_are_counted_from_one() {
        let s = Source {
            path: Path::new("a.toml"),
            text: "a\nb\nc",
        };
        assert_eq!(s.line_of(0), 1);
        assert_eq!(s.line_of(4), 3);
    }
}
