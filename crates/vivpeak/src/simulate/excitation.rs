//! The extra terms of the paper's Eq. 5 that turn a clean limit cycle into a realistic
//! record: the vortex-shedding forcing C_L sin(ω_s t + θ), a random buffeting force, and the
//! Gaussian numbers behind them and behind measurement noise. Every random number comes
//! from a seeded `SplitMix64`, so a record is reproducible from its seed.

use crate::rng::SplitMix64;

/// An external force per unit mass (m/s²) as a function of time, added to the equation of
/// motion. Implemented by [`Quiet`] (none: the fast path, compiled away) and [`Forcing`].
pub trait Excitation {
    /// The force per unit mass at time `t` (s).
    fn at(&self, t: f64) -> f64;
}

/// No external force: Eq. 7 exactly.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Quiet;

impl Excitation for Quiet {
    #[inline(always)]
    fn at(&self, _t: f64) -> f64 {
        // −0: x + (−0) = x exactly for every x, so the addition folds away (x + 0 does not).
        -0.0
    }
}

/// Standard normal numbers by the Box–Muller transform on a `SplitMix64` stream (both
/// numbers of each pair are used).
#[derive(Debug, Clone)]
pub struct Gaussian {
    rng: SplitMix64,
    spare: Option<f64>,
}

impl Gaussian {
    /// A stream seeded by `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: SplitMix64(seed),
            spare: None,
        }
    }

    /// The next standard normal number.
    pub fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1]: the logarithm stays finite.
        let u1 = 1.0 - self.rng.uniform(0.0, 1.0);
        let u2 = self.rng.uniform(0.0, 1.0);
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// The vortex-shedding forcing term of Eq. 5, C_L sin(ω_s t + θ), with ω_s = 2π St U / D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lift {
    /// C_L: amplitude of the forcing coefficient (force ρU²D·C_L per unit span, Eq. 5).
    pub coefficient: f64,
    /// ω_s = 2π St U / D, rad/s.
    pub omega: f64,
    /// Initial phase θ, rad.
    pub phase: f64,
}

/// A random buffeting force coefficient C_b(t) (force ρU²D·C_b per unit span, the
/// normalisation of Eq. 5): a stationary Gauss–Markov (Ornstein–Uhlenbeck) process of given
/// RMS and correlation time, sampled exactly at knots of fixed spacing and interpolated
/// linearly between them. The knots do not depend on the integrator's step, so a record's
/// force is the same whatever step it is integrated with.
#[derive(Debug, Clone, PartialEq)]
pub struct Buffeting {
    interval: f64,
    values: Vec<f64>,
}

impl Buffeting {
    /// The process of RMS `rms` and correlation time `correlation_time` (s) on knots
    /// `interval` s apart covering `[0, duration]`, from the stream `seed`. All numbers must be
    /// positive and finite (`rms` may be zero); at most 50 million knots.
    pub fn generate(
        rms: f64,
        correlation_time: f64,
        interval: f64,
        duration: f64,
        seed: u64,
    ) -> Result<Self, super::SimulationError> {
        use super::SimulationError::Invalid;
        if !(rms.is_finite() && rms >= 0.0) {
            return Err(Invalid("buffeting RMS must be zero or positive and finite"));
        }
        if !(correlation_time.is_finite() && correlation_time > 0.0) {
            return Err(Invalid(
                "buffeting correlation time must be positive and finite",
            ));
        }
        if !(interval.is_finite() && interval > 0.0 && duration.is_finite() && duration >= 0.0) {
            return Err(Invalid(
                "buffeting knot interval and duration must be positive and finite",
            ));
        }
        let n = (duration / interval).ceil() + 2.0;
        if n > 5e7 {
            return Err(Invalid(
                "buffeting needs more than 50 million knots: lengthen its interval",
            ));
        }
        let mut g = Gaussian::new(seed);
        // Exact discretisation of dx = −x/τ dt + σ√(2/τ) dW: stationary from the first knot.
        let rho = (-interval / correlation_time).exp();
        let kick = rms * (1.0 - rho * rho).sqrt();
        let mut x = rms * g.sample();
        let values = (0..n as usize)
            .map(|_| {
                let now = x;
                x = rho * x + kick * g.sample();
                now
            })
            .collect();
        Ok(Self { interval, values })
    }

    /// C_b at time `t` (linear between knots; held at the ends).
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        let s = (t / self.interval).max(0.0);
        let k = (s as usize).min(self.values.len() - 2);
        let f = (s - k as f64).min(1.0);
        self.values[k] + f * (self.values[k + 1] - self.values[k])
    }

    /// The knot spacing, s.
    pub fn interval(&self) -> f64 {
        self.interval
    }
}

/// The forcing and buffeting terms of Eq. 5 together, as a force per unit mass:
/// (ρU²D/m)·[C_L sin(ω_s t + θ) + C_b(t)].
#[derive(Debug, Clone, PartialEq)]
pub struct Forcing {
    /// ρU²D/m, m/s² per unit force coefficient.
    pub scale: f64,
    /// The shedding term, if any.
    pub lift: Option<Lift>,
    /// The random buffeting term, if any.
    pub buffeting: Option<Buffeting>,
}

impl Forcing {
    /// No terms yet, at air density `density`, wind speed `u`, depth `depth` and mass per
    /// unit span `mass` (for a mode: its equivalent mass).
    pub fn new(density: f64, u: f64, depth: f64, mass: f64) -> Self {
        Self {
            scale: density * u * u * depth / mass,
            lift: None,
            buffeting: None,
        }
    }
}

impl Excitation for Forcing {
    #[inline]
    fn at(&self, t: f64) -> f64 {
        let lift = self
            .lift
            .map_or(0.0, |l| l.coefficient * (l.omega * t + l.phase).sin());
        let buffet = self.buffeting.as_ref().map_or(0.0, |b| b.at(t));
        self.scale * (lift + buffet)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_has_unit_moments() {
        let mut g = Gaussian::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.sample()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let kurt = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n as f64 / (var * var);
        // Standard errors: 1/√n ≈ 0.0022 for the mean, √(2/n) ≈ 0.003 for the variance.
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
        assert!((kurt - 3.0).abs() < 0.05, "{kurt}");
    }

    #[test]
    fn buffeting_has_its_rms_and_correlation() {
        let (rms, tau, dt) = (0.3, 0.5, 0.05);
        let b = Buffeting::generate(rms, tau, dt, 20_000.0, 11).unwrap();
        let v = &b.values;
        let n = v.len() as f64;
        let var = v.iter().map(|x| x * x).sum::<f64>() / n;
        assert!((var.sqrt() / rms - 1.0).abs() < 0.02, "{}", var.sqrt());
        // Autocorrelation at lag τ is e^{-1} for an Ornstein–Uhlenbeck process.
        let lag = (tau / dt).round() as usize;
        let c = v.iter().zip(&v[lag..]).map(|(a, b)| a * b).sum::<f64>() / (n - lag as f64);
        assert!((c / var - (-1.0f64).exp()).abs() < 0.03, "{}", c / var);
        // Linear between knots.
        let mid = b.at(2.5 * dt);
        assert!((mid - 0.5 * (v[2] + v[3])).abs() < 1e-15);
        // The same seed gives the same record.
        assert_eq!(b, Buffeting::generate(rms, tau, dt, 20_000.0, 11).unwrap());
        assert!(Buffeting::generate(rms, -1.0, dt, 10.0, 1).is_err());
    }
}
