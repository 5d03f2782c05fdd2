"""Draws docs/figures/fitting-concave.svg, fitting-marra.svg and fitting-steady.svg: the three
envelope fits of `[aero] fit` on a concave plateau-then-fall H1*(A), on the Marra et al.
(2015) peaks, and on steady amplitudes at 14 Sc x 21 Ur of a family whose curves start apart
(envelope points filled, lower bounds of H1*max hollow).

    cargo build --release && python3 docs/figures/make_fitting.py target/release/vivpeak

Needs numpy and matplotlib. Every curve comes from `vivpeak run --json` of the cases this
script writes (into a temporary folder): nothing here fits anything itself.
"""
import json
import math
import pathlib
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
COLOURS = {"least-squares": "#1f77b4", "one-sided": "#d62728", "none": "#2ca02c"}


def plateau(a):
    return 12.0 / (1.0 + np.exp((a - 0.04) / 0.012)) - 1.0


def pchip(x, y, xs):
    """Fritsch-Carlson monotone cubic through (x, y), at xs (what fit = "none" uses)."""
    x, y = np.asarray(x), np.asarray(y)
    h = np.diff(x)
    d = np.diff(y) / h
    m = np.zeros_like(y)
    for i in range(1, len(x) - 1):
        if d[i - 1] * d[i] > 0:
            w1, w2 = 2 * h[i] + h[i - 1], h[i] + 2 * h[i - 1]
            m[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i])
    m[0], m[-1] = d[0], d[-1]
    out = np.full_like(xs, np.nan)
    for k, v in enumerate(xs):
        i = np.searchsorted(x, v) - 1
        if 0 <= i < len(h) or v == x[-1]:
            i = min(max(i, 0), len(h) - 1)
            t = (v - x[i]) / h[i]
            h00, h10 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t
            h01, h11 = -2 * t**3 + 3 * t**2, t**3 - t**2
            out[k] = h00 * y[i] + h10 * h[i] * m[i] + h01 * y[i + 1] + h11 * h[i] * m[i + 1]
    return out


def run(binary, folder, aero, extra=""):
    results = {}
    for fit in ["least-squares", "one-sided", "none"]:
        case = folder / "case.toml"
        case.write_text(
            f"[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\n{aero}\n"
            f'terms = "auto"\nfit = "{fit}"\n{extra}'
        )
        out = subprocess.run([binary, "run", str(case), "--json", "--quiet"], check=True,
                             capture_output=True, text=True).stdout
        results[fit] = json.loads(out)
    return results


def curve(env, points, a):
    if env["p0"] is None:
        pts = sorted((p["amplitude"], p["h1"]) for p in points if p["kind"] == "envelope")
        return pchip([p[0] for p in pts], [p[1] for p in pts], a)
    return env["p0"] + sum(t["p"] * np.exp(-a / t["c"]) for t in env["terms"])


def draw(results, title, path, truth=None):
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    any_run = next(iter(results.values()))
    pts = any_run["points"]
    lo, hi = any_run["envelope"]["amplitude_range"]
    a = np.linspace(0.8 * lo, 1.05 * hi, 600)
    if any(p["kind"] == "lower_bound" for p in pts):
        a = np.linspace(0.0, 1.05 * hi, 600)
    if truth is not None:
        ax.plot(a, truth(a), color="0.6", lw=4, alpha=0.5, label="true H1*(A)")
    env_pts = [p for p in pts if p["kind"] == "envelope"]
    lower = [p for p in pts if p["kind"] == "lower_bound"]
    ax.plot([p["amplitude"] for p in env_pts], [p["h1"] for p in env_pts], "ko", ms=3.5,
            label="envelope points (fitted)", zorder=5)
    if lower:
        ax.plot([p["amplitude"] for p in lower], [p["h1"] for p in lower], "o", mfc="none",
                mec="k", ms=3.5, label="lower bounds of H1*max (not fitted)", zorder=5)
    for fit, r in results.items():
        env = r["envelope"]
        n = len(env["terms"])
        label = f"{fit} (n = {n})" if env["p0"] is not None else "none (PCHIP of the points)"
        ax.plot(a, curve(env, pts, a), color=COLOURS[fit], lw=1.4, label=label)
    ax.axvspan(lo, hi, color="0.93", zorder=0)
    ax.set_xlabel("A = y/D")
    ax.set_ylabel("H1*max(A)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path)
    print("wrote", path)


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target/release/vivpeak")
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        a = np.linspace(0.005, 0.08, 30)
        rows = "\n".join(f"8.5,{x:.6f},{plateau(x):.6f}" for x in a)
        (folder / "family.csv").write_text("ur,amplitude,h1\n" + rows + "\n")
        draw(run(binary, folder, 'family = "family.csv"'),
             "A plateau that then falls (logistic): Eq. 12 with signed P_i",
             HERE / "fitting-concave.svg", truth=plateau)
        peaks = (ROOT / "examples/marra2015/peaks.csv").read_text()
        (folder / "peaks.csv").write_text(peaks)
        draw(run(binary, folder, 'peaks = "peaks.csv"'),
             "Marra et al. (2015) peaks, B/D = 4 (each a point of H1*max)",
             HERE / "fitting-marra.svg")
        # Steady amplitudes of H1*(A, Ur) = w(Ur) E(A) (the test of issue 22).
        E = lambda x: 100 * np.exp(-x / 0.012) + 8 * np.exp(-x / 0.04) - 0.5  # noqa: E731
        w = lambda ur: math.exp(-(((ur - 8.03) / 0.5) ** 2))  # noqa: E731
        level_per_sc = 0.3 / (2 * math.pi * 0.075)
        rows = []
        for j in range(21):
            ur = 7.0 + 0.1 * j
            for k in range(14):
                sc = 1.5 * (100 / 1.5) ** (k / 13)
                lv, lo_a, hi_a = sc * level_per_sc, 0.0, 1.0
                if w(ur) * E(0.0) <= lv:
                    continue
                for _ in range(200):
                    m = 0.5 * (lo_a + hi_a)
                    lo_a, hi_a = (m, hi_a) if w(ur) * E(m) > lv else (lo_a, m)
                rows.append(f"{ur:.2f},{sc:.6f},{0.5 * (lo_a + hi_a):.8f}")
        (folder / "steady.csv").write_text("ur,scruton,amplitude\n" + "\n".join(rows) + "\n")
        draw(run(binary, folder, 'steady = "steady.csv"'),
             "Steady amplitudes, 14 Sc x 21 Ur, curves starting apart",
             HERE / "fitting-steady.svg", truth=E)


if __name__ == "__main__":
    main()
