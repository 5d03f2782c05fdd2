//! Integrators for ÿ = f(t, y, ẏ): the classical fixed-step Runge–Kutta scheme of order 4
//! (the fast path), and an adaptive Dormand–Prince 5(4) pair with error control that checks
//! it.
//!
//! Both are written here rather than taken from a crate: the fixed-step scheme must stay
//! allocation-free and monomorphised over the model (each step calls the model four times,
//! tens of millions of times a second), and the two solver crates we looked at cap the number
//! of steps by default (ode_solvers 100 000, diffsol 5 000) and carry state vectors on the
//! heap, for a two-dimensional system.

use super::Oscillator;

/// One classical RK4 step of size `h` from (`t`, `y`, `v`): the new (y, ẏ).
#[inline(always)]
pub fn rk4_step<S: Oscillator + ?Sized>(s: &S, t: f64, y: f64, v: f64, h: f64) -> (f64, f64) {
    let hh = 0.5 * h;
    let a1 = s.accel(t, y, v);
    let (y2, v2) = (y + hh * v, v + hh * a1);
    let a2 = s.accel(t + hh, y2, v2);
    let (y3, v3) = (y + hh * v2, v + hh * a2);
    let a3 = s.accel(t + hh, y3, v3);
    let (y4, v4) = (y + h * v3, v + h * a3);
    let a4 = s.accel(t + h, y4, v4);
    let h6 = h / 6.0;
    (
        y + h6 * (v + 2.0 * (v2 + v3) + v4),
        v + h6 * (a1 + 2.0 * (a2 + a3) + a4),
    )
}

/// Error tolerances of the adaptive integrator, on the state (y, ẏ/ω0), both in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance.
    pub relative: f64,
    /// Absolute tolerance, m.
    pub absolute: f64,
}

/// What an adaptive run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveSummary {
    /// Final displacement y, m.
    pub y: f64,
    /// Final velocity ẏ, m/s.
    pub v: f64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Time average of A = √(y² + (ẏ/ω0)²)/D over the last 10 % of the run (trapezoidal
    /// rule on the accepted steps).
    pub steady_amplitude: f64,
}

// Dormand & Prince (1980), the RK5(4)7M pair (the coefficients of MATLAB's ode45).
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights (= the last row of A: first same as last).
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// Fifth minus fourth-order weights: the error estimate.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Integrates from (0, `y0`, `v0`) to `t_end` with Dormand–Prince 5(4) under `tol`, calling
/// `observe(t, y, ẏ)` at t = 0 and after every accepted step. Gives up with
/// [`super::SimulationError::Diverged`] when the state stops being finite, and with
/// [`super::SimulationError::Invalid`] after `max_steps` attempted steps.
pub fn dormand_prince<S: Oscillator + ?Sized>(
    s: &S,
    y0: f64,
    v0: f64,
    t_end: f64,
    tol: Tolerance,
    max_steps: u64,
    mut observe: impl FnMut(f64, f64, f64),
) -> Result<AdaptiveSummary, super::SimulationError> {
    use super::SimulationError;
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(SimulationError::Invalid(
            "duration must be positive and finite",
        ));
    }
    if !(tol.relative > 0.0 && tol.absolute > 0.0) {
        return Err(SimulationError::Invalid("tolerances must be positive"));
    }
    let w = s.omega();
    let inv_w = 1.0 / w;
    let t_window = 0.9 * t_end;
    let (mut t, mut y, mut v) = (0.0, y0, v0);
    observe(t, y, v);
    let mut h = 0.01 * std::f64::consts::TAU * inv_w;
    let mut k = [[0.0f64; 2]; 7];
    k[0] = [v, s.accel(t, y, v)];
    let (mut accepted, mut rejected) = (0u64, 0u64);
    let (mut area, mut a_prev) = (0.0, s.amplitude(y, v));
    while t < t_end {
        if accepted + rejected >= max_steps {
            return Err(SimulationError::Invalid(
                "the adaptive integrator needed more steps than allowed",
            ));
        }
        // Land exactly on the start of the averaging window and on the end.
        let stop = if t < t_window { t_window } else { t_end };
        let last = t + h >= stop;
        let h_try = if last { stop - t } else { h };
        for i in 1..7 {
            let (mut dy, mut dv) = (0.0, 0.0);
            for j in 0..i {
                dy += A[i][j] * k[j][0];
                dv += A[i][j] * k[j][1];
            }
            let (yi, vi) = (y + h_try * dy, v + h_try * dv);
            k[i] = [vi, s.accel(t + C[i] * h_try, yi, vi)];
        }
        let (mut y5, mut v5, mut ey, mut ev) = (y, v, 0.0, 0.0);
        for i in 0..7 {
            y5 += h_try * B5[i] * k[i][0];
            v5 += h_try * B5[i] * k[i][1];
            ey += h_try * E[i] * k[i][0];
            ev += h_try * E[i] * k[i][1];
        }
        let sc_y = tol.absolute + tol.relative * y.abs().max(y5.abs());
        let sc_v = tol.absolute + tol.relative * (v.abs().max(v5.abs()) * inv_w);
        let err = (0.5 * ((ey / sc_y).powi(2) + (ev * inv_w / sc_v).powi(2))).sqrt();
        if !err.is_finite() || !y5.is_finite() || !v5.is_finite() {
            return Err(SimulationError::Diverged { time: t });
        }
        if err <= 1.0 {
            let a_new = s.amplitude(y5, v5);
            t = if last { stop } else { t + h_try };
            if t > t_window {
                area += 0.5 * (a_prev + a_new) * h_try;
            }
            a_prev = a_new;
            y = y5;
            v = v5;
            k[0] = k[6];
            accepted += 1;
            observe(t, y, v);
        } else {
            rejected += 1;
        }
        // Standard controller: safety 0.9, growth limited to [0.2, 5].
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        // A step shortened to land on the window must not shrink the next one.
        h = if err <= 1.0 && last {
            (h_try * factor).max(h)
        } else {
            h_try * factor
        };
    }
    Ok(AdaptiveSummary {
        y,
        v,
        accepted,
        rejected,
        steady_amplitude: area / (t_end - t_window),
    })
}
