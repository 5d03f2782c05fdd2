//! H1*(A) of one Ur from wind-on records: H1*(A) = 2m[ξ0(A) − ξ_tot(A)]/(ρD²) (Sec. 4),
//! with the still-air damping ξ0(A), and the merge of several records of one Ur.

use super::bootstrap;
use super::error::{IdentifyError, Result};
use super::record::{Options, Record, Setup};
use super::signal::SignalProcessor;
use super::transient::{damping_curve, interp, DampingCurve};
use crate::aero::Curve;

/// The still-air damping ξ0(A): a constant, or a curve identified from a wind-off decay.
#[derive(Debug, Clone)]
pub enum StillAir {
    /// The same ξ0 at every amplitude.
    Constant(f64),
    /// ξ0(A) = ξ_tot(A) of a wind-off decay record.
    Measured(DampingCurve),
}

impl StillAir {
    /// ξ0 at `a` (replicate `b` of a measured curve when `b` is given); NaN outside a measured
    /// curve's amplitudes.
    pub fn at(&self, a: f64, b: Option<usize>) -> f64 {
        match self {
            StillAir::Constant(x) => *x,
            StillAir::Measured(c) => match b {
                Some(b) if !c.replicates.is_empty() => {
                    c.interp(&c.replicates[b % c.replicates.len()], a)
                }
                _ => c.at(a),
            },
        }
    }
}

/// H1*(A) at one Ur on a grid of amplitudes, with bootstrap replicates, and where it came
/// from.
#[derive(Debug, Clone)]
pub struct H1Curve {
    /// Amplitudes A = y/D, strictly increasing.
    pub amplitudes: Vec<f64>,
    /// H1* at each.
    pub h1: Vec<f64>,
    /// Bootstrap replicates of `h1` (NaN where a replicate has no value).
    pub replicates: Vec<Vec<f64>>,
    /// Methods that went into it: "decay", "grow", "steady".
    pub methods: Vec<&'static str>,
    /// The amplitude a transient record settled at, if any.
    pub steady_amplitudes: Vec<f64>,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

impl H1Curve {
    /// The pointwise 90 % band, when there are replicates: centred on the bias-corrected
    /// estimate 2ĥ − median(ĥ*) (the replicates' shift from the estimate shows the smoothing
    /// bias), with the replicates' 5–95 % spread times [`bootstrap::WIDEN`].
    pub fn band(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        (!self.replicates.is_empty())
            .then(|| bootstrap::corrected_band(&self.h1, &self.replicates, bootstrap::LEVEL))
    }

    /// "decay", "grow+decay", "decay+steady", …
    pub fn source(&self) -> String {
        self.methods.join("+")
    }

    /// The PCHIP curve of Ur `ur` through the points.
    pub fn curve(&self, ur: f64) -> crate::Result<Curve> {
        Curve::new(ur, self.amplitudes.clone(), self.h1.clone())
    }

    /// The PCHIP curve through replicate `b` (its finite values), if it has two or more.
    pub fn replicate_curve(&self, ur: f64, b: usize) -> Option<Curve> {
        let r = self.replicates.get(b)?;
        let (a, h): (Vec<f64>, Vec<f64>) = self
            .amplitudes
            .iter()
            .zip(r)
            .filter(|(_, v)| v.is_finite())
            .map(|(&a, &v)| (a, v))
            .unzip();
        Curve::new(ur, a, h).ok()
    }
}

/// The H1* curve of one wind-on record (transient method, Sec. 4):
/// H1*(A) = 2m[ξ0(A) − ξ_tot(A)]/(ρD²). Amplitudes outside a measured still-air curve are
/// dropped, with a warning.
///
/// A decay-to-resonance record made from a known H1*(A) (Eq. 8 integrated in time) gives
/// that H1* back:
///
/// ```
/// use vivpeak::aero::{AeroDamping, Envelope, Term};
/// use vivpeak::identify::{identify, synthetic::Eq8, Options, Record, Setup, StillAir};
/// use vivpeak::identify::signal::SignalProcessor;
///
/// let truth = Envelope::new(-4.0, vec![Term { p: 30.0, c: 0.015 }, Term { p: 10.0, c: 0.05 }])
///     .unwrap();
/// let (mass, omega, density, depth, xi0) = (7.3, 49.5, 1.22, 0.075, 0.005);
/// let eq8 = Eq8 { mass, omega, damping: xi0, density, depth };
/// let (t, y) = eq8.simulate(|a| truth.h1(a), None, 0.045, 25.0, 100.0); // from A = 0.045
/// let setup = Setup { mass, omega, density, depth };
/// let options = Options { bootstrap: 0, ..Options::default() };
/// let h = identify(
///     &mut SignalProcessor::new(),
///     &Record::new(&t, &y)?,
///     &setup,
///     &StillAir::Constant(xi0),
///     &options,
/// )?;
/// for (a, h1) in h.amplitudes.iter().zip(&h.h1) {
///     assert!((h1 - truth.h1(*a)).abs() < 0.03 * truth.h1(*a).abs() + 0.1, "A = {a}");
/// }
/// # Ok::<(), vivpeak::identify::IdentifyError>(())
/// ```
pub fn identify(
    processor: &mut SignalProcessor,
    record: &Record,
    setup: &Setup,
    still_air: &StillAir,
    options: &Options,
) -> Result<H1Curve> {
    let d = damping_curve(processor, record, setup, options)?;
    let k = setup.h1_per_damping();
    let mut warnings = d.warnings.clone();
    warnings.extend(d.unsettled.clone());
    let keep: Vec<usize> = (0..d.amplitudes.len())
        .filter(|&i| still_air.at(d.amplitudes[i], None).is_finite())
        .collect();
    if let StillAir::Measured(c) = still_air {
        if keep.len() < 3 {
            return Err(IdentifyError::StillAirRange {
                lo: c.amplitudes[0],
                hi: c.amplitudes[c.amplitudes.len() - 1],
                a_lo: d.amplitudes[0],
                a_hi: d.amplitudes[d.amplitudes.len() - 1],
            });
        }
        if keep.len() < d.amplitudes.len() {
            warnings.push(format!(
                "the still-air damping is known for A = {:.5} to {:.5} only: {} of {} amplitudes of the record are dropped",
                c.amplitudes[0],
                c.amplitudes[c.amplitudes.len() - 1],
                d.amplitudes.len() - keep.len(),
                d.amplitudes.len()
            ));
        }
    }
    let amplitudes: Vec<f64> = keep.iter().map(|&i| d.amplitudes[i]).collect();
    let h1 = keep
        .iter()
        .map(|&i| k * (still_air.at(d.amplitudes[i], None) - d.xi[i]))
        .collect();
    let replicates = d
        .replicates
        .iter()
        .enumerate()
        .map(|(b, r)| {
            keep.iter()
                .map(|&i| k * (still_air.at(d.amplitudes[i], Some(b)) - r[i]))
                .collect()
        })
        .collect();
    Ok(H1Curve {
        amplitudes,
        h1,
        replicates,
        methods: vec![d.kind.name()],
        steady_amplitudes: d.steady_amplitude.into_iter().collect(),
        warnings,
    })
}

/// Merges the H1* curves of several records of one Ur (decay and grow records, say) into
/// one: on the union of their grids, the inverse-variance weighted mean of the curves that
/// cover each amplitude (equal weights without replicates); replicates are merged alike.
pub fn merge(curves: &[H1Curve]) -> H1Curve {
    if curves.len() == 1 {
        return curves[0].clone();
    }
    let mut grid: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.amplitudes.iter().copied())
        .collect();
    grid.sort_by(f64::total_cmp);
    let span = grid[grid.len() - 1] - grid[0];
    grid.dedup_by(|x, y| (*x - *y).abs() <= 1e-9 * span.max(f64::MIN_POSITIVE));
    let nrep = curves.iter().map(|c| c.replicates.len()).min().unwrap_or(0);
    // Weight of curve c at amplitude a: 1/variance of its replicates there (interpolated).
    let weights: Vec<Vec<f64>> = curves
        .iter()
        .map(|c| {
            let var: Vec<f64> = (0..c.amplitudes.len())
                .map(|k| bootstrap::variance_at(&c.replicates, k).unwrap_or(f64::NAN))
                .collect();
            grid.iter()
                .map(|&a| {
                    let v = interp(&c.amplitudes, &var, a);
                    if nrep > 0 && v.is_finite() && v > 0.0 {
                        1.0 / v
                    } else {
                        1.0
                    }
                })
                .collect()
        })
        .collect();
    let mix = |values: &dyn Fn(&H1Curve) -> &[f64]| -> Vec<f64> {
        grid.iter()
            .enumerate()
            .map(|(k, &a)| {
                let (mut s, mut w) = (0.0, 0.0);
                for (c, wc) in curves.iter().zip(&weights) {
                    let v = interp(&c.amplitudes, values(c), a);
                    if v.is_finite() {
                        s += wc[k] * v;
                        w += wc[k];
                    }
                }
                if w > 0.0 {
                    s / w
                } else {
                    f64::NAN
                }
            })
            .collect()
    };
    let h1 = mix(&|c| &c.h1);
    let replicates = (0..nrep).map(|b| mix(&|c| &c.replicates[b])).collect();
    let mut methods: Vec<&'static str> = curves.iter().flat_map(|c| c.methods.clone()).collect();
    methods.sort();
    methods.dedup();
    H1Curve {
        amplitudes: grid,
        h1,
        replicates,
        methods,
        steady_amplitudes: curves
            .iter()
            .flat_map(|c| c.steady_amplitudes.clone())
            .collect(),
        warnings: curves.iter().flat_map(|c| c.warnings.clone()).collect(),
    }
}
