//! Numbers as the verdict, the text and the report print them: significant digits without
//! trailing zeros, damping ratios in per cent, with the digits that tell neighbouring values
//! apart, and needed damping rounded up so that the printed value meets the limit.

/// `x` with `n` significant digits, trailing zeros dropped ("2.39", "1", "0.011"); in
/// powers of ten ("3.56e120") outside 1e-6 ≤ |x| < 1e9, where the digits would be a line
/// of zeros.
pub fn sig(x: f64, n: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return if x.is_finite() {
            "0".into()
        } else {
            format!("{x}")
        };
    }
    if !(1e-6..1e9).contains(&x.abs()) {
        let s = format!("{:.*e}", n.saturating_sub(1), x);
        // "3.560e120" → "3.56e120"
        return match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        };
    }
    let mag = x.abs().log10().floor() as i32;
    let decimals = (n as i32 - 1 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// A damping ratio in per cent ("2.39 %").
pub fn percent(x: f64) -> String {
    format!("{} %", sig(100.0 * x, 3))
}

/// The significant digits, 3 at least (12 at most), at which the distinct values of `xs`
/// print distinctly with [`sig`]: damping ratios of neighbouring rows (0.81 % and 0.8102 %)
/// must not read as the same.
pub fn distinct_digits(xs: &[f64]) -> usize {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    (3..=12)
        .find(|&n| v.windows(2).all(|w| sig(w[0], n) != sig(w[1], n)))
        .unwrap_or(12)
}

/// Two damping ratios in per cent, with the digits to tell them apart ("0.81 %" and
/// "0.8102 %", not "0.81 %" twice).
pub fn percent_pair(a: f64, b: f64) -> (String, String) {
    let n = distinct_digits(&[100.0 * a, 100.0 * b]);
    (
        format!("{} %", sig(100.0 * a, n)),
        format!("{} %", sig(100.0 * b, n)),
    )
}

/// `v` to three significant digits rounded *up*, trailing zeros kept ("2.40" for 2.391,
/// where "2.39" is less than it), in powers of ten outside 1e-6 ≤ v < 1e9 (as [`sig`]); `v`
/// not positive or not finite as [`sig`] writes it.
pub fn sig_at_least(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return sig(v, 3);
    }
    let mag = v.log10().floor() as i32;
    let scale = 10f64.powi(2 - mag);
    let up = (v * scale).ceil() / scale;
    if !(1e-6..1e9).contains(&up) {
        return sig(up, 3);
    }
    let decimals = (2 - mag).max(0) as usize;
    format!("{up:.decimals$}")
}

/// A damping ratio that is needed, in per cent to three digits rounded *up* ("1.19 %" for
/// 1.1867 %; 2.3910 % is "2.40 %", not "2.39 %"): the printed value, used as the damping,
/// meets the limit. Beyond 100 % (more than critical damping) it says so.
pub fn percent_at_least(x: f64) -> String {
    let v = sig_at_least(100.0 * x);
    if x >= 1.0 {
        format!("{v} % (more than critical damping)")
    } else {
        format!("{v} %")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_their_significant_digits_without_trailing_zeros() {
        assert_eq!(sig(0.0239, 3), "0.0239");
        assert_eq!(sig(10.0, 3), "10");
        assert_eq!(sig(-0.0, 3), "0");
        assert_eq!(sig(-1e-9, 2), "-1e-9");
        assert_eq!(sig(2.5e-6, 2), "0.0000025");
        assert_eq!(percent(0.001), "0.1 %");
        assert_eq!(percent(0.02389), "2.39 %");
        assert_eq!(percent(0.01), "1 %");
        assert_eq!(distinct_digits(&[0.81, 0.8102166309161697, 1.0]), 4);
        assert_eq!(distinct_digits(&[0.1, 0.2, 0.2]), 3);
        assert_eq!(
            percent_pair(0.0081, 0.008102166309161697),
            ("0.81 %".to_string(), "0.8102 %".to_string())
        );
        // Needed damping is rounded up, so that the printed value passes when used.
        assert_eq!(percent_at_least(0.011867), "1.19 %");
        assert_eq!(percent_at_least(0.021049), "2.11 %");
        assert_eq!(percent_at_least(0.0211), "2.11 %");
        assert_eq!(percent_at_least(0.023909742973726403), "2.40 %");
        assert_eq!(percent_at_least(0.02), "2.00 %");
        assert_eq!(percent_at_least(0.000123), "0.0123 %");
        assert_eq!(percent_at_least(0.0), "0 %");
        assert_eq!(percent_at_least(3.5), "350 % (more than critical damping)");
        assert_eq!(sig_at_least(2.3909742973726403), "2.40");
        // Extreme magnitudes in powers of ten, not 300 digits.
        assert_eq!(sig(3.5600232e300, 3), "3.56e300");
        assert_eq!(sig(-1e-12, 3), "-1e-12");
        assert_eq!(sig(123456789.0, 3), "123456789");
    }
}
