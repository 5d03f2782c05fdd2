//! Vertical mode shapes of a flexible deck (paper Eqs. 2–4): validation, normalisation to
//! max |φ| = 1, quadrature on the shape's own (possibly uneven) x grid, the span averages
//! that turn a sectional H1*(A) into the mode's H̄(a) (Eq. 10b), and Euler–Bernoulli girder
//! finite elements for preliminary mode shapes.
//!
//! Conventions: x in metres along the deck (all spans, one grid); φ dimensionless and
//! normalised so that max |φ| = 1, so that the amplitude a of the generalised coordinate
//! (over D) is the deck's peak amplitude A_max; masses per unit length in kg/m.

pub mod girder;
mod quadrature;
pub mod resample;
mod span;

pub use quadrature::quadrature_weights;
pub use span::{SpanAverage, SpanDistribution};

use crate::error::{Error, Result};

/// Fewest points a mode shape may have: the quadrature needs three.
pub const MIN_SHAPE_POINTS: usize = 3;

/// A vertical mode shape φ(x) sampled on its own grid, normalised to max |φ| = 1, with
/// optionally the deck mass per unit length m(x) on the same grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShape {
    x: Vec<f64>,
    phi: Vec<f64>,
    mass: Option<Vec<f64>>,
    weights: Vec<f64>,
    scale: f64,
    /// The sub-intervals of [`Self::resampled`], decided once from the points as given
    /// (scaled to their largest |φ| = 1): rescaled to a spline's top, a coarse shape's
    /// steps shrink and it was taken for a fine one.
    subdivisions: Option<usize>,
    /// The spline's largest |φ| over the largest given point's (1 for a fine shape).
    spline_top: f64,
}

fn bad(problem: String) -> Error {
    Error::BadModeShape { problem }
}

/// Two points given at the same x with different values (indices as given, 0-based): a
/// discontinuous shape, not an export quirk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RepeatedPoint {
    /// The point kept (the first of the two in the given order).
    pub first: usize,
    /// The point that disagrees with it.
    pub second: usize,
    /// Their φ agree (within [`REPEATED_POINT_TOLERANCE`]) and their masses do not.
    pub in_mass: bool,
}

/// Largest rise of a coarse shape's spline above its largest given point that is accepted
/// (×1.5): beyond it the points do not fix the shape, and the amplitude at its largest
/// deflection would rest on the spline alone (4 points at x = 0, 0.001, 100, 100.001 rose
/// 24 000 times above them). [`crate::study::bridge::SPLINE_TOP_WARN`] warns from 5 %.
pub const MAX_SPLINE_TOP: f64 = 1.5;

/// How far apart two values given at one x may be and still be one node written twice, as a
/// share of the column's largest magnitude: 1e-3, the rounding of an export to 4 significant
/// digits (±1 in the 4th digit of values near the top, which element-wise exports of one
/// node show; at 1e-9 such a file was refused). A larger difference is a discontinuous shape
/// (or mass), not rounding; a difference within it moves the span integrals by less than it.
pub const REPEATED_POINT_TOLERANCE: f64 = 1e-3;

/// The points of a shape as an FE program writes them, in the order to use: sorted by x
/// (stable, so the given order decides among equal x), a repeated x kept once (its first
/// point) when its φ, and its `mass` if given, agree to [`REPEATED_POINT_TOLERANCE`] of
/// their column's largest magnitude. Returns the indices kept; a repeated x whose values
/// differ more is a [`RepeatedPoint`]. [`ModeShape::new`] applies it, and the command line
/// applies it to a file's rows (mass column included) to name lines.
pub fn merged_order(
    x: &[f64],
    phi: &[f64],
    mass: Option<&[f64]>,
) -> std::result::Result<Vec<usize>, RepeatedPoint> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&i, &j| x[i].total_cmp(&x[j]));
    let largest = |c: &[f64]| c.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    // (1 + 1e-9): a last-digit difference of exactly 1e-3 (1 and 0.999) is 1.0000000000000009e-3
    // in binary.
    let big = largest(phi) * (1.0 + 1e-9);
    let heavy = mass.map_or(0.0, largest) * (1.0 + 1e-9);
    let mut kept: Vec<usize> = Vec::with_capacity(order.len());
    for i in order {
        if let Some(&j) = kept.last().filter(|&&j| x[j] == x[i]) {
            let phi_differs = (phi[i] - phi[j]).abs() > REPEATED_POINT_TOLERANCE * big;
            let mass_differs =
                mass.is_some_and(|m| (m[i] - m[j]).abs() > REPEATED_POINT_TOLERANCE * heavy);
            if phi_differs || mass_differs {
                return Err(RepeatedPoint {
                    first: j,
                    second: i,
                    in_mass: !phi_differs,
                });
            }
            continue;
        }
        kept.push(i);
    }
    Ok(kept)
}

impl ModeShape {
    /// A mode shape through the points (`x[i]`, `phi[i]`), as an FE program exports them:
    /// x and φ finite, at least [`MIN_SHAPE_POINTS`] distinct x, in any order (the points
    /// are sorted by x; a shape written from the far end is the same shape). A node written
    /// twice (where two elements meet) is one point when its φ agree to
    /// [`REPEATED_POINT_TOLERANCE`] of max |φ| (the rounding of a 4-digit export); two φ at
    /// one x that differ more are a discontinuous shape and refused. Any sign and scale:
    /// φ is divided by its value of largest magnitude (so the largest value becomes +1). Only
    /// ratios of x enter the answers (any length unit).
    pub fn new(x: Vec<f64>, phi: Vec<f64>) -> Result<Self> {
        if x.len() != phi.len() {
            return Err(bad(format!(
                "{} x values but {} φ values",
                x.len(),
                phi.len()
            )));
        }
        for (i, (&xi, &pi)) in x.iter().zip(&phi).enumerate() {
            if !xi.is_finite() {
                return Err(bad(format!("x = {xi} (point {}) is not finite", i + 1)));
            }
            if !pi.is_finite() {
                return Err(bad(format!("φ = {pi} (point {}) is not finite", i + 1)));
            }
        }
        let (x, phi) = if x.windows(2).all(|w| w[1] > w[0]) {
            (x, phi)
        } else {
            let kept = merged_order(&x, &phi, None).map_err(|r| {
                let big = phi.iter().fold(0.0f64, |m, p| m.max(p.abs()));
                bad(format!(
                    "x = {} is given twice with different φ: {} (point {}) and {} (point {}), {:.2} % of max |φ| apart, more than the {} % of an export's rounding; a mode shape is continuous",
                    x[r.second],
                    phi[r.first],
                    r.first + 1,
                    phi[r.second],
                    r.second + 1,
                    100.0 * (phi[r.second] - phi[r.first]).abs() / big,
                    100.0 * REPEATED_POINT_TOLERANCE
                ))
            })?;
            (
                kept.iter().map(|&i| x[i]).collect(),
                kept.iter().map(|&i| phi[i]).collect(),
            )
        };
        if x.len() < MIN_SHAPE_POINTS {
            return Err(bad(format!(
                "has {} distinct point(s); a mode shape needs at least {MIN_SHAPE_POINTS}",
                x.len()
            )));
        }
        let peak = phi
            .iter()
            .copied()
            .max_by(|a, b| a.abs().total_cmp(&b.abs()))
            .unwrap_or(0.0);
        if peak == 0.0 {
            return Err(bad("φ is zero everywhere".into()));
        }
        let mut phi: Vec<f64> = phi.iter().map(|p| p / peak).collect();
        // A coarse shape's largest deflection lies on its spline, between the points when
        // no point sits on the antinode: A is the amplitude there (10 points of a half sine
        // put their largest at sin 80° = 0.985, and every amplitude 1.5 % low).
        let mut scale = peak;
        let subdivisions = resample::subdivisions(&phi);
        let mut spline_top = 1.0f64;
        if let Some(k) = subdivisions {
            let (_, fine) = resample::resampled_in(&x, &phi, k);
            spline_top = fine.iter().fold(1.0f64, |m, p| m.max(p.abs()));
            if spline_top > MAX_SPLINE_TOP {
                return Err(bad(format!(
                    "the natural cubic spline through its points rises {:.0} % above the largest of them: the points are too far apart (or too unevenly spaced) to fix the shape between them; give the shape at more points",
                    100.0 * (spline_top - 1.0)
                )));
            }
            phi.iter_mut().for_each(|p| *p /= spline_top);
            scale *= spline_top;
        }
        let weights = quadrature_weights(&x);
        Ok(Self {
            x,
            phi,
            mass: None,
            weights,
            scale,
            subdivisions,
            spline_top,
        })
    }

    /// The same shape with a mass per unit length m(x) (kg/m, positive and finite) at each
    /// point, for a deck whose mass varies along the span (Eq. 4a).
    pub fn with_mass(mut self, mass: Vec<f64>) -> Result<Self> {
        if mass.len() != self.x.len() {
            return Err(bad(format!(
                "{} mass values for {} points",
                mass.len(),
                self.x.len()
            )));
        }
        if let Some((i, m)) = mass
            .iter()
            .enumerate()
            .find(|(_, m)| !(m.is_finite() && **m > 0.0))
        {
            return Err(bad(format!(
                "mass {m} kg/m (point {}) must be positive and finite",
                i + 1
            )));
        }
        self.mass = Some(mass);
        Ok(self)
    }

    /// Grid x (m).
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// φ, normalised to max |φ| = 1 over the deck: at its points, or on its spline for a
    /// coarse shape ([`Self::resampled`]), whose points then stay a little below 1 where
    /// none sits on the largest deflection.
    pub fn phi(&self) -> &[f64] {
        &self.phi
    }

    /// The mass per unit length at each point, if given.
    pub fn mass(&self) -> Option<&[f64]> {
        self.mass.as_deref()
    }

    /// The value the input φ was divided by (its entry of largest magnitude).
    pub fn input_scale(&self) -> f64 {
        self.scale
    }

    /// Quadrature weights on the grid ([`quadrature_weights`]): ∫ f dx ≈ Σ w_i f(x_i).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Deck length covered by the grid, m.
    pub fn length(&self) -> f64 {
        self.x[self.x.len() - 1] - self.x[0]
    }

    /// ∫ f(φ(x)) dx over the deck with the shape's quadrature.
    pub fn integral(&self, f: impl Fn(f64) -> f64) -> f64 {
        self.weights
            .iter()
            .zip(&self.phi)
            .map(|(w, &p)| w * f(p))
            .sum()
    }

    /// ∫ f(φ(x)) dx over the deck as the span averages take it: on the spline of a
    /// coarse shape ([`Self::resampled`]), else over its points.
    fn deck_integral(&self, f: impl Fn(f64) -> f64) -> f64 {
        match self.resampled() {
            Some(fine) => fine.integral(f),
            None => self.integral(f),
        }
    }

    /// ∫ φ² dx (m), φ normalised to max |φ| = 1 (on the spline of a coarse shape, as the
    /// span averages: 4 points of a half sine summed as they are gave λ_vdP = 1.000, their
    /// spline 1.002).
    pub fn phi2_integral(&self) -> f64 {
        self.deck_integral(|p| p * p)
    }

    /// ∫ φ⁴ dx (m), as [`Self::phi2_integral`].
    pub fn phi4_integral(&self) -> f64 {
        self.deck_integral(|p| p * p * p * p)
    }

    /// Modal mass M = ∫ m φ² dx (kg, Eq. 4a) of the mass column, if given.
    pub fn modal_mass(&self) -> Option<f64> {
        self.mass.as_ref().map(|m| {
            self.weights
                .iter()
                .zip(&self.phi)
                .zip(m)
                .map(|((w, p), mi)| w * mi * p * p)
                .sum()
        })
    }

    /// The equivalent mass per unit length m_eq = M / ∫φ² (kg/m) of the mass column, if
    /// given: the m of the Scruton number of this mode (docs/model.md, "Flexible bridge").
    pub fn equivalent_mass(&self) -> Option<f64> {
        // Over the same points as the modal mass: a φ²-weighted mean of the mass column.
        self.modal_mass().map(|m| m / self.integral(|p| p * p))
    }

    /// The equivalent mass per unit length m_eq = M / ∫φ_given² dx (kg/m) from the modal
    /// (generalised) mass M = ∫ m φ_given² dx of the shape *as given*, before it was divided
    /// by [`Self::input_scale`], as an FE program reports the two together (M = 1 for a
    /// mass-normalised export). m_eq does not depend on the normalisation; M does, as the
    /// square of it: read against the shape scaled to max |φ| = 1, the M of an export whose
    /// largest φ is 2.5 gave an m_eq 6.25 times too large (an unconservative peak).
    ///
    /// ```
    /// use vivpeak::modes::ModeShape;
    /// // A half sine of amplitude 2.5 on 100 m, uniform m = 30 000 kg/m: M = m ∫φ² = m·2.5²·50.
    /// let x: Vec<f64> = (0..=2000).map(|i| 0.05 * i as f64).collect();
    /// let phi = x.iter().map(|&x| 2.5 * (std::f64::consts::PI * x / 100.0).sin()).collect();
    /// let shape = ModeShape::new(x, phi)?;
    /// let m_eq = shape.equivalent_mass_of_modal(30e3 * 2.5 * 2.5 * 50.0);
    /// assert!((m_eq / 30e3 - 1.0).abs() < 1e-6);
    /// # Ok::<(), vivpeak::Error>(())
    /// ```
    pub fn equivalent_mass_of_modal(&self, modal_mass: f64) -> f64 {
        modal_mass / (self.scale * self.scale * self.phi2_integral())
    }

    /// The van der Pol model's mode-shape correction factor λ_vdP = √(∫φ² / ∫φ⁴), which
    /// does not depend on the damping (√(4/3) for a sine).
    pub fn vdp_correction(&self) -> f64 {
        // Both integrals over one grid (a coarse shape is resampled once, not twice).
        let fine = self.resampled();
        let on = fine.as_ref().unwrap_or(self);
        (on.integral(|p| p * p) / on.integral(|p| p * p * p * p)).sqrt()
    }

    /// The φ²-weighted distribution of |φ| along the deck, from which every span average
    /// H̄(a) is computed (built once per mode): over the shape's own points, or over the
    /// [`Self::resampled`] shape when its points are far apart.
    pub fn distribution(&self) -> SpanDistribution {
        match self.resampled() {
            Some(fine) => SpanDistribution::new(&fine),
            None => SpanDistribution::new(self),
        }
    }

    /// The shape on a fine grid through the natural cubic spline of its points, when
    /// neighbouring points differ by more than [`resample::COARSE_STEP`] in φ (the span
    /// averages would not resolve H1* between them; see [`resample`]); `None` otherwise.
    /// φ keeps this shape's normalisation (its given points are kept; the spline may
    /// pass a little above 1 between them), so the masses and amplitudes refer to the
    /// same φ.
    pub fn resampled(&self) -> Option<ModeShape> {
        let (x, phi) = resample::resampled_in(&self.x, &self.phi, self.subdivisions?);
        let weights = quadrature_weights(&x);
        Some(ModeShape {
            x,
            phi,
            mass: None,
            weights,
            scale: self.scale,
            subdivisions: None,
            spline_top: 1.0,
        })
    }

    /// How far the spline of a coarse shape rises above its largest given point (1.02: 2 %;
    /// 1 for a fine shape). Far above 1 the points do not fix the shape between them.
    pub fn spline_top(&self) -> f64 {
        self.spline_top
    }

    /// The largest |Δφ| between neighbouring given points, φ scaled to their largest
    /// |φ| = 1 (what decides whether the shape is resampled, [`resample::COARSE_STEP`]).
    pub fn largest_step(&self) -> f64 {
        resample::largest_step(&self.phi) * self.spline_top
    }

    /// The points of [`Self::resampled`], without resampling (`None` for a fine shape).
    pub fn resampled_len(&self) -> Option<usize> {
        self.subdivisions.map(|k| (self.x.len() - 1) * k + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    fn sine(n: usize, len: f64, stretch: f64) -> ModeShape {
        // Uneven grid: x = L (u + stretch u(1−u)(0.5−u)) with u uniform.
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let u = i as f64 / (n - 1) as f64;
                len * (u + stretch * u * (1.0 - u) * (0.5 - u))
            })
            .collect();
        let phi = x.iter().map(|&x| -3.0 * (PI * x / len).sin()).collect();
        ModeShape::new(x, phi).unwrap()
    }

    #[test]
    fn normalises_any_sign_and_scale() {
        let m = sine(101, 100.0, 0.5);
        let max = m.phi().iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(max, 1.0);
        assert_eq!(m.input_scale(), -3.0);
    }

    #[test]
    fn sine_integrals_and_vdp_factor() {
        let m = sine(2001, 300.0, 0.8);
        assert_relative_eq!(m.phi2_integral(), 150.0, max_relative = 1e-9);
        assert_relative_eq!(m.phi4_integral(), 300.0 * 3.0 / 8.0, max_relative = 1e-9);
        assert!((m.vdp_correction() - (4.0f64 / 3.0).sqrt()).abs() < 1e-6);
    }

    #[test]
    fn equivalent_mass_of_a_uniform_deck_is_its_mass() {
        let m = sine(301, 100.0, 0.3);
        let n = m.x().len();
        let m = m.with_mass(vec![2.0e4; n]).unwrap();
        assert_relative_eq!(m.equivalent_mass().unwrap(), 2.0e4, max_relative = 1e-12);
    }

    /// FE exports: rows from the far end, nodes written twice where elements meet.
    #[test]
    fn reversed_and_duplicated_points_are_the_same_shape() {
        let plain = sine(101, 100.0, 0.0);
        let (x, p) = (plain.x().to_vec(), plain.phi().to_vec());
        let mut rx: Vec<f64> = x.iter().rev().copied().collect();
        let mut rp: Vec<f64> = p.iter().rev().copied().collect();
        for k in [10usize, 40, 70] {
            rx.insert(k, rx[k]);
            rp.insert(k, rp[k]);
        }
        let m = ModeShape::new(rx, rp).unwrap();
        assert_eq!(m.x(), plain.x());
        assert_eq!(m.phi(), plain.phi());
        assert_eq!(m.weights(), plain.weights());
    }

    /// A node written twice by an export rounded to 4 significant digits (±1 in the 4th
    /// digit of a value near the top, 1e-3 of max |φ|) is one node; 2e-3 apart is refused,
    /// with both values and the tolerance.
    #[test]
    fn a_node_written_twice_with_rounded_values_is_one_node() {
        let x = vec![0.0, 1.0, 2.0, 2.0, 3.0, 4.0];
        let m = ModeShape::new(x.clone(), vec![0.0, 0.6, 1.0, 0.999, 0.6, 0.0]).unwrap();
        assert_eq!(m.x(), &[0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m.phi()[2], 1.0);
        let e = ModeShape::new(x, vec![0.0, 0.6, 1.0, 0.998, 0.6, 0.0]).unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains(
                "1 (point 3) and 0.998 (point 4), 0.20 % of max |φ| apart, more than the 0.1 %"
            ),
            "{e}"
        );
        // The mass column alike: a step of the mass at a node is refused, a rounding is not.
        let order = merged_order(
            &[0.0, 1.0, 1.0, 2.0],
            &[0.0, 1.0, 1.0, 0.0],
            Some(&[2e4, 2e4, 2.001e4, 2e4]),
        );
        assert_eq!(order, Ok(vec![0, 1, 3]));
        let step = merged_order(
            &[0.0, 1.0, 1.0, 2.0],
            &[0.0, 1.0, 1.0, 0.0],
            Some(&[2e4, 2e4, 3e4, 3e4]),
        );
        assert_eq!(
            step,
            Err(RepeatedPoint {
                first: 1,
                second: 2,
                in_mass: true
            })
        );
    }

    #[test]
    fn bad_shapes_are_refused_with_the_reason() {
        let e = ModeShape::new(vec![0.0, 1.0], vec![0.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("at least 3"), "{e}");
        let e = ModeShape::new(vec![0.0, 1.0, 1.0, 2.0], vec![0.0, 1.0, 0.5, 0.0]).unwrap_err();
        assert!(
            e.to_string().contains("given twice with different φ"),
            "{e}"
        );
        assert!(
            e.to_string().contains("(point 2)") && e.to_string().contains("(point 3)"),
            "{e}"
        );
        let e = ModeShape::new(vec![0.0, 1.0, 1.0], vec![0.0, 1.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("2 distinct point(s)"), "{e}");
        let e = ModeShape::new(vec![0.0, 1.0, 2.0], vec![0.0, 0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("zero everywhere"), "{e}");
        let e = ModeShape::new(vec![0.0, f64::NAN, 2.0], vec![0.0, 1.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
        let ok = ModeShape::new(vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 0.0]).unwrap();
        assert!(ok.clone().with_mass(vec![1.0, -1.0, 1.0]).is_err());
        assert!(ok.with_mass(vec![1.0, 1.0]).is_err());
    }
}
