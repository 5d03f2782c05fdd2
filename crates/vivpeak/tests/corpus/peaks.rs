//! Peaks.

use super::*;

/// Every model answers at every damping ratio: a finite peak (never NaN), settled for Eq. 12
/// and van der Pol (and positive: every level is below H̄(0)), settled or above the data for
/// the curves; `solve` agrees with `peak`, its steady states finite and increasing.
#[test]
fn every_model_gives_a_finite_peak_at_every_damping() {
    let mut f = Failures::default();
    for e in CORPUS.iter() {
        for (name, t, r) in e.tables() {
            for xi in DAMPING {
                let lv = level(xi);
                let p = t.peak(lv);
                let (states, p2) = t.solve(lv);
                let msg = |what: &str| {
                    format!(
                        "{} {name}: ξ0 = {xi} (level {lv:.4}): {what}: {p:?}",
                        e.name
                    )
                };
                if r.defined_everywhere() {
                    let ok = matches!(p.settled(), Some(a) if a.is_finite() && a > 0.0);
                    f.check(ok, || msg("not a settled positive peak"));
                } else {
                    let ok = match p.tail {
                        Tail::Settles => p.amplitude.is_finite() && p.amplitude >= 0.0,
                        Tail::AboveRange { hi } => hi.is_finite() && p.amplitude == hi,
                        // The solver never gives it (the studies do).
                        Tail::Unbounded | Tail::BelowRange { .. } => false,
                    };
                    f.check(ok, || msg("neither settled nor cleanly above the data"));
                }
                f.check(
                    p2.tail == p.tail && close(p2.amplitude, p.amplitude, 1e-9, 1e-12),
                    || msg(&format!("solve gives {p2:?}")),
                );
                let finite = states
                    .states
                    .iter()
                    .all(|s| s.amplitude.is_finite() && s.amplitude >= 0.0)
                    && states
                        .states
                        .windows(2)
                        .all(|w| w[1].amplitude > w[0].amplitude);
                f.check(finite, || {
                    msg(&format!("steady states {:?}", states.states))
                });
            }
        }
    }
    f.finish("a model without a clean answer");
}

/// λ = A_flex / A_rigid ≥ 1 − 1e-9 for Eq. 12 (a falling envelope: P_i ≥ 0), plain and held,
/// both peaks settled and positive.
#[test]
fn envelope_lambda_is_at_least_one() {
    let rigid = solver(&*ENV);
    let mut f = Failures::default();
    for e in CORPUS.iter() {
        for (name, t, r) in e.tables().into_iter().filter(|x| x.2.is_envelope()) {
            for xi in DAMPING {
                let lv = level(xi);
                let (pf, pr) = (t.peak(lv), rigid.peak(lv));
                match (pf.settled(), pr.settled()) {
                    (Some(af), Some(ar)) if af > 0.0 && ar > 0.0 => {
                        let lam = af / ar;
                        f.check(lam >= 1.0 - 1e-9, || {
                            format!(
                                "{} {name} ({r:?}): ξ0 = {xi}: λ = {lam} (flexible {af}, rigid {ar})",
                                e.name
                            )
                        });
                    }
                    _ => f.0.push(format!(
                        "{} {name}: ξ0 = {xi}: peaks not settled and positive: flexible {pf:?}, rigid {pr:?}",
                        e.name
                    )),
                }
            }
        }
    }
    f.finish("envelope λ below 1");
}

/// The van der Pol flexible peak over the rigid one is √(∫φ²/∫φ⁴) (closed form), 1e-6.
#[test]
fn vdp_lambda_is_the_closed_form_factor() {
    let v = vdp();
    let rigid = solver(v);
    let mut f = Failures::default();
    for e in CORPUS.iter() {
        let want = e.shape.vdp_correction();
        // ∫φ² / ∫φ⁴ = Σ W / Σ W s² over the points (s, W = w φ²) of the grid the span
        // averages sum on (the spline's, for a coarse shape).
        let grid = e.shape.resampled().unwrap_or_else(|| e.shape.clone());
        let (m0, m2) = own_grid(&grid)
            .iter()
            .fold((0.0, 0.0), |(m0, m2), &(s, w)| (m0 + w, m2 + w * s * s));
        let direct = (m0 / m2).sqrt();
        f.check(close(want, direct, 1e-12, 0.0), || {
            format!(
                "{}: vdp_correction {want} vs √(Σ w φ² / Σ w φ⁴) {direct}",
                e.name
            )
        });
        for xi in DAMPING {
            let lv = level(xi);
            let (af, ar) = (e.vdp.peak(lv).amplitude, rigid.peak(lv).amplitude);
            let closed = v.rigid_amplitude(lv).expect("a limit cycle");
            f.check(close(ar, closed, 1e-9, 0.0), || {
                format!("rigid vdP at ξ0 = {xi}: {ar} vs 2√((1 − h/h0)/ε) = {closed}")
            });
            let lam = af / ar;
            f.check(close(lam, want, 1e-6, 0.0), || {
                format!(
                    "{}: ξ0 = {xi}: λ_vdP = {lam} (flexible {af}, rigid {ar}) vs √(∫φ²/∫φ⁴) = {want}",
                    e.name
                )
            });
        }
    }
    f.finish("van der Pol λ ≠ √(∫φ²/∫φ⁴)");
}

/// At ξ0 = damping required (the level `required_level` gives for a_allow = 0.2 m / D), the
/// Eq. 12 peak is the allowable amplitude, to 0.5 %.
#[test]
fn at_the_required_damping_the_envelope_peak_is_the_allowable_amplitude() {
    let mut f = Failures::default();
    for e in CORPUS.iter() {
        for (name, t, _) in e.tables().into_iter().filter(|x| x.2.is_envelope()) {
            let Some(req) = t.required(A_ALLOW) else {
                f.0.push(format!("{} {name}: no required level", e.name));
                continue;
            };
            let xi = damping_of(req);
            let p = t.peak(level(xi));
            let ok = xi.is_finite() && xi > 0.0 && close(p.amplitude, A_ALLOW, 5e-3, 0.0);
            f.check(ok && p.settled().is_some(), || {
                format!(
                    "{} {name}: ξ_req = {xi} (level {req}): peak {p:?} vs a_allow = {A_ALLOW}",
                    e.name
                )
            });
        }
    }
    f.finish("peak at the required damping ≠ allowable amplitude");
}

/// With `fit = "one-sided"` the envelope model keeps the paper's promise on every shape of
/// the corpus: its flexible peak is never below the DF model's (the largest over the curves
/// of their span averages), at every damping. Family: the three lock-in curves, which cross;
/// Eq. 12 with two terms fitted one-sided to their upper boundary, held below its data as
/// the curves are.
#[test]
fn a_one_sided_envelope_is_never_below_the_df_model_on_any_shape() {
    use vivpeak::aero::{Family, UpperEnvelope};
    use vivpeak::fit::{boundary_points, fit_envelope_with, Fit, Terms};
    let fam = Family::new(CURVES[..3].to_vec()).expect("family");
    let upper = UpperEnvelope::new(fam.clone());
    let pts = boundary_points(&fam, false);
    let fit = fit_envelope_with(&pts, Terms::Fixed(2), Fit::OneSided, Some(&upper)).expect("fit");
    let env = fit.envelope;
    let lo = env.data_range().expect("a data range").0;
    let mut f = Failures::default();
    let mut closest = f64::INFINITY;
    for e in CORPUS.iter() {
        let table = solver(SpanAverage::held_below(&env, lo, &e.dist));
        let df: Vec<_> = fam
            .curves()
            .iter()
            .map(|c| solver(SpanAverage::of_curve(c.clone(), &e.dist)))
            .collect();
        for xi in DAMPING {
            let lv = level(xi);
            let a_env = table.peak(lv);
            let a_df = df
                .iter()
                .filter_map(|s| s.peak(lv).settled())
                .fold(0.0f64, f64::max);
            // Growth beyond the data (unbounded, or above the range) is conservative too.
            let Some(a) = a_env.settled() else {
                f.check(a_env.amplitude >= a_df, || {
                    format!("{}: ξ0 = {xi}: envelope {a_env:?} vs DF {a_df}", e.name)
                });
                continue;
            };
            if a_df > 0.0 {
                closest = closest.min(a / a_df - 1.0);
            }
            f.check(a >= a_df * (1.0 - 1e-6), || {
                format!("{}: ξ0 = {xi}: envelope {a} below DF {a_df}", e.name)
            });
        }
    }
    eprintln!("closest approach of the one-sided envelope to DF: {closest:.3e}");
    f.finish("one-sided envelope below the DF model");
}
