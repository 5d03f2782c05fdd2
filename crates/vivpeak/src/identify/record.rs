//! The inputs of the transient method: a validated record, its physical set-up and the
//! options of its analysis.

use super::error::{IdentifyError, Result};

/// Decay-to-resonance (amplitude falls to its steady value) or grow-to-resonance (rises).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Decay-to-resonance, from a large initial amplitude.
    Decay,
    /// Grow-to-resonance, from a small one.
    Grow,
}

impl Kind {
    /// "decay" or "grow".
    pub fn name(self) -> &'static str {
        match self {
            Kind::Decay => "decay",
            Kind::Grow => "grow",
        }
    }
}

/// Most samples accepted in one record.
const MAX_SAMPLES: usize = 20_000_000;

/// A uniformly sampled record y(t), validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// First time, s.
    pub t0: f64,
    /// Sampling rate, Hz.
    pub fs: f64,
    /// Displacements, m.
    pub y: Vec<f64>,
}

impl Record {
    /// Validates a record: finite values, strictly increasing and uniform time (steps within
    /// 5 % of the mean step), at least 64 samples.
    pub fn new(t: &[f64], y: &[f64]) -> Result<Self> {
        if t.len() != y.len() {
            return Err(IdentifyError::TooShort {
                what: format!("{} times but {} displacements", t.len(), y.len()),
            });
        }
        if t.len() < 64 {
            return Err(IdentifyError::TooShort {
                what: format!("{} samples, at least 64 are needed", t.len()),
            });
        }
        if t.len() > MAX_SAMPLES {
            return Err(IdentifyError::TooShort {
                what: format!(
                    "{} samples is more than the {MAX_SAMPLES} accepted; decimate it",
                    t.len()
                ),
            });
        }
        // One pass: finite, increasing, and steps within 5 % of the mean step (a gap or a
        // jitter shows up as one step far from it).
        let n = t.len();
        let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
        for i in 0..n {
            if !t[i].is_finite() {
                return Err(IdentifyError::NotFinite {
                    sample: i,
                    what: "t",
                });
            }
            if !y[i].is_finite() {
                return Err(IdentifyError::NotFinite {
                    sample: i,
                    what: "y",
                });
            }
            if i > 0 {
                let dt = t[i] - t[i - 1];
                if dt <= 0.0 {
                    return Err(IdentifyError::TimeNotIncreasing {
                        sample: i,
                        t: t[i],
                        previous: t[i - 1],
                    });
                }
                if (dt - mean).abs() > 0.05 * mean {
                    return Err(IdentifyError::UnevenSampling {
                        sample: i,
                        dt,
                        expected: mean,
                    });
                }
            }
        }
        let fs = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
        Ok(Self {
            t0: t[0],
            fs,
            y: y.to_vec(),
        })
    }

    /// Duration, s.
    pub fn duration(&self) -> f64 {
        (self.y.len() - 1) as f64 / self.fs
    }

    /// Refuses a record whose displacement swings by more than the deck depth `depth` (m)
    /// about its mean ([`IdentifyError::LargerThanDepth`]): A = y/D would be above 1, most
    /// likely y in mm for m, and every H1* made of it wrong by that factor.
    pub fn check_depth(&self, depth: f64) -> Result<()> {
        let y = &self.y;
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let (sample, swing) = y
            .iter()
            .map(|v| (v - mean).abs())
            .enumerate()
            .fold((0, 0.0f64), |b, (i, s)| if s > b.1 { (i, s) } else { b });
        if swing <= crate::fit::MAX_DATA_AMPLITUDE * depth {
            return Ok(());
        }
        Err(IdentifyError::LargerThanDepth {
            sample,
            y: y[sample],
            swing,
            depth,
        })
    }

    /// Refuses a record clipped at its largest or smallest value
    /// ([`IdentifyError::Clipped`]): a run of samples at that value (to 1e-9 of the
    /// record's range) lasting 5 % of a period 1/`f0` or more, and at least 3 samples, and
    /// twice as long as a quantised sine stays on its top level (for a record whose values
    /// come in steps: the step is the gap from the extreme to the nearest other value). A
    /// sine is that flat only within 1.2 % of its amplitude (1 − cos 0.05π), so a run that
    /// long is a plateau, not the rounding of a peak: 8-bit samples of a sine stay within a
    /// step of its top for 4 % of a cycle. Clipped cycles make a decay record's H1* rise with
    /// A above the clip (a review measured +18 % on the peak at Sc = 10, unflagged).
    pub fn check_clipped(&self, f0: f64) -> Result<()> {
        let y = &self.y;
        let (lo, hi) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let tol = 1e-9 * (hi - lo);
        if !(tol > 0.0 && f0 > 0.0) {
            return Ok(());
        }
        let per_cycle = self.fs / f0;
        let min_run = ((0.05 * per_cycle).ceil() as usize).max(3);
        for (value, extreme) in [(hi, "largest"), (lo, "smallest")] {
            let at = |v: f64| (v - value).abs() <= tol;
            let (mut samples, mut runs, mut longest, mut start, mut last) = (0, 0, 0, 0, 0);
            // Runs that touch the record's first or last sample are not counted: a record
            // held at its initial displacement before release (or stopped at its end) sits
            // at its extreme there without being clipped.
            let n = y.len();
            let mut i = 0;
            while i < n {
                if !at(y[i]) {
                    i += 1;
                    continue;
                }
                let s0 = i;
                while i < n && at(y[i]) {
                    i += 1;
                }
                if s0 == 0 || i == n {
                    continue;
                }
                let run = i - s0;
                samples += run;
                runs += 1;
                last = i - 1;
                if run > longest {
                    longest = run;
                    start = s0;
                }
            }
            // A quantised record stays on its top level while the sine is within a step q
            // of its top, acos(1 − q/A)/π of a cycle: a run is clipping only if it is
            // twice that long too (10 µm steps on a 0.83 mm amplitude make runs of 6 % of a
            // cycle, which the 5 % rule alone refused). q is the gap from the extreme to the
            // nearest other value, looked for only when a run is long.
            let quantised = || {
                let amp = 0.5 * (hi - lo);
                let q = y
                    .iter()
                    .map(|v| (v - value).abs())
                    .filter(|&d| d > tol)
                    .fold(f64::INFINITY, f64::min);
                let top = (1.0 - (q / amp).min(2.0)).acos() / std::f64::consts::PI;
                (2.0 * top * per_cycle).ceil() as usize + 1
            };
            if longest >= min_run && longest >= quantised() {
                let half_angle = std::f64::consts::PI * (longest - 1) as f64 / per_cycle;
                return Err(IdentifyError::Clipped {
                    sample: start,
                    value,
                    extreme,
                    samples,
                    runs,
                    longest,
                    cycle_percent: 100.0 * longest as f64 / per_cycle,
                    flat_percent: 100.0 * (1.0 - half_angle.min(std::f64::consts::PI).cos()),
                    t_last: self.t0 + last as f64 / self.fs,
                    runs_word: if runs == 1 { "run" } else { "runs" },
                });
            }
        }
        Ok(())
    }
}

/// The physical set-up of a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Mass per unit span m, kg/m.
    pub mass: f64,
    /// Still-air natural circular frequency ω0, rad/s.
    pub omega: f64,
    /// Air density ρ, kg/m³.
    pub density: f64,
    /// Depth D, m (A = y/D).
    pub depth: f64,
}

impl Setup {
    /// 2m/(ρD²): H1* per unit damping ratio (Eq. 11's factor).
    pub fn h1_per_damping(&self) -> f64 {
        2.0 * self.mass / (self.density * self.depth * self.depth)
    }
}

/// Options of the analysis of one record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Relative width σf/f0 of the Gaussian band-pass (default 0.1).
    pub band: f64,
    /// Number of amplitudes at which H1* is reported (default 25).
    pub points: usize,
    /// Bootstrap replicates (0: no bands; default 200).
    pub bootstrap: usize,
    /// Seed of the bootstrap.
    pub seed: u64,
    /// The kind if known; detected otherwise.
    pub kind: Option<Kind>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            band: 0.1,
            points: 25,
            bootstrap: 200,
            seed: 1,
            kind: None,
        }
    }
}
