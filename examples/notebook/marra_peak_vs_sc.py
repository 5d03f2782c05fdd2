"""The Marra et al. (2015) B/D = 4 rectangle from Python: fit Zhang, Xu & Yu's Eq. 12 to the
nine measured peak amplitudes and plot the peak amplitude against the Scruton number, with
van der Pol beside it (the paper's Fig. 7).

A notebook in "percent" format: Jupyter (with jupytext), VS Code and Spyder open the
`# %%` cells as notebook cells; `python marra_peak_vs_sc.py [out.png]` runs it whole and
writes the figure (headless: the Agg backend). Data: examples/marra2015/peaks.csv, a
digitisation of the published figure with about ±2 % reading error (see its SOURCE.md).
"""

# %% The data: Sc = 4π m ξ0/(ρ B D) and the peak A = y/D of each test
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless; drop this line in a live notebook
import matplotlib.pyplot as plt
import numpy as np

import vivpeak

HERE = Path(__file__).resolve().parent
peaks = np.genfromtxt(HERE.parent / "marra2015" / "peaks.csv", delimiter=",", names=True)
sc, a = peaks["scruton"], peaks["amplitude"]
B, D = 0.300, 0.075  # section width and depth, m

# %% Each peak is a point of the envelope: H1*max(A) = Sc·B/(2πD) (Eq. 11)
h1 = vivpeak.damping_level(sc, B, D)
envelope = vivpeak.fit_envelope(a, h1, terms=2)  # Eq. 12, two terms, least squares
vdp = vivpeak.fit_van_der_pol(a, h1)  # H1* = h0 (1 − ε A²/4), fitted to the same points
print(envelope)
print(vdp)

# %% The peak at any Scruton number, without sweeping the wind speed (Eq. 10a)
sweep = np.geomspace(0.5, 200.0, 2000)
a_env, outside = envelope.peak_amplitude(sweep, B, D, return_extrapolated=True)
a_vdp = vdp.peak_amplitude(sweep, B, D)

predicted = envelope.peak_amplitude(sc, B, D)
print(f"{'Sc':>6} {'measured':>9} {'Eq. 12':>9} {'error':>7} {'vdP':>9} {'error':>7}")
for s, m, p, v in zip(sc, a, predicted, vdp.peak_amplitude(sc, B, D)):
    print(f"{s:6.1f} {m:9.5f} {p:9.5f} {(p - m) / m:7.1%} {v:9.5f} {(v - m) / m:7.1%}")

# %% Peak amplitude against Sc
fig, ax = plt.subplots(figsize=(6.4, 4.2))
ax.plot(sweep, np.ma.masked_where(outside, a_env), color="C0", label="envelope model (Eq. 12, n = 2)")
ax.plot(sweep, np.ma.masked_where(~outside, a_env), color="C0", ls=":", label="… extrapolated")
ax.plot(sweep, a_vdp, color="C1", ls="--", label="van der Pol")
ax.plot(sc, a, "ko", mfc="none", label="Marra et al. (2015)")
ax.set_xscale("log")
ax.set_xlabel("Scruton number Sc = 4πmξ₀/(ρBD)")
ax.set_ylabel("peak amplitude A = y/D")
ax.set_ylim(bottom=0)
ax.grid(True, which="both", alpha=0.3)
ax.legend()
fig.tight_layout()

out = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "marra_peak_vs_sc.png"
fig.savefig(out, dpi=120)
print(f"wrote {out}")
