//! Models of the aerodynamic describing function H1*(A) at one reduced frequency, or of its
//! upper envelope H1*max(A), behind one trait.
//!
//! The steady-amplitude solvers of [`crate::response`] take any `&impl AeroDamping` and
//! know nothing else about the model.

mod envelope;
mod model;
mod tabulated;
mod vdp;

pub use envelope::{Envelope, Term};
pub use model::EnvelopeModel;
pub use tabulated::{group_by_value, Curve, Family, UpperEnvelope};
pub use vdp::VanDerPol;

/// The aerodynamic describing function H1*(A) (D-based, dimensionless) of one model: the
/// aerodynamic damping force per unit span is ρ U² D · K H1*(A) · ẏ/U (paper Eqs. 6–8).
pub trait AeroDamping {
    /// H1* at amplitude `a` = y/D. Outside [`AeroDamping::domain`] a model returns
    /// `f64::NEG_INFINITY` (no known excitation) rather than an extrapolated value.
    fn h1(&self, a: f64) -> f64;

    /// dH1*/dA at amplitude `a`.
    fn dh1(&self, a: f64) -> f64;

    /// H1* and dH1*/dA together; models whose two share work (Eq. 12's exponentials)
    /// override it, since the Newton iterations of the solvers call it in their inner loop.
    #[inline]
    fn h1_and_slope(&self, a: f64) -> (f64, f64) {
        (self.h1(a), self.dh1(a))
    }

    /// The amplitude interval `[lo, hi]` on which the model is defined (`hi` may be infinite).
    fn domain(&self) -> (f64, f64);

    /// Sorted amplitudes in the domain, starting at its lower end (and ending at its upper end
    /// when that is finite), between which H1* is monotone. On an infinite domain H1* is
    /// monotone beyond the last one as well.
    fn monotone_breaks(&self) -> Vec<f64>;

    /// The amplitude range of the data the model was built from, if any: answers outside it
    /// are extrapolations.
    fn data_range(&self) -> Option<(f64, f64)> {
        let (lo, hi) = self.domain();
        hi.is_finite().then_some((lo, hi))
    }

    /// How densely a [`crate::response::SteadySolver`] should tabulate the model to start
    /// its root searches close to each root. The default suits a model that is cheap to
    /// evaluate and solved at a modest number of levels.
    fn sub_grid(&self) -> SubGrid {
        SubGrid::UNIFORM
    }
}

/// The sub-grid a steady-state solver tabulates over a model's monotone pieces: `initial`
/// nodes spread uniformly over the pieces (at least the piece ends), then intervals split
/// until the inverse-Hermite start is within 1e-9 of the root everywhere, or `max` nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SubGrid {
    /// Nodes spread uniformly over the pieces before any refinement.
    pub initial: usize,
    /// Largest number of nodes after refinement (no refinement when ≤ `initial`).
    pub max: usize,
}

impl SubGrid {
    /// 1024 uniform nodes, no refinement: a few kB per solver, two or three evaluations of
    /// the model per root.
    pub const UNIFORM: SubGrid = SubGrid {
        initial: 1024,
        max: 1024,
    };
    /// Only the ends of the pieces: for models that are themselves dense piecewise-cubic
    /// tables, whose pieces already are a fine sub-grid.
    pub const PIECE_ENDS: SubGrid = SubGrid { initial: 0, max: 0 };
}

impl<T: AeroDamping + ?Sized> AeroDamping for &T {
    fn h1(&self, a: f64) -> f64 {
        (**self).h1(a)
    }
    fn dh1(&self, a: f64) -> f64 {
        (**self).dh1(a)
    }
    fn h1_and_slope(&self, a: f64) -> (f64, f64) {
        (**self).h1_and_slope(a)
    }
    fn domain(&self) -> (f64, f64) {
        (**self).domain()
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        (**self).monotone_breaks()
    }
    fn data_range(&self) -> Option<(f64, f64)> {
        (**self).data_range()
    }
    fn sub_grid(&self) -> SubGrid {
        (**self).sub_grid()
    }
}

/// Finds every zero of a function that is monotone between consecutive `breaks`, refining
/// sign changes by bisection to full precision. Shared by the envelope's critical points and
/// the crossings of tabulated curves.
pub(crate) fn zeros_on_monotone_pieces(f: impl Fn(f64) -> f64, breaks: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for w in breaks.windows(2) {
        let (mut a, mut b) = (w[0], w[1]);
        let (mut fa, fb) = (f(a), f(b));
        if fa == 0.0 || fa.signum() == fb.signum() || !fa.is_finite() || !fb.is_finite() {
            continue;
        }
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            let fm = f(m);
            if fm == 0.0 {
                a = m;
                b = m;
                break;
            }
            if fm.signum() == fa.signum() {
                a = m;
                fa = fm;
            } else {
                b = m;
            }
        }
        out.push(0.5 * (a + b));
    }
    out
}
