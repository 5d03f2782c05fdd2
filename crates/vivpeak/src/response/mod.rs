//! Steady amplitudes from harmonic balance: a rigid section (Eq. 10a / 11) and a flexible
//! deck through its mode shape (Eq. 10b).

pub mod flexible;
pub mod rigid;

pub use rigid::{
    describing_function, Cursor, DescribingFunctionResult, LockIn, Peak, SteadySolver, SteadyState,
    SteadyStates, Tail,
};
