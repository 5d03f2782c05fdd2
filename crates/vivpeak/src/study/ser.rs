//! `serde` forms of the solver's types that the results carry as they are (steady states,
//! tails), so that the JSON of a 10^5-row sweep is written without a copy per row.

use crate::response::{SteadyState, Tail};
use serde::ser::{SerializeStruct, Serializer};

/// A steady state as `{"amplitude", "stable"}`.
struct State<'a>(&'a SteadyState);

impl serde::Serialize for State<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("SteadyState", 2)?;
        st.serialize_field("amplitude", &self.0.amplitude)?;
        st.serialize_field("stable", &self.0.stable)?;
        st.end()
    }
}

/// Steady states as a list of `{"amplitude", "stable"}`.
pub(super) fn states<S: Serializer>(states: &[SteadyState], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(states.iter().map(State))
}

/// A tail by its name ([`super::tail_name`]).
pub(super) fn tail<S: Serializer>(t: &Tail, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(super::tail_name(*t))
}

/// A tail by its name, or null.
pub(super) fn opt_tail<S: Serializer>(t: &Option<Tail>, s: S) -> Result<S::Ok, S::Error> {
    match t {
        Some(t) => tail(t, s),
        None => s.serialize_none(),
    }
}
