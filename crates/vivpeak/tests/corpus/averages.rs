//! Span averages: fast tables against slow quadratures.

use super::*;

use super::sine::envelope_root;

/// Compares the tables that `which` selects with the shape's own quadrature
/// (`SpanDistribution::average_direct`, the exact reference of the fast path) at 141
/// amplitudes in [0, 0.2], and `average_direct` itself with the same sum written here from
/// the shape's weights (Σ w φ² H / Σ w φ², to 1e-9).
fn own_quadrature(which: impl Fn(Reference) -> bool, rel: f64, abs: f64, what: &str) {
    let mut f = Failures::default();
    let mut worst = Worst::default();
    for e in CORPUS.iter() {
        let own = own_grid(&e.shape);
        for (name, t, r) in e.tables().into_iter().filter(|x| which(x.2)) {
            for (i, a) in table_amplitudes(t, 101, 40).into_iter().enumerate() {
                let direct = e.dist.average_direct(|amp| r.h(amp), a);
                worst.add(
                    &e.name,
                    &name,
                    || format!("a = {a:.5}"),
                    t.h(a),
                    direct,
                    rel,
                    abs,
                );
                if i % 5 == 0 {
                    let naive = average(&own, r, a);
                    f.check(close(direct, naive, 1e-9, 1e-9), || {
                        format!(
                            "{} {name}: a = {a}: average_direct {direct} vs Σ w φ² H / Σ w φ² {naive}",
                            e.name
                        )
                    });
                }
            }
        }
    }
    f.finish("average_direct ≠ the sum over the shape's own grid");
    worst.finish(what);
}

/// The van der Pol tables equal the shape's own quadrature to 1e-6 relative + 1e-6 absolute.
#[test]
fn fast_tables_equal_the_shapes_own_quadrature_vdp() {
    own_quadrature(
        |r| r == Reference::Vdp,
        1e-6,
        1e-6,
        "vdP table ≠ average_direct",
    );
}

/// The Eq. 12 tables (plain, held, in pairs) equal the shape's own quadrature to 5e-6
/// relative + 2e-6 absolute (worst seen 2.6e-6 relative, 2.5e-6 absolute at H̄ = 0.6): the
/// tables are refined to 1e-6 · max(|H̄|, 1) at each interval's midpoint, and the plain
/// table's reduced rule (two nodes per bin) is fourth order, not exact. (Failed by up to
/// 2.2e-4 before the tables put points at the hold's kinks a = lo/s of clustered |φ| and
/// refined on the slope as well as the value.)
#[test]
fn fast_tables_equal_the_shapes_own_quadrature_envelope() {
    own_quadrature(
        |r| matches!(r, Reference::Plain | Reference::Held),
        5e-6,
        2e-6,
        "Eq. 12 table ≠ average_direct",
    );
}

/// The PCHIP curve tables (the DF model) equal the shape's own quadrature to 1e-5 relative
/// plus 1e-6 absolute: their refinement is to 1e-6 at each interval's midpoint (value and
/// slope), and H̄ of a curve is only C¹ (curvature jumps at every knot's image k/s, a
/// (a − lo/p)^{3/2} start at the hold's kink under each local maximum p of |φ|), so between
/// midpoints a cubic piece may be off by a few times that (worst seen 5.9e-6).
#[test]
fn fast_tables_equal_the_shapes_own_quadrature_curves() {
    own_quadrature(
        |r| matches!(r, Reference::Curve(_)),
        1e-5,
        1e-6,
        "curve table ≠ average_direct",
    );
}

/// A guard over every table at once: every table of every shape is finite
/// and within 1e-3 (1 + |H̄|) of the shape's own quadrature (the worst seen is 1.9e-4 (1 + |H̄|),
/// girder_1x1000_mode8 held), which catches NaN and ±∞ averages, wrong weights or a wrong
/// hold rule.
#[test]
fn fast_tables_are_finite_and_within_1e_3_of_the_shapes_own_quadrature() {
    own_quadrature(|_| true, 1e-3, 1e-3, "table far from average_direct");
}

/// The fast tables equal a quadrature 20× finer than the file's grid (φ interpolated by
/// cubics) to 1e-6 relative + 1e-6 absolute, at 25 amplitudes in [0, 0.2]; and the Eq. 12
/// peaks at every damping equal the roots of that quadrature to 1e-6 (what the differences
/// in H̄ mean for a designer).
#[test]
#[ignore = "limitation of the data: the span average integrates on the file's own grid, which does not resolve H(a|φ|)φ² near the mode's nodes (Eq. 12's steep term, c = 0.0014) nor the hold's kink: Eq. 12 plain is off by up to 0.07 in H̄ (girder_4x300_mode5, a = 0.125) and 2.3 % in the peak; see the corpus README"]
fn fast_tables_equal_a_fine_quadrature_of_the_shape() {
    let mut worst = Worst::default();
    for e in CORPUS.iter() {
        let fine = fine_grid(&e.shape);
        // The interpolated shape may rise a little above the largest sample (max |φ| = 1):
        // a finite domain is compared only where a|φ| stays within it.
        let top = fine.iter().fold(1.0f64, |m, p| m.max(p.0));
        let mut cache: Vec<(Reference, f64, f64)> = Vec::new();
        for (name, t, r) in e.tables() {
            let (lo, hi) = t.domain();
            for a in amplitudes(lo.max(0.0), (hi / top * (1.0 - 1e-12)).min(0.2), 17, 8) {
                let want = match cache.iter().find(|c| c.0 == r && c.1 == a) {
                    Some(c) => c.2,
                    None => {
                        let v = average(&fine, r, a);
                        cache.push((r, a, v));
                        v
                    }
                };
                worst.add(
                    &e.name,
                    &name,
                    || format!("a = {a:.5}"),
                    t.h(a),
                    want,
                    1e-6,
                    1e-6,
                );
            }
        }
        for (name, t, held) in [
            ("Eq12 new", &e.env, false),
            ("Eq12 held_below", &e.held, true),
        ] {
            for xi in DAMPING {
                let lv = level(xi);
                let got = t.peak(lv).amplitude;
                let want = envelope_root(&fine, held, lv, got);
                let model = format!("{name} peak");
                worst.add(
                    &e.name,
                    &model,
                    || format!("ξ0 = {xi}"),
                    got,
                    want,
                    1e-6,
                    0.0,
                );
            }
        }
    }
    worst.finish("fast table ≠ a 20× finer quadrature of the shape");
}
