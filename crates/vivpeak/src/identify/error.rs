//! What can go wrong in identifying H1* from a record.

use crate::study::digits::sig;

/// A hint when the record has fewer samples than cycles (no record is sampled that slowly)
/// and would be sampled fast enough with its times in ms read as s.
fn ms_hint(fs: f64, f0: f64, needed: f64) -> &'static str {
    if fs < f0 && 1000.0 * fs > needed {
        " (at 1000 times that it would be: was t given in ms? it is in s)"
    } else {
        ""
    }
}

/// What can go wrong with a record. `sample` is a 0-based sample index (the caller maps it
/// to a file line).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// Too few samples or too few cycles.
    #[error("the record is too short: {what}")]
    TooShort {
        /// What was short, with the numbers.
        what: String,
    },
    /// A value is NaN or infinite.
    #[error("sample {sample}: {what} is not a finite number")]
    NotFinite {
        /// Index of the sample.
        sample: usize,
        /// "t" or "y".
        what: &'static str,
    },
    /// Time does not increase.
    #[error("sample {sample}: time {t} does not increase (previous {previous})")]
    TimeNotIncreasing {
        /// Index of the sample.
        sample: usize,
        /// Its time.
        t: f64,
        /// The previous time.
        previous: f64,
    },
    /// Uneven sampling.
    #[error("sample {sample}: time step {dt} s differs from the record's mean step {expected} s by more than 5 %: resample the record uniformly")]
    UnevenSampling {
        /// Index of the sample.
        sample: usize,
        /// The step that ends there.
        dt: f64,
        /// The mean step of the record.
        expected: f64,
    },
    /// Sampling too slow for the frequency.
    #[error("sampling at {} Hz is too slow for f0 = {} Hz and band {band}: it needs more than {} Hz{}", sig(*.fs, 4), sig(*.f0, 4), sig(*.needed, 4), ms_hint(*.fs, *.f0, *.needed))]
    Undersampled {
        /// Sampling rate, Hz.
        fs: f64,
        /// Natural frequency, Hz.
        f0: f64,
        /// Relative band width.
        band: f64,
        /// The smallest rate accepted, Hz.
        needed: f64,
    },
    /// A parameter is out of range.
    #[error("{name} = {value}: {requirement}")]
    Parameter {
        /// Its name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// The amplitude barely changes: a steady record, not a transient.
    #[error("the amplitude changes by only {change_percent:.1} % over the record (A = {a_start:.5} to {a_end:.5}): it is a steady amplitude, not a decay or grow record; use it as one point of the steady method (Eq. 11)")]
    Steady {
        /// Relative change, %.
        change_percent: f64,
        /// A at the start.
        a_start: f64,
        /// A at the end.
        a_end: f64,
    },
    /// The record does not do what `kind` says.
    #[error("kind = \"{given}\" but the amplitude {how} from A = {a_start:.5} to {a_end:.5}")]
    KindMismatch {
        /// The kind given.
        given: &'static str,
        /// "rises" or "falls".
        how: &'static str,
        /// A at the start.
        a_start: f64,
        /// A at the end.
        a_end: f64,
    },
    /// Two modes (or strong narrow-band noise) inside the pass band make the amplitude beat.
    #[error("the instantaneous frequency fluctuates by {spread_percent:.2} % of f0 (more than {limit_percent} %): a second mode or strong noise inside the pass band {lo:.3} to {hi:.3} Hz makes the amplitude beat; narrow the band (`bandwidth`) or filter the record")]
    Beating {
        /// RMS deviation of the instantaneous frequency, % of f0.
        spread_percent: f64,
        /// The limit, %.
        limit_percent: f64,
        /// Pass band ±2σf, Hz.
        lo: f64,
        /// Upper end, Hz.
        hi: f64,
    },
    /// The record does not oscillate near f0.
    #[error("the record's oscillation at {found:.4} Hz is not near f0 = {f0:.4} Hz; check omega/frequency")]
    WrongFrequency {
        /// Frequency found, Hz.
        found: f64,
        /// f0 given, Hz.
        f0: f64,
    },
    /// Noise hides the signal.
    #[error("the signal stands above the noise (A > {snr}·noise) for only {cycles:.1} cycles; at least {needed} are needed")]
    LowSignal {
        /// Cycles above the noise.
        cycles: f64,
        /// Cycles needed.
        needed: f64,
        /// The signal-to-noise ratio demanded.
        snr: f64,
    },
    /// The still-air record does not cover the record's amplitudes.
    #[error("the still-air damping is known for A = {lo:.5} to {hi:.5} only, which leaves fewer than 3 of the record's amplitudes ({a_lo:.5} to {a_hi:.5})")]
    StillAirRange {
        /// Still-air range.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// The record's range.
        a_lo: f64,
        /// Upper end.
        a_hi: f64,
    },
    /// The displacement swings by more than the deck depth about its mean: A = y/D above 1
    /// is no vortex-induced vibration (y in mm for m, most likely).
    #[error("y = {y} m is {swing} m from the record's mean, more than the deck depth D = {depth} m (A = y/D = {ratio:.4}): not vortex-induced vibration data; y is the displacement in m: was it given in mm?", ratio = swing / depth)]
    LargerThanDepth {
        /// Index of the sample farthest from the mean.
        sample: usize,
        /// Its displacement, m.
        y: f64,
        /// Its distance from the mean, m.
        swing: f64,
        /// The deck depth D, m.
        depth: f64,
    },
    /// The record sits at its largest (or smallest) value for a run of samples: the sensor
    /// or the recorder clipped it, and the amplitude there is not measured.
    #[error("the record is clipped: {samples} samples in {runs} {runs_word} sit at y = {value} m, its {extreme} value, up to {longest} in a row ({cycle_percent:.0} % of a cycle at f0, over which an unclipped sine falls {flat_percent:.1} % below its top), the last at t = {} s: the amplitude is not measured while it is clipped; cut the record to start after t = {} s, or record with a larger range", sig(*.t_last, 6), sig(*.t_last, 6))]
    Clipped {
        /// Index of the first sample of the longest run.
        sample: usize,
        /// The value the record is clipped at, m.
        value: f64,
        /// "largest" or "smallest".
        extreme: &'static str,
        /// Samples at that value.
        samples: usize,
        /// Runs of them.
        runs: usize,
        /// The longest run, samples.
        longest: usize,
        /// The longest run as a share of a period 1/f0, %.
        cycle_percent: f64,
        /// How far a sine falls below its top over the longest run, % of its amplitude.
        flat_percent: f64,
        /// Time of the last sample at that value, s.
        t_last: f64,
        /// "run" or "runs".
        runs_word: &'static str,
    },
    /// The still-air record grows: it is not a wind-off decay.
    #[error(
        "the still-air record grows (A = {a_start:.5} to {a_end:.5}); a wind-off record must decay"
    )]
    StillAirGrows {
        /// A at the start.
        a_start: f64,
        /// A at the end.
        a_end: f64,
    },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, IdentifyError>;
