//! The throughput kernel: the sectional model with the Eq. 12 envelope (Eq. 7/8) for `L`
//! trajectories at once (a sweep over Scruton numbers, masses or initial amplitudes), laid
//! out lane by lane so that the compiler turns each stage into vector instructions.
//!
//! A single trajectory is latency-bound (each RK4 stage waits on a square root and the
//! exponentials of the stage before). Here every stage is one pass over the lanes; the
//! exponentials come from the last ones computed, as in [`super::CachedEnvelope`]
//! (exp(−(A0 + δ)/c) = exp(−A0/c)·exp(−δ/c), degree-7 series while |δ|/c ≤ 2⁻⁶), and the rare
//! lanes that moved further are recomputed with `exp` in a separate, cold pass, so the main
//! pass has no branch.

// `!(x <= limit)` is meant: NaN must count as out of range, without a branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{Linear, SimulationError, Summary, MAX_AMPLITUDE};
use crate::aero::Envelope;
use crate::section::{Air, Structure};

const SERIES_LIMIT: f64 = 1.0 / 64.0;

/// `L` sectional trajectories sharing one Eq. 12 envelope of exactly `T` terms, each with
/// its own structure (m, ω0, ξ0). [`EnvelopeLanes::simulate`] gives each lane what
/// [`super::simulate`] gives it alone with [`Sectional`](super::Sectional)`<&Envelope>`, to
/// rounding.
#[derive(Debug, Clone)]
pub struct EnvelopeLanes<const L: usize, const T: usize> {
    envelope: Envelope,
    p0: f64,
    p: [f64; T],
    inv_c: [f64; T],
    limit: f64,
    c_mech: [f64; L],
    c_aero: [f64; L],
    stiffness: [f64; L],
    inv_omega: [f64; L],
    inv_depth: f64,
}

/// The lanes' cached exponentials: amplitude A0 and P_i exp(−A0/c_i) per lane.
struct Cache<const L: usize, const T: usize> {
    a0: [f64; L],
    e: [[f64; L]; T],
}

impl<const L: usize, const T: usize> EnvelopeLanes<L, T> {
    /// The lanes of `structures` in `air`, depth `depth`, under `envelope`, which must have
    /// exactly `T` terms.
    pub fn new(
        envelope: &Envelope,
        structures: &[Structure; L],
        air: &Air,
        depth: f64,
    ) -> Result<Self, SimulationError> {
        let terms = envelope.terms();
        if terms.len() != T || T == 0 {
            return Err(SimulationError::Invalid(
                "the envelope's number of terms differs from the lanes' T",
            ));
        }
        let lin: Vec<Linear> = structures
            .iter()
            .map(|s| Linear::new(s, air, depth))
            .collect::<Result<_, _>>()?;
        let c_min = terms.iter().map(|t| t.c).fold(f64::INFINITY, f64::min);
        Ok(Self {
            envelope: envelope.clone(),
            p0: envelope.p0(),
            p: std::array::from_fn(|i| terms[i].p),
            inv_c: std::array::from_fn(|i| 1.0 / terms[i].c),
            limit: SERIES_LIMIT * c_min,
            c_mech: std::array::from_fn(|k| lin[k].c_mech),
            c_aero: std::array::from_fn(|k| lin[k].c_aero),
            stiffness: std::array::from_fn(|k| lin[k].stiffness),
            inv_omega: std::array::from_fn(|k| lin[k].inv_omega),
            inv_depth: 1.0 / depth,
        })
    }

    #[inline(always)]
    fn amplitudes(&self, y: &[f64; L], v: &[f64; L]) -> [f64; L] {
        std::array::from_fn(|k| {
            let u = v[k] * self.inv_omega[k];
            (y[k] * y[k] + u * u).sqrt() * self.inv_depth
        })
    }

    #[inline(always)]
    fn accel(&self, c: &mut Cache<L, T>, y: &[f64; L], v: &[f64; L], out: &mut [f64; L]) {
        let a = self.amplitudes(y, v);
        let mut h = [0.0; L];
        let mut far = false;
        for k in 0..L {
            let d = a[k] - c.a0[k];
            far |= !(d.abs() <= self.limit);
            let mut s = self.p0;
            for i in 0..T {
                let x = -d * self.inv_c[i];
                let x2 = x * x;
                let lo = (1.0 + x) + x2 * (0.5 + x * (1.0 / 6.0));
                let hi = (1.0 / 24.0 + x * (1.0 / 120.0)) + x2 * (1.0 / 720.0 + x * (1.0 / 5040.0));
                s += c.e[i][k] * (lo + (x2 * x2) * hi);
            }
            h[k] = s;
        }
        if far {
            self.refresh(c, &a, &mut h);
        }
        for k in 0..L {
            out[k] = -(self.c_mech[k] - self.c_aero[k] * h[k]) * v[k] - self.stiffness[k] * y[k];
        }
    }

    #[cold]
    #[inline(never)]
    fn refresh(&self, c: &mut Cache<L, T>, a: &[f64; L], h: &mut [f64; L]) {
        for k in 0..L {
            let d = a[k] - c.a0[k];
            if !(d.abs() <= self.limit) {
                c.a0[k] = a[k];
                let mut s = self.p0;
                for i in 0..T {
                    c.e[i][k] = self.p[i] * (-a[k] * self.inv_c[i]).exp();
                    s += c.e[i][k];
                }
                h[k] = s;
            }
        }
    }

    /// Integrates every lane from its start (y0, ẏ0) with fixed-step RK4 under `settings`
    /// (the envelope is defined at every amplitude, so `settings.outside` does not matter).
    /// A lane whose amplitude exceeds [`MAX_AMPLITUDE`] or stops being finite gets
    /// [`SimulationError::Diverged`].
    pub fn simulate(
        &self,
        starts: [(f64, f64); L],
        settings: &super::Settings,
    ) -> [Result<Summary, SimulationError>; L] {
        let (dt, duration) = (settings.dt, settings.duration);
        let bad = |e: SimulationError| std::array::from_fn(|_| Err(e.clone()));
        if !(duration.is_finite() && duration > 0.0) {
            return bad(SimulationError::Invalid(
                "duration must be positive and finite",
            ));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return bad(SimulationError::Invalid(
                "time step must be positive and finite",
            ));
        }
        let steps_f = (duration / dt).ceil();
        if steps_f > super::MAX_STEPS as f64 {
            return bad(SimulationError::Invalid(
                "more than 10 billion steps: lengthen the step or shorten the record",
            ));
        }
        let n = (steps_f as u64).max(10);
        let h = duration / n as f64;
        let (hh, h6) = (0.5 * h, h / 6.0);
        let n_window = (n / 10).max(2);
        let half = n - n_window / 2;
        let start = n - n_window;
        let mut y: [f64; L] = std::array::from_fn(|k| starts[k].0);
        let mut v: [f64; L] = std::array::from_fn(|k| starts[k].1);
        let mut cache = Cache {
            a0: [f64::NAN; L],
            e: [[0.0; L]; T],
        };
        let mut failed: [Option<SimulationError>; L] = std::array::from_fn(|k| {
            (!(y[k].is_finite() && v[k].is_finite()))
                .then_some(SimulationError::Invalid("initial state must be finite"))
        });
        let mut a = self.amplitudes(&y, &v);
        let mut max_a = a;
        let (mut sum1, mut sum2) = ([0.0; L], [0.0; L]);
        let (mut a1, mut a2, mut a3, mut a4) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L]);
        let mut ys = [0.0; L];
        let (mut v2, mut v3, mut v4) = ([0.0; L], [0.0; L], [0.0; L]);
        for i in 1..=n {
            self.accel(&mut cache, &y, &v, &mut a1);
            for k in 0..L {
                ys[k] = y[k] + hh * v[k];
                v2[k] = v[k] + hh * a1[k];
            }
            self.accel(&mut cache, &ys, &v2, &mut a2);
            for k in 0..L {
                ys[k] = y[k] + hh * v2[k];
                v3[k] = v[k] + hh * a2[k];
            }
            self.accel(&mut cache, &ys, &v3, &mut a3);
            for k in 0..L {
                ys[k] = y[k] + h * v3[k];
                v4[k] = v[k] + h * a3[k];
            }
            self.accel(&mut cache, &ys, &v4, &mut a4);
            for k in 0..L {
                y[k] += h6 * (v[k] + 2.0 * (v2[k] + v3[k]) + v4[k]);
                v[k] += h6 * (a1[k] + 2.0 * (a2[k] + a3[k]) + a4[k]);
            }
            a = self.amplitudes(&y, &v);
            let mut wild = false;
            for k in 0..L {
                wild |= !(a[k] <= MAX_AMPLITUDE);
                max_a[k] = max_a[k].max(a[k]);
            }
            if wild {
                for k in 0..L {
                    if !(a[k] <= MAX_AMPLITUDE) && failed[k].is_none() {
                        failed[k] = Some(SimulationError::Diverged { time: i as f64 * h });
                    }
                }
            }
            if i > start {
                let sum = if i > half { &mut sum2 } else { &mut sum1 };
                for k in 0..L {
                    sum[k] += a[k];
                }
            }
        }
        let (n1, n2) = ((half - start) as f64, (n - half) as f64);
        std::array::from_fn(|k| {
            if let Some(e) = failed[k].take() {
                return Err(e);
            }
            let mean = (sum1[k] + sum2[k]) / (n1 + n2);
            Ok(Summary {
                steady_amplitude: mean,
                drift: if mean > 0.0 {
                    (sum2[k] / n2 - sum1[k] / n1) / mean
                } else {
                    0.0
                },
                steps: n,
                dt: h,
                duration,
                final_amplitude: a[k],
                max_amplitude: max_a[k],
                y: y[k],
                v: v[k],
                outside: None,
            })
        })
    }

    /// The envelope.
    pub fn envelope(&self) -> &Envelope {
        &self.envelope
    }
}
