//! The adaptive refinement of a span-average table, alone or several in step.

use super::cubic::{hermite_coefficients, PiecewiseCubic};

/// How table values are computed exactly.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Exact {
    Cubic(PiecewiseCubic),
    Nodes,
}

/// Grid sizes of the table before refinement: uniform points on a finite domain, geometric
/// ones on an infinite one (relative spacing 7 %); the refinement (value and slope at every
/// midpoint) does the rest, so a denser start only costs time.
pub(super) const UNIFORM_POINTS: usize = 40;
pub(super) const GEOMETRIC_POINTS: usize = 160;
pub(super) const GEOMETRIC_SPAN: f64 = 1e5;
/// Refinement of the table: passes (each halves the intervals it splits; eight reach 1/256 of
/// the initial spacing, enough for the (a − lo/p)^{3/2} start of H̄ at each hold kink),
/// tolerance relative to the local |H̄|, and a cap on its size.
pub(super) const REFINE_PASSES: usize = 8;
/// (1e-6 keeps amplitudes within a few 1e-6 of the exact sums; tighter costs 3x the time.)
pub(super) const REFINE_TOLERANCE: f64 = 1e-6;
pub(super) const MAX_TABLE_POINTS: usize = 2500;

/// The adaptive refinement of one table: every interval whose Hermite midpoint misses the
/// exact value by more than REFINE_TOLERANCE of the local |H̄| (at least 1, since H1* and
/// the damping levels that matter are of order 1 to 100) is halved; only the halves of split
/// intervals are looked at again (a few passes, capped). Driven from outside ([`Self::mids`]
/// then [`Self::accept`]) so that tables sharing their exact sums can be refined in step.
///
/// The points are kept in the order they were computed and sorted once at the end: a pass
/// costs only its own intervals (rebuilding the sorted table every pass was a tenth of the
/// time of a bridge's describing-function tables).
pub(super) struct Refiner {
    /// (A, H̄, dH̄/dA) of every point so far, in the order computed.
    pub(super) points: Vec<(f64, f64, f64)>,
    /// The intervals to look at in the next pass, as indices into `points`, increasing.
    pub(super) todo: Vec<(u32, u32)>,
    pub(super) passes: usize,
}

impl Refiner {
    /// A table on the increasing `grid` with its exact values and slopes.
    pub(super) fn new(grid: Vec<f64>, values: Vec<f64>, slopes: Vec<f64>) -> Self {
        let points: Vec<(f64, f64, f64)> = grid
            .iter()
            .zip(&values)
            .zip(&slopes)
            .map(|((&a, &h), &d)| (a, h, d))
            .collect();
        let todo = (1..points.len() as u32).map(|i| (i - 1, i)).collect();
        Self {
            points,
            todo,
            passes: 0,
        }
    }

    /// The midpoints to compute exactly for the next pass, increasing (none when done).
    pub(super) fn mids(&self) -> Vec<f64> {
        if self.passes >= REFINE_PASSES || self.points.len() >= MAX_TABLE_POINTS {
            return Vec::new();
        }
        let p = &self.points;
        self.todo
            .iter()
            .map(|&(l, r)| 0.5 * (p[l as usize].0 + p[r as usize].0))
            .collect()
    }

    /// One pass: the exact values and slopes at the points [`Self::mids`] gave.
    pub(super) fn accept(&mut self, mids: &[f64], exact_mid: &[(f64, f64)]) {
        self.passes += 1;
        let mut next = Vec::with_capacity(2 * self.todo.len());
        for (k, &(l, r)) in self.todo.iter().enumerate() {
            let ((x0, v0, s0), (x1, v1, s1)) = (self.points[l as usize], self.points[r as usize]);
            let (mid, (h, d)) = (mids[k], exact_mid[k]);
            let len = x1 - x0;
            let e = hermite_coefficients(v0, v1, len * s0, len * s1);
            let guess = e[0] + 0.5 * (e[1] + 0.5 * (e[2] + 0.5 * e[3]));
            // The slope too: a kink of H̄ inside the interval (the hold rule's, at a = lo/s
            // for every s) can leave the midpoint value right by chance, never its slope.
            let guess_slope = e[1] + e[2] + 0.75 * e[3];
            let local = v0.abs().max(v1.abs()).max(1.0);
            let off = (h - guess).abs().max(0.25 * (len * d - guess_slope).abs());
            if off > REFINE_TOLERANCE * local && mid > x0 && mid < x1 {
                let m = self.points.len() as u32;
                self.points.push((mid, h, d));
                next.push((l, m));
                next.push((m, r));
            }
        }
        self.todo = next;
    }

    /// The refined table: grid, values and slopes, by increasing A.
    pub(super) fn into_table(mut self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        // Every point is distinct (a midpoint lies strictly inside its interval).
        self.points.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let n = self.points.len();
        let (mut g, mut v, mut d) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for (a, h, s) in self.points {
            g.push(a);
            v.push(h);
            d.push(s);
        }
        (g, v, d)
    }
}

/// Builds and refines several tables in step, from their initial grids: at every point
/// that any of them needs, `eval(a, need, out)` computes the exact value and slope of the
/// tables k with `need[k]` into `out[k]` (so that work shared between the tables, e.g. the
/// model's values at the shape's nodes, is done once per point). Each table ends up exactly
/// as if it had been refined alone.
pub(super) fn refine_in_step(
    grids: Vec<Vec<f64>>,
    mut eval: impl FnMut(f64, &[bool], &mut [(f64, f64)]),
) -> Vec<Refiner> {
    let k = grids.len();
    let mut need = vec![false; k];
    let mut out = vec![(0.0, 0.0); k];
    // The values of every table at its sorted points `pts[j]`.
    let mut run = |pts: &[&[f64]]| -> Vec<Vec<(f64, f64)>> {
        let mut res: Vec<Vec<(f64, f64)>> =
            pts.iter().map(|p| Vec::with_capacity(p.len())).collect();
        let mut at = vec![0usize; k];
        // The lists are strictly increasing: walk their union in order (a k-way merge; the
        // smallest head next), each point once.
        loop {
            let mut next: Option<f64> = None;
            for j in 0..k {
                if let Some(&v) = pts[j].get(at[j]) {
                    if next.is_none_or(|a| v < a) {
                        next = Some(v);
                    }
                }
            }
            let Some(a) = next else { break };
            for j in 0..k {
                need[j] = pts[j].get(at[j]) == Some(&a);
            }
            eval(a, &need, &mut out);
            for j in 0..k {
                if need[j] {
                    at[j] += 1;
                    res[j].push(out[j]);
                }
            }
        }
        res
    };
    let first = run(&grids.iter().map(|g| g.as_slice()).collect::<Vec<_>>());
    let mut refiners: Vec<Refiner> = grids
        .into_iter()
        .zip(first)
        .map(|(g, vs)| {
            let (v, d) = vs.into_iter().unzip();
            Refiner::new(g, v, d)
        })
        .collect();
    loop {
        let mids: Vec<Vec<f64>> = refiners.iter().map(Refiner::mids).collect();
        if mids.iter().all(|m| m.is_empty()) {
            break;
        }
        let exact = run(&mids.iter().map(|m| m.as_slice()).collect::<Vec<_>>());
        for ((r, m), e) in refiners.iter_mut().zip(&mids).zip(&exact) {
            if !m.is_empty() {
                r.accept(m, e);
            }
        }
    }
    refiners
}
