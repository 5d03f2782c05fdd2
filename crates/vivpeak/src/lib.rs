//! # vivpeak — peak vertical vortex-induced vibration (VIV) amplitude of bridge decks
//!
//! An implementation of the simplified model of Zhang, Xu & Yu for the peak vertical VIV
//! amplitude of bridge decks: the aerodynamic describing function H1*(A, K) of a deck
//! section, its upper envelope H1*max(A) fitted with Eq. 12, and the peak amplitude at any
//! Scruton number from it, with the full describing-function model and Scanlan's van der
//! Pol-type model beside it.
//!
//! ## Conventions (read these first)
//! - SI units throughout: m, kg/m, rad/s (ω) or Hz (f), kg/m³.
//! - Amplitudes are dimensionless, **A = y/D** (amplitude of the vertical displacement over
//!   the deck depth D).
//! - **H1* is D-based**: the self-excited force per unit span is ρ U² D · K H1*(A, K) · ẏ/U,
//!   with the reduced frequency **K = ω0 D / U** and the reduced speed **Ur = U/(f0 D) = 2π/K**.
//! - The **Scruton number is Sc = 4π m ξ0 / (ρ B D)** (B·D, not D²). A steady amplitude
//!   satisfies H1*(A) = Sc·B/(2πD) = 2mξ0/(ρD²) (Eq. 11), the *damping level*.
//!
//! ## Map of the crate (after the paper)
//! - [`section`]: air, section, structure; Sc, Ur, K (Sec. 2).
//! - [`aero`]: the [`aero::AeroDamping`] trait and its models: the Eq. 12 envelope, tabulated
//!   H1*(A, K) curves and their exact upper boundary (Eq. 9), van der Pol.
//! - [`fit`]: envelope points from data (Eq. 11) and the fit of Eq. 12 and of van der Pol.
//! - [`response`]: steady amplitudes, stability and peaks (Eq. 10a), the DF model, and a
//!   flexible deck's modes through their shapes (Eq. 10b).
//! - [`modes`]: mode shapes, their quadrature and span averages, girder finite elements.
//! - [`identify`]: H1*(A, K) from wind-tunnel records: decay/grow signals, steady amplitudes,
//!   still-air damping, bootstrap bands (Sec. 4).
//! - [`study`]: a whole study on its own: the models from the data, the sectional peaks, the
//!   measured peaks against the models, a flexible bridge's modes with the designer's numbers.
//! - [`simulate`]: time-domain integration of the sectional and single-mode equations
//!   (Eqs. 5, 7, 10b) and van der Pol, to check the steady amplitudes and make records.

#![warn(missing_docs)]

pub mod aero;
pub mod error;
pub mod fit;
pub mod identify;
pub mod modes;
pub mod response;
mod rng;
pub mod section;
mod simd;
pub mod simulate;
pub mod study;
#[cfg(any(test, feature = "testing"))]
pub mod testing;

pub use error::{Error, Result};

/// The README's Rust example, compiled and run as a doctest so that it stays true.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
