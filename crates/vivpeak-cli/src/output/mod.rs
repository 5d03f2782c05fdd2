//! The renderers of a [`crate::run::Report`]: aligned text tables ([`text`]) and the JSON
//! contract ([`json`]); the HTML report is [`crate::report`].

pub mod json;
pub mod text;

pub use text::{
    amplitude_error, comparison_cells, render, render_modes, COMPARISON_HEADER,
    MAX_LOCK_IN_COLUMNS, MAX_TABLE_ROWS,
};
