//! Synthetic free-vibration records for tests, benchmarks and the bundled example: an
//! accurate fixed-step RK4 integration of the sectional equation of motion (paper Eq. 8),
//!
//! ```text
//! ÿ + ω0 [2ξ0 − (ρD²/m) H1*(A)] ẏ + ω0² y = 0,   A = √(y² + (ẏ/ω0)²) / D,
//! ```
//!
//! with the describing function evaluated at the instantaneous amplitude. Written here, and
//! kept independent of the identification code, so that records made from a known H1* can
//! check what the identification recovers. These records are not measurements.

use crate::rng::SplitMix64;
use std::f64::consts::PI;

/// The structure and air of an Eq. 8 record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eq8 {
    /// Mass per unit span m, kg/m.
    pub mass: f64,
    /// Natural circular frequency ω0, rad/s.
    pub omega: f64,
    /// Still-air damping ratio ξ0.
    pub damping: f64,
    /// Air density ρ, kg/m³.
    pub density: f64,
    /// Depth D, m.
    pub depth: f64,
}

impl Eq8 {
    /// Integrates Eq. 8 from y = `a0`·D, ẏ = 0 for `duration` s and samples y at `fs` Hz
    /// (t = 0, 1/fs, …). `h1` is H1*(A); `xi0(A)`, when given, replaces the constant ξ0
    /// (an amplitude-dependent still-air damping). RK4 with at least 256 steps per cycle.
    pub fn simulate(
        &self,
        h1: impl Fn(f64) -> f64,
        xi0: Option<&dyn Fn(f64) -> f64>,
        a0: f64,
        duration: f64,
        fs: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let n = (duration * fs).floor() as usize + 1;
        let period = 2.0 * PI / self.omega;
        let sub = ((256.0 / (period * fs)).ceil() as usize).max(1);
        let h = 1.0 / (fs * sub as f64);
        let k = self.density * self.depth * self.depth / self.mass;
        let rhs = |y: f64, v: f64| {
            let a = (y * y + (v / self.omega).powi(2)).sqrt() / self.depth;
            let xi = xi0.map_or(self.damping, |f| f(a));
            let c = self.omega * (2.0 * xi - k * h1(a));
            (v, -c * v - self.omega * self.omega * y)
        };
        let (mut y, mut v) = (a0 * self.depth, 0.0);
        let mut t = Vec::with_capacity(n);
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            t.push(i as f64 / fs);
            out.push(y);
            for _ in 0..sub {
                let (k1y, k1v) = rhs(y, v);
                let (k2y, k2v) = rhs(y + 0.5 * h * k1y, v + 0.5 * h * k1v);
                let (k3y, k3v) = rhs(y + 0.5 * h * k2y, v + 0.5 * h * k2v);
                let (k4y, k4v) = rhs(y + h * k3y, v + h * k3v);
                y += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
        }
        (t, out)
    }
}

/// A standard normal number (Box–Muller).
pub fn gauss(rng: &mut SplitMix64) -> f64 {
    let u1 = rng.uniform(f64::MIN_POSITIVE, 1.0);
    let u2 = rng.uniform(0.0, 1.0);
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// Adds white Gaussian noise of standard deviation `sigma` (units of y) to `y`.
pub fn add_white_noise(y: &mut [f64], sigma: f64, seed: u64) {
    let mut rng = SplitMix64(seed);
    for v in y {
        *v += sigma * gauss(&mut rng);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_system_decays_at_its_closed_form_rate() {
        // With H1* constant, Eq. 8 is linear: y = a e^{−ζω0 t} cos(ωd t) (plus a sine term),
        // ζ = ξ0 − ρD²H1/(2m), ωd = ω0√(1−ζ²).
        let e = Eq8 {
            mass: 7.3,
            omega: 49.5,
            damping: 0.004,
            density: 1.22,
            depth: 0.075,
        };
        let h1 = 2.0;
        let zeta = e.damping - e.density * e.depth * e.depth * h1 / (2.0 * e.mass);
        let (t, y) = e.simulate(|_| h1, None, 0.02, 5.0, 1000.0);
        let wd = e.omega * (1.0 - zeta * zeta).sqrt();
        let y0 = 0.02 * e.depth;
        for (&ti, &yi) in t.iter().zip(&y).step_by(97) {
            let exact = y0
                * (-zeta * e.omega * ti).exp()
                * ((wd * ti).cos() + zeta * e.omega / wd * (wd * ti).sin());
            assert!((yi - exact).abs() < 1e-7 * y0, "{ti} {yi} {exact}");
        }
    }
}
