#!/usr/bin/env python3
"""The core issue's benchmark job written with vectorised NumPy, for comparison with
`vivpeak run` (see README "Speed"): read the Marra peaks, fit Eq. 12 with n = 2 by variable
projection on the same 28 x 28 grid of decay scales (no polishing: that favours NumPy),
solve H1*max(A) = Sc B/(2 pi D) at 10^5 Scruton numbers by vectorised safeguarded Newton,
van der Pol beside it, and print the same thinned table.

    python3 bench/numpy_sweep.py examples/marra2015/peaks.csv 100000
"""
import sys
import time

import numpy as np

t_start = time.perf_counter()
path = sys.argv[1]
count = int(sys.argv[2]) if len(sys.argv) > 2 else 100_000
B, D = 0.3, 0.075

data = np.genfromtxt(path, delimiter=",", names=True)
sc_data, a_data = data["scruton"], data["amplitude"]
h_data = sc_data * B / (2 * np.pi * D)

# Eq. 12, n = 2, variable projection on a log grid of (c1 < c2).
amin, amax = a_data.min(), a_data.max()
grid = np.exp(np.linspace(np.log(max((amax - amin) / 200, amax * 1e-4)), np.log(20 * amax), 28))
i1, i2 = np.triu_indices(len(grid), k=1)
c1, c2 = grid[i1], grid[i2]
X = np.stack([np.ones((len(c1), len(a_data))), np.exp(-a_data / c1[:, None]), np.exp(-a_data / c2[:, None])], axis=2)
XtX = np.einsum("kmi,kmj->kij", X, X)
Xty = np.einsum("kmi,m->ki", X, h_data)
P = np.linalg.solve(XtX + 1e-12 * np.eye(3), Xty[..., None])[..., 0]
rss = ((np.einsum("kmi,ki->km", X, P) - h_data) ** 2).sum(axis=1)
k = np.argmin(rss)


def projected(theta):
    c = np.exp(theta)
    Xc = np.stack([np.ones_like(a_data), np.exp(-a_data / c[0]), np.exp(-a_data / c[1])], axis=1)
    p, *_ = np.linalg.lstsq(Xc, h_data, rcond=None)
    return Xc @ p - h_data, p


# Levenberg-Marquardt polish of the best grid point, as vivpeak does.
theta = np.log(np.array([c1[k], c2[k]]))
r, _ = projected(theta)
mu = 1e-3
for _ in range(100):
    J = np.empty((len(r), 2))
    for j in range(2):
        d = np.zeros(2)
        d[j] = 1e-6
        J[:, j] = (projected(theta + d)[0] - projected(theta - d)[0]) / 2e-6
    JtJ, g = J.T @ J, J.T @ r
    for _ in range(20):
        cand = theta + np.linalg.solve(JtJ + mu * np.diag(np.diag(JtJ) + 1e-12), -g)
        rc, _ = projected(cand)
        if rc @ rc < r @ r:
            done = (r @ r - rc @ rc) / (r @ r) < 1e-14
            theta, r, mu = cand, rc, max(mu * 0.3, 1e-12)
            break
        mu *= 10
    else:
        break
    if done:
        break
_, (p0, p1, p2) = projected(theta)
k1, k2 = np.exp(theta)

# Van der Pol: H = c0 + c2 A^2.
V = np.stack([np.ones_like(a_data), a_data**2], axis=1)
(v0, v2), *_ = np.linalg.lstsq(V, h_data, rcond=None)
h0, eps = v0, -4 * v2 / v0

# Sweep: bracketed Newton on [0, 40 max(c)], all levels at once.
sc = np.linspace(0.5, 80.0, count)
level = sc * B / (2 * np.pi * D)
lo = np.zeros(count)
hi = np.full(count, 40 * max(k1, k2))
x = 0.5 * (lo + hi)
for _ in range(60):
    e1, e2 = p1 * np.exp(-x / k1), p2 * np.exp(-x / k2)
    g = p0 + e1 + e2 - level
    dg = -(e1 / k1 + e2 / k2)
    above = g > 0
    lo = np.where(above, x, lo)
    hi = np.where(above, hi, x)
    newton = x - g / dg
    ok = (newton > lo) & (newton < hi)
    x_new = np.where(ok, newton, 0.5 * (lo + hi))
    if np.all(np.abs(x_new - x) <= 1e-12 * np.abs(x)):
        x = x_new
        break
    x = x_new
h_zero = p0 + p1 + p2
amax_env = np.where(level >= h_zero, 0.0, x)
extrapolated = (amax_env > amax) | ((amax_env > 0) & (amax_env < amin))
amax_vdp = np.where(level >= h0, 0.0, 2 * np.sqrt(np.clip((1 - level / h0) / eps, 0, None)))

step = max(1, -(-count // 60))
lines = [f"{'Sc':>8} {'level':>8} {'A envelope':>10} {'A vdP':>8} note"]
for i in list(range(0, count, step)) + [count - 1]:
    note = "extrapolated" if extrapolated[i] else ""
    lines.append(f"{sc[i]:8.4g} {level[i]:8.4g} {amax_env[i]:10.4g} {amax_vdp[i]:8.4g} {note}")
print("\n".join(lines))
print(f"# {extrapolated.sum()} of {count} extrapolated; compute {1e3 * (time.perf_counter() - t_start):.2f} ms", file=sys.stderr)
