//! Identification of H1*(A, K) from wind-tunnel records (paper Sec. 4; "Identification" in
//! `docs/model.md`).
//!
//! - **Transient method**: a decay-to-resonance or grow-to-resonance record at one Sc and one
//!   Ur gives the instantaneous amplitude A(t) (analytic signal of the band-passed record,
//!   [`signal`]), a smooth fit of ln A(t) (`smooth`) and from its slope the total damping
//!   ξ_tot(A) = −(dA/dt)/(ω0 A), hence H1*(A) = 2m[ξ0(A) − ξ_tot(A)]/(ρD²). ω0 is the
//!   still-air natural frequency, the coefficient of Eq. 8: averaging Eq. 8 over a cycle
//!   gives dA/dt = −ω0[ξ0 − ρD²H1*/(2m)]A whatever the oscillation frequency.
//! - **Still-air damping** ξ0(A): a constant, or identified from a wind-off decay record by
//!   the same steps ([`damping_curve`]).
//! - **Steady method** (Eq. 11): steady amplitudes at several Sc give points H1*(A_j) =
//!   Sc_j·B/(2πD) ([`crate::fit::steady_family`]); [`combine_with_steady`] joins them with a
//!   transient curve of the same Ur, as the paper recommends: the steady points fix the
//!   level, the record gives the shape between and beyond them.
//! - **Bands** ([`bootstrap`]): a moving-block bootstrap of each record's residuals about
//!   the smooth fit, point resampling for the steady method; every replicate is carried
//!   through merging and combination so that bands on H1*, on the envelope and on the peaks
//!   predicted from it all come from the same replicates.

pub mod bootstrap;
pub mod signal;
pub(crate) mod smooth;
pub mod synthetic;

mod error;
mod h1_curve;
mod record;
mod settle;
mod steady;
mod transient;

pub use error::{IdentifyError, Result};
pub use h1_curve::{identify, merge, H1Curve, StillAir};
pub use record::{Kind, Options, Record, Setup};
pub use steady::{combine_with_steady, steady_curve};
pub use transient::{damping_curve, DampingCurve};

#[cfg(test)]
mod tests;
