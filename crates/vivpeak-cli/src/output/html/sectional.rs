//! Figures of the sectional job: the H1* family with its envelope and fits (paper Figs. 2, 6,
//! 9), peak amplitude against Sc (Figs. 7, 10), lock-in curves (Figs. 3a, 8).

use super::figure::{
    mode_colour, sequential, split_inside, Colour, Entry, Figure, Series, Shade, Style, Swatch,
    DATA, DF, ENVELOPE, VAN_DER_POL,
};
use crate::case::Case;
use crate::run::{Models, Report};
use vivpeak::aero::AeroDamping;
use vivpeak::fit::PointKind;
use vivpeak::response::rigid::{describing_function, family_solvers};
use vivpeak::response::{SteadySolver, Tail};
use vivpeak::study::digits::sig;

/// Points of `model` on `n` amplitudes across [lo, hi], skipping where it is undefined.
fn sample(model: &impl AeroDamping, lo: f64, hi: f64, n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .map(|a| (a, model.h1(a)))
        .filter(|p| p.1.is_finite())
        .collect()
}

/// The data's largest amplitude (the envelope points', else the family's grid).
fn data_top(models: &Models) -> f64 {
    let hi = models
        .points
        .iter()
        .map(|p| p.amplitude)
        .fold(0.0, f64::max);
    if hi > 0.0 {
        hi
    } else {
        models
            .family
            .as_ref()
            .map_or(0.1, |f| f.amplitude_grid().last().copied().unwrap_or(0.1))
    }
}

/// The largest amplitude the report's answers use: the sweep's peaks and the modes' (at
/// their antinodes), for the envelope figure to reach them.
pub fn amplitude_used(report: &Report) -> f64 {
    let modes = report
        .modes
        .iter()
        .flatten()
        .filter_map(|r| r.amax)
        .fold(0.0, f64::max);
    // The sweep's largest peak is at one of its ends (the envelope model's peak falls as
    // Sc grows): the thinned rows hold both, and only they are computed.
    let sweep = report.sectional.as_ref().map_or(0.0, |s| {
        s.thinned(crate::output::text::MAX_TABLE_ROWS)
            .iter()
            .filter_map(|(_, r)| r.amax)
            .fold(0.0, f64::max)
    });
    modes.max(sweep)
}

/// A legend entry for the envelope model: Eq. 12, or the data's boundary with `fit = "none"`.
fn envelope_label(eq12: &str, none: &str, e: &vivpeak::aero::EnvelopeModel) -> String {
    match e.eq12() {
        Some(_) => eq12.to_string(),
        None => none.to_string(),
    }
}

/// The series of an envelope curve `pts`: solid where `inside` (within the data), dashed
/// beyond (extrapolated), both in the envelope's colour.
fn envelope_series(
    name: &str,
    pts: &[(f64, f64)],
    inside: impl Fn(&(f64, f64)) -> bool,
) -> Vec<Series> {
    let (a, b) = split_inside(pts, inside);
    let mut out = Vec::new();
    if !a.is_empty() {
        out.push(Series::with_breaks(name, a, Style::Line).coloured(ENVELOPE));
    }
    if !b.is_empty() {
        out.push(
            Series::with_breaks("envelope beyond its data (extrapolated)", b, Style::Dashed)
                .coloured(ENVELOPE),
        );
    }
    out
}

/// The label of the envelope's data range as shaded.
pub const DATA_RANGE: &str = "amplitude range of the envelope's data";

/// H1*(A, K) curves, the envelope points, the Eq. 12 fit and van der Pol, over the data and
/// on to the largest amplitude `used` by the report's answers.
pub fn h1_figure(models: &Models, used: f64) -> Option<Figure> {
    if models.points.is_empty() && models.envelope.is_none() && models.family.is_none() {
        return None;
    }
    let top = data_top(models);
    let (lo, hi) = (0.0, top.max(used) * 1.1);
    let mut series = Vec::new();
    let mut legend = Vec::new();
    if let Some(f) = &models.family {
        // Each curve in the colour of its Ur (dark to light, as a colour bar in the legend).
        let (u0, u1) = f.ur_range();
        let t = |ur: f64| if u1 > u0 { (ur - u0) / (u1 - u0) } else { 0.0 };
        for c in f.curves() {
            let (a0, a1) = c.domain();
            series.push(
                Series::new(
                    format!("Ur = {}", c.ur()),
                    sample(c, a0, a1, 60),
                    Style::Thin,
                )
                .coloured(sequential(t(c.ur())))
                .unlisted(),
            );
        }
        legend.push(Entry {
            text: format!(
                "H1*(A, K), {} curves: Ur = {} (dark) to {} (light)",
                f.curves().len(),
                sig(u0, 3),
                sig(u1, 3)
            ),
            swatch: Swatch::Bar((0..8).map(|k| sequential(k as f64 / 7.0)).collect()),
        });
    }
    let of_kind = |k: PointKind| -> Vec<(f64, f64)> {
        models
            .points
            .iter()
            .filter(|p| p.kind == k)
            .map(|p| (p.amplitude, p.h1))
            .collect()
    };
    let (envelope_points, lower) = (of_kind(PointKind::Envelope), of_kind(PointKind::LowerBound));
    if !envelope_points.is_empty() {
        series.push(
            Series::new("envelope points (fitted)", envelope_points, Style::Markers).coloured(DATA),
        );
    }
    if !lower.is_empty() {
        series.push(
            Series::new(
                "lower bounds of H1*max only (not fitted)",
                lower,
                Style::HollowMarkers,
            )
            .coloured(DATA),
        );
    }
    // Clip the model curves to the range of the data's H1* widened by half of it (Eq. 12
    // may shoot up below the data, van der Pol down far above them).
    let ymax = models
        .points
        .iter()
        .map(|p| p.h1)
        .fold(f64::NEG_INFINITY, f64::max);
    let ymin = models
        .points
        .iter()
        .map(|p| p.h1)
        .fold(f64::INFINITY, f64::min);
    let clip = |pts: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        if ymax.is_finite() {
            let margin = 0.5 * (ymax - ymin).abs().max(1.0);
            pts.into_iter()
                .filter(|p| p.1 <= 1.5 * ymax.abs() + 1.0 && p.1 >= ymin - margin)
                .collect()
        } else {
            pts
        }
    };
    let mut shades = Vec::new();
    if let Some((e, _)) = &models.envelope {
        let range = e.data_range();
        let pts = clip(sample(e, lo, hi, 500));
        let name = envelope_label(
            "H1*max, Eq. 12",
            "H1*max, the data's boundary (no Eq. 12)",
            e,
        );
        series.extend(envelope_series(&name, &pts, |p| {
            range.is_none_or(|(l, h)| p.0 >= l && p.0 <= h)
        }));
        if let Some((l, h)) = range {
            shades.push(Shade::X(l, h));
        }
    }
    if let Some((v, _)) = &models.vdp {
        series.push(
            Series::new(
                "van der Pol, h0(1 − εA²/4)",
                clip(sample(v, lo, hi, 400)),
                Style::Thin,
            )
            .coloured(VAN_DER_POL),
        );
    }
    Some(Figure {
        id: "h1-envelope".into(),
        title: "Aerodynamic describing function and its upper envelope".into(),
        caption: format!(
            "H1*(A, K) from the data (one curve per Ur, coloured by Ur), the upper boundary of all curves (filled: points of H1*max, which the fit follows; hollow: only lower bounds of it, where the curve on top is held below its data or a point belongs to one curve), its Eq. 12 fit and the van der Pol polynomial fitted to the same points (cf. the paper's Figs. 2, 6 and 9). The shaded band is the amplitude range of the envelope's data; the envelope is dashed beyond it, drawn out to the largest amplitude the answers use (A = {}).",
            sig(used.max(top), 3)
        ),
        x_label: "amplitude A = y/D [–]".into(),
        y_label: "H1* [–]".into(),
        series,
        shade_label: (!shades.is_empty()).then(|| DATA_RANGE.to_string()),
        shades,
        legend,
        ..Default::default()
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
        series.push(
            Series::new(
                "measured peaks",
                rows.iter().map(|r| (r.scruton, r.measured)).collect(),
                Style::Markers,
            )
            .coloured(DATA),
        );
    }
    let mut shades = Vec::new();
    // The solvers were built once already by `run` on the same models, which would have
    // stopped on a non-finite table: here they cannot fail.
    if let Some(s) = models
        .envelope
        .as_ref()
        .and_then(|(e, _)| SteadySolver::new(e).ok())
    {
        let name = envelope_label(
            "envelope model (Eq. 12)",
            "envelope model (the data's boundary, no Eq. 12)",
            s.model(),
        );
        let peaks: Vec<(f64, f64, bool)> = grid
            .iter()
            .map(|&x| {
                let p = s.peak(level(x));
                (x, p.amplitude, p.extrapolated)
            })
            .collect();
        let pts: Vec<(f64, f64)> = peaks.iter().map(|p| (p.0, p.1)).collect();
        series.extend(envelope_series(&name, &pts, |q| {
            peaks.iter().any(|p| p.0 == q.0 && !p.2)
        }));
        if let Some((l, h)) = s.model().data_range() {
            shades.push(Shade::Y(l, h));
        }
    }
    if let Some(solvers) = models.family.as_ref().and_then(|f| family_solvers(f).ok()) {
        // Markers at every 8th Sc of the grid, as the paper draws its DF answers: the envelope
        // model's line stays visible where the two agree.
        series.push(
            Series::new(
                "describing-function model",
                grid.iter()
                    .step_by(8)
                    .map(|&x| (x, describing_function(&solvers, level(x)).peak))
                    .filter(|(_, p)| p.tail == Tail::Settles)
                    .map(|(x, p)| (x, p.amplitude))
                    .collect(),
                Style::Markers,
            )
            .coloured(DF),
        );
    }
    if let Some((v, _)) = &models.vdp {
        series.push(
            Series::new(
                "van der Pol model",
                grid.iter()
                    .filter_map(|&x| v.rigid_amplitude(level(x)).map(|a| (x, a)))
                    .collect(),
                Style::Thin,
            )
            .coloured(VAN_DER_POL),
        );
    }
    Some(Figure {
        id: "peak-vs-scruton".into(),
        title: "Peak amplitude of the rigid section".into(),
        caption: "Peak amplitude against the Scruton number: measurements, the envelope model (Eq. 12 via Eq. 11; dashed where its peak lies beyond the amplitude range of its data, shaded), the DF model (maximum over Ur) where a family is given, and van der Pol (cf. the paper's Figs. 7 and 10).".into(),
        x_label: "Scruton number Sc = 4πmξ0/(ρBD) [–]".into(),
        y_label: "peak amplitude Amax = y/D [–]".into(),
        x_log: true,
        series,
        y_from_zero: true,
        shade_label: (!shades.is_empty()).then(|| DATA_RANGE.to_string()),
        shades,
        ..Default::default()
    })
}

/// Fewest reduced speeds for a lock-in figure: with fewer, A against Ur is no curve.
pub const MIN_LOCK_IN_CURVES: usize = 3;

/// Lock-in curves of the DF model: the steady amplitudes against Ur at each Sc, the stable
/// branch solid (0 where rest is the only stable state) and the unstable one dashed (the
/// threshold above which a disturbance grows to the upper branch), as the paper's Figs. 3a
/// and 8. None for a family of fewer than [`MIN_LOCK_IN_CURVES`] reduced speeds.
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
    if !rows.iter().any(|r| r.lock_in.is_some())
        || rows
            .iter()
            .filter_map(|r| r.lock_in.as_ref())
            .all(|l| l.len() < MIN_LOCK_IN_CURVES)
    {
        return None;
    }
    let gap = (f64::NAN, f64::NAN);
    let mut series = Vec::new();
    let (mut quiet, mut above, mut gaps) = (Vec::new(), Vec::new(), false);
    for (k, r) in rows.iter().enumerate() {
        let c = mode_colour(k);
        let (mut stable, mut unstable) = (Vec::new(), Vec::new());
        let (mut viv, mut beyond) = (false, false);
        for l in r.lock_in.iter().flatten() {
            if matches!(l.tail, Tail::AboveRange { .. } | Tail::Unbounded) {
                // Not known from the data (above the family's largest amplitude): a gap.
                beyond = true;
                stable.push(gap);
                unstable.push(gap);
                continue;
            }
            let top = l
                .states
                .iter()
                .filter(|s| s.stable)
                .map(|s| s.amplitude)
                .fold(0.0, f64::max);
            viv |= top > 0.0;
            stable.push((l.ur, top));
            match l.states.iter().find(|s| !s.stable) {
                Some(s) => unstable.push((l.ur, s.amplitude)),
                None => unstable.push(gap),
            }
        }
        gaps |= viv && beyond;
        if !viv {
            if beyond {
                above.push(sig(r.scruton, 3));
            } else {
                quiet.push(sig(r.scruton, 3));
            }
            continue;
        }
        series.push(
            Series::with_breaks(format!("Sc = {}", sig(r.scruton, 3)), stable, Style::Line)
                .coloured(c),
        );
        if unstable.iter().any(|p| p.0.is_finite()) {
            series.push(
                Series::with_breaks("unstable", unstable, Style::Dashed)
                    .coloured(c)
                    .unlisted(),
            );
        }
    }
    if series.is_empty() {
        return None;
    }
    let legend = if series.iter().any(|s| s.style == Style::Dashed) {
        vec![Entry {
            text: "unstable branch (threshold), dashed".into(),
            swatch: Swatch::Series(Colour::Rgb(90, 90, 90), Style::Dashed),
        }]
    } else {
        Vec::new()
    };
    let mut none = String::new();
    if !quiet.is_empty() {
        none.push_str(&format!(" No VIV at any Ur for Sc = {}.", quiet.join(", ")));
    }
    if !above.is_empty() {
        none.push_str(&format!(
            " For Sc = {} the steady amplitude lies above the family's largest amplitude wherever there is VIV: not known from the data, not drawn.",
            above.join(", ")
        ));
    }
    if gaps {
        none.push_str(" Gaps in a curve: amplitudes above the family's data.");
    }
    Some(Figure {
        id: "lock-in".into(),
        title: "Lock-in curves of the describing-function model".into(),
        caption: format!(
            "Steady amplitudes at every reduced speed of the family, for each Scruton number of the case: the stable branch solid (0 where rest is the only stable state), the unstable branch dashed — a disturbance above it grows to the upper branch, hence the hysteresis (cf. the paper's Figs. 3a and 8).{none}"
        ),
        x_label: "reduced wind speed Ur = U/(f0 D) [–]".into(),
        y_label: "steady amplitude A = y/D [–]".into(),
        series,
        y_from_zero: true,
        legend,
        ..Default::default()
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
        let c = mode_colour(k);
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
                Series::new(format!("90 % band, Ur = {ur}"), lows, Style::Band).coloured(c);
            band.upper = highs;
            series.push(band);
        }
        series.push(
            Series::new(
                format!("identified H1*, Ur = {ur}"),
                pts.iter().map(|p| (p.amplitude, p.h1)).collect(),
                Style::Line,
            )
            .coloured(c),
        );
    }
    if let Some(band) = &report.envelope_band {
        let mut b = Series::new(
            "90 % band of the Eq. 12 fit",
            band.iter().map(|p| (p.amplitude, p.low)).collect(),
            Style::Band,
        )
        .coloured(ENVELOPE);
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
            Series::new("H1*max, Eq. 12", sample(e, lo, hi, 200), Style::Line).coloured(ENVELOPE),
        );
    }
    Some(Figure {
        id: "identified-h1".into(),
        title: "H1* identified from the records".into(),
        caption: "H1*(A) at each reduced speed from the decay and grow records (combined with steady amplitudes where given), their 90 % bootstrap bands, and the band of the Eq. 12 envelope fitted to them (cf. the paper's Figs. 4 and 9).".into(),
        x_label: "amplitude A = y/D [–]".into(),
        y_label: "H1* [–]".into(),
        series,
        ..Default::default()
    })
}
