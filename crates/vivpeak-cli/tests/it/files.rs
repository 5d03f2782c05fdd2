//! Files an engineer can trust (issue 13): outputs never replace what is not ours or an
//! input, a report is written whole or not at all, inputs are read only if they are regular
//! files of bounded size, and large inputs take seconds.

use crate::util::Dir;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A sectional case on the Marra peaks with a sweep of `count` Scruton numbers.
fn sweep_case(count: usize) -> String {
    let peaks = crate::util::root().join("examples/marra2015/peaks.csv");
    format!(
        "[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"{}\"\nterms = 2\n\
         [sectional]\nscruton = {{ from = 0.5, to = 80.0, count = {count} }}\n",
        peaks.display()
    )
}

/// Names in `dir` other than those given.
fn others(dir: &Path, except: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !except.contains(&n.as_str()))
        .collect();
    v.sort();
    v
}

/// Runs `vivpeak args` in `dir`, failing the test if it takes more than `limit`.
fn run_within(dir: &Path, args: &[&str], limit: Duration) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_vivpeak"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            use std::io::Read;
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut err)
                .unwrap();
            return (status.code().unwrap_or(-1), err);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("vivpeak {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Starts `vivpeak args` in `dir`, waits (up to 60 s) for a file of its named `*SUFFIX` (the
/// `what` of a failure's message), lets it run `after` more, sends it SIG`signal` and
/// returns how it ended.
fn interrupted(
    dir: &Path,
    args: &[&str],
    (suffix, what): (&str, &str),
    after: Duration,
    signal: &str,
) -> std::process::ExitStatus {
    let mut child = Command::new(env!("CARGO_BIN_EXE_vivpeak"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !others(dir, &[]).iter().any(|n| n.ends_with(suffix)) {
        assert!(start.elapsed() < Duration::from_secs(60), "no {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(after);
    assert!(Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    child.wait().unwrap()
}

#[test]
fn a_device_a_fifo_and_a_folder_are_never_replaced() {
    let d = Dir::new();
    let sim = std::fs::read_to_string(crate::util::root().join("examples/simulate/case.toml"))
        .unwrap()
        .replace(
            "../marra2015/",
            &format!(
                "{}/",
                crate::util::root().join("examples/marra2015").display()
            ),
        );
    d.write("case.toml", &sim);
    // A private device node (the same as /dev/null) and a FIFO.
    let made = Command::new("mknod")
        .args([d.path("dev").to_str().unwrap(), "c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success());
    assert!(Command::new("mkfifo")
        .arg(d.path("fifo"))
        .status()
        .unwrap()
        .success());
    std::fs::create_dir(d.path("folder")).unwrap();
    let mut targets = vec!["fifo", "folder"];
    if made {
        targets.push("dev");
    } else {
        eprintln!("note: mknod is not allowed here; the device case is covered by /dev/null");
        targets.push("/dev/null");
    }
    for t in targets {
        let (code, err) = run_within(
            d.tmp.path(),
            &["simulate", "case.toml", "--out", t],
            Duration::from_secs(60),
        );
        assert_eq!(code, 2, "{t}: {err}");
        assert!(
            err.contains(&format!("{t}: will not write here: it is a")),
            "{t}: {err}"
        );
    }
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(d.path("fifo"))
        .unwrap()
        .file_type()
        .is_fifo());
    if made {
        assert!(std::fs::metadata(d.path("dev"))
            .unwrap()
            .file_type()
            .is_char_device());
    }
    // No temporary file is left.
    assert_eq!(
        others(d.tmp.path(), &["case.toml", "dev", "fifo", "folder"]),
        Vec::<String>::new()
    );
}

#[test]
fn a_symlinked_output_replaces_its_target_and_stays_a_link() {
    let d = Dir::new();
    d.write("case.toml", &sweep_case(5));
    std::fs::create_dir(d.path("real")).unwrap();
    std::os::unix::fs::symlink("real", d.path("link")).unwrap();
    let r = d.run(&["report", "case.toml", "--out", "link", "-q"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(std::fs::symlink_metadata(d.path("link"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(d.path("real/report.html").is_file());
}

#[test]
fn inputs_are_never_overwritten() {
    let d = Dir::new();
    d.write("case.toml", &sweep_case(5));
    let peaks = crate::util::root().join("examples/marra2015/peaks.csv");
    d.write("peaks.csv", &std::fs::read_to_string(peaks).unwrap());
    d.write(
        "case.toml",
        &sweep_case(5).replace(
            &crate::util::root()
                .join("examples/marra2015/peaks.csv")
                .display()
                .to_string(),
            "peaks.csv",
        ),
    );
    // A report into the case's own folder would replace it whole.
    let r = d.run(&["report", "case.toml", "--out", "."]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("which the case reads"), "{}", r.stderr);
    let r = d.run(&[
        "report",
        "case.toml",
        "--out",
        d.tmp.path().to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    // A folder of somebody else's files is not replaced either.
    d.write("notes/mine.txt", "keep me");
    let r = d.run(&["report", "case.toml", "--out", "notes"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("not a vivpeak report"), "{}", r.stderr);
    assert_eq!(
        std::fs::read_to_string(d.path("notes/mine.txt")).unwrap(),
        "keep me"
    );
    assert!(d.path("peaks.csv").is_file() && d.path("case.toml").is_file());
}

#[test]
fn a_new_report_leaves_no_file_of_the_old_one() {
    let d = Dir::new();
    d.write("case.toml", &sweep_case(5));
    let r = d.run(&["report", "case.toml", "--out", "r", "-q"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(d.path("r/sectional.csv").is_file());
    // The same folder, a case without a sweep: its sectional.csv must not survive.
    let no_sweep = sweep_case(5);
    let no_sweep = no_sweep.split("[sectional]").next().unwrap();
    d.write("case2.toml", no_sweep);
    let r = d.run(&["report", "case2.toml", "--out", "r", "-q"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        !d.path("r/sectional.csv").exists(),
        "a stale file of the old report survived"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path("r/results.json")).unwrap()).unwrap();
    assert_eq!(json["case"], "case2.toml");
    // Nothing beside the report.
    assert_eq!(
        others(d.tmp.path(), &["case.toml", "case2.toml", "r"]),
        Vec::<String>::new()
    );
}

#[test]
fn inputs_that_are_not_regular_files_are_refused_at_once() {
    let d = Dir::new();
    assert!(Command::new("mkfifo")
        .arg(d.path("fifo.csv"))
        .status()
        .unwrap()
        .success());
    d.write(
        "case.toml",
        &sweep_case(5).replace(
            &crate::util::root()
                .join("examples/marra2015/peaks.csv")
                .display()
                .to_string(),
            "fifo.csv",
        ),
    );
    let (code, err) = run_within(d.tmp.path(), &["run", "case.toml"], Duration::from_secs(30));
    assert_eq!(code, 2);
    assert!(
        err.contains("fifo.csv: cannot read") && err.contains("a FIFO"),
        "{err}"
    );
    for dev in ["/dev/zero", "/dev/urandom"] {
        let (code, err) = run_within(d.tmp.path(), &["run", dev], Duration::from_secs(30));
        assert_eq!(code, 2);
        assert!(err.contains("a device, not a regular file"), "{err}");
    }
    // A case file over its size limit (10 MiB) is refused without being read whole.
    let big = std::fs::File::create(d.path("big.toml")).unwrap();
    big.set_len(11 << 20).unwrap();
    let (code, err) = run_within(d.tmp.path(), &["run", "big.toml"], Duration::from_secs(30));
    assert_eq!(code, 2);
    assert!(err.contains("11.0 MiB, more than the 10.0 MiB"), "{err}");
}

#[test]
fn disk_full_names_the_file_and_leaves_nothing() {
    let d = Dir::new();
    d.write("case.toml", &sweep_case(20_000));
    let r = d.run(&["run", "case.toml", "--json", "-q"]);
    assert_eq!(r.code, 0);
    // Standard output on a full device.
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "{} run case.toml --json -q > /dev/full",
            env!("CARGO_BIN_EXE_vivpeak")
        ))
        .current_dir(d.tmp.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("standard output: cannot write: no space left on device"),
        "{err}"
    );
    // A report on a small file system that fills up: the path and the cause, and nothing
    // left behind.
    let mnt = d.path("small");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            "size=512k",
            "tmpfs",
            mnt.to_str().unwrap(),
        ])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("note: cannot mount a tmpfs here; the disk-full report is not exercised");
        return;
    }
    struct Unmount<'a>(&'a Path);
    impl Drop for Unmount<'_> {
        fn drop(&mut self) {
            let _ = Command::new("umount").arg(self.0).status();
        }
    }
    let _guard = Unmount(&mnt);
    let r = d.run(&["report", "case.toml", "--out", "small/r", "-q"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("no space left on device"), "{}", r.stderr);
    assert!(r.stderr.contains("small/"), "{}", r.stderr);
    assert_eq!(others(&mnt, &[]), Vec::<String>::new());
    // The same file system read-only: the cause is named, nothing is written.
    let remounted = Command::new("mount")
        .args(["-o", "remount,ro", mnt.to_str().unwrap()])
        .status()
        .is_ok_and(|s| s.success());
    if remounted {
        let r = d.run(&["report", "case.toml", "--out", "small/r2", "-q"]);
        assert_eq!(r.code, 2, "{}", r.stderr);
        assert!(r.stderr.contains("read-only file system"), "{}", r.stderr);
        assert_eq!(others(&mnt, &[]), Vec::<String>::new());
    }
}

#[test]
fn an_interrupted_report_leaves_the_old_one_whole_and_no_temporaries() {
    let d = Dir::new();
    d.write("small.toml", &sweep_case(5));
    let r = d.run(&["report", "small.toml", "--out", "r", "-q"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let old = std::fs::read_to_string(d.path("r/results.json")).unwrap();
    d.write("big.toml", &sweep_case(3_000_000));
    for signal in ["TERM", "INT"] {
        let status = interrupted(
            d.tmp.path(),
            &["report", "big.toml", "--out", "r", "-q"],
            (".new", "staging folder"),
            Duration::from_millis(200),
            signal,
        );
        assert!(
            !status.success(),
            "the big report finished before the signal"
        );
        assert_eq!(
            others(d.tmp.path(), &["small.toml", "big.toml", "r"]),
            Vec::<String>::new(),
            "temporaries left after SIG{signal}"
        );
        assert_eq!(
            std::fs::read_to_string(d.path("r/results.json")).unwrap(),
            old
        );
        assert!(d.path("r/report.html").is_file());
    }
}

#[test]
fn two_reports_into_one_folder_never_mix() {
    let d = Dir::new();
    d.write("a.toml", &sweep_case(200_000));
    d.write("b.toml", &sweep_case(200_001));
    let spawn = |case: &str| {
        Command::new(env!("CARGO_BIN_EXE_vivpeak"))
            .args(["report", case, "--out", "r", "-q"])
            .current_dir(d.tmp.path())
            .output()
    };
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| spawn("a.toml").unwrap());
        let b = s.spawn(|| spawn("b.toml").unwrap());
        (a.join().unwrap(), b.join().unwrap())
    });
    let ok: Vec<bool> = [&a, &b].iter().map(|o| o.status.success()).collect();
    assert!(ok.contains(&true), "neither report was written");
    for o in [&a, &b] {
        if !o.status.success() {
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(
                err.contains("another vivpeak is writing a report there"),
                "{err}"
            );
        }
    }
    // The folder holds one report, whole: its JSON and its CSV are of the same case.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path("r/results.json")).unwrap()).unwrap();
    let rows = json["sectional"].as_array().unwrap().len();
    let csv = std::fs::read_to_string(d.path("r/sectional.csv")).unwrap();
    assert_eq!(rows, csv.lines().count() - 1);
    // Each row's tails as the JSON's (why a peak cell is empty).
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with(",tail,df_tail,amax_low,amax_high"),
        "{header}"
    );
    for (line, row) in csv
        .lines()
        .skip(1)
        .zip(json["sectional"].as_array().unwrap())
        .step_by(997)
    {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[7], row["tail"].as_str().unwrap(), "{line}");
        assert_eq!(cells[8], row["df_tail"].as_str().unwrap_or(""), "{line}");
    }
    assert_eq!(
        rows,
        if json["case"] == "a.toml" {
            200_000
        } else {
            200_001
        }
    );
}

#[test]
fn a_million_peaks_take_seconds() {
    // 10^6 measured peaks (a long monitoring campaign), noisy about one decaying curve.
    let d = Dir::new();
    let mut s = String::from("scruton,amplitude\n");
    let mut x = 1u64;
    for _ in 0..1_000_000 {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (x >> 11) as f64 / (1u64 << 53) as f64;
        let sc = 1.0 + 39.0 * u;
        let noise = 1.0 + 0.02 * (((x >> 3) % 1000) as f64 / 500.0 - 1.0);
        s.push_str(&format!(
            "{sc:.6},{:.6}\n",
            0.07 * (-sc / 25.0).exp() * noise
        ));
    }
    d.write("peaks.csv", &s);
    d.write(
        "case.toml",
        "[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\nterms = 2\n\
         [sectional]\nscruton = [10.0, 20.0, 30.0]\n",
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_vivpeak"))
        .args(["run", "case.toml", "--json", "-q"])
        .current_dir(d.tmp.path())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut out = String::new();
    use std::io::Read;
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut out)
        .unwrap();
    assert!(child.wait().unwrap().success());
    assert!(
        start.elapsed() < Duration::from_secs(120),
        "{:?}",
        start.elapsed()
    );
    // The peaks follow A = 0.07 e^(−Sc/25) within ±2 %: the fitted envelope (Eq. 12 through
    // Eq. 11) gives them back within a few per cent.
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for row in v["sectional"].as_array().unwrap() {
        let sc = row["scruton"].as_f64().unwrap();
        let a = row["amax"].as_f64().unwrap();
        let truth = 0.07 * (-sc / 25.0).exp();
        assert!(
            (a / truth - 1.0).abs() < 0.03,
            "Sc = {sc}: {a} against {truth}"
        );
    }
    assert_eq!(v["comparison"].as_array().unwrap().len(), 1_000_000);
    // The text shows every k-th of them and says so (it printed 66 MB).
    let r = d.run(&["run", "case.toml", "-q"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.lines().count() < 400,
        "{} lines",
        r.stdout.lines().count()
    );
    assert!(
        r.stdout.contains("th of 1000000 measured peaks"),
        "{}",
        r.stdout
    );
}

#[test]
fn the_examples_never_write_into_a_folder_of_other_files() {
    let d = Dir::new();
    d.write("home/index.html", "my own page");
    let r = d.run(&["example", "--out", "home", "-q"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("not vivpeak's examples"), "{}", r.stderr);
    assert_eq!(
        std::fs::read_to_string(d.path("home/index.html")).unwrap(),
        "my own page"
    );
}

/// The simulate example with the Marra peaks found from anywhere, `edit` applied.
fn simulate_case(edit: impl Fn(String) -> String) -> String {
    let text = std::fs::read_to_string(crate::util::root().join("examples/simulate/case.toml"))
        .unwrap()
        .replace(
            "../marra2015/",
            &format!(
                "{}/",
                crate::util::root().join("examples/marra2015").display()
            ),
        )
        .replace("check = true", "check = false");
    edit(text)
}

#[test]
fn hostile_numbers_are_bad_input_or_honest_answers() {
    let d = Dir::new();
    let env = |p0: &str, p: &str, range: &str| {
        format!(
            "[section]\nwidth = 0.3\ndepth = 0.075\n[aero.envelope]\np0 = {p0}\n\
             terms = [{{ p = {p}, c = 0.01 }}, {{ p = {p}, c = 0.03 }}]\n{range}\
             [sectional]\nscruton = [1.0]\n"
        )
    };
    let spans = vec!["50.0"; 10_000].join(", ");
    let girder = |spans: &str, ei: &str| {
        format!(
            "[section]\nwidth = 30.0\ndepth = 3.0\n[aero.envelope]\np0 = -0.6\n\
             terms = [{{ p = 25.0, c = 0.01 }}]\n[bridge]\ndamping = [0.005]\n\
             [bridge.girder]\nspans = [{spans}]\nstiffness = {ei}\nmass = 2.0e4\nmodes = 2\n"
        )
    };
    let cases: Vec<(String, &str)> = vec![
        // P0 = −1e308 with P = 1e308 twice: H1*max(0) = inf (was `h1_at_zero: null`).
        (env("-1e308", "1e308", ""), "|P0| + Σ|P_i| overflows"),
        (
            env("-0.6", "25.0", "").replace("width = 0.3", "width = 1e308"),
            "width × depth = ",
        ),
        (girder(&spans, "1e11"), "has 10000 spans"),
        (
            girder("100.0, 200.0, 100.0", "1e308"),
            "the stiffness or mass matrix overflows",
        ),
        (
            girder("100.0", "1e11").replace("modes = 2", "modes = 2\nelements = 2000"),
            "from 4 to 600",
        ),
        // P = 1e308 with c = 1e-308: the slope P/c is ∞ and ∞·0 = NaN at every A (was an
        // "internal error", exit 3).
        (
            env("-0.6", "25.0", "").replace("c = 0.01", "c = 1e-308"),
            "the slope P/c and curvature P/c² overflow",
        ),
        // m = 1e308: an infinite Scruton number (was `scruton: null` and PASSES, exit 0);
        // ω = 1e200 rad/s: an infinite acceleration (was `acceleration: null`).
        (
            girder("100.0", "1e11")
                .replace("[bridge.girder]", "[[bridge.mode]]\nname = \"m\"\nomega = 1.0\nmass = 1e308\ngirder_mode = 1\n[bridge.girder]"),
            "[[bridge.mode]] m: mass: an equivalent mass of 1e308 kg/m gives an infinite Scruton number",
        ),
        (
            girder("100.0", "1e11")
                .replace("[bridge.girder]", "[[bridge.mode]]\nname = \"m\"\nomega = 1e200\nmass = 3e4\ngirder_mode = 1\n[bridge.girder]"),
            "[[bridge.mode]] m: omega: ω = 1e200 rad/s overflows the acceleration",
        ),
    ];
    for (i, (case, want)) in cases.iter().enumerate() {
        let name = format!("case{i}.toml");
        d.write(&name, case);
        let (code, err) = run_within(d.tmp.path(), &["run", &name], Duration::from_secs(60));
        assert_eq!(code, 2, "{want}: {err}");
        assert!(err.contains(want), "wanted '{want}' in: {err}");
    }
    // An envelope monotone everywhere is not said to turn, however wide its data range.
    d.write(
        "range.toml",
        &env("-0.6", "25.0", "amplitude_range = [1e-300, 1e300]\n"),
    );
    let r = d.run(&["run", "range.toml"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(!r.stderr.contains("not monotone"), "{}", r.stderr);
}

#[test]
fn a_record_too_short_or_too_heavy_to_settle_is_not_called_settled() {
    let d = Dir::new();
    for (edit, why) in [
        ("duration = 1e-300", "periods of the structure"),
        ("mass = 1e308", "settling time constants"),
    ] {
        let key = edit.split(' ').next().unwrap();
        d.write(
            "case.toml",
            &simulate_case(|t| {
                t.lines()
                    .map(|l| {
                        if l.starts_with(&format!("{key} ")) {
                            edit
                        } else {
                            l
                        }
                    })
                    .collect::<Vec<_>>()
                    .join("\n")
            }),
        );
        let r = d.run(&["simulate", "case.toml", "--json"]);
        assert_eq!(r.code, 0, "{edit}: {}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        assert_eq!(v["simulation"]["settled"], false, "{edit}");
        assert!(r.stderr.contains(why), "{edit}: {}", r.stderr);
        // No 300-digit percentage anywhere.
        assert!(r.stderr.lines().all(|l| l.len() < 400), "{}", r.stderr);
    }
}

#[test]
fn an_interrupted_series_leaves_no_temporary_file() {
    let d = Dir::new();
    d.write(
        "case.toml",
        &simulate_case(|t| {
            t.replace("duration = 100.0", "duration = 4000.0")
                .replace("output_interval = 0.005", "output_interval = 0.002")
        }),
    );
    let status = interrupted(
        d.tmp.path(),
        &["simulate", "case.toml", "--out", "s.csv", "-q"],
        (".partial", "temporary series"),
        Duration::from_millis(300),
        "TERM",
    );
    assert!(!status.success());
    assert_eq!(others(d.tmp.path(), &["case.toml"]), Vec::<String>::new());
}

#[test]
fn odd_files_and_settings_get_clear_messages() {
    let d = Dir::new();
    let case = |file: &str| {
        sweep_case(5).replace(
            &crate::util::root()
                .join("examples/marra2015/peaks.csv")
                .display()
                .to_string(),
            file,
        )
    };
    d.write("comments.csv", "# scruton,amplitude\n# nothing else\n\n");
    d.write("c1.toml", &case("comments.csv"));
    let r = d.run(&["run", "c1.toml"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("has only comments and blank lines"),
        "{}",
        r.stderr
    );
    d.write_bytes(
        "nul.csv",
        b"scruton,amplitude\n1.9,0.06545\0\n3.3,0.06\n6.0,0.05\n",
    );
    d.write("c2.toml", &case("nul.csv"));
    let r = d.run(&["run", "c2.toml"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("'0.06545\\u{0}' is not a number"),
        "{}",
        r.stderr
    );
    // 100 000 threads asked for: capped with a warning, the run as usual.
    d.write("c3.toml", &sweep_case(5));
    let out = Command::new(env!("CARGO_BIN_EXE_vivpeak"))
        .args(["run", "c3.toml", "-q"])
        .env("VIVPEAK_THREADS", "100000")
        .current_dir(d.tmp.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("100000 threads asked for"), "{err}");
}

#[test]
fn a_family_of_a_hundred_thousand_curves_takes_seconds() {
    // 10^5 curves on six shared amplitudes (the envelope points are the boundary's there).
    let d = Dir::new();
    let mut s = String::from("ur,amplitude,h1\n");
    for i in 0..100_000 {
        let ur = 5.0 + i as f64 * 1e-4;
        let k = 1.0 + 0.1 * (i as f64 * 0.37).sin();
        for (a, h) in [
            (0.01, 8.0),
            (0.02, 5.0),
            (0.03, 3.2),
            (0.04, 2.0),
            (0.05, 1.1),
            (0.06, 0.5),
        ] {
            s.push_str(&format!("{ur:.6},{a},{}\n", h * k));
        }
    }
    d.write("family.csv", &s);
    d.write(
        "case.toml",
        "[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = \"family.csv\"\nterms = 1\n\
         [sectional]\nscruton = [5.0]\n",
    );
    let (code, err) = run_within(
        d.tmp.path(),
        &["run", "case.toml", "--json", "-q"],
        Duration::from_secs(120),
    );
    assert_eq!(code, 0, "{err}");
}
