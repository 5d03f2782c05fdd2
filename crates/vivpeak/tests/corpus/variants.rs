//! Variants of one shape.

use super::*;

/// Every answer of a shape: H̄ of every table at 41 amplitudes, every peak, the damping
/// required of the Eq. 12 tables and the van der Pol factor.
fn answers(e: &Entry) -> Vec<(String, f64)> {
    let mut out = vec![("vdp_correction".to_string(), e.shape.vdp_correction())];
    for (name, t, r) in e.tables() {
        for a in table_amplitudes(t, 21, 20) {
            out.push((format!("{name} H̄({a})"), t.h(a)));
        }
        for xi in DAMPING {
            out.push((
                format!("{name} peak at ξ0 = {xi}"),
                t.peak(level(xi)).amplitude,
            ));
        }
        if r.is_envelope() {
            let req = t.required(A_ALLOW).map_or(f64::NAN, damping_of);
            out.push((format!("{name} damping required"), req));
        }
    }
    out
}

/// Files that are another file's shape in other units (mm, km), exported from the far end
/// or with nodes written twice give that file's answers to 1e-9 relative.
#[test]
fn mm_km_mirrored_and_duplicated_variants_give_the_answers_of_their_base_file() {
    let mut f = Failures::default();
    let mut pairs = 0;
    for e in CORPUS.iter() {
        let Some((stem, what)) = base_of(&e.name) else {
            continue;
        };
        pairs += 1;
        let base = entry(stem);
        for ((name, got), (_, want)) in answers(e).into_iter().zip(answers(base)) {
            // H̄ crosses zero: 1e-9 (1 + |H̄|) for it (H1* is of order 1 to 10^4).
            let abs = if name.contains("H̄") { 1e-9 } else { 0.0 };
            f.check(close(got, want, 1e-9, abs), || {
                format!("{} ({what}) vs {stem}: {name}: {got} vs {want}", e.name)
            });
        }
    }
    assert!(pairs >= 10, "only {pairs} variant files");
    f.finish("a variant's answers differ from its base file's");
}
