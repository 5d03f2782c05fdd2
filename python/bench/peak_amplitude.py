#!/usr/bin/env python3
"""`Envelope.peak_amplitude` on 10^5 Scruton numbers against the same sweep in Rust: the
benchmark case of bench/README.md (`run`: the Marra peaks, Eq. 12 with two terms, Sc from
0.5 to 80 in 10^5 steps, section 0.3 x 0.075 m), timed as whole `vivpeak run` processes
(text output, as the README's "Speed" measures it) and in this process, run by run in
alternation so that both see the same load.

    python python/bench/peak_amplitude.py [path/to/vivpeak] [runs]

The issue's goal: the Python call within 2x the time of the Rust sweep; the same sweep in
Rust, in-process: `cargo run --release --manifest-path python/bench/rust_sweep/Cargo.toml`.
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import vivpeak

REPO = Path(__file__).resolve().parents[2]
exe = sys.argv[1] if len(sys.argv) > 1 else str(REPO / "target" / "release" / "vivpeak")
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 30
B, D = 0.3, 0.075

tmp = Path(tempfile.mkdtemp())
(tmp / "peaks.csv").write_text((REPO / "examples" / "marra2015" / "peaks.csv").read_text())
case = tmp / "case.toml"
case.write_text(
    f'[air]\ndensity = 1.22\n[section]\nwidth = {B}\ndepth = {D}\n[aero]\npeaks = "peaks.csv"\n'
    "terms = 2\n[sectional]\nscruton = { from = 0.5, to = 80.0, count = 100000 }\n"
)
peaks = np.loadtxt(tmp / "peaks.csv", delimiter=",", skiprows=1, usecols=(0, 1))
sc = np.linspace(0.5, 80.0, 100_000)
h = vivpeak.damping_level(peaks[:, 0], B, D)
warnings.simplefilter("ignore", vivpeak.VivpeakWarning)
env = vivpeak.fit_envelope(peaks[:, 1], h)
env.peak_amplitude(sc[:10], B, D)  # the solver is prepared on first use

cli, alone, whole = [], [], []
with open(os.devnull, "wb") as null:
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run([exe, "run", str(case), "--quiet"], stdout=null, check=True)
        cli.append(time.perf_counter() - t)
        t = time.perf_counter()
        env.peak_amplitude(sc, B, D)
        alone.append(time.perf_counter() - t)
        t = time.perf_counter()
        vivpeak.fit_envelope(peaks[:, 1], h).peak_amplitude(sc, B, D)
        whole.append(time.perf_counter() - t)


def ms(ts):
    return f"median {statistics.median(ts) * 1e3:6.2f} ms, best {min(ts) * 1e3:6.2f} ms"


print(f"{runs} runs each, load average {os.getloadavg()[0]:.2f}")
print(f"vivpeak run (whole process, text)        {ms(cli)}")
print(f"Envelope.peak_amplitude(10^5 Sc)         {ms(alone)}")
print(f"fit_envelope + peak_amplitude(10^5 Sc)   {ms(whole)}")
print(
    f"ratio Python call / Rust process: {statistics.median(alone) / statistics.median(cli):.2f} "
    f"(fit included: {statistics.median(whole) / statistics.median(cli):.2f}); goal <= 2"
)
