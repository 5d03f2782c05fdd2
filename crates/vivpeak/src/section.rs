//! Air, deck section and structure; the Scruton number and the reduced wind speed
//! (paper Sec. 2, notation of `docs/model.md`).
//!
//! Conventions: SI units; `K = ω0 D / U` and `Ur = U / (f0 D) = 2π / K` are based on the
//! depth D; `Sc = 4π m ξ0 / (ρ B D)` uses B·D.

use crate::error::{non_negative, positive, Result};
use std::f64::consts::PI;

/// Standard air density at sea level, kg/m³.
pub const STANDARD_AIR_DENSITY: f64 = 1.225;

/// The air the deck sits in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Air {
    /// Density ρ, kg/m³.
    pub density: f64,
}

impl Air {
    /// Air of density `density` (kg/m³), which must be positive.
    pub fn new(density: f64) -> Result<Self> {
        Ok(Self {
            density: positive("air density ρ", density)?,
        })
    }
}

impl Default for Air {
    fn default() -> Self {
        Self {
            density: STANDARD_AIR_DENSITY,
        }
    }
}

/// The deck cross-section: width B and depth D (m), and optionally its Strouhal number
/// St = f_s D / U.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Width B, m.
    pub width: f64,
    /// Depth D, m. H1*, K, Ur and A = y/D are all based on D.
    pub depth: f64,
    /// Strouhal number based on D, if known.
    pub strouhal: Option<f64>,
}

impl Section {
    /// A section of width `width` and depth `depth` (m), both positive.
    pub fn new(width: f64, depth: f64) -> Result<Self> {
        let (width, depth) = (positive("width B", width)?, positive("depth D", depth)?);
        // Every formula takes B·D, B/D and D² (Sc = 4πmξ0/(ρBD), level = Sc·B/(2πD)): each
        // must be a normal number, or the answers would be inf or 0 from rounding alone.
        for (what, v) in [
            ("width × depth", width * depth),
            ("width / depth", width / depth),
            ("depth / width", depth / width),
            ("depth²", depth * depth),
        ] {
            if !(v.is_normal() && v < 1e150) {
                return Err(crate::error::Error::InvalidInput(format!(
                    "the section B = {width:e} m, D = {depth:e} m: {what} = {v:e} overflows or \
                     underflows (deck dimensions are metres, e.g. B = 30, D = 3)"
                )));
            }
        }
        Ok(Self {
            width,
            depth,
            strouhal: None,
        })
    }

    /// What looks wrong in the section's sizes, as warnings (the answers are still given):
    /// an aspect ratio B/D outside 0.5–30 (decks are 3–15, section models of them the same),
    /// a depth above 20 m (a deck, not a tower) or below 5 mm (a section model's D is
    /// centimetres): most often a unit slip, such as a depth in mm (`depth = 3000` passed as
    /// B/D = 0.01).
    pub fn plausibility_warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let ratio = self.width / self.depth;
        if !(0.5..=30.0).contains(&ratio) {
            out.push(format!(
                "the section's B/D = {} (B = {} m, D = {} m) is outside 0.5 to 30, where bridge decks and their section models lie: check the units of width and depth (metres)",
                crate::study::digits::sig(ratio, 3),
                self.width,
                self.depth
            ));
        }
        if self.depth > 20.0 {
            out.push(format!(
                "the section's depth D = {} m is more than 20 m, deeper than any bridge deck: is it in mm?",
                self.depth
            ));
        } else if self.depth < 0.005 {
            out.push(format!(
                "the section's depth D = {} m is less than 5 mm, shallower than any section model: is it in km, or in m where mm were meant?",
                self.depth
            ));
        }
        out
    }

    /// The same section with a Strouhal number (positive).
    pub fn with_strouhal(mut self, strouhal: f64) -> Result<Self> {
        self.strouhal = Some(positive("Strouhal number", strouhal)?);
        Ok(self)
    }

    /// The level that H1* must fall to for a steady amplitude: `Sc·B/(2πD)` (Eq. 11).
    /// It equals `2 m ξ0 / (ρ D²)`.
    #[inline]
    pub fn damping_level(&self, scruton: f64) -> f64 {
        scruton * self.width / (2.0 * PI * self.depth)
    }

    /// The Scruton number whose damping level (Eq. 11) is `h`: the inverse of
    /// [`Section::damping_level`].
    #[inline]
    pub fn scruton_at_level(&self, h: f64) -> f64 {
        h * 2.0 * PI * self.depth / self.width
    }

    /// Reduced wind speed Ur = U / (f0 D) at wind speed `u` (m/s) and frequency `f0` (Hz).
    pub fn reduced_speed(&self, u: f64, f0: f64) -> f64 {
        u / (f0 * self.depth)
    }

    /// Wind speed U = Ur f0 D (m/s) at reduced speed `ur` and frequency `f0` (Hz).
    pub fn wind_speed(&self, ur: f64, f0: f64) -> f64 {
        ur * f0 * self.depth
    }

    /// The reduced speed at which the shedding frequency St·U/D equals f0: Ur = 1/St.
    pub fn lock_in_reduced_speed(&self) -> Option<f64> {
        self.strouhal.map(|st| 1.0 / st)
    }
}

/// Reduced frequency K = 2π / Ur (D-based).
#[inline]
pub fn reduced_frequency(ur: f64) -> f64 {
    2.0 * PI / ur
}

/// Reduced speed Ur = 2π / K (D-based).
#[inline]
pub fn reduced_speed_from_frequency(k: f64) -> f64 {
    2.0 * PI / k
}

/// A one-degree-of-freedom structure: mass per unit span m (kg/m), natural circular
/// frequency ω0 (rad/s) and still-air damping ratio ξ0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Structure {
    /// Mass per unit span m, kg/m (for a flexible bridge: the mode's equivalent mass per unit length).
    pub mass: f64,
    /// Natural circular frequency ω0, rad/s.
    pub omega: f64,
    /// Mechanical damping ratio ξ0 (still air).
    pub damping: f64,
}

impl Structure {
    /// A structure from its circular frequency ω0 (rad/s). Mass and ω0 must be positive,
    /// the damping ratio non-negative.
    pub fn new(mass: f64, omega: f64, damping: f64) -> Result<Self> {
        Ok(Self {
            mass: positive("mass m", mass)?,
            omega: positive("circular frequency ω0", omega)?,
            damping: non_negative("damping ratio ξ0", damping)?,
        })
    }

    /// A structure from its natural frequency f0 in Hz.
    pub fn from_frequency(mass: f64, frequency_hz: f64, damping: f64) -> Result<Self> {
        positive("frequency f0", frequency_hz)?;
        Self::new(mass, 2.0 * PI * frequency_hz, damping)
    }

    /// Natural frequency f0 = ω0 / 2π, Hz.
    pub fn frequency(&self) -> f64 {
        self.omega / (2.0 * PI)
    }

    /// Scruton number Sc = 4π m ξ0 / (ρ B D).
    pub fn scruton(&self, air: &Air, section: &Section) -> f64 {
        scruton(self.mass, self.damping, air, section)
    }

    /// Reduced frequency K = ω0 D / U at wind speed `u`.
    pub fn reduced_frequency(&self, section: &Section, u: f64) -> f64 {
        self.omega * section.depth / u
    }
}

/// The largest structural damping ratio ξ0 accepted: a bridge deck's is a few tenths of a
/// per cent, and 0.2 is 20 %, which no deck has; a ratio this large is a percentage typed
/// as a ratio (0.5 for 0.5 %), and every answer would be wrong by a factor of 100.
pub const MAX_DAMPING_RATIO: f64 = 0.2;

/// A structural damping ratio above which the answer is computed with a warning (5 %: a
/// deck with a tuned damper may reach a few per cent, a bare deck does not).
pub const PLAUSIBLE_DAMPING_RATIO: f64 = 0.05;

/// A ratio in per cent, to the digits it was given with (100 × 0.07 is 7.000000000000001).
fn percent(xi: f64) -> f64 {
    (100.0 * xi * 1e9).round() / 1e9
}

/// Checks a structural damping ratio ξ0 (a ratio, not a percentage): `Err` with the reason
/// when it is not finite, not positive, or at least [`MAX_DAMPING_RATIO`] (with how to
/// write it as a ratio); `Ok(Some(warning))` above [`PLAUSIBLE_DAMPING_RATIO`].
///
/// ```
/// use vivpeak::section::check_damping_ratio;
/// assert_eq!(check_damping_ratio(0.005), Ok(None));
/// assert!(check_damping_ratio(0.5).unwrap_err().contains("0.005"));
/// assert!(check_damping_ratio(0.08).unwrap().is_some());
/// ```
pub fn check_damping_ratio(xi: f64) -> std::result::Result<Option<String>, String> {
    if !(xi.is_finite() && xi > 0.0) {
        return Err(format!(
            "must be a positive damping ratio (e.g. 0.005 for 0.5 %), got {xi}"
        ));
    }
    if xi >= MAX_DAMPING_RATIO {
        return Err(format!(
            "{xi} is a damping ratio of {} %: a ratio, not a percentage, is wanted (0.5 % is 0.005); ratios from {MAX_DAMPING_RATIO} up are refused",
            percent(xi)
        ));
    }
    Ok((xi > PLAUSIBLE_DAMPING_RATIO).then(|| {
        format!(
            "a damping ratio of {xi} is {} % of critical, more than a bridge deck has without dampers: check that it is a ratio (0.5 % is 0.005)",
            percent(xi)
        )
    }))
}

/// Scruton number Sc = 4π m ξ0 / (ρ B D).
#[inline]
pub fn scruton(mass: f64, damping: f64, air: &Air, section: &Section) -> f64 {
    4.0 * PI * mass * damping / (air.density * section.width * section.depth)
}

/// Damping ratio ξ0 = Sc ρ B D / (4π m) that gives Scruton number `sc` at mass `mass`.
#[inline]
pub fn damping_for_scruton(sc: f64, mass: f64, air: &Air, section: &Section) -> f64 {
    sc * air.density * section.width * section.depth / (4.0 * PI * mass)
}

/// Aerodynamic damping ratio ξ_aero = −ρ D² H1* / (2m) (Sec. 2 of the paper).
#[inline]
pub fn aerodynamic_damping_ratio(h1: f64, mass: f64, air: &Air, section: &Section) -> f64 {
    -air.density * section.depth * section.depth * h1 / (2.0 * mass)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Sec. 5.2: the slotted box deck of [38], m = 50.45 kg/m, B = 1.70 m, D = 0.175 m,
    /// ξ0 = 0.26 % and 0.45 %, gives Sc = 4.5 and 7.8 (to the paper's two digits; the
    /// paper does not give ρ: standard air).
    #[test]
    fn the_slotted_box_scruton_numbers_of_sec_5_2() {
        let s = Section::new(1.70, 0.175).unwrap();
        let air = Air::new(1.225).unwrap();
        for (xi, sc) in [(0.0026, 4.5), (0.0045, 7.8)] {
            let got = scruton(50.45, xi, &air, &s);
            assert!(
                (got - sc).abs() <= 0.05,
                "ξ0 = {xi}: Sc = {got}, paper {sc}"
            );
        }
    }

    #[test]
    fn marra_scruton_numbers_come_out_of_the_set_up() {
        // Marra et al. 2015 rows (data/marra2015_peaks.csv): m, ξ0, ρ → Sc.
        let s = Section::new(0.3, 0.075).unwrap();
        let rows = [
            (6.99, 0.00058, 1.19, 1.9),
            (7.19, 0.0065, 1.22, 21.7),
            (7.19, 0.0234, 1.22, 78.1),
        ];
        for (m, xi, rho, sc) in rows {
            let got = scruton(m, xi, &Air::new(rho).unwrap(), &s);
            assert_relative_eq!(got, sc, max_relative = 0.03);
        }
    }

    #[test]
    fn damping_level_is_2m_xi_over_rho_d2() {
        let air = Air::new(1.22).unwrap();
        let s = Section::new(0.3, 0.075).unwrap();
        let st = Structure::new(7.19, 49.5, 0.0065).unwrap();
        let direct = 2.0 * st.mass * st.damping / (air.density * s.depth * s.depth);
        assert_relative_eq!(
            s.damping_level(st.scruton(&air, &s)),
            direct,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            s.scruton_at_level(direct),
            st.scruton(&air, &s),
            max_relative = 1e-14
        );
        let xi = damping_for_scruton(st.scruton(&air, &s), st.mass, &air, &s);
        assert_relative_eq!(xi, st.damping, max_relative = 1e-14);
    }

    #[test]
    fn reduced_speed_and_frequency_are_inverse() {
        let s = Section::new(0.3, 0.075).unwrap();
        assert_relative_eq!(reduced_speed_from_frequency(reduced_frequency(8.14)), 8.14);
        let u = s.wind_speed(8.14, 7.88);
        assert_relative_eq!(s.reduced_speed(u, 7.88), 8.14, max_relative = 1e-14);
        let st = Structure::from_frequency(7.0, 7.88, 0.001).unwrap();
        assert_relative_eq!(
            st.reduced_frequency(&s, u),
            reduced_frequency(8.14),
            max_relative = 1e-12
        );
    }

    #[test]
    fn nonsense_is_refused() {
        assert!(Section::new(0.0, 0.1).is_err());
        assert!(Section::new(0.3, -0.1).is_err());
        assert!(Section::new(f64::NAN, 0.1).is_err());
        assert!(Structure::new(-1.0, 1.0, 0.01).is_err());
        assert!(Structure::new(1.0, 1.0, -0.01).is_err());
        assert!(Structure::new(1.0, f64::INFINITY, 0.01).is_err());
        assert!(Air::new(0.0).is_err());
    }
}
