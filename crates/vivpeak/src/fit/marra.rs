//! The Marra et al. (2015) peak amplitudes of a B/D = 4 rectangle (examples/marra2015).
use super::*;
use crate::section::Section;

use crate::testing::MARRA_2015_PEAKS as PEAKS;

#[test]
fn two_terms_reproduce_every_measured_peak_within_5_percent() {
    let s = Section::new(0.3, 0.075).unwrap();
    let p = peak_points(&s, &PEAKS);
    let fit = fit_envelope(&p, Terms::Fixed(2)).unwrap();
    eprintln!(
        "{:?} {:?} {:?}",
        fit.envelope, fit.predicted, fit.max_relative_amplitude
    );
    assert!(
        fit.max_relative_amplitude < 0.05,
        "{}",
        fit.max_relative_amplitude
    );
    let auto = fit_envelope(&p, Terms::Auto).unwrap();
    eprintln!(
        "auto {:?} {:?}",
        auto.criterion, auto.max_relative_amplitude
    );
    // Van der Pol cannot follow them (docs/model.md): it misses some peak by far more.
    let v = fit_van_der_pol(&p).unwrap();
    let worst = PEAKS
        .iter()
        .map(|&(sc, a)| (v.model.rigid_amplitude(s.damping_level(sc)).unwrap_or(0.0) - a).abs() / a)
        .fold(0.0, f64::max);
    eprintln!("vdp {:?} worst {worst}", v.model);
    assert!(worst > 0.2, "{worst}");
}
