//! Steady amplitudes of a flexible deck in one vertical mode (paper Eq. 10b).
//!
//! With z(x, t) = φ(x) q(t), max |φ| = 1 and a the amplitude of q over D, harmonic balance
//! gives 2 ξ0 M = ρ D² ∫ H(a|φ|) φ² dx; with M = m_eq ∫φ² this is
//!
//! ```text
//! H̄(a) = ∫ H(a|φ|) φ² dx / ∫ φ² dx = Sc·B/(2πD),   Sc from m_eq,
//! ```
//!
//! the rigid-section condition (Eq. 11) with H replaced by its span average H̄
//! ([`SpanAverage`]). So every solver of [`super::rigid`] applies unchanged; the deck's peak
//! amplitude is A_max = a, and the mode-shape correction factor is
//! λ = A_max(flexible) / A_max(rigid, same Sc).
//!
//! - Envelope model: H = H1*max (Eq. 12).
//! - Describing-function model: H = H1*(·, K) of each curve (one K along the whole span),
//!   then the maximum over K.
//! - Van der Pol: H = h0 (1 − ε A²/4), whose span average is h0 (1 − ε (∫φ⁴/∫φ²) a²/4):
//!   λ_vdP = √(∫φ²/∫φ⁴) at every damping.

use super::rigid::{Peak, SteadySolver, Tail};
use crate::aero::{AeroDamping, Curve, Family};
use crate::error::{Error, Result};
use crate::modes::{SpanAverage, SpanDistribution};

/// The steady-state solver of a model averaged over a mode.
///
/// A mode's peak through its shape (Eq. 10b): van der Pol over a sine mode is the rigid
/// answer times λ_vdP = √(∫φ²/∫φ⁴) = √(4/3):
///
/// ```
/// use vivpeak::aero::VanDerPol;
/// use vivpeak::modes::ModeShape;
/// use vivpeak::response::{flexible::span_solver, SteadySolver};
///
/// let x: Vec<f64> = (0..=1000).map(|i| i as f64).collect(); // m
/// let phi = x.iter().map(|x| (std::f64::consts::PI * x / 1000.0).sin()).collect();
/// let shape = ModeShape::new(x, phi)?;
/// let vdp = VanDerPol::new(30.0, 1000.0)?;
/// let level = 10.0; // 2 m_eq ξ0 / (ρ D²)
/// let flexible = span_solver(vdp, &shape.distribution())?.peak(level).settled().unwrap();
/// let rigid = SteadySolver::new(vdp)?.peak(level).settled().unwrap();
/// assert!((flexible / rigid - (4.0f64 / 3.0).sqrt()).abs() < 1e-6);
/// # Ok::<(), vivpeak::Error>(())
/// ```
pub fn span_solver<M: AeroDamping>(
    model: M,
    dist: &SpanDistribution,
) -> Result<SteadySolver<SpanAverage<M>>> {
    SteadySolver::new(SpanAverage::new(model, dist))
}

/// The steady-state solver of a model averaged over a mode, with the model held at its
/// value at `lo` below `lo` (see [`SpanAverage::held_below`]).
pub fn span_solver_held<M: AeroDamping>(
    model: M,
    lo: f64,
    dist: &SpanDistribution,
) -> Result<SteadySolver<SpanAverage<M>>> {
    SteadySolver::new(SpanAverage::held_below(model, lo, dist))
}

/// Solvers of every curve of a family averaged over a mode, for the DF model; built once per
/// mode, reused for every damping ratio.
pub fn df_solvers(
    family: &Family,
    dist: &SpanDistribution,
) -> Result<Vec<SteadySolver<SpanAverage<Curve>>>> {
    SpanAverage::of_curves(family.curves(), dist)
        .into_iter()
        .map(SteadySolver::new)
        .collect()
}

/// The DF model of a flexible deck at one damping level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexibleDf {
    /// The largest peak over the curves of the family.
    pub peak: Peak,
    /// The reduced speed of the curve that gives it (`None` without VIV).
    pub ur_peak: Option<f64>,
}

/// The describing-function model of a flexible deck: the peak of each curve's span average
/// at damping level `level`, and the largest over Ur.
pub fn describing_function_flexible(
    solvers: &[SteadySolver<SpanAverage<Curve>>],
    level: f64,
) -> FlexibleDf {
    match super::rigid::largest_peak(solvers, level) {
        Some((i, peak)) => FlexibleDf {
            peak,
            ur_peak: Some(solvers[i].model().model().ur()),
        },
        None => FlexibleDf {
            peak: Peak {
                amplitude: 0.0,
                tail: Tail::Settles,
                extrapolated: false,
            },
            ur_peak: None,
        },
    }
}

/// λ = A_max(flexible) / A_max(rigid): `None` unless both are settled finite amplitudes and
/// the rigid one is positive.
pub fn correction_factor(flexible: &Peak, rigid: &Peak) -> Option<f64> {
    match (flexible.settled(), rigid.settled()) {
        (Some(f), Some(r)) if r > 0.0 && f.is_finite() => Some(f / r),
        _ => None,
    }
}

/// The damping level at which the mode's peak amplitude comes down to `a_allow`: the largest
/// H̄ on [a_allow, ∞) (for a decreasing H̄ simply H̄(a_allow), so
/// ξ_req = ρD² H̄(a_allow)/(2 m_eq)). `Ok(None)` when H̄ grows without bound; a value of H̄
/// that is not finite is [`Error::NonFinite`], never a level.
pub fn required_level<M: AeroDamping>(
    solver: &SteadySolver<SpanAverage<M>>,
    a_allow: f64,
) -> Result<Option<f64>> {
    match solver.model().max_from(a_allow) {
        Some(h) if h.is_nan() || h == f64::INFINITY => Err(Error::NonFinite {
            what: "the span average H̄ of the model",
            value: h,
            amplitude: a_allow,
        }),
        other => Ok(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::{Envelope, Term, UpperEnvelope, VanDerPol};
    use crate::modes::ModeShape;
    use crate::modes::SpanAverage;
    use crate::response::rigid::{describing_function, family_solvers};
    use crate::testing::{lock_in_family, random_family, SplitMix64};
    use proptest::prelude::*;
    use std::f64::consts::PI;

    fn sine_shape(n: usize, spans: usize) -> ModeShape {
        let len = 1000.0;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let u = i as f64 / (n - 1) as f64;
                len * (u + 0.15 * (2.0 * PI * u).sin() / (2.0 * PI))
            })
            .collect();
        let phi = x
            .iter()
            .map(|&x| (spans as f64 * PI * x / len).sin())
            .collect();
        ModeShape::new(x, phi).unwrap()
    }

    fn marra_like() -> Envelope {
        Envelope::new(
            -0.6007,
            vec![
                Term {
                    p: 25063.1,
                    c: 0.001398,
                },
                Term {
                    p: 74.747,
                    c: 0.018118,
                },
            ],
        )
        .unwrap()
    }

    #[test]
    fn sine_mode_gives_the_van_der_pol_factor_from_the_vdp_path() {
        let shape = sine_shape(2001, 1);
        let dist = shape.distribution();
        let v = VanDerPol::new(31.88, 1137.6).unwrap();
        let flex = span_solver(v, &dist).unwrap();
        let rigid = SteadySolver::new(v).unwrap();
        for level in [-5.0, 0.0, 5.0, 20.0, 31.0] {
            let lam = correction_factor(&flex.peak(level), &rigid.peak(level)).unwrap();
            assert!(
                (lam - (4.0f64 / 3.0).sqrt()).abs() < 1e-6,
                "level {level}: {lam}"
            );
            assert!((lam - shape.vdp_correction()).abs() < 1e-9);
        }
    }

    #[test]
    fn a_rigid_mode_gives_lambda_one_for_every_model() {
        let x: Vec<f64> = (0..301).map(|i| i as f64 * 3.0).collect();
        let shape = ModeShape::new(x, vec![-2.0; 301]).unwrap();
        let dist = shape.distribution();
        let env = marra_like();
        let fam = lock_in_family(9, 30);
        let v = VanDerPol::new(31.88, 1137.6).unwrap();
        let (fe, re) = (
            span_solver(&env, &dist).unwrap(),
            SteadySolver::new(&env).unwrap(),
        );
        let (fv, rv) = (
            span_solver(v, &dist).unwrap(),
            SteadySolver::new(v).unwrap(),
        );
        let fdf = df_solvers(&fam, &dist).unwrap();
        let rdf = family_solvers(&fam).unwrap();
        for level in [1.0, 3.0, 8.0, 15.0, 30.0] {
            let l = correction_factor(&fe.peak(level), &re.peak(level)).unwrap();
            // The tables are refined to ~1e-6 of H̄: λ = 1 to that.
            assert!((l - 1.0).abs() < 1e-6, "envelope {level}: {l}");
            let l = correction_factor(&fv.peak(level), &rv.peak(level)).unwrap();
            assert!((l - 1.0).abs() < 1e-12, "vdp {level}: {l}");
        }
        for level in [0.5, 2.0, 5.0, 10.0] {
            let f = describing_function_flexible(&fdf, level);
            let r = describing_function(&rdf, level);
            let l = correction_factor(&f.peak, &r.peak).unwrap();
            assert!((l - 1.0).abs() < 1e-9, "DF {level}: {l}");
            assert_eq!(f.ur_peak, r.ur_peak);
        }
    }

    #[test]
    fn amplitudes_converge_as_the_shape_grid_is_refined() {
        // An envelope with a moderate first term: Eq. 12 fitted to the Marra data has
        // c1 = 0.0014, whose steep rise near the mode's nodes needs a grid that resolves
        // δx ≈ (c1/a)/|φ'| there (a few metres on a real deck, see the docs).
        let env = Envelope::new(
            -0.6,
            vec![Term { p: 40.0, c: 0.008 }, Term { p: 30.0, c: 0.03 }],
        )
        .unwrap();
        let fam = lock_in_family(11, 40);
        let level = 6.0;
        // The sums over the shape's own points (what a coarse shape is no longer summed
        // over: `ModeShape::distribution` resamples it, checked at the end).
        let solve = |n: usize| {
            let d = crate::modes::SpanDistribution::new(&sine_shape(n, 3));
            (
                span_solver(&env, &d).unwrap().peak(level).amplitude,
                describing_function_flexible(&df_solvers(&fam, &d).unwrap(), level)
                    .peak
                    .amplitude,
            )
        };
        let reference = solve(64001);
        let errors: Vec<(f64, f64)> = [61, 121, 241, 481, 961]
            .iter()
            .map(|&n| {
                let (e, f) = solve(n);
                (
                    (e - reference.0).abs() / reference.0,
                    (f - reference.1).abs() / reference.1,
                )
            })
            .collect();
        for w in errors.windows(2) {
            assert!(w[1].0 < w[0].0 && w[1].1 < w[0].1, "{errors:?}");
        }
        let (first, last) = (errors[0], errors[errors.len() - 1]);
        assert!(
            last.0 < first.0 / 100.0 && last.1 < first.1 / 100.0,
            "{errors:?}"
        );
        assert!(last.0 < 1e-6 && last.1 < 1e-6, "{errors:?}");
        // Resampled on its spline, the coarsest shape answers within 1e-5 already.
        let d = sine_shape(61, 3).distribution();
        let e = span_solver(&env, &d).unwrap().peak(level).amplitude;
        let f = describing_function_flexible(&df_solvers(&fam, &d).unwrap(), level)
            .peak
            .amplitude;
        assert!(
            (e / reference.0 - 1.0).abs() < 1e-5 && (f / reference.1 - 1.0).abs() < 1e-5,
            "{e} {f} against {reference:?}"
        );
    }

    #[test]
    fn the_envelope_model_exceeds_df_on_a_flexible_deck() {
        // Curves that cross (different curves dominate at different amplitudes): over part
        // of the span the upper boundary is above the curve that sets the DF peak, so the
        // envelope model is strictly larger there, while on a rigid deck it equals DF.
        let shape = sine_shape(1201, 1);
        let dist = shape.distribution();
        let mut strictly = 0;
        for seed in 0..6 {
            let fam = random_family(seed, 6);
            let upper = UpperEnvelope::new(fam.clone());
            let env = SteadySolver::new(SpanAverage::of_upper_envelope(upper, &dist)).unwrap();
            let df = df_solvers(&fam, &dist).unwrap();
            for i in 0..30 {
                let level = 0.5 + 0.6 * i as f64;
                let e = env.peak(level).amplitude;
                let d = describing_function_flexible(&df, level).peak.amplitude;
                assert!(
                    e >= d * (1.0 - 1e-5),
                    "seed {seed} level {level}: {e} < {d}"
                );
                if e > d * 1.001 {
                    strictly += 1;
                }
            }
        }
        assert!(strictly > 10, "strictly larger only {strictly} times");
    }

    fn random_shape(seed: u64) -> ModeShape {
        let mut rng = SplitMix64(seed);
        let n = 200 + (rng.next_u64() % 800) as usize;
        let spans = 1 + (rng.next_u64() % 4) as usize;
        let amps: Vec<f64> = (0..spans).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let waves = 1 + (rng.next_u64() % 3) as usize;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let u = i as f64 / (n - 1) as f64;
                spans as f64 * (u + 0.1 * (2.0 * PI * u).sin() / (2.0 * PI))
            })
            .collect();
        let phi = x
            .iter()
            .map(|&x| {
                let k = (x.floor() as usize).min(spans - 1);
                amps[k] * (waves as f64 * PI * (x - k as f64)).sin()
            })
            .collect();
        ModeShape::new(x, phi).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        /// docs/model.md: with the exact upper boundary as the envelope, H̄_max ≥ H̄_K at every
        /// a, so the envelope model's flexible peak is never below the DF model's.
        #[test]
        fn envelope_never_below_df_on_random_families_and_shapes(
            seed in 0u64..100_000, n in 1usize..7, t in 0.0..1.0f64,
        ) {
            let fam = random_family(seed, n);
            let shape = random_shape(seed ^ 0x5eed);
            let dist = shape.distribution();
            let upper = UpperEnvelope::new(fam.clone());
            let pts = fam.upper_boundary_points();
            let hmin = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let hmax = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let level = hmin + t * (hmax - hmin);
            let table = SteadySolver::new(SpanAverage::of_upper_envelope(upper, &dist)).unwrap();
            let env = table.peak(level);
            let df = describing_function_flexible(&df_solvers(&fam, &dist).unwrap(), level);
            // Both sides are solved on tables of H̄ refined to ~1e-6 of H̄, so amplitudes agree
            // to that over the slope of H̄: where H̄ is nearly flat (levels close to its
            // maximum) a lower envelope root is allowed if, at the DF peak, the envelope's H̄
            // still reaches the level within the tables' accuracy (an envelope root truly
            // below the DF peak would leave it clearly below the level there).
            let a_df = df.peak.amplitude;
            let reaches = a_df > 0.0
                && table.model().h1(a_df) >= level - 1e-5 * level.abs().max(1.0);
            prop_assert!(env.amplitude >= a_df * (1.0 - 1e-5) - 1e-12 || reaches,
                "envelope {} below DF {} at level {}", env.amplitude, df.peak.amplitude, level);
        }

        /// The DF maximum that skips curves by their peak bounds is the plain loop's answer:
        /// the first curve, in the family's order, with the largest positive peak.
        #[test]
        fn the_pruned_df_maximum_is_the_plain_maximum(
            seed in 0u64..100_000, n in 1usize..9, t in -0.1..1.1f64,
        ) {
            let fam = random_family(seed, n);
            let dist = random_shape(seed ^ 0xd1f).distribution();
            let solvers = df_solvers(&fam, &dist).unwrap();
            let pts = fam.upper_boundary_points();
            let hmin = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let hmax = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            for level in [hmin + t * (hmax - hmin), hmin, hmax, 0.5 * (hmin + hmax)] {
                let mut plain: Option<(Peak, f64)> = None;
                for s in &solvers {
                    let p = s.peak(level);
                    if p.amplitude > 0.0 && plain.is_none_or(|b| p.amplitude > b.0.amplitude) {
                        plain = Some((p, s.model().model().ur()));
                    }
                }
                let got = describing_function_flexible(&solvers, level);
                prop_assert_eq!(got.peak, plain.map_or(Peak {
                    amplitude: 0.0,
                    tail: Tail::Settles,
                    extrapolated: false,
                }, |b| b.0));
                prop_assert_eq!(got.ur_peak, plain.map(|b| b.1));
            }
        }
    }
}
