//! Figures of time records: a simulated record with its instantaneous amplitude and the
//! harmonic-balance steady amplitude beside it (the check of Eq. 11 in the time domain; the
//! look of the paper's Fig. 3b).

use super::figure::{Colour, Figure, Series, Style, DATA, ENVELOPE};

/// The grey of a displacement record under its envelope.
const RECORD: Colour = Colour::Rgb(150, 150, 150);

/// Keeps the look of a long oscillating record in about `2 * bins` points: the minimum and the
/// maximum of every bin, in time order.
pub fn min_max_decimate(t: &[f64], y: &[f64], bins: usize) -> Vec<(f64, f64)> {
    if t.len() <= 2 * bins {
        return t.iter().copied().zip(y.iter().copied()).collect();
    }
    let per = t.len().div_ceil(bins);
    let mut out = Vec::with_capacity(2 * bins + 2);
    for (tc, yc) in t.chunks(per).zip(y.chunks(per)) {
        let (mut imin, mut imax) = (0, 0);
        for (i, &v) in yc.iter().enumerate() {
            if v < yc[imin] {
                imin = i;
            }
            if v > yc[imax] {
                imax = i;
            }
        }
        let (a, b) = if imin < imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((tc[a], yc[a]));
        if b != a {
            out.push((tc[b], yc[b]));
        }
    }
    out
}

/// A displacement record: time (s), displacement y (m) and velocity (m/s) of a structure of
/// circular frequency `omega` (rad/s).
pub struct Record<'a> {
    /// Time, s.
    pub t: &'a [f64],
    /// Displacement y, m.
    pub y: &'a [f64],
    /// Velocity ẏ, m/s.
    pub v: &'a [f64],
    /// ω0, rad/s.
    pub omega: f64,
}

/// The figure of a record: y/D, the instantaneous amplitude √(y² + (ẏ/ω0)²)/D, and `steady`
/// (the algebraic steady amplitude) when known.
pub fn record_figure(
    id: &str,
    title: &str,
    rec: &Record,
    depth: f64,
    steady: Option<f64>,
) -> Figure {
    let (t, y, v, omega) = (rec.t, rec.y, rec.v, rec.omega);
    let yd: Vec<f64> = y.iter().map(|x| x / depth).collect();
    let a: Vec<f64> = y
        .iter()
        .zip(v)
        .map(|(y, v)| (y * y + (v / omega) * (v / omega)).sqrt() / depth)
        .collect();
    let mut series = vec![
        Series::new(
            "displacement y/D",
            min_max_decimate(t, &yd, 1500),
            Style::Thin,
        )
        .coloured(RECORD),
        Series::new(
            "instantaneous amplitude A(t)",
            min_max_decimate(t, &a, 500),
            Style::Line,
        )
        .coloured(DATA),
    ];
    if let (Some(s), Some(&t0), Some(&t1)) = (steady, t.first(), t.last()) {
        series.push(
            Series::new(
                "steady amplitude, Eq. 11",
                vec![(t0, s), (t1, s)],
                Style::Dashed,
            )
            .coloured(ENVELOPE),
        );
    }
    Figure {
        id: id.into(),
        title: title.into(),
        caption: "The time record of the simulation: displacement over depth, its instantaneous amplitude √(y² + (ẏ/ω0)²)/D, and the steady amplitude that harmonic balance gives (Eq. 11).".into(),
        x_label: "time t [s]".into(),
        y_label: "y/D and A = y/D [–]".into(),
        x_log: false,
        series,
        ..Default::default()
    }
}

/// The peaks of |y| between zero crossings: one per half cycle, the cross-check envelope of a
/// record.
pub fn half_cycle_peaks(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut best: Option<(f64, f64)> = None;
    for i in 0..y.len() {
        if i > 0 && (y[i] >= 0.0) != (y[i - 1] >= 0.0) {
            out.extend(best.take());
        }
        if best.is_none_or(|b| y[i].abs() > b.1) {
            best = Some((t[i], y[i].abs()));
        }
    }
    out.extend(best);
    out
}

/// A measured record y(t) with its half-cycle peak envelope, both over D (the paper's Fig. 3b).
pub fn measured_record_figure(
    id: &str,
    title: &str,
    t: &[f64],
    y: &[f64],
    depth: f64,
    steady: Option<f64>,
) -> Figure {
    let yd: Vec<f64> = y.iter().map(|v| v / depth).collect();
    let peaks = half_cycle_peaks(t, &yd);
    let step = peaks.len().div_ceil(400).max(1);
    let mut series = vec![
        Series::new(
            "displacement y/D",
            min_max_decimate(t, &yd, 1500),
            Style::Thin,
        )
        .coloured(RECORD),
        Series::new(
            "half-cycle peaks |y|/D",
            peaks.into_iter().step_by(step).collect(),
            Style::Markers,
        )
        .coloured(DATA),
    ];
    if let (Some(s), Some(&t0), Some(&t1)) = (steady, t.first(), t.last()) {
        series.push(
            Series::new(
                "steady amplitude of the record",
                vec![(t0, s), (t1, s)],
                Style::Dashed,
            )
            .coloured(Colour::Rgb(148, 103, 189)),
        );
    }
    Figure {
        id: id.into(),
        title: title.into(),
        caption: "A free-vibration record and its envelope (cf. the paper's Fig. 3b); the identification uses the analytic-signal amplitude, of which the half-cycle peaks are a cross-check.".into(),
        x_label: "time t [s]".into(),
        y_label: "y/D [–]".into(),
        x_log: false,
        series,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_extremes_of_every_bin() {
        let t: Vec<f64> = (0..10_000).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|t| (40.0 * t).sin() * (1.0 + t)).collect();
        let d = min_max_decimate(&t, &y, 100);
        assert!(d.len() <= 200);
        let max = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let dmax = d.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(max, dmax);
        assert!(d.windows(2).all(|w| w[1].0 > w[0].0));
    }
}
