//! The settled end of a record, and the amplitudes a record does not determine.
//!
//! Eq. 8 averaged over a cycle is a one-dimensional autonomous flow,
//! dA/dt = −ω0 ξ_tot(A) A, so the true amplitude of a record is monotone in time: a decay
//! only falls, a grow record only rises, each towards its steady amplitude. A smoothed
//! envelope that turns back (noise about a settled amplitude, or ringing of the smoother
//! where the record is flat) crosses the same amplitudes again with a rate that is the
//! noise's, and the crossings' mean then reads ξ_tot ≈ 0: H1* "reads the damping level"
//! there. Those amplitudes are not determined by the record; [`against_flow`] finds them.
//!
//! A long flat tail after settling also costs the smoother its resolution where it matters:
//! its knots are spread uniformly over the whole run (at most [`MAX_INTERVALS`] of them),
//! so a 1000 s record spaced them 12.5 s apart against a settling time constant of 4 s and
//! read H1* 3–10 % off within 30 % of the settled amplitude. [`Settling::keep`] shortens the
//! run to the approach and a margin of the settled part.

use super::record::Kind;

/// Most knot intervals of the smoother (cost: the normal equations are dense in the
/// intervals).
pub(super) const MAX_INTERVALS: usize = 80;

/// Fraction of the smoothed run at its end over which the settled amplitude is averaged.
const TAIL: f64 = 0.1;

/// Largest distance, relative to the amplitude, from a record's last amplitude to the
/// settled amplitude estimated from its tail. Near its steady amplitude ξ_tot(A) is linear in
/// A (ξ_tot = 0 there, and H1* is smooth); over 1 % of the amplitude the neglected curvature
/// of a Marra-like H1* moves the estimate by about 1.5 % of that distance, 0.06 % of H1* at
/// the steady point. Farther, the record has not settled.
const MAX_EXTRAPOLATION: f64 = 0.01;

/// The model error given to the settled amplitude, as a fraction of the distance the
/// rate moved it from the tail's mean (see [`MAX_EXTRAPOLATION`]: several times the
/// curvature's effect there).
const EXTRAPOLATION_ERROR: f64 = 0.1;

/// Intervals narrower than this, relative to their amplitude, are the smoother's rounding,
/// not a turn of the envelope.
const NEGLIGIBLE: f64 = 1e-6;

/// What the end of a smoothed record says about its steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Settling {
    /// The settled amplitude (see [`settling`]).
    pub amplitude: f64,
    /// Standard error of `amplitude`: the tail's noise, averaged over its independent
    /// values, and a tenth of a creep's correction.
    pub error: f64,
    /// Half-width of the settled band: 3× the tail's RMS wander about its mean, and at
    /// least 1e-4 of the amplitude.
    pub band: f64,
    /// Index of the first smoothed sample within the settled band.
    pub entry: usize,
}

impl Settling {
    /// The number of leading samples worth smoothing: the approach up to `entry` and half
    /// as long again (at least `min_margin` samples) of the settled part, so that the
    /// smoother's free end lies where the record is flat. `None` when that is nearly all of
    /// them anyway.
    pub fn keep(&self, len: usize, min_margin: usize) -> Option<usize> {
        let keep = self.entry + (self.entry / 2).max(min_margin);
        (keep < len - len / 10).then_some(keep)
    }
}

/// A smoothed record, as [`settling`] reads it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Smoothed<'a> {
    /// Times of the envelope samples, s.
    pub t: &'a [f64],
    /// The envelope's own amplitudes A = |z|/D at `t`.
    pub raw: &'a [f64],
    /// The smoothed amplitudes at `t`.
    pub amp: &'a [f64],
    /// The smoothed total damping ξ_tot at `t`.
    pub rate: &'a [f64],
    /// ω0, rad/s.
    pub omega: f64,
    /// Envelope samples counted as one independent observation (the band-pass's
    /// correlation length).
    pub corr: f64,
}

/// Whether a smoothed record has settled at its end, and where; also the relative change of
/// its smoothed amplitude over its tail. `rate_settled` is the caller's test that ξ_tot at
/// the end is small against its largest value.
///
/// The settled amplitude A_s is where ξ_tot = 0 (Eq. 11: H1* = 2mξ0/(ρD²) exactly there).
/// It is read from the envelope's own amplitudes over the last tenth of the record (the
/// smoother's free end swings with the noise there): their mean, and when they still creep
/// (a clean record) where that creep is heading. Near A_s, ξ_tot = β(A − A_s) with
/// β = dξ_tot/dA > 0 (a stable steady state), so from the tail's mean Ā and slope dA/dt,
/// A_s = Ā + (dA/dt)/(ω0 Ā β): a clean 30 s decay ending 0.3 % above its steady amplitude
/// gives it to 4·10⁻⁴ (its mean lags 0.3 % behind). β comes from the smoothed approach just
/// before the tail (between 2 and 20 settled bands from the tail's mean, at most 5 % of it),
/// where ξ_tot is well above the noise and still nearly linear; an error in β moves A_s
/// only by that fraction of the creep's correction. On a noisy record that ends before it
/// has quite settled the creep cannot be told from the noise, and the mean lags: 25–30 s
/// records with 1–3 % noise ending 0.3–1 % above their steady amplitude read it 0.2–1.4 %
/// high.
///
/// The record has settled when A_s is within [`MAX_EXTRAPOLATION`] of its last smoothed
/// amplitude; farther, its tail is not the steady state, and an exact steady point put
/// there would contradict the data beside it.
pub(super) fn settling(
    r: &Smoothed<'_>,
    kind: Kind,
    rate_settled: bool,
) -> (Option<Settling>, f64) {
    let (amp, rate) = (r.amp, r.rate);
    let n = amp.len();
    let k = n - ((TAIL * n as f64) as usize).max(3).min(n);
    let tail = &amp[k..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    let a_end = amp[n - 1];
    let change = (a_end - tail[0]) / mean;
    if !rate_settled {
        return (None, change);
    }
    let wander = (tail.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / tail.len() as f64).sqrt();
    let band = (3.0 * wander).max(1e-4 * mean);
    // β: least-squares slope of ξ_tot on A over the approach near the settled band.
    let (d_lo, d_hi) = (2.0 * band, (20.0 * band).min(0.05 * mean).max(4.0 * band));
    let near: Vec<(f64, f64)> = amp[..k]
        .iter()
        .zip(&rate[..k])
        .filter(|(a, _)| (*a - mean).abs() >= d_lo && (*a - mean).abs() <= d_hi)
        .map(|(&a, &x)| (a, x))
        .collect();
    let beta = line(&near).map_or(f64::NAN, |l| l.1);
    // The envelope's own tail: its line A = Ā + s (t − t̄), the residuals' RMS, and the
    // slope's standard error with `corr` samples to one observation.
    let pts: Vec<(f64, f64)> = r.t[k..]
        .iter()
        .copied()
        .zip(r.raw[k..].iter().copied())
        .collect();
    let Some((raw_mean, slope, resid, sxx)) = line(&pts).map(|(m, b)| {
        let tm = pts.iter().map(|p| p.0).sum::<f64>() / pts.len() as f64;
        let sxx: f64 = pts.iter().map(|p| (p.0 - tm).powi(2)).sum();
        let ss: f64 = pts.iter().map(|p| (p.1 - m - b * (p.0 - tm)).powi(2)).sum();
        (m, b, (ss / pts.len() as f64).sqrt(), sxx)
    }) else {
        return (None, change);
    };
    let corr = r.corr.max(1.0);
    let independent = (pts.len() as f64 / corr).max(1.0);
    // The creep towards the steady amplitude, (dA/dt)/(ω0 Ā β), is trusted only where the
    // smoothed tail is monotone (a tail that turns back is the noise's about a settled
    // amplitude), it points the record's way, and it stands out of the tail's residual noise
    // by 3 standard errors: the tail holds few independent values and its residuals about a
    // line underrate the noise, and extrapolating a noisy tail's creep read settled
    // amplitudes up to 0.9 % off. Otherwise the tail's mean is the estimate.
    let turns = against_flow(tail, kind)
        .iter()
        .any(|&(a, b)| b - a > NEGLIGIBLE * a);
    let mean_error = resid / independent.sqrt();
    let forward = match kind {
        Kind::Decay => slope < 0.0,
        Kind::Grow => slope > 0.0,
    };
    let (amplitude, error) = if beta > 0.0 {
        let per = r.omega * raw_mean * beta;
        let correction = slope / per;
        let noise = resid * (corr / sxx).sqrt() / per;
        if !turns && forward && correction.abs() > 3.0 * noise {
            (
                raw_mean + correction,
                mean_error.hypot(noise) + EXTRAPOLATION_ERROR * correction.abs(),
            )
        } else {
            (raw_mean, mean_error)
        }
    } else if (a_end / mean - 1.0).abs() < 1e-4 {
        // No approach to read β from (the record starts settled, or a clean one settled long
        // before its end): the tail is flat.
        (raw_mean, mean_error)
    } else {
        return (None, change);
    };
    if !(amplitude.is_finite() && (amplitude - a_end).abs() <= MAX_EXTRAPOLATION * a_end) {
        return (None, change);
    }
    let entry = entry(amp, amplitude, band);
    (
        Some(Settling {
            amplitude,
            error,
            band,
            entry,
        }),
        change,
    )
}

/// The least-squares line through `pts`: (value at the mean abscissa, slope); `None` with
/// fewer than 5 points or no spread.
fn line(pts: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = pts.len() as f64;
    if pts.len() < 5 {
        return None;
    }
    let xm = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let ym = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for p in pts {
        sxy += (p.0 - xm) * (p.1 - ym);
        sxx += (p.0 - xm).powi(2);
    }
    (sxx > 0.0).then(|| (ym, sxy / sxx))
}

/// The first index at which `amp` is within `band` of `amplitude` (the last index if never).
pub(super) fn entry(amp: &[f64], amplitude: f64, band: f64) -> usize {
    amp.iter()
        .position(|a| (a - amplitude).abs() <= band)
        .unwrap_or(amp.len() - 1)
}

/// The amplitudes a smoothed record does not determine.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Undetermined {
    /// At the record's end: from its last amplitudes to the highest (decay) or lowest (grow)
    /// amplitude the envelope reaches once it has turned back there. For a settled record,
    /// everything the envelope visits after it first turns back within its settled band: the
    /// wander about the steady amplitude, and the noise-driven creep below its turns.
    pub end: Option<(f64, f64)>,
    /// Turns before the end, each [running extreme, extreme of the turn], increasing.
    pub gaps: Vec<(f64, f64)>,
}

impl Undetermined {
    /// Every interval, increasing.
    pub fn all(&self) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = self.gaps.iter().copied().chain(self.end).collect();
        v.sort_by(|x, y| x.0.total_cmp(&y.0));
        v
    }
}

/// What the smoothed amplitudes `amp` of a record of `kind` do not determine (see
/// [`against_flow`] and [`Undetermined`]); `settled` is the record's settling, if any, found
/// on these same samples' record.
pub(super) fn undetermined(amp: &[f64], kind: Kind, settled: Option<&Settling>) -> Undetermined {
    let (lo, hi) = amp
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let end_level = match kind {
        Kind::Decay => lo,
        Kind::Grow => hi,
    };
    let mut turns = against_flow(amp, kind);
    let mut end = None;
    if let Some(s) = settled {
        // After the envelope first turns back within the settled band, all it does is the
        // tail's: the end interval spans every amplitude it visits from then on.
        // (within 3 bands: turns of the approach just before it are the tail's too)
        let from = entry(amp, s.amplitude, 3.0 * s.band);
        if let Some(start) = first_turn(&amp[from..], kind) {
            let rest = &amp[from + start..];
            let (rlo, rhi) = rest
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(x, y), &v| {
                    (x.min(v), y.max(v))
                });
            // The steady point closes the curve there: a tail lying wholly on the far side
            // of it cuts nothing above it.
            end = Some(match kind {
                Kind::Decay => (lo.min(s.amplitude), rhi.max(s.amplitude)),
                Kind::Grow => (rlo.min(s.amplitude), hi.max(s.amplitude)),
            });
        }
    } else if let Some(last) = match kind {
        Kind::Decay => turns.first().copied().filter(|iv| iv.0 <= end_level),
        Kind::Grow => turns.last().copied().filter(|iv| iv.1 >= end_level),
    } {
        end = Some(last);
    }
    if let Some((a, b)) = end {
        // Turns overlapping the end interval join it.
        let (mut a, mut b) = (a, b);
        turns.retain(|&(x, y)| {
            let overlaps = x <= b && y >= a;
            if overlaps {
                a = a.min(x);
                b = b.max(y);
            }
            !overlaps
        });
        end = Some((a, b));
    }
    Undetermined { end, gaps: turns }
}

/// The index of the running extreme (minimum in a decay, maximum in a grow record) from
/// which `amp` first turns back by more than [`NEGLIGIBLE`].
fn first_turn(amp: &[f64], kind: Kind) -> Option<usize> {
    let sign = match kind {
        Kind::Decay => 1.0,
        Kind::Grow => -1.0,
    };
    let (mut floor, mut at) = (f64::INFINITY, 0);
    for (i, &a) in amp.iter().enumerate() {
        let x = sign * a;
        if x <= floor {
            (floor, at) = (x, i);
        } else if x - floor > NEGLIGIBLE * floor.abs() {
            return Some(at);
        }
    }
    None
}

/// The amplitude intervals [a, b] that `amp` crosses against the direction of a record of
/// `kind` (upwards in a decay, downwards in a grow record), merged and sorted: the
/// amplitudes the record does not determine. Turns narrower than [`NEGLIGIBLE`] are left
/// out.
pub(super) fn against_flow(amp: &[f64], kind: Kind) -> Vec<(f64, f64)> {
    let sign = match kind {
        Kind::Decay => 1.0,
        Kind::Grow => -1.0,
    };
    // In the decay's orientation (sign·A falls): a sample above the running minimum was
    // reached by an upswing, which crossed every level between that minimum and it.
    let mut raw: Vec<(f64, f64)> = Vec::new();
    let mut floor = f64::INFINITY;
    let mut swing: Option<(f64, f64)> = None;
    for &a in amp {
        let x = sign * a;
        if x <= floor {
            if let Some(s) = swing.take() {
                raw.push(s);
            }
            floor = x;
        } else {
            let s = swing.get_or_insert((floor, x));
            s.1 = s.1.max(x);
        }
    }
    raw.extend(swing);
    let mut out: Vec<(f64, f64)> = raw
        .into_iter()
        .map(|(a, b)| {
            let (a, b) = (sign * a, sign * b);
            (a.min(b), a.max(b))
        })
        .filter(|&(a, b)| b - a > NEGLIGIBLE * a.abs().max(b.abs()))
        .collect();
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut merged: Vec<(f64, f64)> = Vec::with_capacity(out.len());
    for (a, b) in out {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    merged
}

/// The amplitudes at which a record's H1* is reported: `points` of them, uniform over the
/// determined range of the smoothed amplitudes [`lo`, `hi`] (the range less the
/// `undetermined` intervals that reach its ends), those inside an undetermined interval
/// within the range left out, and the settled amplitude `steady` (beyond the range's settled
/// end, where the record ends) as one of them, the end point of the grid. Returns the grid
/// and the index of the steady point in it.
pub(super) fn grid(
    lo: f64,
    hi: f64,
    undetermined: &[(f64, f64)],
    steady: Option<f64>,
    kind: Kind,
    points: usize,
) -> (Vec<f64>, Option<usize>) {
    let (mut a, mut b) = (lo, hi);
    for &(x, y) in undetermined {
        if x <= a {
            a = a.max(y);
        }
    }
    for &(x, y) in undetermined.iter().rev() {
        if y >= b {
            b = b.min(x);
        }
    }
    if b <= a {
        // Nothing determined: keep the range (the caller's checks refuse such records).
        (a, b) = (lo, hi);
    }
    let uniform = |a: f64, b: f64, m: usize| -> Vec<f64> {
        (0..m)
            .map(|k| a + (b - a) * (k as f64 / (m - 1).max(1) as f64).clamp(1e-9, 1.0 - 1e-9))
            .collect()
    };
    let inside = |v: f64| undetermined.iter().any(|&(x, y)| v > x && v < y);
    let Some(s) = steady else {
        let g: Vec<f64> = uniform(a, b, points)
            .into_iter()
            .filter(|&v| !inside(v))
            .collect();
        return (g, None);
    };
    // The steady point closes the grid at the settled end. When the cut is smaller than one
    // step of the grid, the grid simply runs from the steady point; otherwise the steady
    // point stands alone beyond the cut.
    let (near, far) = match kind {
        Kind::Decay => (a.max(s), b),
        Kind::Grow => (b.min(s), a),
    };
    let step = (far - s).abs() / (points - 1).max(1) as f64;
    let mut g = if (near - s).abs() < step {
        let mut g = uniform(s, far, points);
        g[0] = s;
        g
    } else {
        let mut g = vec![s];
        g.extend(uniform(near, far, points - 1));
        g
    };
    g.retain(|&v| v == s || !inside(v));
    if kind == Kind::Grow {
        g.reverse();
    }
    let at = g.iter().position(|&v| v == s);
    (g, at)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_monotone_decay_has_nothing_against_its_flow() {
        let amp: Vec<f64> = (0..100).map(|i| 1.0 + (-0.1 * i as f64).exp()).collect();
        assert!(against_flow(&amp, Kind::Decay).is_empty());
        // the same samples read as a grow record turn back everywhere
        let iv = against_flow(&amp, Kind::Grow);
        assert_eq!(iv.len(), 1);
        assert!((iv[0].0 - amp[99]).abs() < 1e-12 && (iv[0].1 - amp[0]).abs() < 1e-12);
    }

    #[test]
    fn upswings_of_a_decay_give_the_levels_they_cross_again() {
        // falls to 1.0, rises to 1.2, falls to 0.9, rises to 0.95, falls to 0.5
        let amp = [2.0, 1.5, 1.0, 1.1, 1.2, 1.0, 0.9, 0.95, 0.7, 0.5];
        let iv = against_flow(&amp, Kind::Decay);
        assert_eq!(iv, vec![(0.9, 0.95), (1.0, 1.2)]);
        // a grow record mirrored
        let up: Vec<f64> = amp.iter().map(|a| 3.0 - a).collect();
        let iv = against_flow(&up, Kind::Grow);
        assert_eq!(iv.len(), 2);
        assert!((iv[0].0 - 1.8).abs() < 1e-12 && (iv[0].1 - 2.0).abs() < 1e-12);
        assert!((iv[1].0 - 2.05).abs() < 1e-12 && (iv[1].1 - 2.1).abs() < 1e-12);
    }

    #[test]
    fn the_grid_skips_what_the_record_does_not_determine_and_ends_at_the_steady_point() {
        // A decay over [1, 2] whose envelope wanders in [1, 1.3] and turns once at 1.5–1.52.
        let und = [(1.0, 1.3), (1.5, 1.52)];
        let (g, at) = grid(1.0, 2.0, &und, Some(1.03), Kind::Decay, 11);
        assert_eq!(at, Some(0));
        assert_eq!(g[0], 1.03);
        assert!((g[1] - 1.3).abs() < 1e-6, "{g:?}");
        assert!(g[1..].iter().all(|&v| v >= 1.3 && !(v > 1.5 && v < 1.52)));
        assert!((g[g.len() - 1] - 2.0).abs() < 1e-6);
        // A cut below one step: the grid runs uniformly from the steady point.
        let (g, at) = grid(1.0, 2.0, &[(1.0, 1.0005)], Some(1.0002), Kind::Decay, 11);
        assert_eq!((g.len(), at), (11, Some(0)));
        assert!((g[1] - (1.0002 + 0.9998 / 10.0)).abs() < 1e-6);
        // A grow record: the steady point is the top.
        let (g, at) = grid(1.0, 2.0, &[(1.8, 2.0)], Some(1.97), Kind::Grow, 11);
        assert_eq!(at, Some(g.len() - 1));
        assert_eq!(g[g.len() - 1], 1.97);
        assert!((g[g.len() - 2] - 1.8).abs() < 1e-6, "{g:?}");
        assert!(g.windows(2).all(|w| w[0] < w[1]));
        // Unsettled: uniform over the determined range.
        let (g, at) = grid(1.0, 2.0, &[(1.0, 1.2)], None, Kind::Decay, 5);
        assert_eq!(at, None);
        assert!((g[0] - 1.2).abs() < 1e-6 && g.len() == 5);
    }
}
