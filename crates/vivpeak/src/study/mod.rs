//! A whole study, from the data of a section model to the designer's numbers: the library
//! answers it on its own, so that the command line, another Rust program or the Python
//! module ask the same questions of the same code.
//!
//! 1. [`AeroData`] holds the sources of H1*: a tabulated family H1*(A, K), steady amplitudes
//!    at several Scruton numbers (Eq. 11), measured peaks, curves identified from records
//!    ([`Identified`], Sec. 4), or an envelope / van der Pol model given directly.
//! 2. [`Models::build`] turns them into the models: the envelope H1*max(A) (Eq. 12 fitted to
//!    the envelope points, or the data's boundary with [`FitChoice::None`]), van der Pol
//!    beside it, and the family of curves for the DF model, with bootstrap replicates of the
//!    envelope when the identified curves carry them.
//! 3. The questions: [`sectional::sweep`] (peaks at many Scruton numbers, Eq. 10a),
//!    [`sectional::compare`] (measured peaks against the models), [`Bridge::assess`]
//!    (each vertical mode of a flexible deck through its shape, Eq. 10b, with the amplitude
//!    in metres, the acceleration, the wind speeds of the peak and of lock-in, the allowable
//!    amplitude and the damping needed to meet it).
//! 4. The [`Verdict`] of it all: pass or fail, the governing mode, the damping it needs,
//!    the answers that lie beyond the data.
//!
//! Every result is a plain typed value; with the `serde` feature they implement
//! `serde::Serialize` with the field names of the command line's JSON (a contract: add,
//! never rename).
//!
//! ```
//! use vivpeak::modes::girder::Girder;
//! use vivpeak::section::{Air, Section};
//! use vivpeak::study::{AeroData, Bridge, BridgeMode, Limit, Models};
//!
//! // A 1:40 section model of a 12 m × 3 m deck: its peaks (Sc, A/D) measured in the tunnel.
//! let section = Section::new(12.0, 3.0)?;
//! let peaks = vec![(5.0, 0.066), (10.0, 0.047), (20.0, 0.030), (30.0, 0.021), (40.0, 0.013)];
//! let models = Models::build(&AeroData::from_peaks(peaks), &section)?;
//! // The first vertical mode of a 60 m simply supported girder, from finite elements.
//! let girder = Girder::new(vec![60.0], &[2.0e11], &[2.0e4], 0.0)?;
//! let mode = BridgeMode::from_girder(&girder, 1)?;
//! // A 0.1 m limit: A = 0.033, within the data (the code's 0.04/f would be below them).
//! let bridge = Bridge::new(vec![mode], vec![0.003], Limit::Metres(0.1))?;
//! let study = bridge.assess(&models, &Air::new(1.225)?, &section)?;
//! let row = &study.rows[0];
//! // Van der Pol's mode-shape factor of a sine is √(∫φ²/∫φ⁴) = 2/√3 in closed form.
//! assert!((row.lambda_vdp.unwrap() - 2.0 / 3f64.sqrt()).abs() < 1e-6);
//! // The antinode of the flexible deck moves more than a rigid deck at the same Sc.
//! assert!(row.lambda.unwrap() > 1.0);
//! assert!(row.damping_required.is_some());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bands;
pub mod bridge;
pub mod digits;
pub mod envelope;
mod models;
pub mod records;
pub mod sectional;
#[cfg(feature = "serde")]
mod ser;
pub mod verdict;

pub use bands::{BandRow, IdentifiedRow, RecordRow};
pub use bridge::{BelowData, Bridge, BridgeMode, BridgeStudy, Limit, ModeRow};
pub use envelope::{EnvelopeSummary, VdpSummary};
pub use models::{
    AeroData, FitChoice, Identified, IdentifiedCurve, Models, ModelsError, PeakData, PointRow,
    RecordInfo, SteadyData,
};
pub use records::{identify_records, RecordError, RecordRef, SignalRecord, StillAirSource};
pub use sectional::{Comparison, Counts, LockIn, SectionalRow, Sweep, Sweeper};
pub use verdict::{ModeVerdict, SectionalVerdict, Verdict};

use crate::response::Tail;

/// The name of a [`Tail`] in reports and the JSON: "settles", "above_range", "unbounded",
/// "below_range".
pub fn tail_name(t: Tail) -> &'static str {
    match t {
        Tail::Settles => "settles",
        Tail::AboveRange { .. } => "above_range",
        Tail::Unbounded => "unbounded",
        Tail::BelowRange { .. } => "below_range",
    }
}

#[cfg(test)]
mod tests;
