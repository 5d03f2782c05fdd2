//! The `"sectional"` rows of a report, stored column-wise.
//!
//! A Scruton sweep may ask for 10^5 values or more. As a `Vec<SectionalJson>` each row took
//! ≈ 200 bytes (optional numbers, inline steady states, the lock-in vector), and writing,
//! page-faulting and re-reading those 20 MB was a third of a 10^5-value `vivpeak run`.
//! Here a row of the envelope and van der Pol models takes ≈ 55 bytes; each is expanded into
//! the [`SectionalJson`] of the JSON contract only when it is read or serialized.

use crate::run::{LockInJson, SectionalJson};
use serde::ser::{Serialize, Serializer};
use vivpeak::response::rigid::States;
use vivpeak::response::SteadyState;

/// The `[sectional]` rows (`"sectional"` in the JSON: a list of [`SectionalJson`]).
#[derive(Debug, Clone, Default)]
pub struct Sectional {
    /// Consecutive runs of rows (one per thread of a parallel sweep, kept as they are
    /// rather than copied together).
    parts: Vec<Part>,
    /// Index of the first row of each part.
    starts: Vec<usize>,
    len: usize,
    /// The 90 % band on `amax`, one per row; empty without bands.
    bands: Vec<(Option<f64>, Option<f64>)>,
}

/// A run of consecutive rows.
#[derive(Debug, Clone, Default)]
struct Part {
    rows: Vec<Row>,
    /// Steady states of the rows that have other than the one stable state at `amax`.
    states: Vec<SteadyState>,
    /// The DF columns, one per row; empty when no row has them.
    df: Vec<DfColumns>,
}

/// One row of the envelope and van der Pol models (40 bytes).
#[derive(Debug, Clone, Copy)]
struct Row {
    scruton: f64,
    level: f64,
    /// NaN stands for null (a peak is never NaN: it is a finite number or null).
    amax: f64,
    amax_vdp: f64,
    /// The row's steady states are `states[end of the row before..states_end]` (none when
    /// `flags` says "one stable state at amax").
    states_end: u32,
    /// Bits 0–1: the tail (see [`TAILS`]); bit 2: extrapolated; bit 3: the steady states
    /// are the one stable state at `amax` (the usual case, stored without a copy).
    flags: u8,
}

/// The describing-function part of a row.
#[derive(Debug, Clone, Default)]
struct DfColumns {
    amax_df: Option<f64>,
    ur_peak: Option<f64>,
    lock_in: Option<Vec<LockInJson>>,
}

/// The tail names of the JSON, by code.
const TAILS: [&str; 3] = ["settles", "above_range", "unbounded"];
const EXTRAPOLATED: u8 = 4;
const ONE_AT_AMAX: u8 = 8;

fn encode(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

fn decode(v: f64) -> Option<f64> {
    (!v.is_nan()).then_some(v)
}

impl Sectional {
    /// Room for `n` rows.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            parts: vec![Part {
                rows: Vec::with_capacity(n),
                ..Part::default()
            }],
            starts: vec![0],
            ..Self::default()
        }
    }

    /// Appends a row. Its band is ignored (see [`Sectional::set_bands`]).
    #[inline]
    pub fn push(&mut self, row: SectionalJson) {
        let part = self.next_row();
        part.push(
            RowParts {
                scruton: row.scruton,
                level: row.level,
                amax: row.amax,
                amax_vdp: row.amax_vdp,
                extrapolated: row.extrapolated,
                tail: row.tail,
                steady: &row.steady,
            },
            DfColumns {
                amax_df: row.amax_df,
                ur_peak: row.ur_peak,
                lock_in: row.lock_in,
            },
        );
    }

    /// The part the next row goes to (counted already).
    fn next_row(&mut self) -> &mut Part {
        if self.parts.is_empty() {
            self.parts.push(Part::default());
            self.starts.push(self.len);
        }
        self.len += 1;
        let last = self.parts.len() - 1;
        &mut self.parts[last]
    }

    /// Appends a row without the DF model from its parts (the sweep's fast path: no
    /// [`SectionalJson`] is built, the steady states are only borrowed).
    #[inline]
    pub fn push_parts(&mut self, row: RowParts<'_>) {
        let part = self.next_row();
        part.push(row, DfColumns::default());
    }
}

/// The envelope and van der Pol columns of a row (the fields of [`SectionalJson`] with
/// the same names).
#[derive(Debug, Clone, Copy)]
pub struct RowParts<'a> {
    /// Sc.
    pub scruton: f64,
    /// The damping level Sc·B/(2πD).
    pub level: f64,
    /// Envelope model peak.
    pub amax: Option<f64>,
    /// Van der Pol peak.
    pub amax_vdp: Option<f64>,
    /// The envelope answer lies outside the amplitude range of its data.
    pub extrapolated: bool,
    /// "settles", "above_range" or "unbounded".
    pub tail: &'static str,
    /// Every steady state of the envelope model.
    pub steady: &'a [SteadyState],
}

impl Part {
    #[inline]
    fn push(&mut self, row: RowParts<'_>, df: DfColumns) {
        let i = self.rows.len();
        debug_assert!(row.amax.is_none_or(|a| !a.is_nan()));
        // (The names differ in length, so this is a length test, not a string search.)
        let mut flags = match row.tail {
            "above_range" => 1,
            "unbounded" => 2,
            _ => 0,
        };
        if row.extrapolated {
            flags |= EXTRAPOLATED;
        }
        let one_at_amax = matches!(row.steady,
            [s] if s.stable && Some(s.amplitude) == row.amax);
        if one_at_amax {
            flags |= ONE_AT_AMAX;
        } else {
            self.states.extend_from_slice(row.steady);
        }
        self.rows.push(Row {
            scruton: row.scruton,
            level: row.level,
            amax: encode(row.amax),
            amax_vdp: encode(row.amax_vdp),
            // Overflows only past 4·10^9 stored states (64 GB of them).
            states_end: u32::try_from(self.states.len()).unwrap_or(u32::MAX),
            flags,
        });
        // The DF column starts at the first row that has it (earlier rows get nulls).
        if !self.df.is_empty() || df.amax_df.is_some() || df.lock_in.is_some() {
            self.df.resize(i, DfColumns::default());
            self.df.push(df);
        }
    }
}

impl Sectional {
    /// Appends the rows of `other` (a later chunk of the same sweep), without copying them.
    pub fn append(&mut self, other: Sectional) {
        let n = self.len;
        for (part, start) in other.parts.into_iter().zip(other.starts) {
            if !part.rows.is_empty() {
                self.starts.push(n + start);
                self.parts.push(part);
            }
        }
        self.len += other.len;
        if !other.bands.is_empty() {
            self.bands.resize(n, (None, None));
            self.bands.extend(other.bands);
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether the rows carry the DF model (a family in the case).
    pub fn has_df(&self) -> bool {
        self.parts
            .iter()
            .any(|p| p.df.iter().any(|d| d.lock_in.is_some()))
    }

    /// Whether the rows carry a band on `amax`.
    pub fn has_bands(&self) -> bool {
        self.bands.iter().any(|b| b.0.is_some())
    }

    /// Sc of row `i`.
    pub fn scruton(&self, i: usize) -> f64 {
        self.row(i).1.scruton
    }

    /// The damping level of row `i`.
    pub fn level(&self, i: usize) -> f64 {
        self.row(i).1.level
    }

    /// The envelope model's peak of row `i` (null without an envelope or when unbounded).
    pub fn amax(&self, i: usize) -> Option<f64> {
        decode(self.row(i).1.amax)
    }

    /// Sets the 90 % bands on `amax`, one per row (ignored unless there is one per row).
    pub fn set_bands(&mut self, bands: Vec<(Option<f64>, Option<f64>)>) {
        if bands.len() == self.len() {
            self.bands = bands;
        }
    }

    /// Row `i` as the JSON contract has it. Panics when `i` is out of range, like indexing.
    pub fn get(&self, i: usize) -> SectionalJson {
        let (part, r, k) = self.row(i);
        let steady: States = if r.flags & ONE_AT_AMAX != 0 {
            std::iter::once(SteadyState {
                amplitude: r.amax,
                stable: true,
            })
            .collect()
        } else {
            let start = if k == 0 {
                0
            } else {
                part.rows[k - 1].states_end as usize
            };
            part.states[start..r.states_end as usize]
                .iter()
                .copied()
                .collect()
        };
        let df = part.df.get(k).cloned().unwrap_or_default();
        let (amax_low, amax_high) = self.bands.get(i).copied().unwrap_or((None, None));
        SectionalJson {
            scruton: r.scruton,
            level: r.level,
            amax: decode(r.amax),
            amax_low,
            amax_high,
            amax_df: df.amax_df,
            ur_peak: df.ur_peak,
            amax_vdp: decode(r.amax_vdp),
            extrapolated: r.flags & EXTRAPOLATED != 0,
            steady,
            tail: TAILS[(r.flags & 3) as usize % TAILS.len()],
            lock_in: df.lock_in,
        }
    }

    /// Row `i`: its part, the row, and its index in the part.
    fn row(&self, i: usize) -> (&Part, Row, usize) {
        assert!(i < self.len, "row {i} of {}", self.len);
        let p = self.starts.partition_point(|&s| s <= i) - 1;
        let part = &self.parts[p];
        let k = i - self.starts[p];
        (part, part.rows[k], k)
    }

    /// Every row, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = SectionalJson> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }
}

impl Serialize for Sectional {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::SectionalJson;

    fn row(i: usize, df: bool) -> SectionalJson {
        let x = i as f64;
        SectionalJson {
            scruton: x,
            level: 2.0 * x,
            amax: (i % 3 != 0).then_some(0.01 * x),
            amax_low: None,
            amax_high: None,
            amax_df: df.then_some(0.02 * x),
            ur_peak: df.then_some(8.0 + x),
            amax_vdp: (i % 4 != 0).then_some(0.03 * x),
            extrapolated: i % 5 == 0,
            // Rows 7, 14, …: the one stable state at amax (stored without a copy); row 40
            // has more states than a count in a few bits could hold.
            steady: if i % 7 == 0 && i % 3 != 0 {
                std::iter::once(SteadyState {
                    amplitude: 0.01 * x,
                    stable: true,
                })
                .collect()
            } else {
                (0..if i == 40 { 40 } else { i % 3 })
                    .map(|k| SteadyState {
                        amplitude: x + k as f64,
                        stable: k % 2 == 0,
                    })
                    .collect()
            },
            tail: TAILS[i % 3],
            lock_in: df.then(|| {
                vec![LockInJson {
                    ur: 8.0,
                    states: States::new(),
                    peak: Some(x),
                    tail: "settles",
                }]
            }),
        }
    }

    #[test]
    fn rows_come_back_as_they_went_in() {
        for df in [false, true] {
            let rows: Vec<SectionalJson> = (0..50).map(|i| row(i, df)).collect();
            let mut s = Sectional::with_capacity(rows.len());
            for r in rows.clone() {
                s.push(r);
            }
            assert_eq!(s.len(), 50);
            assert_eq!(s.has_df(), df);
            let bands: Vec<_> = (0..50).map(|i| (Some(i as f64), None)).collect();
            s.set_bands(bands);
            assert!(s.has_bands());
            let want: Vec<SectionalJson> = rows
                .into_iter()
                .enumerate()
                .map(|(i, mut r)| {
                    r.amax_low = Some(i as f64);
                    r
                })
                .collect();
            let json = serde_json::to_string(&want).unwrap();
            assert_eq!(serde_json::to_string(&s).unwrap(), json);
            // The same rows in chunks of 7, as a parallel sweep builds them.
            let mut chunked = Sectional::default();
            for c in want.chunks(7) {
                let mut part = Sectional::with_capacity(c.len());
                for r in c {
                    part.push(r.clone());
                }
                chunked.append(part);
            }
            chunked.set_bands((0..50).map(|i| (Some(i as f64), None)).collect());
            assert_eq!(chunked.len(), 50);
            assert_eq!(serde_json::to_string(&chunked).unwrap(), json);
            assert_eq!(chunked.amax(13), want[13].amax);
        }
    }
}
