#!/usr/bin/env python3
"""The speed ratios of bench/README.md, whole process against whole process, in one run:
`vivpeak run` against the vectorised NumPy version of the same job, each run as a process
with its stdout to a file (truncated before every run), the two alternating round by round
so that both see the same load. Needs NumPy (`pip install numpy`) and a release build.

    cargo build --release && python3 bench/ratios.py [--rounds 9] [--vivpeak PATH]

Prints, for each job, the median wall time of each side and their ratio (goals in
bench/README.md: the bridge case ≥ 50x, the sweep ≥ 20x in text and in JSON, the
identification ≥ 10x). Then the floor of the JSON job: `dd` writing as many bytes as
`--json` did (from /dev/zero, 1 MiB blocks) and nothing else, against the same NumPy job: no
program that writes those bytes to a file on this machine can do better than that ratio.
Last, the identification of a 10^6-sample record with 200 bootstrap replicates
(bench/identify.toml against bench/numpy_identify.py; needs SciPy too), its record written
first by `vivpeak simulate bench/identify-record.toml` when target/bench/ lacks it.
`--jobs WORD` runs only the jobs whose name holds WORD (e.g. `--jobs identification`).
"""
import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def timed(cmd, out):
    """Wall time of one process, stdout to the file `out`."""
    with open(out, "wb") as f:
        t = time.perf_counter()
        subprocess.run(cmd, stdout=f, stderr=subprocess.DEVNULL, check=True, cwd=ROOT)
        return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=9, help="NumPy runs per job (default 9)")
    ap.add_argument("--per-round", type=int, default=10, help="vivpeak runs per round (default 10)")
    ap.add_argument("--vivpeak", default=str(ROOT / "target/release/vivpeak"))
    ap.add_argument("--jobs", default="", help="only the jobs whose name holds this")
    args = ap.parse_args()
    py = sys.executable
    peaks = str(ROOT / "examples/marra2015/peaks.csv")
    jobs = [
        ("bridge case (bench/case.toml)", [args.vivpeak, "run", "bench/case.toml"],
         [py, "bench/numpy_flex.py", "--once"]),
        ("10^5-value sweep, text", [args.vivpeak, "run", "bench/sweep.toml"],
         [py, "bench/numpy_sweep.py", peaks, "100000"]),
        ("10^5-value sweep, --json", [args.vivpeak, "run", "bench/sweep.toml", "--json"],
         [py, "bench/numpy_sweep.py", peaks, "100000"]),
        ("floor of --json: dd writing its bytes alone", None,
         [py, "bench/numpy_sweep.py", peaks, "100000"]),
        ("identification, 10^6 samples, 200 replicates (bench/identify.toml)",
         [args.vivpeak, "run", "bench/identify.toml"],
         [py, "bench/numpy_identify.py", "bench/identify.toml"]),
    ]
    jobs = [j for j in jobs if args.jobs in j[0]]
    record = ROOT / "target/bench/identify-record.csv"
    if any("identification" in j[0] for j in jobs) and not record.exists():
        record.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run([args.vivpeak, "simulate", "bench/identify-record.toml", "--out",
                        str(record), "--quiet"], check=True, cwd=ROOT,
                       stdout=subprocess.DEVNULL)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "stdout"
        size = 0
        for name, ours, theirs in jobs:
            who = "vivpeak"
            if ours is None:  # the floor: as many bytes as the job before wrote
                who = "dd"
                ours = ["dd", "if=/dev/zero", "bs=1M", f"count={size}", "iflag=count_bytes",
                        "status=none"]
            timed(ours, out)  # warm the page cache
            ts, tn = [], []
            for _ in range(args.rounds):
                ts.extend(timed(ours, out) for _ in range(args.per_round))
                size = out.stat().st_size
                tn.append(timed(theirs, out))
            s, n = statistics.median(ts), statistics.median(tn)
            print(f"{name}: {who} {1e3 * s:.2f} ms (median of {len(ts)}), "
                  f"NumPy {1e3 * n:.1f} ms (median of {len(tn)}): {n / s:.1f}x "
                  f"({who}'s stdout {size / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
