//! Answers the data do not give: a DF peak above the family's data, and a peak below the
//! smallest amplitude of the measured boundary (`fit = "none"`).

use crate::util::{self, Dir};
use serde_json::Value;

fn json(out: &util::Output) -> Value {
    assert_eq!(out.code, 0, "stderr: {}", out.stderr);
    serde_json::from_str(&out.stdout).expect("valid JSON")
}

/// The rows (ur, amplitude, h1) of a CSV with that header.
fn rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .map(|l| l.split(',').map(|x| x.trim().parse().unwrap()).collect())
        .collect()
}

#[test]
fn a_df_peak_above_the_family_s_data_is_null_and_warned_of() {
    let family = util::root().join("examples/synthetic-b4/family.csv");
    let dir = Dir::new();
    dir.write(
        "case.toml",
        &format!(
            "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = {:?}\nterms = 2\n[sectional]\nscruton = [1.0, 3.0]\n",
            family.to_str().unwrap()
        ),
    );
    // Independent of the models: at Sc = 1 (level Sc·B/(2πD)) some curve's H1* at the
    // family's largest amplitude is still above the level, so its steady amplitude, and the
    // maximum over Ur, lie above the data.
    let data = rows(&family);
    let top = data.iter().map(|r| r[1]).fold(0.0, f64::max);
    let level = 1.0 * 0.3 / (2.0 * std::f64::consts::PI * 0.075);
    assert!(data.iter().any(|r| r[1] == top && r[2] > level));
    let v = json(&dir.run(&["run", "case.toml", "--json"]));
    let row = &v["sectional"][0];
    assert!(row["amax_df"].is_null(), "{row}");
    assert!(row["ur_peak"].is_null(), "{row}");
    assert_eq!(row["df_tail"], "above_range");
    assert!(row["lock_in"]
        .as_array()
        .unwrap()
        .iter()
        .any(|l| l["tail"] == "above_range"));
    // Sc = 3 is within the data: a number below their top, and its Ur.
    let row = &v["sectional"][1];
    assert_eq!(row["df_tail"], "settles");
    assert!(row["amax_df"].as_f64().unwrap() < top);
    assert!(row["ur_peak"].is_number());
    let warned = v["warnings"].as_array().unwrap();
    assert!(
        warned.iter().any(|w| w
            .as_str()
            .unwrap()
            .contains("1 of 2 Scruton numbers have a DF peak above")),
        "{warned:?}"
    );
    let text = dir.run(&["run", "case.toml"]).stdout;
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("1.000"))
        .unwrap();
    assert!(line.contains("> data"), "{line}");
    assert!(!line.contains(&format!("{top}")), "{line}");
}

#[test]
fn with_fit_none_a_peak_below_the_data_is_beyond_them_not_no_viv() {
    let peaks = util::root().join("examples/marra2015/peaks.csv");
    // Independent of the models: the data's largest Sc is where their smallest amplitude is
    // the peak; above it the boundary never reaches the damping level.
    let sc_max = rows(&peaks).iter().map(|r| r[0]).fold(0.0, f64::max);
    let lo = rows(&peaks).iter().map(|r| r[1]).fold(1.0, f64::min);
    assert!(sc_max < 80.0);
    let dir = Dir::new();
    dir.write("shape.csv", &{
        let mut s = String::from("x,phi\n");
        for i in 0..=200 {
            let x = 1000.0 * i as f64 / 200.0;
            s.push_str(&format!(
                "{x},{}\n",
                (std::f64::consts::PI * x / 1000.0).sin()
            ));
        }
        s
    });
    dir.write(
        "case.toml",
        &format!(
            "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = {:?}\nfit = \"none\"\n[sectional]\nscruton = [40.0, 80.0, 100.0]\n",
            peaks.to_str().unwrap()
        ),
    );
    let v = json(&dir.run(&["run", "case.toml", "--json"]));
    for row in &v["sectional"].as_array().unwrap()[1..] {
        assert!(row["amax"].is_null(), "{row}");
        assert_eq!(row["extrapolated"], true);
        assert_eq!(row["tail"], "below_range");
    }
    assert_eq!(v["verdict"]["sectional"]["extrapolated_rows"], 2);
    let text = dir.run(&["run", "case.toml"]).stdout;
    for sc in ["80.00", "100.0"] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(sc))
            .unwrap();
        assert!(
            line.contains("below the data") && !line.contains("no VIV"),
            "{line}"
        );
    }
    assert!(!text.contains("every one of the 3 sectional rows lies within"));
    // The bridge: a mode at Sc > sc_max has its peak below lo, y < lo·D.
    let (b, d) = (24.0, 6.0);
    let (m, f) = (30.0e3, 0.2);
    let xi = 2.0 * sc_max * 1.22 * b * d / (4.0 * std::f64::consts::PI * m);
    dir.write(
        "bridge.toml",
        &format!(
            "[air]\ndensity = 1.22\n[section]\nwidth = {b}\ndepth = {d}\n[aero]\npeaks = {:?}\nfit = \"none\"\n[bridge]\ndamping = [{xi}]\n[[bridge.mode]]\nname = \"m1\"\nfrequency = {f}\nmass = {m}\nshape = \"shape.csv\"\n",
            peaks.to_str().unwrap()
        ),
    );
    let v = json(&dir.run(&["run", "bridge.toml", "--json"]));
    let row = &v["modes"][0];
    assert!(row["amax"].is_null() && row["amax_m"].is_null(), "{row}");
    assert!(row["amax_rigid"].is_null(), "{row}");
    assert_eq!(row["tail"], "below_range");
    assert_eq!(row["extrapolated"], true);
    // lo·D is within the code's 0.04/f: it passes, whatever the peak below the data.
    assert!(lo * d <= 0.04 / f);
    assert_eq!(row["passes"], true);
    assert_eq!(v["verdict"]["extrapolated_rows"], 1);
}

#[test]
fn a_bundled_bridge_gives_no_wind_speed_for_a_df_peak_it_does_not_know() {
    let out = util::run_in(
        &util::root().join("examples/cable-stayed"),
        &["run", "case.toml", "--json", "--quiet"],
    );
    let v = json(&out);
    let rows = v["modes"].as_array().unwrap();
    let unknown: Vec<&Value> = rows.iter().filter(|r| r["amax_df"].is_null()).collect();
    // The README's table: at ξ0 ≤ 0.002 DF peaks lie above the family's data.
    assert!(!unknown.is_empty());
    for r in unknown {
        assert!(r["ur_peak"].is_null() && r["u_peak"].is_null(), "{r}");
        assert!(r["u_peak_source"].is_null(), "{r}");
    }
    for r in rows.iter().filter(|r| r["amax_df"].is_number()) {
        assert_eq!(r["u_peak_source"], "df");
    }
}

#[test]
fn with_fit_none_a_peak_where_the_curve_on_top_ends_is_above_its_data() {
    // Ur 8 is measured to A = 0.03 only (10 → 8), Ur 9 below it to 0.05 (7 → 3).
    let dir = Dir::new();
    let mut csv = String::from("ur,amplitude,h1\n");
    for k in 0..5 {
        let a = 0.01 + 0.005 * k as f64;
        csv += &format!("8,{a},{}\n", 10.0 - 100.0 * (a - 0.01));
    }
    for k in 0..5 {
        let a = 0.01 + 0.01 * k as f64;
        csv += &format!("9,{a},{}\n", 7.0 - 100.0 * (a - 0.01));
    }
    dir.write("family.csv", &csv);
    // Level 6 lies between Ur 8's last value (8) and the boundary's next (Ur 9's 4 at 0.04).
    let sc = 6.0 * 2.0 * std::f64::consts::PI * 0.075 / 0.3;
    dir.write(
        "case.toml",
        &format!("[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = \"family.csv\"\nfit = \"none\"\n[sectional]\nscruton = [{sc}]\n"),
    );
    let v = json(&dir.run(&["run", "case.toml", "--json"]));
    let row = &v["sectional"][0];
    assert_eq!(row["tail"], "above_range", "{row}");
    assert_eq!(row["df_tail"], "above_range", "{row}");
    assert_eq!(row["amax"], 0.03, "{row}");
    assert_eq!(row["extrapolated"], true);
    assert!(v["warnings"].as_array().unwrap().iter().any(|w| w
        .as_str()
        .unwrap()
        .contains("joins the end of the curve on top")));
    let text = dir.run(&["run", "case.toml"]).stdout;
    assert!(text.contains("above the data"), "{text}");
    assert!(!text.contains("Eq. 12 extrapolated"), "{text}");
}

#[test]
fn a_df_model_below_the_level_over_its_data_is_below_them_not_no_viv() {
    // The synthetic family's curves start at A = 0.011, where the largest H1* is that of the
    // boundary (Eq. 12 at 0.011, ≈ 50): at Sc = 200 (level ≈ 127) every curve is below the
    // level over its data.
    let family = util::root().join("examples/synthetic-b4/family.csv");
    let data = rows(&family);
    let level = 200.0 * 0.3 / (2.0 * std::f64::consts::PI * 0.075);
    assert!(data.iter().all(|r| r[2] < level));
    let dir = Dir::new();
    dir.write(
        "case.toml",
        &format!(
            "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = {:?}\n[sectional]\nscruton = [200.0]\n",
            family.to_str().unwrap()
        ),
    );
    let v = json(&dir.run(&["run", "case.toml", "--json"]));
    let row = &v["sectional"][0];
    assert!(row["amax_df"].is_null(), "{row}");
    assert_eq!(row["df_tail"], "below_range");
    let text = dir.run(&["run", "case.toml"]).stdout;
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("200.0"))
        .unwrap();
    assert!(line.contains("< data"), "{line}");
    assert!(text.contains("A DF \"< data\""), "{text}");
}
