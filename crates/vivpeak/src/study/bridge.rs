//! A flexible bridge, one vertical mode at a time: the peak through the mode shape (Eq. 10b)
//! with the envelope, DF and van der Pol models, the mode-shape correction factor λ, and
//! the numbers a designer checks (amplitude in metres, acceleration, the wind speeds of the
//! peak and of lock-in, the allowable amplitude, the damping needed to meet it).

use super::Models;
use crate::aero::AeroDamping;
use crate::modes::girder::{Girder, GirderMode};
use crate::modes::{ModeShape, SpanAverage, SpanDistribution};
use crate::response::flexible::{
    correction_factor, describing_function_flexible, df_solvers, required_level, span_solver,
};
use crate::response::rigid::family_solvers;
use crate::response::{Peak, SteadySolver, Tail};
use crate::section::{scruton, Air, Section};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

/// The allowable amplitude of a mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limit {
    /// JTG/T 3360-01-2018: 0.04/f metres, f in Hz.
    Code,
    /// A limit in metres.
    Metres(f64),
    /// A limit on the peak acceleration, m/s² (amplitude = limit/ω²).
    Acceleration(f64),
}

impl Limit {
    /// The allowable amplitude in metres of a mode of circular frequency `omega`.
    pub fn metres(&self, omega: f64) -> f64 {
        match *self {
            Limit::Code => 0.04 / (omega / (2.0 * PI)),
            Limit::Metres(m) => m,
            Limit::Acceleration(acc) => acc / (omega * omega),
        }
    }

    /// The rule's name in reports (`allowable_rule`).
    pub fn name(&self) -> &'static str {
        match self {
            Limit::Code => "JTG/T 3360-01-2018 (0.04/f m)",
            Limit::Metres(_) => "allowable (m)",
            Limit::Acceleration(_) => "allowable_acceleration (m/s²)",
        }
    }
}

/// Below the envelope's data range, in the span averages of a mode (docs/bridges.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BelowData {
    /// Hold H1*max at its value at the data's smallest amplitude (`"hold"`, the default).
    #[default]
    Hold,
    /// Use Eq. 12 as it is (`"extrapolate"`).
    Extrapolate,
}

/// One vertical mode of the bridge.
#[derive(Debug, Clone)]
pub struct BridgeMode {
    /// Its name.
    pub name: String,
    /// Circular frequency ω (rad/s).
    pub omega: f64,
    /// Equivalent mass per unit length m_eq = M / ∫φ² (kg/m).
    pub mass: f64,
    /// The shape, max |φ| = 1.
    pub shape: ModeShape,
    /// Where the shape came from (a file, or a girder mode).
    pub source: String,
}

impl BridgeMode {
    /// Mode `n` (from 1) of `girder`, with its frequency and equivalent mass, named "mode n".
    pub fn from_girder(girder: &Girder, n: usize) -> crate::Result<BridgeMode> {
        let modes = girder.modes(n)?;
        Ok(Self::from_girder_mode(n, modes[n - 1].clone()))
    }

    /// A mode already solved from a girder (`n` from 1, for its name).
    pub fn from_girder_mode(n: usize, m: GirderMode) -> BridgeMode {
        BridgeMode {
            name: format!("mode {n}"),
            omega: m.omega,
            mass: m.shape.equivalent_mass().unwrap_or(f64::NAN),
            shape: m.shape,
            source: format!("girder mode {n}"),
        }
    }
}

/// A flexible bridge: its vertical modes, the damping ratios to assess them at, and the
/// allowable amplitude.
#[derive(Debug, Clone)]
pub struct Bridge {
    /// Mechanical damping ratios ξ0.
    pub damping: Vec<f64>,
    /// The allowable amplitude.
    pub limit: Limit,
    /// The modes.
    pub modes: Vec<BridgeMode>,
    /// Below the envelope's data range: hold or extrapolate.
    pub below_data: BelowData,
}

impl Bridge {
    /// A bridge of `modes`, assessed at the damping ratios `damping` against `limit`, with
    /// H1*max held below its data. Refuses no modes, a ratio outside (0, 1), a mode whose
    /// frequency or mass is not positive and finite, and two modes of one name (or an
    /// empty one).
    pub fn new(modes: Vec<BridgeMode>, damping: Vec<f64>, limit: Limit) -> crate::Result<Bridge> {
        let bad = |m: String| Err(crate::Error::InvalidInput(m));
        if modes.is_empty() {
            return bad("a bridge needs at least one mode".into());
        }
        if damping.is_empty() {
            return bad("the list of damping ratios is empty".into());
        }
        if let Some(x) = damping
            .iter()
            .find(|x| !(x.is_finite() && **x > 0.0 && **x < 1.0))
        {
            return bad(format!("damping ratios must lie between 0 and 1, got {x}"));
        }
        check_names(&modes).map_err(crate::Error::InvalidInput)?;
        for m in &modes {
            if !(m.omega.is_finite() && m.omega > 0.0 && m.mass.is_finite() && m.mass > 0.0) {
                return bad(format!(
                    "{}: ω = {} rad/s and m = {} kg/m must be positive",
                    m.name, m.omega, m.mass
                ));
            }
        }
        Ok(Bridge {
            damping,
            limit,
            modes,
            below_data: BelowData::Hold,
        })
    }

    /// The same bridge with Eq. 12 below its data `below` (held or extrapolated).
    pub fn with_below_data(mut self, below: BelowData) -> Bridge {
        self.below_data = below;
        self
    }
}

/// What is wrong with the names of a bridge's modes, by index into its modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NameProblem {
    /// Mode `j`'s name is blank.
    Blank(usize),
    /// Mode `second` has the name of the earlier mode `first`.
    Repeated {
        /// The earlier mode.
        first: usize,
        /// The mode that repeats its name.
        second: usize,
    },
}

/// The first problem with the modes' names, in the order of the modes: each must be its own
/// and not blank, since the name keys a mode's rows (in the verdict, the tables, the Python
/// module's frames) and two modes of one name would be assessed as one.
pub fn name_problem(modes: &[BridgeMode]) -> Option<NameProblem> {
    modes.iter().enumerate().find_map(|(j, m)| {
        if m.name.trim().is_empty() {
            return Some(NameProblem::Blank(j));
        }
        modes[..j]
            .iter()
            .position(|p| p.name == m.name)
            .map(|i| NameProblem::Repeated {
                first: i,
                second: j,
            })
    })
}

/// [`name_problem`] as a message.
fn check_names(modes: &[BridgeMode]) -> Result<(), String> {
    match name_problem(modes) {
        None => Ok(()),
        Some(NameProblem::Blank(j)) => Err(format!("mode {} has an empty name", j + 1)),
        Some(NameProblem::Repeated { first, second }) => Err(format!(
            "modes {} and {} are both named \"{}\"; give each mode a name of its own",
            first + 1,
            second + 1,
            modes[second].name
        )),
    }
}

/// Every mode of a bridge at every damping ratio.
#[derive(Debug, Clone, Default)]
pub struct BridgeStudy {
    /// One row per mode and damping ratio, mode by mode in the order given.
    pub rows: Vec<ModeRow>,
    /// Warnings, each naming its mode.
    pub warnings: Vec<String>,
}

/// One mode at one damping ratio (`"modes"` rows of the JSON).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ModeRow {
    /// Name of the mode.
    pub name: String,
    /// Circular frequency ω, rad/s.
    pub omega: f64,
    /// f = ω/2π, Hz.
    pub frequency_hz: f64,
    /// Mechanical damping ratio ξ0.
    pub damping: f64,
    /// Sc = 4π m_eq ξ0/(ρBD) of the mode.
    pub scruton: f64,
    /// Envelope model, flexible deck (Eq. 10b): peak A = y/D (null without an envelope, when
    /// unbounded, and when below the data, `tail` "below_range").
    pub amax: Option<f64>,
    /// Envelope model, rigid deck at the same Sc (Eq. 10a).
    pub amax_rigid: Option<f64>,
    /// λ = amax / amax_rigid.
    pub lambda: Option<f64>,
    /// Envelope model, flexible, with H1*max held at its value at the data's smallest
    /// amplitude below it (null when the envelope has no data range).
    pub amax_hold: Option<f64>,
    /// Envelope model, flexible, with Eq. 12 used below its data as it is.
    pub amax_extrapolate: Option<f64>,
    /// Which of the two `amax` is: "hold", "extrapolate" or "none (no data range)".
    pub below_data_rule: &'static str,
    /// DF model, flexible deck (null without a family).
    pub amax_df: Option<f64>,
    /// λ of the DF model (flexible DF / rigid DF).
    pub lambda_df: Option<f64>,
    /// Van der Pol, flexible deck.
    pub amax_vdp: Option<f64>,
    /// λ of van der Pol (√(∫φ²/∫φ⁴) whenever there is VIV).
    pub lambda_vdp: Option<f64>,
    /// Peak amplitude in metres, amax · D.
    pub amax_m: Option<f64>,
    /// Peak acceleration ω² · amax · D, m/s².
    pub acceleration: Option<f64>,
    /// Wind speed of the peak, m/s (see `u_peak_source`).
    pub u_peak: Option<f64>,
    /// Allowable amplitude, m.
    pub allowable_m: f64,
    /// amax_m ≤ allowable_m; below the data (`tail` "below_range") true when their smallest
    /// amplitude × D is within the allowable amplitude, else null.
    pub passes: Option<bool>,
    /// Damping ratio that brings the envelope model's peak down to the allowable amplitude.
    pub damping_required: Option<f64>,
    /// Equivalent mass per unit length of the mode, kg/m.
    pub mass: f64,
    /// Damping level Sc·B/(2πD) = 2 m_eq ξ0/(ρD²).
    pub level: f64,
    /// Rigid DF peak at the same Sc.
    pub amax_rigid_df: Option<f64>,
    /// Rigid van der Pol peak.
    pub amax_rigid_vdp: Option<f64>,
    /// Ur of the flexible DF peak (null when `amax_df` is: a peak above or below the data).
    pub ur_peak: Option<f64>,
    /// "df" (the Ur of the DF peak), "strouhal" (1/St, when the DF model gives no Ur) or
    /// null.
    pub u_peak_source: Option<&'static str>,
    /// Lock-in wind-speed range [lo, hi], m/s: the family's Ur range, or ±20 % around the
    /// Strouhal speed.
    pub u_lock_in: Option<[f64; 2]>,
    /// The limit used: code default, metres or acceleration.
    pub allowable_rule: &'static str,
    /// The envelope answer is outside the amplitude range of the data.
    pub extrapolated: bool,
    /// "settles", "above_range", "unbounded" or "below_range" (envelope model).
    #[cfg_attr(feature = "serde", serde(serialize_with = "super::ser::tail"))]
    pub tail: Tail,
    /// Share of ∫φ² where the local amplitude amax·|φ| is below the data's smallest amplitude.
    pub below_data_share: Option<f64>,
    /// What Eq. 12 below its data adds to H̄ at amax (against holding it at its value there).
    pub below_data_excess: Option<f64>,
    /// Where the shape came from.
    pub shape_source: String,
    /// Points of the shape, and λ_vdP in closed form √(∫φ²/∫φ⁴).
    pub shape_points: usize,
    /// √(∫φ²/∫φ⁴) of the shape.
    pub lambda_vdp_closed_form: f64,
    /// The flexible DF peak's tail: "settles", "above_range" (above its curve's data) or
    /// "below_range" (every curve's H̄ below the damping level over the data: any peak lies
    /// below them); null without a family. `amax_df` is null unless "settles".
    #[cfg_attr(feature = "serde", serde(serialize_with = "super::ser::opt_tail"))]
    pub df_tail: Option<Tail>,
}

fn settled(p: &crate::response::Peak) -> Option<f64> {
    p.settled().filter(|a| a.is_finite())
}

/// The rigid-deck peaks at one damping level (envelope, DF, van der Pol).
#[derive(Debug, Clone, Copy)]
struct RigidPeaks {
    envelope: Option<Peak>,
    df: Option<Peak>,
    vdp: Option<Peak>,
}

impl Bridge {
    /// The peak of every mode at every damping ratio, with the designer's numbers, through
    /// each mode's shape (Eq. 10b) with the envelope, DF and van der Pol models of `models`,
    /// beside the rigid deck at the same Scruton number (Eq. 10a) and the mode-shape
    /// correction factor λ.
    ///
    /// The modes are independent: their span-average tables (the bulk of the work) are built
    /// on the threads of the rayon pool, the largest first, and the rows come back in the
    /// order of the modes. An error is an internal one (a table value that is not finite).
    pub fn assess(
        &self,
        models: &Models,
        air: &Air,
        section: &Section,
    ) -> crate::Result<BridgeStudy> {
        let bridge = self;
        // The fields are public: a bridge built without `Bridge::new` is checked here.
        check_names(&bridge.modes).map_err(crate::Error::InvalidInput)?;
        let env = models.envelope_model();
        let vdp = models.vdp_model();
        let n = bridge.modes.len();
        // The rigid answers depend on the damping level only, which modes of the same mass
        // and damping ratios share: each distinct level is solved once.
        let mut levels: Vec<u64> = bridge
            .modes
            .iter()
            .flat_map(|m| {
                bridge.damping.iter().map(|&xi| {
                    let sc = scruton(m.mass, xi, air, section);
                    section.damping_level(sc).to_bits()
                })
            })
            .collect();
        levels.sort_unstable();
        levels.dedup();
        let dists: Vec<OnceLock<SpanDistribution>> = (0..n).map(|_| OnceLock::new()).collect();
        let dist = |i: usize| dists[i].get_or_init(|| bridge.modes[i].shape.distribution());
        let boundary = super::sectional::BoundaryData::of(models);
        let lo = boundary.lo;
        let hold_envelope = bridge.below_data == BelowData::Hold;
        // One task per mode and model (DF tables first, the largest), and the rigid deck's
        // solvers and peaks as one more.
        let build = |t: usize| -> Built {
            if t == n {
                let rigid = (|| {
                    Ok(RigidSolvers {
                        envelope: env.map(SteadySolver::new).transpose()?,
                        boundary: &boundary,
                        df_lo: models.family.as_ref().map(|f| f.known_from()),
                        df: models.family.as_ref().map(family_solvers).transpose()?,
                        vdp: vdp.map(SteadySolver::new).transpose()?,
                    })
                })();
                return Built::Rigid(rigid.map(|rigid| {
                    levels
                        .iter()
                        .map(|&l| (l, rigid.peaks(f64::from_bits(l))))
                        .collect()
                }));
            }
            let (kind, i) = if t < n {
                (0, t)
            } else {
                ((t - 1) / n, (t - 1) % n)
            };
            match kind {
                0 => Built::Df(
                    models
                        .family
                        .as_ref()
                        .map(|f| df_solvers(f, dist(i)))
                        .transpose(),
                ),
                1 => Built::Env((|| {
                    let Some(e) = env else {
                        return Ok(Box::new((None, None)));
                    };
                    // Eq. 12 gives the table held below its data and the one as it is;
                    // the measured boundary (fit = "none") only the held one.
                    let (held, plain) = SpanAverage::of_envelope_model(e, lo, dist(i));
                    let held = SteadySolver::new(held)?;
                    let plain = plain.map(SteadySolver::new).transpose()?;
                    Ok(Box::new(match plain {
                        Some(plain) if !hold_envelope => (Some(plain), Some(held)),
                        plain => (Some(held), plain),
                    }))
                })()),
                _ => Built::Vdp(
                    vdp.map(|v| span_solver(v, dist(i)))
                        .transpose()
                        .map(Box::new),
                ),
            }
        };
        // Each mode's rows are computed as soon as its three tables and the rigid peaks are
        // built, by the task that finished last, while the other tables are still being
        // built (a barrier between the two phases left a core idle at the end of the first,
        // and a thread gone to sleep there woke only after a millisecond or more).
        let slots: Vec<Mutex<Option<Built>>> = (0..3 * n + 1).map(|_| Mutex::new(None)).collect();
        let pending: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(4)).collect();
        let rigid: OnceLock<crate::Result<HashMap<u64, RigidPeaks>>> = OnceLock::new();
        let results: Vec<OnceLock<crate::Result<ModeResult>>> =
            (0..n).map(|_| OnceLock::new()).collect();
        let take = |t: usize| {
            slots[t]
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .take()
                .expect("every table is built before its mode's rows")
        };
        let rows = |i: usize| -> crate::Result<ModeResult> {
            let rigid = match rigid.get() {
                Some(Ok(r)) => r,
                Some(Err(e)) => return Err(e.clone()),
                None => unreachable!("the rigid peaks are built before any mode's rows"),
            };
            let mut m = ModeTables {
                df: None,
                env: None,
                other_env: None,
                vdp: None,
            };
            for t in [i, n + 1 + i, 2 * n + 1 + i] {
                match take(t) {
                    Built::Df(x) => m.df = x?,
                    Built::Env(pair) => (m.env, m.other_env) = *pair?,
                    Built::Vdp(x) => m.vdp = *x?,
                    Built::Rigid(_) => unreachable!("task n is the rigid deck's"),
                }
            }
            bridge_mode(
                models,
                &boundary,
                air,
                section,
                bridge,
                &bridge.modes[i],
                &m,
                rigid,
            )
        };
        let (build, rows, slots, pending, done, rigid_slot) =
            (&build, &rows, &slots, &pending, &results, &rigid);
        // Handed out in order as threads come free, the largest (the DF tables) first: a
        // greedy schedule, which a split of the index range in halves is not.
        // Then the rigid deck, then mode by mode its Eq. 12 and van der Pol tables, so that
        // the first modes' rows can start while the last modes' tables are being built.
        let order = (0..=n).chain((0..n).flat_map(|i| [n + 1 + i, 2 * n + 1 + i]));
        rayon::scope_fifo(|s| {
            for t in order {
                s.spawn_fifo(move |s| {
                    match build(t) {
                        Built::Rigid(r) => {
                            let _ = rigid_slot.set(r);
                        }
                        built => *slots[t].lock().unwrap_or_else(|e| e.into_inner()) = Some(built),
                    }
                    let modes = if t == n {
                        0..n
                    } else {
                        let i = if t < n { t } else { (t - 1) % n };
                        i..i + 1
                    };
                    for i in modes {
                        if pending[i].fetch_sub(1, Ordering::AcqRel) == 1 {
                            s.spawn_fifo(move |_| {
                                let _ = done[i].set(rows(i));
                            });
                        }
                    }
                });
            }
        });
        let mut study = BridgeStudy::default();
        for result in results {
            let (r, w) = result
                .into_inner()
                .expect("every mode's rows are computed")?;
            study.rows.extend(r);
            study.warnings.extend(w);
        }
        Ok(study)
    }
}

/// The damping ratio `xi` (from the level at which the peak is the allowable amplitude),
/// raised by the least relative step that makes `passes(xi)` hold: at `xi` itself the peak
/// lands on the limit, and rounding (of the level, of 0.04/f) could leave it an ulp above,
/// so that the damping said to be needed failed when used. The steps double from 1e-15 and
/// stop at 1e-6, the tables' own accuracy: beyond that `xi` is returned as it is (the peak
/// then misses the limit by more than rounding, which the rows show).
fn passing_damping(xi: f64, passes: impl Fn(f64) -> bool) -> f64 {
    if xi <= 0.0 || passes(xi) {
        return xi;
    }
    let mut step = 1e-15;
    while step <= 1e-6 {
        let up = xi * (1.0 + step);
        if passes(up) {
            return up;
        }
        step *= 2.0;
    }
    xi
}

/// The rigid-deck solvers of the case's models.
struct RigidSolvers<'m> {
    envelope: Option<SteadySolver<&'m crate::aero::EnvelopeModel>>,
    /// The measured boundary's start, gaps and curve ends.
    boundary: &'m super::sectional::BoundaryData,
    /// The family's [`crate::aero::Family::known_from`].
    df_lo: Option<f64>,
    df: Option<Vec<SteadySolver<crate::aero::Curve>>>,
    vdp: Option<SteadySolver<crate::aero::VanDerPol>>,
}

impl RigidSolvers<'_> {
    fn peaks(&self, level: f64) -> RigidPeaks {
        RigidPeaks {
            envelope: self.envelope.as_ref().map(|s| {
                super::sectional::known_envelope_peak(s, s.peak(level), level, self.boundary)
            }),
            // Rigid DF: only the peak of each curve is needed here.
            df: self.df.as_ref().map(|s| {
                crate::response::rigid::largest_peak(s, level)
                    .map_or(
                        Peak {
                            amplitude: 0.0,
                            tail: Tail::Settles,
                            extrapolated: false,
                        },
                        |b| b.1,
                    )
                    .below_data(self.df_lo)
            }),
            vdp: self.vdp.as_ref().map(|s| s.peak(level)),
        }
    }
}

type EnvSolver<'m> = SteadySolver<SpanAverage<&'m crate::aero::EnvelopeModel>>;

/// The span-average tables of one mode, as solvers.
struct ModeTables<'m> {
    df: Option<Vec<SteadySolver<SpanAverage<crate::aero::Curve>>>>,
    env: Option<EnvSolver<'m>>,
    other_env: Option<EnvSolver<'m>>,
    vdp: Option<SteadySolver<SpanAverage<crate::aero::VanDerPol>>>,
}

/// One task's tables (or the rigid peaks by damping level); an error is a table whose
/// values are not finite (an internal error).
enum Built<'m> {
    Rigid(crate::error::Result<HashMap<u64, RigidPeaks>>),
    Df(crate::error::Result<Option<Vec<SteadySolver<SpanAverage<crate::aero::Curve>>>>>),
    Env(crate::error::Result<Box<(Option<EnvSolver<'m>>, Option<EnvSolver<'m>>)>>),
    Vdp(crate::error::Result<Box<Option<SteadySolver<SpanAverage<crate::aero::VanDerPol>>>>>),
}

/// The rows of one mode and its warnings.
type ModeResult = (Vec<ModeRow>, Vec<String>);

/// A coarse shape's spline may pass a little above its largest given point (a half sine
/// of 10 points: 1.5 %); beyond this the points do not fix the shape and a warning says so.
pub const SPLINE_TOP_WARN: f64 = 1.05;

/// Vertical modes of bridge decks prone to VIV lie within these frequencies, Hz (long
/// suspension spans from about 0.05 Hz, short footbridges to a few Hz); outside them a
/// frequency is most likely ω given as f or f as ω, or a unit slip.
pub const PLAUSIBLE_FREQUENCY_HZ: [f64; 2] = [0.02, 20.0];

/// Equivalent masses of bridge decks lie within these, kg/m (a light footbridge about 200,
/// a double-deck road-rail girder tens of tonnes a metre); outside them the mass is most
/// likely in t/m, or a modal mass read against another normalisation of the shape.
pub const PLAUSIBLE_MASS_KG_PER_M: [f64; 2] = [50.0, 5.0e5];

/// f = ω/2π (Hz) with the fewest significant digits whose 2π·f is `omega` exactly: a mode
/// given as `frequency = 0.379` is ω = 2π·0.379, and ω/2π gives back 0.37900000000000006,
/// which the designer's table then printed; any other ω gives ω/2π as it is.
pub fn frequency_of(omega: f64) -> f64 {
    let f = omega / (2.0 * PI);
    (1..=17)
        .filter_map(|digits| format!("{f:.*e}", digits - 1).parse::<f64>().ok())
        .find(|&short| 2.0 * PI * short == omega)
        .unwrap_or(f)
}

/// Warnings for a mode whose numbers are outside what a bridge deck has (the answers are
/// computed all the same: the check is a plausibility, not a rule).
fn plausibility(mode: &BridgeMode) -> Vec<String> {
    let mut out = Vec::new();
    let f = frequency_of(mode.omega);
    let [f_lo, f_hi] = PLAUSIBLE_FREQUENCY_HZ;
    if !(f_lo..=f_hi).contains(&f) {
        out.push(format!(
            "{}: f = {} Hz is outside the {f_lo} to {f_hi} Hz of bridge decks' vertical modes: check omega (rad/s) against frequency (Hz); the allowable amplitude, the acceleration and the lock-in wind speed all scale with it",
            mode.name,
            crate::study::digits::sig(f, 6)
        ));
    }
    let [m_lo, m_hi] = PLAUSIBLE_MASS_KG_PER_M;
    if !(m_lo..=m_hi).contains(&mode.mass) {
        out.push(format!(
            "{}: the equivalent mass m_eq = {} kg/m is outside the {m_lo} to {m_hi:e} kg/m of bridge decks: check its unit (kg/m, not t/m), or a modal mass's shape (it is ∫mφ²dx of the shape as given); the Scruton number, and with it every peak, scales with it",
            mode.name,
            crate::study::digits::sig(mode.mass, 4)
        ));
    }
    let phi = mode.shape.phi();
    // (The largest given |φ|: a coarse shape's spline may rise a little above it.)
    let top = phi.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    let end = |i: usize| phi[i].abs() >= top * (1.0 - 1e-12);
    // (Not for a uniform shape, φ ≡ 1: the rigid deck's own mode.)
    let uniform = phi.iter().all(|p| p.abs() >= 0.99 * top);
    if !uniform && (end(0) || end(phi.len() - 1)) {
        let x = mode.shape.x();
        let at = if end(0) { x[0] } else { x[x.len() - 1] };
        out.push(format!(
            "{}: the shape's largest |φ| is at its end (x = {}): right for a cantilever (an erection stage), otherwise the shape covers only part of the deck and its span averages are over that part",
            mode.name,
            crate::study::digits::sig(at, 6)
        ));
    }
    out
}

/// One mode at every damping ratio: its span-average tables (built once), then the peaks.
#[allow(clippy::too_many_arguments)]
fn bridge_mode(
    models: &Models,
    boundary: &super::sectional::BoundaryData,
    air: &Air,
    section: &Section,
    bridge: &Bridge,
    mode: &BridgeMode,
    tables: &ModeTables,
    rigid: &HashMap<u64, RigidPeaks>,
) -> crate::Result<ModeResult> {
    let d = section.depth;
    let env = models.envelope_model();
    let mut rows = Vec::with_capacity(bridge.damping.len());
    let mut warnings = plausibility(mode);
    let (lo, gaps) = (boundary.lo, &boundary.gaps[..]);
    // The measured boundary of a family alone (with measured peaks among its points the
    // curves' ends do not decide: `Models::curve_ends`).
    let family_boundary = env.is_some_and(|e| e.eq12().is_none()) && !boundary.ends.is_empty();
    let (flex_env, other_env) = (&tables.env, &tables.other_env);
    // The measured boundary (fit = "none") is not defined below its data: always held.
    let hold = bridge.below_data == BelowData::Hold || env.is_some_and(|e| e.eq12().is_none());
    let (flex_df, flex_vdp) = (&tables.df, &tables.vdp);
    let df_lo = models.family.as_ref().map(|f| f.known_from());
    let f = frequency_of(mode.omega);
    let lambda_vdp_closed_form = mode.shape.vdp_correction();
    let allowable = bridge.limit.metres(mode.omega);
    let lock_in = match (&models.family, section.strouhal) {
        (Some(fam), _) => {
            let (lo, hi) = fam.ur_range();
            Some([lo * f * d, hi * f * d])
        }
        (None, Some(st)) => Some([0.8 * f * d / st, 1.2 * f * d / st]),
        _ => None,
    };
    // The envelope's peak at a damping level as the rows give it: a held table (hold rule,
    // or the measured boundary) knows nothing below the data: its "no VIV" says only that
    // the deck's peak is below their smallest amplitude. Nor does the measured boundary
    // know the peak where the curve on top ends.
    let held = |s: &EnvSolver, is_held: bool, level: f64| {
        let p = s.peak(level).beyond_gap(gaps, |x| s.model().h1(x) > level);
        if is_held {
            p.below_data(lo)
        } else {
            p
        }
    };
    // Whether a peak meets the limit: below the data it is not known, but y < lo·D, which
    // passes when within the limit.
    let passes = |p: &Peak| match p.tail {
        Tail::BelowRange { lo } => (lo * d <= allowable).then_some(true),
        // Above the data the peak is only known to exceed its amplitude: that fails when
        // it is already beyond the limit.
        Tail::AboveRange { .. } => (p.amplitude * d > allowable).then_some(false),
        _ => settled(p).map(|a| a * d <= allowable),
    };
    // A model not known above its data (the measured boundary) says nothing of a peak
    // there: the damping needed is then the one that keeps the peak within them (not 0,
    // which a level of -∞ beyond the table would give). A held one knows nothing below
    // them: an allowable amplitude below the data's smallest is met by no damping it knows.
    let below_reach = hold && lo.is_some_and(|lo| allowable < lo * d);
    if below_reach && flex_env.is_some() {
        warnings.push(format!(
            "{}: the allowable amplitude {allowable:.4} m (A = {:.5}) is below the envelope's data (A ≥ {:.5}): with H1*max held below them no damping is known to meet it (no required damping; {}give data at smaller amplitudes)",
            mode.name,
            allowable / d,
            lo.unwrap_or(0.0),
            if env.is_some_and(|e| e.eq12().is_some()) {
                "below_data = \"extrapolate\" uses Eq. 12 there, or "
            } else {
                ""
            }
        ));
    }
    let req_level = match flex_env.as_ref().filter(|_| !below_reach) {
        Some(s) => {
            let a_allow = (allowable / d).min(s.model().domain().1);
            let mut req = required_level(s, a_allow)?;
            // Inside a gap of the measured boundary (x0, x1] a peak is known only to exceed
            // x0. The levels whose peak falls in a gap below the allowable amplitude lie
            // below the largest H̄ from x0 on: the damping needed (from which every larger
            // one passes) keeps the peak at or below x0 when the required level is below it.
            for &(x0, _) in gaps.iter().rev().filter(|g| g.0 < a_allow) {
                if let (Some(r), Some(at_gap)) = (req, required_level(s, x0)?) {
                    if at_gap > r {
                        req = Some(at_gap);
                    }
                }
            }
            req
        }
        None => None,
    };
    // A level at or below 0 needs no damping at all: the section's own aerodynamic damping
    // already keeps the peak below the limit (the level is finite here, so max is safe).
    let damping_required = match (req_level, flex_env.as_ref()) {
        (Some(h), Some(s)) => Some(passing_damping(
            (h * air.density * d * d / (2.0 * mode.mass)).max(0.0),
            |xi| {
                let level = section.damping_level(scruton(mode.mass, xi, air, section));
                passes(&held(s, hold, level)) == Some(true)
            },
        )),
        _ => None,
    };
    let mut held_share: f64 = 0.0;
    let mut excess_worst: Option<(f64, f64, f64)> = None;
    // The damping ratio, boundary and DF peaks where the boundary is most below the DF.
    let mut below_df: Option<(f64, f64, f64)> = None;
    for &xi in &bridge.damping {
        let sc = scruton(mode.mass, xi, air, section);
        let level = section.damping_level(sc);
        let pe = flex_env.as_ref().map(|s| held(s, hold, level));
        let rigid = rigid[&level.to_bits()];
        let pr = rigid.envelope;
        // "No VIV" at every Ur within the curves' data (held below them near the nodes)
        // says only that any peak lies below them.
        let df = flex_df.as_ref().map(|s| {
            let mut x = describing_function_flexible(s, level);
            x.peak = x.peak.below_data(df_lo);
            x
        });
        // The measured boundary and the DF model are made of the same curves: where the
        // DF's maximum is not known (a curve's H̄ still above the level where its data
        // end), neither is the boundary's (as on the rigid deck, `Peak::beyond_ends`).
        let pe = match (pe, &df) {
            (Some(p), Some(x))
                if family_boundary
                    && p.tail == Tail::Settles
                    && matches!(x.peak.tail, Tail::AboveRange { .. }) =>
            {
                Some(Peak {
                    amplitude: p.amplitude.max(x.peak.amplitude),
                    tail: x.peak.tail,
                    extrapolated: true,
                })
            }
            (p, _) => p,
        };
        // Below a curve's first amplitude the DF model holds that curve at its first value;
        // the boundary is held only below the family's smallest amplitude: where the deck's
        // local amplitudes fall between the two the boundary's peak can come out below the
        // DF model's, against Sec. 5.3 (the envelope model is conservative). Said, not hidden.
        // (A boundary peak below its data, "< data", is at most their smallest amplitude.)
        let env_at_most = pe.as_ref().and_then(|p| match p.tail {
            Tail::BelowRange { lo } => Some(lo),
            _ => settled(p),
        });
        if let (true, Some(a), Some(b)) = (
            family_boundary,
            env_at_most,
            df.as_ref().and_then(|x| x.peak.settled()),
        ) {
            if a < b * (1.0 - 1e-9) && below_df.is_none_or(|w: (f64, f64, f64)| b / a > w.2 / w.1) {
                below_df = Some((xi, a, b));
            }
        }
        let dfr = rigid.df;
        let pv = flex_vdp.as_ref().map(|s| s.peak(level));
        let rv = rigid.vdp;
        let amax = pe.as_ref().and_then(settled);
        let amax_other = other_env
            .as_ref()
            .and_then(|s| settled(&held(s, !hold, level)));
        let (amax_hold, amax_extrapolate) = match (lo, hold) {
            (None, _) => (None, amax),
            (Some(_), true) => (amax, amax_other),
            (Some(_), false) => (amax_other, amax),
        };
        // The Ur of a DF peak above the data is not known (nor is the peak).
        let ur_df = df.and_then(|x| x.peak.settled().and(x.ur_peak));
        let (u_peak, source) = match (ur_df, section.strouhal) {
            (Some(ur), _) => (Some(ur * f * d), Some("df")),
            (None, Some(st)) => (Some(f * d / st), Some("strouhal")),
            _ => (None, None),
        };
        if let (Some(s), Some(x)) = (&flex_df, df) {
            if let Some(a) = settled(&x.peak) {
                let best = s
                    .iter()
                    .find(|c| Some(c.model().model().ur()) == x.ur_peak)
                    .map_or(0.0, |c| c.model().below_data_share(a));
                held_share = held_share.max(best);
            }
        }
        let (share, excess) = match (&flex_env, amax) {
            (Some(s), Some(a)) => {
                let ex = s.model().below_data_excess(a);
                let hb = s.model().h1(a);
                if ex.abs() > 0.0 && excess_worst.is_none_or(|w| ex.abs() / hb.abs() > w.0) {
                    excess_worst = Some((ex.abs() / hb.abs().max(1e-300), xi, ex));
                }
                (Some(s.model().below_data_share(a)), Some(ex))
            }
            _ => (None, None),
        };
        rows.push(ModeRow {
            name: mode.name.clone(),
            omega: mode.omega,
            frequency_hz: f,
            damping: xi,
            scruton: sc,
            amax,
            amax_rigid: pr.as_ref().and_then(settled),
            amax_hold,
            amax_extrapolate,
            below_data_rule: match (lo, hold) {
                (None, _) => "none (no data range)",
                (Some(_), true) => "hold",
                (Some(_), false) => "extrapolate",
            },
            lambda: match (&pe, &pr) {
                (Some(a), Some(b)) => correction_factor(a, b),
                _ => None,
            },
            amax_df: df.as_ref().and_then(|x| settled(&x.peak)),
            lambda_df: match (&df, &dfr) {
                (Some(a), Some(b)) => correction_factor(&a.peak, b),
                _ => None,
            },
            amax_vdp: pv.as_ref().and_then(settled),
            lambda_vdp: match (&pv, &rv) {
                (Some(a), Some(b)) => correction_factor(a, b),
                _ => None,
            },
            amax_m: amax.map(|a| a * d),
            acceleration: amax.map(|a| mode.omega * mode.omega * a * d),
            u_peak,
            allowable_m: allowable,
            // Below the data the peak is not known, but y < lo·D: that passes when within
            // the limit.
            passes: pe.as_ref().and_then(passes),
            damping_required,
            mass: mode.mass,
            level,
            amax_rigid_df: dfr.as_ref().and_then(settled),
            amax_rigid_vdp: rv.as_ref().and_then(settled),
            ur_peak: ur_df,
            u_peak_source: source,
            u_lock_in: lock_in,
            allowable_rule: bridge.limit.name(),
            extrapolated: pe.is_some_and(|p| p.extrapolated),
            tail: pe.map_or(Tail::Settles, |p| p.tail),
            below_data_share: share,
            below_data_excess: excess,
            shape_source: mode.source.clone(),
            shape_points: mode.shape.x().len(),
            lambda_vdp_closed_form,
            df_tail: df.map(|x| x.peak.tail),
        });
    }
    // A coarse shape's span averages are summed on its spline (`ModeShape::resampled`):
    // the answer then rests on that interpolation between the given points.
    let step = mode.shape.largest_step();
    if let Some(points) = mode
        .shape
        .resampled_len()
        .filter(|_| step > crate::modes::resample::WARN_STEP)
    {
        warnings.push(format!(
            "{}: the mode shape's points are far apart (φ changes by up to {step:.3} between neighbours, max |φ| = 1): H̄ is summed on the natural cubic spline through them, at {} points; give the FE program's shape at more points (|Δφ| ≤ {}) to rest on its own values",
            mode.name,
            points,
            crate::modes::resample::WARN_STEP
        ));
    }
    if let Some((xi, a, b)) = below_df {
        warnings.push(format!(
            "{}: the measured boundary's peak (fit = \"none\") is below the DF model's (A ≤ {} against {} at ξ0 = {}): the DF model holds each curve at its own first amplitude below it, the boundary only below the family's smallest; where the deck's local amplitudes fall between, the DF model's answer is the conservative one, and the required damping and the verdict, the boundary's, may not meet the limit by it (give the curves from a common smallest amplitude)",
            mode.name,
            crate::study::digits::sig(a, 4),
            crate::study::digits::sig(b, 4),
            crate::study::digits::percent(xi)
        ));
    }
    // A spline far above the given points: they do not fix the shape between them.
    if mode.shape.spline_top() > SPLINE_TOP_WARN {
        warnings.push(format!(
            "{}: the natural cubic spline through the shape's points rises {:.1} % above its largest given point: the points are too far apart to fix the shape between them, and its largest deflection (where A is taken) rests on that spline; give the FE program's shape at more points",
            mode.name,
            100.0 * (mode.shape.spline_top() - 1.0)
        ));
    }
    if held_share > 0.0 {
        warnings.push(format!(
            "{}: at the DF peaks up to {:.2} % of ∫φ² lies below the family's smallest amplitude; there H1* is held at its value at that amplitude",
            mode.name,
            100.0 * held_share
        ));
    }
    if let Some((rel, xi, ex)) = excess_worst {
        if rel > 1e-3 {
            warnings.push(format!(
                "{}: near the mode's nodes the local amplitude is below the envelope's data; Eq. 12 extrapolated there adds ΔH̄ = {ex:.4} ({:.1} % of H̄) at ξ0 = {xi}",
                mode.name,
                100.0 * rel
            ));
        }
    }
    Ok((rows, warnings))
}
