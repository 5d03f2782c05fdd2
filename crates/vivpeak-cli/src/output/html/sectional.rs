//! Figures of the sectional job: the H1* family with its envelope and fits (paper Figs. 2, 6,
//! 9), peak amplitude against Sc (Figs. 7, 10), lock-in curves (Figs. 3a, 8).

use super::figure::{Figure, Series, Style};
use crate::case::Case;
use crate::run::{Models, Report};
use vivpeak::aero::AeroDamping;
use vivpeak::response::rigid::{describing_function, family_solvers};
use vivpeak::response::SteadySolver;

/// Points of `model` on `n` amplitudes across [lo, hi], skipping where it is undefined.
fn sample(model: &impl AeroDamping, lo: f64, hi: f64, n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .map(|a| (a, model.h1(a)))
        .filter(|p| p.1.is_finite())
        .collect()
}

/// The amplitude range to draw: the data's, widened a little.
fn amplitude_span(models: &Models) -> (f64, f64) {
    let hi = models
        .points
        .iter()
        .map(|p| p.amplitude)
        .fold(0.0, f64::max);
    let hi = if hi > 0.0 {
        hi
    } else {
        models
            .family
            .as_ref()
            .map_or(0.1, |f| f.amplitude_grid().last().copied().unwrap_or(0.1))
    };
    (0.0, hi * 1.15)
}

/// A legend entry for the envelope model: Eq. 12, or the data's boundary with `fit = "none"`.
fn envelope_label(eq12: &str, none: &str, e: &vivpeak::aero::EnvelopeModel) -> String {
    match e.eq12() {
        Some(_) => eq12.to_string(),
        None => none.to_string(),
    }
}

/// H1*(A, K) curves, the envelope points, the Eq. 12 fit and van der Pol.
pub fn h1_figure(models: &Models) -> Option<Figure> {
    if models.points.is_empty() && models.envelope.is_none() && models.family.is_none() {
        return None;
    }
    let (lo, hi) = amplitude_span(models);
    let mut series = Vec::new();
    if let Some(f) = &models.family {
        // All curves as one series (breaks between curves), so that a 21-curve family does
        // not turn the legend into a list.
        let mut pts = Vec::new();
        for c in f.curves() {
            let (a0, a1) = c.domain();
            pts.extend(sample(c, a0, a1, 60));
            pts.push((f64::NAN, f64::NAN));
        }
        let (u0, u1) = f.ur_range();
        series.push(Series::with_breaks(
            format!("H1*(A, K), {} curves, Ur {u0}–{u1}", f.curves().len()),
            pts,
            Style::Line,
        ));
    }
    if !models.points.is_empty() {
        series.push(Series::new(
            "upper boundary of the data",
            models.points.iter().map(|p| (p.amplitude, p.h1)).collect(),
            Style::Markers,
        ));
    }
    // Clip the model curves to the range of the data's H1* (Eq. 12 may shoot up below it).
    let ymax = models
        .points
        .iter()
        .map(|p| p.h1)
        .fold(f64::NEG_INFINITY, f64::max);
    let clip = |pts: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        if ymax.is_finite() {
            pts.into_iter()
                .filter(|p| p.1 <= 1.5 * ymax.abs() + 1.0)
                .collect()
        } else {
            pts
        }
    };
    if let Some((e, _)) = &models.envelope {
        series.push(Series::new(
            envelope_label(
                "H1*max, Eq. 12",
                "H1*max, the data's boundary (no Eq. 12)",
                e,
            ),
            clip(sample(e, lo, hi, 400)),
            Style::Line,
        ));
    }
    if let Some((v, _)) = &models.vdp {
        series.push(Series::new(
            "van der Pol, h0(1 − εA²/4)",
            clip(sample(v, lo, hi, 400)),
            Style::Dashed,
        ));
    }
    Some(Figure {
        id: "h1-envelope".into(),
        title: "Aerodynamic describing function and its upper envelope".into(),
        caption: "H1*(A, K) from the data, the upper boundary of all curves, its Eq. 12 fit and the van der Pol polynomial fitted to the same points (cf. the paper's Figs. 2, 6 and 9).".into(),
        x_label: "amplitude A = y/D [–]".into(),
        y_label: "H1* [–]".into(),
        x_log: false,
        series,
    })
}

/// Peak amplitude against the Scruton number: data, envelope model, DF model, van der Pol.
pub fn peak_figure(case: &Case, models: &Models, report: &Report) -> Option<Figure> {
    let mut sc: Vec<f64> = case.scruton.clone().unwrap_or_default();
    if let Some(p) = &case.aero.data.peaks {
        sc.extend(p.rows.iter().map(|r| r.0));
    }
    if sc.is_empty() {
        return None;
    }
    let lo = sc.iter().copied().fold(f64::INFINITY, f64::min) / 1.5;
    let hi = sc.iter().copied().fold(0.0, f64::max) * 1.5;
    let grid: Vec<f64> = (0..200)
        .map(|i| lo * (hi / lo).powf(i as f64 / 199.0))
        .collect();
    let level = |s: f64| case.section.damping_level(s);
    let mut series = Vec::new();
    if let Some(rows) = &report.comparison {
        series.push(Series::new(
            "measured peaks",
            rows.iter().map(|r| (r.scruton, r.measured)).collect(),
            Style::Markers,
        ));
    }
    // The solvers were built once already by `run` on the same models, which would have
    // stopped on a non-finite table: here they cannot fail.
    if let Some(s) = models
        .envelope
        .as_ref()
        .and_then(|(e, _)| SteadySolver::new(e).ok())
    {
        series.push(Series::new(
            envelope_label(
                "envelope model (Eq. 12)",
                "envelope model (the data's boundary, no Eq. 12)",
                s.model(),
            ),
            grid.iter()
                .map(|&x| (x, s.peak(level(x)).amplitude))
                .collect(),
            Style::Line,
        ));
    }
    if let Some(solvers) = models.family.as_ref().and_then(|f| family_solvers(f).ok()) {
        series.push(Series::new(
            "describing-function model",
            grid.iter()
                .map(|&x| (x, describing_function(&solvers, level(x)).peak.amplitude))
                .collect(),
            Style::Line,
        ));
    }
    if let Some((v, _)) = &models.vdp {
        series.push(Series::new(
            "van der Pol model",
            grid.iter()
                .filter_map(|&x| v.rigid_amplitude(level(x)).map(|a| (x, a)))
                .collect(),
            Style::Dashed,
        ));
    }
    Some(Figure {
        id: "peak-vs-scruton".into(),
        title: "Peak amplitude of the rigid section".into(),
        caption: "Peak amplitude against the Scruton number: measurements, the envelope model (Eq. 12 via Eq. 11), the DF model (maximum over Ur) where a family is given, and van der Pol (cf. the paper's Figs. 7 and 10).".into(),
        x_label: "Scruton number Sc = 4πmξ0/(ρBD) [–]".into(),
        y_label: "peak amplitude Amax = y/D [–]".into(),
        x_log: true,
        series,
    })
}

/// Lock-in curves of the DF model: stable steady amplitudes against Ur at each Sc.
pub fn lock_in_figure(report: &Report) -> Option<Figure> {
    let sweep = report.sectional.as_ref()?;
    if sweep.is_empty() || sweep.len() > crate::output::text::MAX_LOCK_IN_COLUMNS {
        return None;
    }
    let rows: Vec<_> = sweep
        .thinned(crate::output::text::MAX_LOCK_IN_COLUMNS)
        .into_iter()
        .map(|(_, r)| r)
        .collect();
    if !rows.iter().any(|r| r.lock_in.is_some()) {
        return None;
    }
    let series = rows
        .iter()
        .map(|r| {
            let pts = r
                .lock_in
                .iter()
                .flatten()
                .flat_map(|l| {
                    l.states
                        .iter()
                        .filter(|s| s.stable)
                        .map(move |s| (l.ur, s.amplitude))
                })
                .collect();
            Series::new(format!("Sc = {:.3}", r.scruton), pts, Style::Markers)
        })
        .collect();
    Some(Figure {
        id: "lock-in".into(),
        title: "Lock-in curves of the describing-function model".into(),
        caption: "Stable steady amplitudes at every reduced speed of the family, for each Scruton number of the case (both branches where there is hysteresis; cf. the paper's Figs. 3a and 8).".into(),
        x_label: "reduced wind speed Ur = U/(f0 D) [–]".into(),
        y_label: "steady amplitude A = y/D [–]".into(),
        x_log: false,
        series,
    })
}

/// H1* identified from records at each Ur with its 90 % band, and the band on the fitted
/// envelope (Sec. 4 of the paper).
pub fn identified_figure(report: &Report, models: &Models) -> Option<Figure> {
    let ident = report.identified.as_ref()?;
    let mut urs: Vec<f64> = ident.iter().map(|p| p.ur).collect();
    urs.dedup();
    let mut series = Vec::new();
    for (k, ur) in urs.iter().enumerate() {
        let pts: Vec<_> = ident.iter().filter(|p| p.ur == *ur).collect();
        let lows: Vec<(f64, f64)> = pts
            .iter()
            .filter_map(|p| Some((p.amplitude, p.h1_low?)))
            .collect();
        let highs: Vec<(f64, f64)> = pts
            .iter()
            .filter_map(|p| Some((p.amplitude, p.h1_high?)))
            .collect();
        if !lows.is_empty() && lows.len() == highs.len() {
            let mut band =
                Series::new(format!("90 % band, Ur = {ur}"), lows, Style::Band).in_colour(k);
            band.upper = highs;
            series.push(band);
        }
        series.push(
            Series::new(
                format!("identified H1*, Ur = {ur}"),
                pts.iter().map(|p| (p.amplitude, p.h1)).collect(),
                Style::Line,
            )
            .in_colour(k),
        );
    }
    let k = urs.len();
    if let Some(band) = &report.envelope_band {
        let mut b = Series::new(
            "90 % band of the Eq. 12 fit",
            band.iter().map(|p| (p.amplitude, p.low)).collect(),
            Style::Band,
        )
        .in_colour(k);
        b.upper = band.iter().map(|p| (p.amplitude, p.high)).collect();
        series.push(b);
    }
    if let Some((e, _)) = &models.envelope {
        let lo = ident
            .iter()
            .map(|p| p.amplitude)
            .fold(f64::INFINITY, f64::min);
        let hi = ident.iter().map(|p| p.amplitude).fold(0.0, f64::max);
        series.push(
            Series::new("H1*max, Eq. 12", sample(e, lo, hi, 200), Style::Dashed).in_colour(k),
        );
    }
    Some(Figure {
        id: "identified-h1".into(),
        title: "H1* identified from the records".into(),
        caption: "H1*(A) at each reduced speed from the decay and grow records (combined with steady amplitudes where given), their 90 % bootstrap bands, and the band of the Eq. 12 envelope fitted to them (cf. the paper's Figs. 4 and 9).".into(),
        x_label: "amplitude A = y/D [–]".into(),
        y_label: "H1* [–]".into(),
        x_log: false,
        series,
    })
}
