"""Vectorised NumPy version of the benchmark job (bench/case.toml), for the speed comparison
of docs/README-flex.md: 5 modes x 100 damping ratios x the 21-curve synthetic family x
2,500-point shapes, envelope (held below its data), DF and van der Pol, rigid and flexible.

Same method, in array form: H̄(a) = Σ_j w_j φ_j² H(a|φ_j|) / Σ w φ² on a grid of a
(NA points) for every curve at once (np.interp, i.e. linear in A rather than PCHIP), the
largest downward crossing of each damping level found on that grid. It is less accurate
than vivpeak (linear interpolation, grid-resolution roots), so the comparison flatters NumPy.
Run: python3 bench/numpy_flex.py   (prints the time of the computation, files read first)
     python3 bench/numpy_flex.py --once   (the whole job once, as a process: what `vivpeak run
     bench/case.toml` is timed against, whole process against whole process)
"""
import math
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
P0, P1, C1, P2, C2 = -0.6007375220397368, 25063.131432395967, 0.001398001681499896, 74.74679687993105, 0.01811759773794742
LO, HI = 0.011, 0.06545
H0, EPS = 31.879973999076057, 1137.618282022777
RHO, B, D = 1.225, 24.0, 6.0
NA = 400


def load():
    fam = np.loadtxt(HERE / "../examples/synthetic-b4/family.csv", delimiter=",", skiprows=2)
    curves = [(ur, fam[fam[:, 0] == ur, 1], fam[fam[:, 0] == ur, 2]) for ur in np.unique(fam[:, 0])]
    shapes = [np.loadtxt(HERE / f"mode{k}.csv", delimiter=",", skiprows=1) for k in range(1, 6)]
    return curves, shapes


def envelope(a):
    a = np.maximum(a, LO)  # hold below the data
    return P0 + P1 * np.exp(-a / C1) + P2 * np.exp(-a / C2)


def largest_root(grid, h, level):
    """Largest a where h falls through level (h: (..., NA)), linear between grid points."""
    g = h - level[:, None] if h.ndim == 1 else h - level[:, None, None]
    down = (g[..., :-1] > 0) & (g[..., 1:] <= 0)
    idx = np.where(down.any(-1), down.shape[-1] - 1 - np.argmax(down[..., ::-1], -1), -1)
    safe = np.maximum(idx, 0)
    g0 = np.take_along_axis(g, safe[..., None], -1)[..., 0]
    g1 = np.take_along_axis(g, safe[..., None] + 1, -1)[..., 0]
    a0, a1 = grid[safe], grid[safe + 1]
    root = a0 + (a1 - a0) * g0 / (g0 - g1)
    return np.where(idx >= 0, root, 0.0)


def run(curves, shapes):
    damping = np.linspace(0.0005, 0.01, 100)
    omega = 1.2 + 0.4 * np.arange(1, 6)
    grid_env = np.linspace(1e-4, 0.2, NA)
    grid_df = np.linspace(LO, HI, NA)
    out = []
    for k, sh in enumerate(shapes):
        x, phi = sh[:, 0], sh[:, 1] / np.abs(sh[:, 1]).max()
        w = np.zeros_like(x)
        dx = np.diff(x)
        w[:-1] += dx / 2
        w[1:] += dx / 2
        W = w * phi**2
        W /= W.sum()
        s = np.abs(phi)
        amp_env = grid_env[:, None] * s[None, :]
        hbar_env = (envelope(amp_env) * W).sum(1)
        amp_df = grid_df[:, None] * s[None, :]
        hbar_df = np.stack(
            [(np.interp(np.maximum(amp_df, a_c[0]), a_c, h_c) * W).sum(1) for _, a_c, h_c in curves]
        )
        m4 = (W * s**2).sum()
        sc = 4 * math.pi * 30.0e3 * damping / (RHO * B * D)
        level = sc * B / (2 * math.pi * D)
        a_env = largest_root(grid_env, hbar_env, level)
        a_rigid = largest_root(grid_env, envelope(grid_env), level)
        a_df = largest_root(grid_df, hbar_df, level).max(-1)
        rigid_df = np.stack([np.interp(grid_df, a_c, h_c) for _, a_c, h_c in curves])
        a_df_rigid = largest_root(grid_df, rigid_df, level).max(-1)
        ratio = np.clip(1 - level / H0, 0, None)
        a_vdp = 2 * np.sqrt(ratio / (EPS * m4))
        out.append((a_env, a_rigid, a_df, a_df_rigid, a_vdp, omega[k]))
    return out


if __name__ == "__main__":
    import sys

    curves, shapes = load()
    if "--once" in sys.argv[1:]:
        a_env, a_rigid, a_df, a_dfr, a_vdp, _ = run(curves, shapes)[0]
        print(f"mode 1, xi = {0.0005 + 0.0095 * 40 / 99:.5f}: A env {a_env[40]:.5f} rigid {a_rigid[40]:.5f} DF {a_df[40]:.5f}")
        sys.exit(0)
    run(curves, shapes)  # warm up
    best = math.inf
    for _ in range(5):
        t = time.perf_counter()
        res = run(curves, shapes)
        best = min(best, time.perf_counter() - t)
    print(f"numpy: best of 5 = {best * 1e3:.1f} ms (NA = {NA} grid points in a)")
    a_env, a_rigid, a_df, a_dfr, a_vdp, _ = res[0]
    print(f"mode 1, xi = {0.0005 + 0.0095 * 40 / 99:.5f}: A env {a_env[40]:.5f} rigid {a_rigid[40]:.5f} DF {a_df[40]:.5f}")
