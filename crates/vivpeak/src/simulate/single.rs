//! The fast kernel for ONE sectional trajectory with the Eq. 12 envelope: classical RK4
//! (the same scheme as [`super::rk4_step`]), written out so that the chain of dependent
//! operations from one stage to the next is as short as possible.
//!
//! A single trajectory is latency-bound: stage k + 1 cannot start before H1* of stage k is
//! known. What is on that chain, and what was done about it (speeds measured in
//! `docs/README-sim.md`):
//! - the square root of A: gone; the stages work in s = A² and the table is in s
//!   ([`TabulatedEnvelope`]);
//! - the exponentials: gone; a cubic from the table;
//! - finding the table interval: off the chain; the interval of the stage before is kept
//!   and the new s is only compared with its ends (the stages of a step, and successive
//!   steps, nearly always fall in the same interval, and the branch is predicted);
//! - the force: the next stage's velocity is affine in H1*, v_{k+1} = α + β H1*(s_k), with
//!   α, β computed from what is already known while H1* is being evaluated, and so is s_{k+1}
//!   = (y_{k+1}/D)² + (α' + β' H1*)²: two multiply-adds after H1* instead of the whole force.
//!
//! What remains per stage is: one multiply-add to w = ẏ/(ω0 D), one to d = w² + (base − lo)
//! (the offset in the interval, without forming s), the cubic by Estrin (two deep). The
//! observer is called only on the steps asked for, and the
//! amplitude itself (√s) is taken only where it is used: in the averaging window.

// `!(s <= max)` is meant: NaN must count as diverged.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(target_arch = "x86_64")]
use super::tabulated::Fused;
use super::tabulated::{MulAdd, Plain, Segment, TabulatedEnvelope};
use super::{Excitation, Sectional, Settings, SimulationError, Summary, MAX_AMPLITUDE, MAX_STEPS};

/// Integrates the sectional `system` (Eq. 7/8 with Eq. 12 tabulated, any H4* and
/// excitation) from y = `y0`, ẏ = `v0` at t = 0 with fixed-step RK4, like [`super::simulate`]:
/// the same step, the same summary (to rounding and to the table's error), but
/// `observe(step, t, y, ẏ)` is called at step 0 and then only every `every` steps (1: every
/// step). The envelope is defined at every amplitude, so `settings.outside` does not matter.
pub fn simulate_tabulated<E: Excitation>(
    system: &Sectional<TabulatedEnvelope, E>,
    y0: f64,
    v0: f64,
    settings: &Settings,
    every: u64,
    observe: impl FnMut(u64, f64, f64, f64),
) -> Result<Summary, SimulationError> {
    let Settings { dt, duration, .. } = *settings;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(SimulationError::Invalid(
            "duration must be positive and finite",
        ));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimulationError::Invalid(
            "time step must be positive and finite",
        ));
    }
    if !(y0.is_finite() && v0.is_finite()) {
        return Err(SimulationError::Invalid("initial state must be finite"));
    }
    if every == 0 {
        return Err(SimulationError::Invalid(
            "the observer needs a call every 1 or more steps",
        ));
    }
    let steps_f = (duration / dt).ceil();
    if steps_f > MAX_STEPS as f64 {
        return Err(SimulationError::Invalid(
            "more than 10 billion steps: lengthen the step or shorten the record",
        ));
    }
    let n = (steps_f as u64).max(10);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the processor has FMA (checked just above).
        return unsafe { run_fma(system, y0, v0, n, duration, every, observe) };
    }
    run::<Plain, E>(system, y0, v0, n, duration, every, observe)
}

/// [`run`] with fused multiply-adds: each is one operation on the chain where a·b + c is
/// two (with the folded s − lo, 16 → 21.7 M steps/s of CPU time here).
///
/// # Safety
/// Only on a processor with FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn run_fma<E: Excitation>(
    system: &Sectional<TabulatedEnvelope, E>,
    y0: f64,
    v0: f64,
    n: u64,
    duration: f64,
    every: u64,
    observe: impl FnMut(u64, f64, f64, f64),
) -> Result<Summary, SimulationError> {
    run::<Fused, E>(system, y0, v0, n, duration, every, observe)
}

/// The run of `n` steps (validated), with multiply-adds done by `F`.
#[inline(always)]
fn run<F: MulAdd, E: Excitation>(
    system: &Sectional<TabulatedEnvelope, E>,
    y0: f64,
    v0: f64,
    n: u64,
    duration: f64,
    every: u64,
    mut observe: impl FnMut(u64, f64, f64, f64),
) -> Result<Summary, SimulationError> {
    let h = duration / n as f64;
    let n_window = (n / 10).max(2);
    let half = n - n_window / 2;
    let start = n - n_window;

    let k = Kernel::new(system, h);
    let (b0, w0) = (y0 * k.p, v0 * k.q);
    let mut st = State {
        y: y0,
        v: v0,
        base: b0 * b0,
        w: w0,
        seg: Segment::EMPTY,
    };
    let s_max = MAX_AMPLITUDE * MAX_AMPLITUDE;
    let s0 = st.base + st.w * st.w;
    if !(s0 <= s_max) {
        return Err(SimulationError::Diverged { time: 0.0 });
    }
    observe(0, 0.0, st.y, st.v);
    let (mut sum1, mut sum2, mut max_s, mut s) = (0.0, 0.0, s0, s0);
    let mut next_call = every;
    // Three loops (before the window, its two halves) so that the step has no branch on i
    // but the observer's countdown and the divergence test, both predicted.
    for (from, to, sum) in [
        (1, start, None),
        (start + 1, half, Some(&mut sum1)),
        (half + 1, n, Some(&mut sum2)),
    ] {
        let mut acc = 0.0;
        let window = sum.is_some();
        for i in from..=to {
            k.step::<F>(&mut st, (i - 1) as f64 * h);
            // A² of the new state, off the chain (the next step starts from base and w).
            s = st.base + st.w * st.w;
            if !(s <= s_max) {
                return Err(SimulationError::Diverged { time: i as f64 * h });
            }
            max_s = max_s.max(s);
            if window {
                acc += s.sqrt();
            }
            if i == next_call {
                next_call = next_call.saturating_add(every);
                observe(i, i as f64 * h, st.y, st.v);
            }
        }
        if let Some(sum) = sum {
            *sum = acc;
        }
    }
    let (n1, n2) = ((half - start) as f64, (n - half) as f64);
    let mean = (sum1 + sum2) / (n1 + n2);
    let drift = if mean > 0.0 {
        (sum2 / n2 - sum1 / n1) / mean
    } else {
        0.0
    };
    Ok(Summary {
        steady_amplitude: mean,
        drift,
        steps: n,
        dt: h,
        duration,
        final_amplitude: s.sqrt(),
        max_amplitude: max_s.sqrt(),
        y: st.y,
        v: st.v,
        outside: None,
    })
}

/// The state carried from step to step: y, ẏ, A² = base + w² (base = (y/D)², w = ẏ/(ω0 D))
/// and the table interval last used.
struct State {
    y: f64,
    v: f64,
    base: f64,
    w: f64,
    seg: Segment,
}

/// The constants of one run.
struct Kernel<'a, E> {
    table: &'a TabulatedEnvelope,
    excitation: &'a E,
    /// 2ξ0ω0, (ρD²/m)ω0, stiffness.
    c_mech: f64,
    c_aero: f64,
    stiffness: f64,
    /// 1/D and 1/(ω0 D): y/D and ẏ/(ω0 D), whose squares add to s.
    p: f64,
    q: f64,
    h: f64,
    hh: f64,
    h6: f64,
}

impl<'a, E: Excitation> Kernel<'a, E> {
    fn new(system: &'a Sectional<TabulatedEnvelope, E>, h: f64) -> Self {
        let l = &system.lin;
        Self {
            table: &system.model,
            excitation: &system.excitation,
            c_mech: l.c_mech,
            c_aero: l.c_aero,
            stiffness: l.stiffness,
            p: l.inv_depth,
            q: l.inv_depth * l.inv_omega,
            h,
            hh: 0.5 * h,
            h6: h / 6.0,
        }
    }

    /// The off-chain part g of the acceleration at (y, v) with force f: ÿ = ca·v·H + g.
    /// (f − … rather than … − f: Quiet's −0 then folds away.)
    #[inline(always)]
    fn rest(&self, y: f64, v: f64, f: f64) -> f64 {
        f - (self.c_mech * v + self.stiffness * y)
    }

    /// The next stage (y0 + c v, v0 + c a) with a = ca·v·H + g: its y, v, (y/D)² and ẏ/(ω0 D),
    /// the last two affine in H (H last, so that everything else is ready before it).
    #[inline(always)]
    fn stage<F: MulAdd>(
        &self,
        y0: f64,
        v0: f64,
        c: f64,
        v: f64,
        g: f64,
        hval: f64,
    ) -> (f64, f64, f64, f64) {
        let yn = F::ma(c, v, y0);
        let alpha = F::ma(c, g, v0);
        let beta = c * self.c_aero * v;
        let vn = F::ma(beta, hval, alpha);
        let ys = yn * self.p;
        let w = F::ma(beta * self.q, hval, alpha * self.q);
        (yn, vn, ys * ys, w)
    }

    /// One classical RK4 step from time t: the same stages as [`super::rk4_step`].
    #[inline(always)]
    fn step<F: MulAdd>(&self, st: &mut State, t: f64) {
        let (y, v) = (st.y, st.v);
        let (hh, h) = (self.hh, self.h);
        let f1 = self.excitation.at(t);
        let fm = self.excitation.at(t + hh);
        let f4 = self.excitation.at(t + h);
        let tab = self.table;
        // Stage 1 at (y, v), A² known from the step before.
        let h1 = tab.at_squared::<F>(&mut st.seg, st.base, st.w);
        let g1 = self.rest(y, v, f1);
        let (y2, v2, b2, w2) = self.stage::<F>(y, v, hh, v, g1, h1);
        let h2 = tab.at_squared::<F>(&mut st.seg, b2, w2);
        let g2 = self.rest(y2, v2, fm);
        let (y3, v3, b3, w3) = self.stage::<F>(y, v, hh, v2, g2, h2);
        let h3 = tab.at_squared::<F>(&mut st.seg, b3, w3);
        let g3 = self.rest(y3, v3, fm);
        let (y4, v4, b4, w4) = self.stage::<F>(y, v, h, v3, g3, h3);
        let h4 = tab.at_squared::<F>(&mut st.seg, b4, w4);
        let g4 = self.rest(y4, v4, f4);
        // a_k = ca v_k H_k + g_k; the last one enters v' through H4 only.
        let ca = self.c_aero;
        let a1 = F::ma(ca * v, h1, g1);
        let a2 = F::ma(ca * v2, h2, g2);
        let a3 = F::ma(ca * v3, h3, g3);
        let h6 = self.h6;
        let yn = F::ma(h6, v + 2.0 * (v2 + v3) + v4, y);
        let alpha = F::ma(h6, (a1 + 2.0 * (a2 + a3)) + g4, v);
        let beta = h6 * ca * v4;
        let ys = yn * self.p;
        st.y = yn;
        st.v = F::ma(beta, h4, alpha);
        st.base = ys * ys;
        st.w = F::ma(beta * self.q, h4, alpha * self.q);
    }
}
