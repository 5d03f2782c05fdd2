//! Vertical modes of a girder for preliminary design: Euler–Bernoulli beam finite elements
//! (cubic Hermite, two degrees of freedom per node) continuous over several spans, pinned
//! at every support (deflection zero, rotation free), EI and m uniform or per span, with an
//! optional axial tension T (geometric stiffness: a first approximation of the stiffening
//! that the cables give a suspension deck).
//!
//! K φ = ω² M φ is solved densely: Cholesky M = L Lᵀ, the symmetric eigenproblem of
//! L⁻¹ K L⁻ᵀ (nalgebra), which is exact and quick for the few hundred degrees of freedom a
//! preliminary model needs.

use super::ModeShape;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, SymmetricEigen};

/// Shortest span accepted, as a share of the longest.
pub const MIN_SPAN_RATIO: f64 = 1e-3;

/// Default number of elements over the whole girder (shared between spans by length).
pub const DEFAULT_ELEMENTS: usize = 200;
/// Fewest elements per span.
pub const MIN_ELEMENTS_PER_SPAN: usize = 4;
/// Largest number of elements, whatever keys are written: the dense eigen solve grows as
/// its cube (measured with 50 modes of a three-span girder: 400 elements 0.8 s, 600 3.2 s,
/// 1 000 15 s). A banded subspace iteration would lift it; 600 elements give the 50th mode
/// of a three-span girder about 12 elements per half-wave, enough for a preliminary design.
pub const MAX_ELEMENTS: usize = 600;
/// Points at which each element's deflection is sampled for the mode shape.
pub const SAMPLES_PER_ELEMENT: usize = 8;

/// A continuous girder pinned at its supports.
#[derive(Debug, Clone, PartialEq)]
pub struct Girder {
    spans: Vec<f64>,
    stiffness: Vec<f64>,
    mass: Vec<f64>,
    tension: f64,
    elements: usize,
}

/// One vertical mode of a girder.
#[derive(Debug, Clone, PartialEq)]
pub struct GirderMode {
    /// Circular frequency ω (rad/s).
    pub omega: f64,
    /// The shape, normalised to max |φ| = 1, with the girder's mass per unit length at each
    /// point, sampled [`SAMPLES_PER_ELEMENT`] times per element.
    pub shape: ModeShape,
}

fn bad(problem: String) -> Error {
    Error::BadGirder { problem }
}

/// Expands a per-span quantity given once (uniform) or once per span.
fn per_span(name: &str, v: &[f64], spans: usize) -> Result<Vec<f64>> {
    let out = match v.len() {
        1 => vec![v[0]; spans],
        n if n == spans => v.to_vec(),
        n => {
            return Err(bad(format!(
                "{name} has {n} values for {spans} spans; give one value or one per span"
            )))
        }
    };
    if let Some((i, x)) = out
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && **x > 0.0))
    {
        return Err(bad(format!(
            "{name} {x} (span {}) must be positive and finite",
            i + 1
        )));
    }
    Ok(out)
}

impl Girder {
    /// A girder with these span lengths (m), bending stiffness EI (N m²) and mass per unit
    /// length (kg/m), each given once or per span, and axial tension `tension` (N, ≥ 0).
    pub fn new(spans: Vec<f64>, stiffness: &[f64], mass: &[f64], tension: f64) -> Result<Self> {
        if spans.is_empty() {
            return Err(bad("needs at least one span".into()));
        }
        if let Some((i, l)) = spans
            .iter()
            .enumerate()
            .find(|(_, l)| !(l.is_finite() && **l > 0.0))
        {
            return Err(bad(format!(
                "span {} has length {l}; lengths must be positive and finite",
                i + 1
            )));
        }
        // A span a thousandth of the longest is two supports at one point: its elements'
        // stiffness (EI/L³) swamps the others' and the eigenvalues come out negative.
        let longest = spans.iter().copied().fold(0.0, f64::max);
        if let Some((i, l)) = spans
            .iter()
            .enumerate()
            .find(|(_, l)| **l < MIN_SPAN_RATIO * longest)
        {
            return Err(bad(format!(
                "span {} is {l} m, less than {MIN_SPAN_RATIO} of the longest span ({longest} m): supports that close are one support; give the spans without it",
                i + 1
            )));
        }
        let n = spans.len();
        if MIN_ELEMENTS_PER_SPAN * n > MAX_ELEMENTS {
            return Err(bad(format!(
                "has {n} spans: at {MIN_ELEMENTS_PER_SPAN} elements each that is more than the \
                 {MAX_ELEMENTS} elements the model takes (at most {} spans)",
                MAX_ELEMENTS / MIN_ELEMENTS_PER_SPAN
            )));
        }
        let stiffness = per_span("stiffness EI", stiffness, n)?;
        let mass = per_span("mass", mass, n)?;
        if !(tension.is_finite() && tension >= 0.0) {
            return Err(bad(format!(
                "tension {tension} N must be finite and not negative (compression is not modelled)"
            )));
        }
        Ok(Self {
            spans,
            stiffness,
            mass,
            tension,
            elements: DEFAULT_ELEMENTS.max(MIN_ELEMENTS_PER_SPAN * n),
        })
    }

    /// The same girder with `elements` finite elements in total (shared by span length, at
    /// least [`MIN_ELEMENTS_PER_SPAN`] per span, at most [`MAX_ELEMENTS`]).
    pub fn with_elements(mut self, elements: usize) -> Result<Self> {
        let min = MIN_ELEMENTS_PER_SPAN * self.spans.len();
        if elements < min || elements > MAX_ELEMENTS {
            return Err(bad(format!(
                "elements = {elements}: must be from {min} ({MIN_ELEMENTS_PER_SPAN} per span) to {MAX_ELEMENTS}"
            )));
        }
        self.elements = elements;
        Ok(self)
    }

    /// The span lengths, m.
    pub fn spans(&self) -> &[f64] {
        &self.spans
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.spans.iter().sum()
    }

    /// Elements of each span: proportional to its length, at least the minimum.
    fn elements_per_span(&self) -> Vec<usize> {
        let total = self.length();
        let mut e: Vec<usize> = self
            .spans
            .iter()
            .map(|l| {
                ((self.elements as f64 * l / total).round() as usize).max(MIN_ELEMENTS_PER_SPAN)
            })
            .collect();
        // Keep the total within bounds after rounding.
        while e.iter().sum::<usize>() > self.elements.max(MIN_ELEMENTS_PER_SPAN * e.len()) {
            let (i, _) = e
                .iter()
                .enumerate()
                .filter(|(_, &k)| k > MIN_ELEMENTS_PER_SPAN)
                .max_by_key(|(_, &k)| k)
                .expect("some span has spare elements");
            e[i] -= 1;
        }
        e
    }

    /// The first `n` vertical modes, lowest frequency first.
    pub fn modes(&self, n: usize) -> Result<Vec<GirderMode>> {
        if n == 0 {
            return Err(bad("modes = 0: ask for at least one mode".into()));
        }
        let per = self.elements_per_span();
        // Elements: (x0, length, EI, m).
        let mut elems = Vec::new();
        let mut x0 = 0.0;
        let mut supports = vec![0usize];
        for (s, &k) in per.iter().enumerate() {
            let le = self.spans[s] / k as f64;
            for j in 0..k {
                elems.push((x0 + j as f64 * le, le, self.stiffness[s], self.mass[s]));
            }
            x0 += self.spans[s];
            supports.push(elems.len());
        }
        let nodes = elems.len() + 1;
        // Free DOFs: every rotation, every deflection except at supports.
        let mut index = vec![usize::MAX; 2 * nodes];
        let mut free = 0;
        for node in 0..nodes {
            if !supports.contains(&node) {
                index[2 * node] = free;
                free += 1;
            }
            index[2 * node + 1] = free;
            free += 1;
        }
        if n > free {
            return Err(bad(format!(
                "modes = {n}: the model has only {free} degrees of freedom; ask for fewer modes or more elements"
            )));
        }
        let mut k = DMatrix::<f64>::zeros(free, free);
        let mut m = DMatrix::<f64>::zeros(free, free);
        for (e, &(_, le, ei, mu)) in elems.iter().enumerate() {
            let (ke, me) = element_matrices(le, ei, mu, self.tension);
            let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3].map(|d| index[d]);
            for a in 0..4 {
                if dofs[a] == usize::MAX {
                    continue;
                }
                for b in 0..4 {
                    if dofs[b] == usize::MAX {
                        continue;
                    }
                    k[(dofs[a], dofs[b])] += ke[a][b];
                    m[(dofs[a], dofs[b])] += me[a][b];
                }
            }
        }
        // EI = 1e308 or a huge mass overflow the element matrices (12 EI/l³): say so, rather
        // than let the eigen solve return nonsense.
        if k.iter().chain(m.iter()).any(|v| !v.is_finite()) {
            return Err(bad(format!(
                "the stiffness or mass matrix overflows (EI = {:e} N m², m = {:e} kg/m on \
                 elements of {:e} m): check the units (N m², kg/m, m)",
                self.stiffness.iter().copied().fold(0.0, f64::max),
                self.mass.iter().copied().fold(0.0, f64::max),
                elems.iter().map(|e| e.1).fold(f64::INFINITY, f64::min)
            )));
        }
        let chol = m
            .clone()
            .cholesky()
            .ok_or_else(|| bad("the mass matrix is not positive definite".into()))?;
        let l = chol.l();
        let x = l
            .solve_lower_triangular(&k)
            .ok_or_else(|| bad("singular mass factor".into()))?;
        let mut c = l
            .solve_lower_triangular(&x.transpose())
            .ok_or_else(|| bad("singular mass factor".into()))?;
        c = (&c + c.transpose()) * 0.5;
        let eig = SymmetricEigen::new(c);
        let mut order: Vec<usize> = (0..free).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let lt = l.transpose();
        order
            .into_iter()
            .take(n)
            .map(|j| {
                let lam = eig.eigenvalues[j];
                if !(lam > 0.0 && lam.is_finite()) {
                    return Err(bad(format!("eigenvalue ω² = {lam} is not positive")));
                }
                let y = eig.eigenvectors.column(j).into_owned();
                let v = lt
                    .solve_upper_triangular(&y)
                    .ok_or_else(|| bad("singular mass factor".into()))?;
                let dof = |d: usize| {
                    if index[d] == usize::MAX {
                        0.0
                    } else {
                        v[index[d]]
                    }
                };
                let mut xs = Vec::with_capacity(elems.len() * SAMPLES_PER_ELEMENT + 1);
                let mut ph = Vec::with_capacity(xs.capacity());
                let mut ms = Vec::with_capacity(xs.capacity());
                for (e, &(x0, le, _, mu)) in elems.iter().enumerate() {
                    let (w0, t0, w1, t1) =
                        (dof(2 * e), dof(2 * e + 1), dof(2 * e + 2), dof(2 * e + 3));
                    let first = if e == 0 { 0 } else { 1 };
                    for i in first..=SAMPLES_PER_ELEMENT {
                        let t = i as f64 / SAMPLES_PER_ELEMENT as f64;
                        let (t2, t3) = (t * t, t * t * t);
                        let w = (2.0 * t3 - 3.0 * t2 + 1.0) * w0
                            + (t3 - 2.0 * t2 + t) * le * t0
                            + (-2.0 * t3 + 3.0 * t2) * w1
                            + (t3 - t2) * le * t1;
                        xs.push(x0 + t * le);
                        ph.push(w);
                        ms.push(mu);
                    }
                }
                let shape = ModeShape::new(xs, ph)?.with_mass(ms)?;
                Ok(GirderMode {
                    omega: lam.sqrt(),
                    shape,
                })
            })
            .collect()
    }
}

/// Element stiffness (bending + geometric from tension T) and consistent mass of a beam
/// element of length `l`, DOFs (w0, θ0, w1, θ1).
fn element_matrices(l: f64, ei: f64, mu: f64, t: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let (l2, l3) = (l * l, l * l * l);
    let kb = ei / l3;
    let kb = [
        [12.0 * kb, 6.0 * l * kb, -12.0 * kb, 6.0 * l * kb],
        [6.0 * l * kb, 4.0 * l2 * kb, -6.0 * l * kb, 2.0 * l2 * kb],
        [-12.0 * kb, -6.0 * l * kb, 12.0 * kb, -6.0 * l * kb],
        [6.0 * l * kb, 2.0 * l2 * kb, -6.0 * l * kb, 4.0 * l2 * kb],
    ];
    let g = t / (30.0 * l);
    let kg = [
        [36.0 * g, 3.0 * l * g, -36.0 * g, 3.0 * l * g],
        [3.0 * l * g, 4.0 * l2 * g, -3.0 * l * g, -l2 * g],
        [-36.0 * g, -3.0 * l * g, 36.0 * g, -3.0 * l * g],
        [3.0 * l * g, -l2 * g, -3.0 * l * g, 4.0 * l2 * g],
    ];
    let c = mu * l / 420.0;
    let me = [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
    ];
    let mut ke = [[0.0; 4]; 4];
    for a in 0..4 {
        for b in 0..4 {
            ke[a][b] = kb[a][b] + kg[a][b];
        }
    }
    (ke, me)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn single_span_matches_the_closed_form() {
        let (l, ei, m) = (300.0, 2.0e11, 2.0e4);
        let g = Girder::new(vec![l], &[ei], &[m], 0.0)
            .unwrap()
            .with_elements(80)
            .unwrap();
        let modes = g.modes(5).unwrap();
        for (i, md) in modes.iter().enumerate() {
            let k = (i + 1) as f64 * PI / l;
            assert_relative_eq!(md.omega, k * k * (ei / m).sqrt(), max_relative = 1e-5);
            // The shape is the sine, up to its scale (the grid need not hit the crest).
            let sh = &md.shape;
            let sines: Vec<f64> = sh.x().iter().map(|x| (k * x).sin()).collect();
            let scale = sh.phi().iter().zip(&sines).map(|(p, s)| p * s).sum::<f64>()
                / sines.iter().map(|s| s * s).sum::<f64>();
            for (p, s) in sh.phi().iter().zip(&sines) {
                assert!((p - scale * s).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn tension_adds_the_string_term_and_a_slack_beam_is_a_string() {
        let (l, m, t) = (1000.0, 2.5e4, 3.0e8);
        let ei = 1.0e10;
        let g = Girder::new(vec![l], &[ei], &[m], t)
            .unwrap()
            .with_elements(60)
            .unwrap();
        for (i, md) in g.modes(4).unwrap().iter().enumerate() {
            let k = (i + 1) as f64 * PI / l;
            let exact = ((k.powi(4) * ei + k * k * t) / m).sqrt();
            assert_relative_eq!(md.omega, exact, max_relative = 1e-6);
        }
        // EI → 0: the tensioned string ω_n = (nπ/L) √(T/m).
        let g = Girder::new(vec![l], &[1.0], &[m], t)
            .unwrap()
            .with_elements(80)
            .unwrap();
        for (i, md) in g.modes(3).unwrap().iter().enumerate() {
            let exact = (i + 1) as f64 * PI / l * (t / m).sqrt();
            assert_relative_eq!(md.omega, exact, max_relative = 1e-4);
        }
    }

    #[test]
    fn two_equal_spans_have_the_single_span_mode_first() {
        // Antisymmetric mode: no moment over the middle support, so each span vibrates as a
        // simply supported beam; the symmetric one is the clamped–pinned span (λL = 3.9266).
        let (l, ei, m) = (200.0, 5.0e10, 1.5e4);
        let g = Girder::new(vec![l, l], &[ei], &[m], 0.0)
            .unwrap()
            .with_elements(80)
            .unwrap();
        let modes = g.modes(2).unwrap();
        let k1 = PI / l;
        assert_relative_eq!(
            modes[0].omega,
            k1 * k1 * (ei / m).sqrt(),
            max_relative = 1e-6
        );
        let k2 = 3.926_602_312_047_919 / l;
        assert_relative_eq!(
            modes[1].omega,
            k2 * k2 * (ei / m).sqrt(),
            max_relative = 1e-6
        );
        // Zero deflection at the supports.
        let sh = &modes[1].shape;
        let mid = sh.x().iter().position(|&x| (x - l).abs() < 1e-9).unwrap();
        assert!(sh.phi()[mid].abs() < 1e-12);
    }

    #[test]
    fn bad_girders_are_refused() {
        assert!(Girder::new(vec![], &[1.0], &[1.0], 0.0).is_err());
        assert!(Girder::new(vec![100.0, -1.0], &[1.0], &[1.0], 0.0).is_err());
        let e = Girder::new(vec![100.0, 200.0], &[1.0, 2.0, 3.0], &[1.0], 0.0).unwrap_err();
        assert!(e.to_string().contains("3 values for 2 spans"), "{e}");
        assert!(Girder::new(vec![100.0], &[0.0], &[1.0], 0.0).is_err());
        assert!(Girder::new(vec![100.0], &[1.0], &[1.0], -5.0).is_err());
        let g = Girder::new(vec![100.0, 100.0], &[1.0], &[1.0], 0.0).unwrap();
        assert!(g.clone().with_elements(3).is_err());
        assert!(g.modes(0).is_err());
        let g = g.with_elements(8).unwrap();
        assert!(g
            .modes(1000)
            .unwrap_err()
            .to_string()
            .contains("degrees of freedom"));
    }
}
