//! A bridge study through the library alone: Eq. 12 fitted to a family of H1*(A) curves,
//! the vertical modes of a continuous girder from finite elements, each mode's peak through
//! its shape (Eq. 10b), and the damping each mode needs to meet the code's limit.
//!
//! ```text
//! cargo run -p vivpeak --example bridge_study [FAMILY.csv]
//! ```
//!
//! The default family is the bundled synthetic B/D = 4 family (`examples/synthetic-b4`);
//! the deck is the cable-stayed bridge of the paper's Sec. 5.3 (B = 24 m, D = 6 m, spans
//! 100 + 100 + 300 + 1088 + 300 + 100 + 100 m): the frequencies and equivalent masses of its
//! first five vertical modes are the paper's Table 2, their shapes those of a continuous
//! girder pinned at the towers and piers (the paper's finite-element shapes are not
//! published; `examples/cable-stayed` does the same from a case file).

use std::error::Error;
use std::path::{Path, PathBuf};
use vivpeak::aero::{Curve, Family};
use vivpeak::modes::girder::Girder;
use vivpeak::section::{Air, Section};
use vivpeak::study::{AeroData, Bridge, BridgeMode, BridgeStudy, Limit, Models};

/// Reads a family CSV (`ur,amplitude,h1`, `#` comments) into curves, one per Ur.
fn read_family(path: &Path) -> Result<Family, Box<dyn Error>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows: Vec<(f64, f64, f64)> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("ur") {
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{}: line {}: {e}", path.display(), n + 1))?;
        let [ur, a, h] = v[..] else {
            return Err(format!("{}: line {}: want ur,amplitude,h1", path.display(), n + 1).into());
        };
        rows.push((ur, a, h));
    }
    let mut urs: Vec<f64> = rows.iter().map(|r| r.0).collect();
    urs.sort_by(f64::total_cmp);
    urs.dedup();
    let curves = urs
        .iter()
        .map(|&ur| {
            let (a, h): (Vec<f64>, Vec<f64>) = rows
                .iter()
                .filter(|r| r.0 == ur)
                .map(|r| (r.1, r.2))
                .unzip();
            Curve::new(ur, a, h)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Family::new(curves)?)
}

/// What [`study`] gives: the deck, the air, the models, the bridge and its assessment.
type Study = (Section, Air, Models, Bridge, BridgeStudy);

/// ω (rad/s) and m_eq (kg/m) of the first five vertical modes, the paper's Table 2.
const TABLE_2: [(f64, f64); 5] = [
    (1.245, 30.70e3),
    (1.519, 31.11e3),
    (2.149, 33.60e3),
    (2.530, 35.41e3),
    (2.837, 38.92e3),
];

/// The study: the deck, the models fitted to `family`, five modes (Table 2 on girder
/// shapes), three damping ratios, the code's limit (JTG/T 3360-01-2018, 0.04/f m).
fn study(family: Family) -> Result<Study, Box<dyn Error>> {
    let section = Section::new(24.0, 6.0)?;
    let air = Air::new(1.225)?;
    let models = Models::build(&AeroData::from_family(family), &section)?;
    let spans = vec![100.0, 100.0, 300.0, 1088.0, 300.0, 100.0, 100.0];
    let girder = Girder::new(spans, &[2.0e12], &[30.7e3], 0.0)?.with_elements(150)?;
    let modes = girder
        .modes(5)?
        .into_iter()
        .zip(TABLE_2)
        .enumerate()
        .map(|(i, (m, (omega, mass)))| BridgeMode {
            omega,
            mass,
            ..BridgeMode::from_girder_mode(i + 1, m)
        })
        .collect();
    let bridge = Bridge::new(modes, vec![0.003, 0.005, 0.01], Limit::Code)?;
    let result = bridge.assess(&models, &air, &section)?;
    Ok((section, air, models, bridge, result))
}

/// The designer's table of `result`.
fn table(result: &BridgeStudy) -> String {
    let opt = |v: Option<f64>, d: usize| v.map_or("—".to_string(), |x| format!("{x:.d$}"));
    let mut out = format!(
        "{:<7} {:>7} {:>9} {:>6} {:>6} {:>7} {:>8} {:>8} {:>8} {:>5} {:>9}\n",
        "mode",
        "f (Hz)",
        "m (kg/m)",
        "ξ0 %",
        "Sc",
        "A/D",
        "y (m)",
        "a (m/s²)",
        "limit m",
        "pass",
        "ξ0 req %"
    );
    for r in &result.rows {
        out.push_str(&format!(
            "{:<7} {:>7.4} {:>9.0} {:>6.2} {:>6.2} {:>7} {:>8} {:>8} {:>8.4} {:>5} {:>9}\n",
            r.name,
            r.frequency_hz,
            r.mass,
            100.0 * r.damping,
            r.scruton,
            opt(r.amax, 4),
            opt(r.amax_m, 4),
            opt(r.acceleration, 3),
            r.allowable_m,
            r.passes.map_or("—", |p| if p { "yes" } else { "NO" }),
            opt(r.damping_required.map(|x| 100.0 * x), 3),
        ));
    }
    out
}

fn default_family() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/synthetic-b4/family.csv")
}

fn main() -> Result<(), Box<dyn Error>> {
    let path = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(default_family);
    let (_, _, models, _, result) = study(read_family(&path)?)?;
    if let Some((_, Some(fit))) = &models.envelope {
        let e = &fit.envelope;
        println!(
            "Eq. 12 fitted to the upper boundary of {} (RMS ΔH1* = {:.3}): P0 = {:.4}, {} terms",
            path.display(),
            fit.rms_h1,
            e.p0(),
            e.terms().len()
        );
    }
    print!("{}", table(&result));
    for w in &result.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_study_answers_every_mode_and_its_required_damping_meets_the_limit() {
        let (section, air, models, bridge, result) =
            study(read_family(&default_family()).unwrap()).unwrap();
        assert_eq!(result.rows.len(), 5 * 3);
        let text = table(&result);
        assert_eq!(text.lines().count(), 1 + 15, "{text}");
        for r in &result.rows {
            // Every mode has a finite answer and a damping requirement.
            let (a, need) = (r.amax.unwrap(), r.damping_required.unwrap());
            assert!(
                a.is_finite() && a >= 0.0 && need.is_finite() && need >= 0.0,
                "{r:?}"
            );
            // The code's limit, 0.04/f m.
            assert!((r.allowable_m - 0.04 / r.frequency_hz).abs() < 1e-12);
            assert_eq!(r.passes, Some(r.amax_m.unwrap() <= r.allowable_m));
        }
        // At the damping it reports as required, each mode's peak is the limit: the inverse
        // computed by re-assessing, not by the same formula.
        for (k, mode) in bridge.modes.iter().enumerate() {
            let need = result.rows[3 * k].damping_required.unwrap();
            if need <= 0.0 {
                continue;
            }
            let again = Bridge::new(vec![mode.clone()], vec![need], Limit::Code)
                .unwrap()
                .assess(&models, &air, &section)
                .unwrap();
            let r = &again.rows[0];
            let rel = (r.amax_m.unwrap() - r.allowable_m).abs() / r.allowable_m;
            assert!(
                rel < 1e-4,
                "{}: {} m against {} m",
                r.name,
                r.amax_m.unwrap(),
                r.allowable_m
            );
        }
    }
}
