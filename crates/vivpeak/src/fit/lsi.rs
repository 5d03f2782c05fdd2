//! Least squares with linear inequality constraints (LSI), exactly, by the method of Lawson &
//! Hanson (*Solving Least Squares Problems*, 1974, ch. 23): the problem
//! min ‖E x − f‖ subject to G x ≥ g is turned, through the QR factors of E, into a least
//! distance problem (LDP) min ‖z‖ subject to Ĝ z ≥ ĥ, and that into a non-negative least
//! squares problem (NNLS, ch. 23 Algorithm NNLS) whose active set is exact: the answer is the
//! constrained optimum itself, on the constraints' boundary when they bind, not a filtered or
//! penalised approximation.
//!
//! Written here rather than taken from a crate: the Eq. 12 problems have at most five
//! unknowns and a few hundred constraints, and the scale search solves thousands of them per
//! fit; a general QP crate (interior point, as Clarabel or OSQP) answers to a tolerance, not
//! exactly, and spends more on set-up than on the solve at this size. The whole method is
//! ~150 lines of dense algebra on vectors of at most six entries.

/// Most unknowns of a problem (P0 and four terms of Eq. 12).
pub(super) const MAX_UNKNOWNS: usize = 5;

/// The QR factors of the least-squares part: E = Q R with R upper triangular (k × k), Qᵀf,
/// and the residual of the unconstrained solution, ‖f‖² − ‖Qᵀf‖².
#[derive(Debug, Clone)]
pub(super) struct Factored {
    /// R, row-major, k × k.
    pub r: [[f64; MAX_UNKNOWNS]; MAX_UNKNOWNS],
    /// Qᵀf.
    pub qtf: [f64; MAX_UNKNOWNS],
    /// The number of unknowns k.
    pub k: usize,
    /// ‖E x_u − f‖² at the unconstrained solution x_u.
    pub rss: f64,
}

impl Factored {
    /// The unconstrained solution R⁻¹ Qᵀf.
    pub(super) fn unconstrained(&self) -> Vec<f64> {
        self.solve_r(&self.qtf[..self.k])
    }

    /// R⁻¹ v by back substitution.
    fn solve_r(&self, v: &[f64]) -> Vec<f64> {
        let k = self.k;
        let mut x = vec![0.0; k];
        for j in (0..k).rev() {
            let s: f64 = (j + 1..k).map(|l| self.r[j][l] * x[l]).sum();
            x[j] = (v[j] - s) / self.r[j][j];
        }
        x
    }

    /// u R⁻¹ for a row u (solves Rᵀ yᵀ = uᵀ by forward substitution).
    fn row_times_r_inv(&self, u: &[f64]) -> [f64; MAX_UNKNOWNS] {
        let k = self.k;
        let mut y = [0.0; MAX_UNKNOWNS];
        for j in 0..k {
            let s: f64 = (0..j).map(|l| self.r[l][j] * y[l]).sum();
            y[j] = (u[j] - s) / self.r[j][j];
        }
        y
    }
}

/// A constraint row: Σ_j row[j] x_j ≥ rhs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Constraint {
    /// The coefficients (the first k are used).
    pub row: [f64; MAX_UNKNOWNS],
    /// The bound.
    pub rhs: f64,
}

/// Solves min ‖E x − f‖ subject to every constraint, given E's factors: returns x and the
/// residual sum of squares, or `None` when the constraints cannot all be met (or the problem
/// is too ill-conditioned to tell).
///
/// With z = R x − Qᵀf the problem is min ‖z‖ subject to (G R⁻¹) z ≥ g − G x_u (the LDP), and
/// ‖E x − f‖² = rss_u + ‖z‖².
pub(super) fn solve(fac: &Factored, constraints: &[Constraint]) -> Option<(Vec<f64>, f64)> {
    let k = fac.k;
    let xu = fac.unconstrained();
    if xu.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let dot = |row: &[f64], x: &[f64]| row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
    // The LDP's rows, each scaled to unit norm (the feasible set is the same; NNLS then sees
    // columns of one size).
    let mut gh: Vec<([f64; MAX_UNKNOWNS], f64)> = Vec::with_capacity(constraints.len());
    let mut worst = 0.0f64;
    for c in constraints {
        let mut g = fac.row_times_r_inv(&c.row[..k]);
        let mut h = c.rhs - dot(&c.row[..k], &xu);
        let norm = g[..k].iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && h.is_finite()) {
            return None;
        }
        if norm == 0.0 {
            // 0 ≥ h: met or not, whatever x is.
            if c.rhs > 1e-12 * c.rhs.abs().max(1.0) {
                return None;
            }
            continue;
        }
        g[..k].iter_mut().for_each(|v| *v /= norm);
        h /= norm;
        worst = worst.max(h);
        gh.push((g, h));
    }
    if worst <= 0.0 {
        // The unconstrained solution keeps every constraint: it is the answer.
        return Some((xu, fac.rss));
    }
    // min ‖z‖ subject to Ĝ z ≥ ĥ is homogeneous in ĥ: solve it for ĥ/worst.
    for p in &mut gh {
        p.1 /= worst;
    }
    let z = ldp(&gh, k)?;
    let z: Vec<f64> = z.iter().map(|v| v * worst).collect();
    let mut v = [0.0; MAX_UNKNOWNS];
    for j in 0..k {
        v[j] = z[j] + fac.qtf[j];
    }
    let x = fac.solve_r(&v[..k]);
    if x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let rss = fac.rss + z.iter().map(|v| v * v).sum::<f64>();
    Some((x, rss))
}

/// Least distance programming: min ‖z‖ subject to g_i · z ≥ h_i (rows of unit norm, the
/// largest h_i equal to 1), by NNLS on the (k + 1) × m matrix [Ĝᵀ; ĥᵀ] against e_{k+1}
/// (Lawson & Hanson, ch. 23 Algorithm LDP). `None` when the constraints are inconsistent.
fn ldp(gh: &[([f64; MAX_UNKNOWNS], f64)], k: usize) -> Option<Vec<f64>> {
    let rows = k + 1;
    let column = |j: usize| {
        let mut c = [0.0; MAX_UNKNOWNS + 1];
        c[..k].copy_from_slice(&gh[j].0[..k]);
        c[k] = gh[j].1;
        c
    };
    let mut b = [0.0; MAX_UNKNOWNS + 1];
    b[k] = 1.0;
    let u = nnls(gh.len(), rows, column, &b)?;
    // r = E u − b.
    let mut r = [0.0; MAX_UNKNOWNS + 1];
    for (j, &uj) in u.iter().enumerate() {
        if uj != 0.0 {
            let c = column(j);
            for i in 0..rows {
                r[i] += c[i] * uj;
            }
        }
    }
    r[k] -= 1.0;
    // ‖r‖ = 0 means b is a non-negative combination of the columns: no z meets them all.
    if r[k].abs() <= 1e-12 {
        return None;
    }
    let z: Vec<f64> = (0..k).map(|i| -r[i] / r[k]).collect();
    // The constraints hold to the rounding of the solve, or the answer is not to be trusted.
    let size = 1.0 + z.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let met = gh.iter().all(|(g, h)| {
        let s: f64 = g[..k].iter().zip(&z).map(|(a, b)| a * b).sum();
        s >= h - 1e-9 * size
    });
    met.then_some(z)
}

/// Non-negative least squares, min ‖A u − b‖ with u ≥ 0, A of `rows` ≤ 6 rows and `n`
/// columns given by `column(j)` (Lawson & Hanson, ch. 23 Algorithm NNLS). `None` if it does
/// not end within its iteration bound (never seen; it guards against rounding cycles).
fn nnls(
    n: usize,
    rows: usize,
    column: impl Fn(usize) -> [f64; MAX_UNKNOWNS + 1],
    b: &[f64; MAX_UNKNOWNS + 1],
) -> Option<Vec<f64>> {
    const TOL: f64 = 1e-13;
    let mut u = vec![0.0; n];
    let mut passive: Vec<usize> = Vec::with_capacity(rows);
    let mut residual = *b; // b − A u
    let mut iterations = 0usize;
    let max_iterations = 3 * n + 30;
    loop {
        if passive.len() >= rows {
            break;
        }
        // The most negative gradient among the active set: w = Aᵀ (b − A u).
        let mut best: Option<(usize, f64)> = None;
        for (j, &uj) in u.iter().enumerate() {
            if uj > 0.0 || passive.contains(&j) {
                continue;
            }
            let c = column(j);
            let w: f64 = (0..rows).map(|i| c[i] * residual[i]).sum();
            if w > TOL && best.is_none_or(|(_, bw)| w > bw) {
                best = Some((j, w));
            }
        }
        let Some((j, _)) = best else { break };
        passive.push(j);
        // Inner loop: the unconstrained solve on the passive set, stepping back onto the
        // feasible region while a passive variable would go non-positive.
        loop {
            iterations += 1;
            if iterations > max_iterations {
                return None;
            }
            let cols: Vec<[f64; MAX_UNKNOWNS + 1]> = passive.iter().map(|&j| column(j)).collect();
            let Some(s) = small_least_squares(&cols, rows, b) else {
                // The new column is dependent on the passive ones: it cannot lower the
                // residual; drop it and stop looking (its gradient was rounding).
                passive.pop();
                return finish(u, passive);
            };
            if s.iter().all(|&v| v > 0.0) {
                for (&j, &v) in passive.iter().zip(&s) {
                    u[j] = v;
                }
                break;
            }
            // Step from u towards s as far as every passive variable stays ≥ 0.
            let mut alpha = f64::INFINITY;
            for (&j, &v) in passive.iter().zip(&s) {
                if v <= 0.0 {
                    let a = u[j] / (u[j] - v);
                    alpha = alpha.min(a);
                }
            }
            for (&j, &v) in passive.iter().zip(&s) {
                u[j] += alpha * (v - u[j]);
            }
            passive.retain(|&j| {
                if u[j] <= TOL {
                    u[j] = 0.0;
                    false
                } else {
                    true
                }
            });
            if passive.is_empty() {
                break;
            }
        }
        residual = *b;
        for &j in &passive {
            let c = column(j);
            for i in 0..rows {
                residual[i] -= c[i] * u[j];
            }
        }
    }
    finish(u, passive)
}

fn finish(mut u: Vec<f64>, passive: Vec<usize>) -> Option<Vec<f64>> {
    for (j, v) in u.iter_mut().enumerate() {
        if !passive.contains(&j) {
            *v = 0.0;
        }
    }
    Some(u)
}

/// min ‖C s − b‖ for the few columns `cols` (each of `rows` entries), by modified Gram–Schmidt
/// with one re-orthogonalisation; `None` when a column depends on the others.
fn small_least_squares(
    cols: &[[f64; MAX_UNKNOWNS + 1]],
    rows: usize,
    b: &[f64; MAX_UNKNOWNS + 1],
) -> Option<Vec<f64>> {
    let p = cols.len();
    let mut q = cols.to_vec();
    let mut r = [[0.0f64; MAX_UNKNOWNS + 1]; MAX_UNKNOWNS + 1];
    for j in 0..p {
        let norm0 = (0..rows).map(|i| q[j][i] * q[j][i]).sum::<f64>().sqrt();
        for _pass in 0..2 {
            for l in 0..j {
                let d: f64 = (0..rows).map(|i| q[l][i] * q[j][i]).sum();
                r[l][j] += d;
                let ql = q[l];
                q[j][..rows]
                    .iter_mut()
                    .zip(&ql[..rows])
                    .for_each(|(x, y)| *x -= d * y);
            }
        }
        let norm = (0..rows).map(|i| q[j][i] * q[j][i]).sum::<f64>().sqrt();
        // (Written so that a NaN norm is refused too.)
        if norm.is_nan() || norm <= 1e-10 * norm0 {
            return None;
        }
        r[j][j] = norm;
        q[j][..rows].iter_mut().for_each(|x| *x /= norm);
    }
    let qtb: Vec<f64> = (0..p)
        .map(|j| (0..rows).map(|i| q[j][i] * b[i]).sum())
        .collect();
    let mut s = vec![0.0; p];
    for j in (0..p).rev() {
        let t: f64 = (j + 1..p).map(|l| r[j][l] * s[l]).sum();
        s[j] = (qtb[j] - t) / r[j][j];
    }
    Some(s)
}

/// QR factors of the m × k matrix whose column j is `basis(j, i)` at row i, against `f`, by
/// modified Gram–Schmidt with one re-orthogonalisation pass. `None` when a column is
/// (numerically, to 1e-7 of its size) a combination of the others.
pub(super) fn factor(
    m: usize,
    k: usize,
    basis: impl Fn(usize, usize) -> f64,
    f: &[f64],
) -> Option<Factored> {
    let mut q = vec![0.0; m * k];
    for j in 0..k {
        for i in 0..m {
            q[j * m + i] = basis(j, i);
        }
    }
    let mut r = [[0.0f64; MAX_UNKNOWNS]; MAX_UNKNOWNS];
    for j in 0..k {
        let norm0 = q[j * m..(j + 1) * m]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        for _pass in 0..2 {
            for l in 0..j {
                let (head, tail) = q.split_at_mut(j * m);
                let ql = &head[l * m..(l + 1) * m];
                let qj = &mut tail[..m];
                let d: f64 = ql.iter().zip(qj.iter()).map(|(a, b)| a * b).sum();
                r[l][j] += d;
                qj.iter_mut().zip(ql).for_each(|(b, a)| *b -= d * a);
            }
        }
        let norm = q[j * m..(j + 1) * m]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        if !norm.is_finite() || norm <= 1e-7 * norm0 {
            return None;
        }
        r[j][j] = norm;
        q[j * m..(j + 1) * m].iter_mut().for_each(|x| *x /= norm);
    }
    let mut qtf = [0.0; MAX_UNKNOWNS];
    for j in 0..k {
        qtf[j] = q[j * m..(j + 1) * m]
            .iter()
            .zip(f)
            .map(|(a, b)| a * b)
            .sum();
    }
    let ff: f64 = f.iter().map(|x| x * x).sum();
    let fac = Factored {
        r,
        qtf,
        k,
        rss: 0.0,
    };
    let rss = ff - qtf[..k].iter().map(|x| x * x).sum::<f64>();
    // The shortcut ‖f‖² − ‖Qᵀf‖² loses digits when the fit is nearly exact: recompute then.
    let rss = if rss > 1e-8 * ff {
        rss
    } else {
        let x = fac.unconstrained();
        (0..m)
            .map(|i| {
                let e: f64 = (0..k).map(|j| basis(j, i) * x[j]).sum::<f64>() - f[i];
                e * e
            })
            .sum()
    };
    (rss.is_finite()).then_some(Factored {
        rss: rss.max(0.0),
        ..fac
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The brute-force reference: every set of at most k constraints taken as equalities
    /// (the KKT system of equality-constrained least squares, by nalgebra's LU), the best of
    /// those whose answer keeps every constraint. Exact, and slow: 2^mc systems.
    fn brute_force(
        e: &[Vec<f64>],
        f: &[f64],
        cons: &[Constraint],
        k: usize,
    ) -> Option<(Vec<f64>, f64)> {
        use nalgebra::{DMatrix, DVector};
        let mut ete = DMatrix::zeros(k, k);
        let mut etf = DVector::zeros(k);
        for (row, &fi) in e.iter().zip(f) {
            for r in 0..k {
                etf[r] += row[r] * fi;
                for s in 0..k {
                    ete[(r, s)] += row[r] * row[s];
                }
            }
        }
        let rss = |x: &[f64]| {
            e.iter()
                .zip(f)
                .map(|(row, fi)| (row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() - fi).powi(2))
                .sum::<f64>()
        };
        let mut best: Option<(Vec<f64>, f64)> = None;
        for mask in 0u32..(1 << cons.len()) {
            let act: Vec<usize> = (0..cons.len()).filter(|i| mask >> i & 1 == 1).collect();
            if act.len() > k {
                continue;
            }
            let na = act.len();
            let mut m = DMatrix::zeros(k + na, k + na);
            let mut rhs = DVector::zeros(k + na);
            m.view_mut((0, 0), (k, k)).copy_from(&ete);
            rhs.rows_mut(0, k).copy_from(&etf);
            for (i, &c) in act.iter().enumerate() {
                for r in 0..k {
                    m[(k + i, r)] = cons[c].row[r];
                    m[(r, k + i)] = cons[c].row[r];
                }
                rhs[k + i] = cons[c].rhs;
            }
            let Some(sol) = m.lu().solve(&rhs) else {
                continue;
            };
            let x: Vec<f64> = sol.iter().take(k).copied().collect();
            let ok = cons.iter().all(|c| {
                c.row[..k].iter().zip(&x).map(|(a, b)| a * b).sum::<f64>()
                    >= c.rhs - 1e-10 * (1.0 + c.rhs.abs())
            });
            if ok {
                let v = rss(&x);
                if best.as_ref().is_none_or(|b| v < b.1) {
                    best = Some((x, v));
                }
            }
        }
        best
    }

    fn problem(
        seed: u64,
        k: usize,
        m: usize,
        mc: usize,
    ) -> (Vec<Vec<f64>>, Vec<f64>, Vec<Constraint>) {
        let mut rng = crate::rng::SplitMix64(seed);
        let mut u = || rng.uniform(-1.0, 1.0);
        let e: Vec<Vec<f64>> = (0..m).map(|_| (0..k).map(|_| u()).collect()).collect();
        let f: Vec<f64> = (0..m).map(|_| 3.0 * u()).collect();
        // A point every constraint keeps, so the problem is feasible.
        let x0: Vec<f64> = (0..k).map(|_| u()).collect();
        let cons = (0..mc)
            .map(|_| {
                let mut row = [0.0; MAX_UNKNOWNS];
                for v in row.iter_mut().take(k) {
                    *v = u();
                }
                let at: f64 = row[..k].iter().zip(&x0).map(|(a, b)| a * b).sum();
                Constraint {
                    row,
                    rhs: at - 0.5 * (u() + 1.0),
                }
            })
            .collect();
        (e, f, cons)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn lsi_equals_the_brute_force_optimum(seed in 0u64..1_000_000, k in 1usize..=5, mc in 0usize..=9) {
            let m = k + 3;
            let (e, f, cons) = problem(seed, k, m, mc);
            let fac = factor(m, k, |j, i| e[i][j], &f).expect("random columns are independent");
            let (x, rss) = solve(&fac, &cons).expect("feasible by construction");
            let (xb, rssb) = brute_force(&e, &f, &cons, k).expect("feasible by construction");
            for c in &cons {
                let s: f64 = c.row[..k].iter().zip(&x).map(|(a, b)| a * b).sum();
                prop_assert!(s >= c.rhs - 1e-9 * (1.0 + c.rhs.abs()), "constraint broken: {s} < {}", c.rhs);
            }
            let scale = 1.0 + xb.iter().map(|v| v.abs()).fold(0.0, f64::max);
            for (a, b) in x.iter().zip(&xb) {
                prop_assert!((a - b).abs() <= 1e-9 * scale, "x = {x:?}, brute force {xb:?}");
            }
            prop_assert!((rss - rssb).abs() <= 1e-9 * (1.0 + rssb), "rss {rss} vs {rssb}");
        }
    }

    #[test]
    fn inconsistent_constraints_are_refused() {
        // x ≥ 1 and −x ≥ 0 (x ≤ 0).
        let f = [0.5, 0.5];
        let fac = factor(2, 1, |_, _| 1.0, &f).unwrap();
        let mut a = [0.0; MAX_UNKNOWNS];
        a[0] = 1.0;
        let mut b = [0.0; MAX_UNKNOWNS];
        b[0] = -1.0;
        let cons = [
            Constraint { row: a, rhs: 1.0 },
            Constraint { row: b, rhs: 0.0 },
        ];
        assert!(solve(&fac, &cons).is_none());
        // x ≥ 1 alone: the answer is on the bound, rss = 2 · 0.5².
        let (x, rss) = solve(&fac, &cons[..1]).unwrap();
        assert!((x[0] - 1.0).abs() < 1e-14 && (rss - 0.5).abs() < 1e-14);
    }
}
