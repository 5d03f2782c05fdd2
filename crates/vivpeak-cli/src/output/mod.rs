//! The renderers of a [`crate::run::Report`]: aligned text tables ([`text`]), the JSON
//! contract ([`json`]) and the HTML report with its figures, CSV tables and `results.json`
//! ([`html`]). They read the library's typed results only.

pub mod html;
pub mod json;
pub mod provenance;
pub mod text;

pub use text::{
    amplitude_error, comparison_cells, render, render_modes, COMPARISON_HEADER,
    MAX_LOCK_IN_COLUMNS, MAX_TABLE_ROWS,
};
