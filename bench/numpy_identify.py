#!/usr/bin/env python3
"""The identification benchmark's job (bench/identify.toml) written with vectorised NumPy and
SciPy, for the speed comparison of bench/README.md: H1*(A) of one free-vibration record with
200 bootstrap replicates for its 90 % bands, by the method of vivpeak::identify
(docs/identification.md), step for step:

- the record read and checked (uniform time, finite, within the deck depth, not clipped);
- detrended, one real FFT; the Gaussian band-pass around the spectral centroid, the noise
  level from the spectrum's flanks, the band-passed signal at the full rate by an inverse
  real FFT (per-cycle peaks, the cross-check) and the analytic signal at baseband by a small
  inverse FFT; instantaneous amplitude and frequency;
- the window, the longest run above 5x the noise, the beating check;
- ln A(t) smoothed by the same P-spline (cubic B-splines on uniform knots, third-difference
  penalty, Demmler-Reinsch diagonalisation, lambda by inflated GCV on the same grid and
  golden-section search, x 0.1), the rate xi_tot = -(d ln A/dt)/omega0;
- the settled end: the settled amplitude from the tail, the run shortened to the approach and
  a margin, smoothed again, the amplitudes the smoothed envelope crosses against the
  record's direction cut, the grid with the steady point, xi_tot at the grid by crossings;
- the bootstrap: correlated envelope noise (white noise through the same Gaussian kernel),
  its level from six pilot refits at fixed lambda, 200 replicates refitted with lambda chosen
  afresh (a decade either side, 6 golden steps), xi_tot at the grid by crossings, the
  bias-corrected, widened 90 % band;
- H1* = 2m[xi0 - xi_tot]/(rho D^2) with its band, printed as a table.

Vectorised: the FFTs are NumPy's/SciPy's, the basis a sparse matrix, GCV on its grid for all
lambda at once, and the replicates as one array (200 x n) through every step (their noise
by one batched FFT convolution, their refits and golden-section searches side by side, their
crossings with every grid level at once). The random numbers are NumPy's, so the replicates
are the same procedure, not the same draws. vivpeak's `run` does more than this (it also
fits Eq. 12 to the curve and to every replicate, and solves the peak and its band).

    python3 bench/numpy_identify.py bench/identify.toml   (prints the curve; with --times,
                                                           the time of each step to stderr)
"""
import math
import os
import sys
import time
import tomllib
from pathlib import Path

# One BLAS thread: the matrices here are small (83 x 83), and OpenBLAS's threads on this
# 2-core machine made the job 1 s slower (eigh 150 ms a call instead of 1 ms). In NumPy's
# favour, as everything below.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.fft as sfft  # noqa: E402
import scipy.linalg as sla  # noqa: E402
import scipy.sparse as sp  # noqa: E402

T_START = time.perf_counter()
MARKS = []


def mark(what):
    MARKS.append((what, time.perf_counter()))


TRIM_SIGMAS = 6.0
MIN_CYCLES = 8.0
BEAT_LIMIT = 0.005
SNR = 5.0
CORR_SIGMAS = 3.5449077018110318
GCV_GAMMA = 1.4
UNDERSMOOTH = 0.1
MAX_INTERVALS = 80
TAIL = 0.1
MAX_EXTRAPOLATION = 0.01
EXTRAPOLATION_ERROR = 0.1
NEGLIGIBLE = 1e-6
LEVEL = 0.90
WIDEN = 1.5
MIN_REPLICATES = 10


def fast_len(n):
    """The smallest n' >= n with only the factors 2, 3 and 5."""
    m = max(n, 1)
    while True:
        k = m
        for p in (2, 3, 5):
            while k % p == 0:
                k //= p
        if k == 1:
            return m
        m += 1


# ---------------------------------------------------------------------------------------
# The case and the record

case_path = Path(sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("--") else "bench/identify.toml")
case = tomllib.loads(case_path.read_text())
sig = case["aero"]["signal"][0]
RHO = case["air"]["density"]
DEPTH = case["section"]["depth"]
MASS, OMEGA, XI0 = sig["mass"], sig["omega"], sig["damping"]
BAND = sig.get("bandwidth", 0.1)
POINTS = sig.get("points", 25)
NBOOT = sig.get("bootstrap", 200)
SEED = sig.get("seed", 1)
F0 = OMEGA / (2 * math.pi)
K_H1 = 2 * MASS / (RHO * DEPTH * DEPTH)

data = np.loadtxt(case_path.parent / sig["file"], delimiter=",", skiprows=1, usecols=(0, 1))
t_rec, y = data[:, 0], data[:, 1]
mark("read")

n = len(y)
if n < 64:
    sys.exit("too short")
if not (np.isfinite(t_rec).all() and np.isfinite(y).all()):
    sys.exit("not finite")
dts = np.diff(t_rec)
mean_dt = (t_rec[-1] - t_rec[0]) / (n - 1)
if (dts <= 0).any() or (np.abs(dts - mean_dt) > 0.05 * mean_dt).any():
    sys.exit("uneven or not increasing")
fs = (n - 1) / (t_rec[-1] - t_rec[0])
if fs <= 2 * F0 * (1 + 8 * BAND):
    sys.exit("undersampled")
if np.abs(y - y.mean()).max() > DEPTH:
    sys.exit("larger than the depth: mm?")
# Clipping: a run at the largest or smallest value (not touching the ends) of 5 % of a cycle,
# at least 3 samples, and twice as long as a quantised sine stays on its top level.
lo_y, hi_y = y.min(), y.max()
tol = 1e-9 * (hi_y - lo_y)
per_cycle = fs / F0
min_run = max(math.ceil(0.05 * per_cycle), 3)
for value in (hi_y, lo_y):
    at = np.abs(y - value) <= tol
    edges = np.diff(np.concatenate(([0], at.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    keep = (starts > 0) & (ends < n)
    longest = (ends - starts)[keep].max(initial=0)
    if longest >= min_run:
        d = np.abs(y - value)
        q = d[d > tol].min()
        amp = 0.5 * (hi_y - lo_y)
        top = math.acos(1 - min(q / amp, 2)) / math.pi
        if longest >= math.ceil(2 * top * per_cycle) + 1:
            sys.exit("clipped")
mark("checks")

# ---------------------------------------------------------------------------------------
# Band-pass and analytic signal (signal.rs)

dt = 1 / fs
sigma_f = BAND * F0
sigma_t = 1 / (2 * math.pi * sigma_f)
trim = TRIM_SIGMAS * sigma_t
guard = math.ceil(2 * trim * fs)
L = fast_len(n + 2 * guard)
L = fast_len(L + L % 2)
idx = np.arange(n)
xm = (n - 1) / 2
b_line = np.dot(idx - xm, y - y.mean()) / np.dot(idx - xm, idx - xm)
a_line = y.mean() - b_line * xm
spectrum = sfft.rfft(y - a_line - b_line * idx, L)
df = fs / L
k_lo = max(math.floor((F0 - 3 * sigma_f) / df), 1)
k_hi = min(math.ceil((F0 + 3 * sigma_f) / df), L // 2)
p = np.abs(spectrum[k_lo:k_hi + 1]) ** 2
centre = (p * np.arange(k_lo, k_hi + 1) * df).sum() / p.sum()
band_lo = max(math.floor((centre - 6 * sigma_f) / df), 1)
band_hi = min(math.ceil((centre + 6 * sigma_f) / df), L // 2)
kb = np.arange(band_lo, band_hi + 1)
gain = np.exp(-0.5 * ((kb * df - centre) / sigma_f) ** 2)
flank = []
for side in (-1, 1):
    f1, f2 = centre + side * 10 * sigma_f, centre + side * 30 * sigma_f
    k1 = max(math.ceil(min(f1, f2) / df), 1)
    k2 = min(math.floor(max(f1, f2) / df), L // 2)
    flank.append(np.abs(spectrum[k1:k2 + 1]) ** 2)
flank = np.concatenate(flank)
noise = math.sqrt(np.median(flank) / math.log(2) / n * ((2 * gain) ** 2).sum() / L) if len(flank) else 0.0
# the band-passed signal at the full rate, and its per-cycle peaks
filtered = np.zeros(L // 2 + 1, complex)
filtered[kb] = spectrum[kb] * gain
if band_hi == L // 2:
    filtered[band_hi] = filtered[band_hi].real
x_bp = sfft.irfft(filtered, L)[:n]
ax = np.abs(x_bp)
a3, b3, c3 = ax[:-2], ax[1:-1], ax[2:]
sg = np.sign(x_bp)
is_peak = (b3 > a3) & (b3 >= c3) & (sg[:-2] == sg[1:-1]) & (sg[2:] == sg[1:-1])
pi_ = np.flatnonzero(is_peak) + 1
pa, pb, pc = ax[pi_ - 1], ax[pi_], ax[pi_ + 1]
den = pa - 2 * pb + pc
with np.errstate(divide="ignore", invalid="ignore"):
    off = np.where(den < 0, 0.5 * (pa - pc) / den, 0.0)
peak_t = (pi_ + off) * dt
peak_v = np.where(den < 0, pb - 0.25 * (pa - pc) * off, pb)
# analytic signal at baseband
kc = round(centre / df)
t_len = L * dt
m_base = fast_len(max(math.ceil(8 * F0 * t_len), int(2 * (band_hi - band_lo + 1)) + 8))
base = np.zeros(m_base, complex)
np.add.at(base, (kb - kc) % m_base, spectrum[kb] * (2 * gain / L))
base = np.fft.ifft(base) * m_base
step = t_len / m_base
count = min(math.floor(((n - 1) * dt) / step) + 1, m_base)
env_t = np.arange(count) * step
env_a = np.abs(base[:count])
zz = base[:count]
ja = np.maximum(np.arange(count) - 1, 0)
jb = np.minimum(np.arange(count) + 1, count - 1)
env_f = kc * df + np.angle(zz[jb] * np.conj(zz[ja])) / (2 * math.pi * step * np.maximum(jb - ja, 1))
mark("band-pass and analytic signal")

# ---------------------------------------------------------------------------------------
# The record's run, beating (transient.rs)

if abs(centre - F0) > 2 * sigma_f:
    sys.exit("wrong frequency")
duration = (n - 1) / fs
w0, w1 = trim, duration - trim
win = np.flatnonzero((env_t >= w0) & (env_t <= w1))
amax = env_a[win].max()
above = (env_a[win] > SNR * noise) & (env_a[win] > 0)
edges = np.diff(np.concatenate(([0], above.astype(np.int8), [0])))
rs, re_ = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
longest = np.argmax(re_ - rs)
run = win[rs[longest]:re_[longest]]
run_cycles = len(run) * step * F0
if run_cycles < MIN_CYCLES:
    sys.exit("low signal")
fmed = np.median(env_f[run])
w = env_a[run] ** 2
spread = math.sqrt((w * (env_f[run] - fmed) ** 2).sum() / w.sum()) / F0
if spread > BEAT_LIMIT:
    sys.exit("beating")
corr = CORR_SIGMAS * sigma_t / step


# ---------------------------------------------------------------------------------------
# The P-spline (smooth.rs)

def basis(t0, h, intervals, t):
    u = np.clip((t - t0) / h, 0, intervals)
    j = np.minimum(np.floor(u).astype(int), intervals - 1)
    s = u - j
    r = 1 - s
    b = np.stack([r ** 3 / 6, (3 * s ** 3 - 6 * s ** 2 + 4) / 6, (-3 * s ** 3 + 3 * s ** 2 + 3 * s + 1) / 6, s ** 3 / 6], 1)
    d = np.stack([-r * r / 2 / h, (3 * s * s - 4 * s) / 2 / h, (-3 * s * s + 2 * s + 1) / 2 / h, s * s / 2 / h], 1)
    return j, b, d


class PSpline:
    def __init__(self, t, yv, wv, intervals, corr):
        self.n = len(t)
        self.t0, self.h, self.iv = t[0], (t[-1] - t[0]) / intervals, intervals
        nb = intervals + 3
        self.nb = nb
        j, b, d = basis(self.t0, self.h, intervals, t)
        rows = np.repeat(np.arange(self.n), 4)
        cols = (j[:, None] + np.arange(4)).ravel()
        self.B = sp.csr_matrix((b.ravel(), (rows, cols)), shape=(self.n, nb))
        self.Dm = sp.csr_matrix((d.ravel(), (rows, cols)), shape=(self.n, nb))
        self.w = wv
        G = (self.B.T @ sp.diags(wv) @ self.B).toarray()
        D3 = np.diff(np.eye(nb), 3, axis=0)
        P = D3.T @ D3
        G += 1e-10 * np.trace(G) / nb * np.eye(nb)
        Lc = np.linalg.cholesky(G)
        X = sla.solve_triangular(Lc, P, lower=True)
        M = sla.solve_triangular(Lc, X.T, lower=True)
        dvals, U = np.linalg.eigh(0.5 * (M + M.T))
        self.d = np.maximum(dvals, 0)
        self.T = sla.solve_triangular(Lc.T, U, lower=False)
        self.scale = nb / self.d.sum() if self.d.sum() > 0 else 1.0
        self.n_eff = self.n / max(corr, 1)
        self.lam, self.coef = self.select(yv[:, None], None)
        self.coef = self.coef[:, 0]
        self.lam = self.lam[0]
        self.edf = (1 / (1 + self.lam * self.d)).sum()
        self.resid = yv - self.B @ self.coef

    def gcv(self, Y, bt, log_l):
        """GCV of each column of Y at its own log10(lambda/scale) (vector): the fitted
        values through the sparse basis."""
        lam = self.scale * 10.0 ** log_l
        edf = (1 / (1 + lam[None, :] * self.d[:, None])).sum(0)
        denom = 1 - GCV_GAMMA * edf / self.n_eff
        C = self.T @ (bt / (1 + lam[None, :] * self.d[:, None]))
        rss = (self.w[:, None] * (Y - self.B @ C) ** 2).sum(0)
        return np.where(denom > 0, rss / self.n / denom ** 2, np.inf)

    def select(self, Y, near):
        """lambda (x UNDERSMOOTH) and the coefficients for each column of Y; near: the
        log10 of the previous choice (a decade either side) or None (the whole grid)."""
        R = Y.shape[1]
        bt = self.T.T @ (self.B.T @ (self.w[:, None] * Y))
        grid = np.arange(-8, 6.01, 0.5) if near is None else near + np.array([-1, -0.5, 0, 0.5, 1])
        vals = np.stack([self.gcv(Y, bt, np.full(R, g)) for g in grid])  # (grid, R)
        ib = np.argmin(vals, 0)
        a = grid[np.maximum(ib - 1, 0)]
        bb = grid[np.minimum(ib + 1, len(grid) - 1)]
        g = 0.618033988749895
        x1, x2 = bb - g * (bb - a), a + g * (bb - a)
        f1, f2 = self.gcv(Y, bt, x1), self.gcv(Y, bt, x2)
        for _ in range(12 if near is None else 6):
            left = f1 < f2
            bb = np.where(left, x2, bb)
            a = np.where(left, a, x1)
            nx1 = np.where(left, bb - g * (bb - a), x2)
            nx2 = np.where(left, x1, a + g * (bb - a))
            fn = self.gcv(Y, bt, np.where(left, nx1, nx2))
            f2 = np.where(left, f1, fn)
            f1 = np.where(left, fn, f2)
            x1, x2 = nx1, nx2
        best = np.where(f1 < f2, x1, x2)
        best = np.where(vals[ib, np.arange(R)] < np.minimum(f1, f2), grid[ib], best)
        lam = self.scale * 10.0 ** best * UNDERSMOOTH
        return lam, self.T @ (bt / (1 + lam[None, :] * self.d[:, None]))

    def refit_fixed(self, Y):
        bt = self.T.T @ (self.B.T @ (self.w[:, None] * Y))
        return self.T @ (bt / (1 + self.lam * self.d[:, None]))


def smooth(run_idx):
    tt = env_t[run_idx]
    ly = np.log(env_a[run_idx])
    wv = (env_a[run_idx] / amax) ** 2
    intervals = int(np.clip(round(len(run_idx) * step * F0 / 1.5), 6, MAX_INTERVALS))
    f = PSpline(tt, ly, wv, intervals, corr)
    lnamp = f.B @ f.coef
    amp = np.exp(lnamp) / DEPTH
    rate = -(f.Dm @ f.coef) / OMEGA
    return dict(tt=tt, wv=wv, fit=f, lnamp=lnamp, amp=amp, rate=rate)


sm = smooth(run)
change = sm["amp"][-1] / sm["amp"][0] - 1
if abs(change) < 0.05:
    sys.exit("steady")
decay = change < 0
mark("smoothing")


# ---------------------------------------------------------------------------------------
# The settled end (settle.rs)

def against_flow(a):
    """Intervals of amplitude crossed against the record's direction, merged."""
    x = a if decay else -a
    floor = np.minimum.accumulate(x)
    up = x > floor
    if not up.any():
        return []
    edges = np.diff(np.concatenate(([0], up.astype(np.int8), [0])))
    s0, s1 = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    iv = [(floor[i], x[i:j].max()) for i, j in zip(s0, s1)]
    iv = [(min(p, q), max(p, q)) for p, q in ((u * (1 if decay else -1), v * (1 if decay else -1)) for u, v in iv)]
    iv = sorted((p, q) for p, q in iv if q - p > NEGLIGIBLE * max(abs(p), abs(q)))
    merged = []
    for p, q in iv:
        if merged and p <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], q))
        else:
            merged.append((p, q))
    return merged


def first_turn(a):
    x = a if decay else -a
    floor = np.minimum.accumulate(x)
    up = np.flatnonzero(x - floor > NEGLIGIBLE * np.abs(floor))
    if len(up) == 0:
        return None
    i = up[0]
    return int(np.flatnonzero(x[:i] == floor[i])[-1])


def line(tv, v):
    tm = tv.mean()
    b = np.dot(tv - tm, v - v.mean()) / np.dot(tv - tm, tv - tm)
    return v.mean(), b, tm


amp, rate = sm["amp"], sm["rate"]
rt = np.abs(rate)
tail_n = max(len(rate) // 20, 1)
rate_settled = rt[-tail_n:].mean() < 0.1 * rt.max()
settled = None
nn = len(amp)
k = nn - min(max(int(TAIL * nn), 3), nn)
tail = amp[k:]
mean_t = tail.mean()
if rate_settled:
    wander = math.sqrt(((tail - mean_t) ** 2).mean())
    bandw = max(3 * wander, 1e-4 * mean_t)
    dd = np.abs(amp[:k] - mean_t)
    sel = (dd >= 2 * bandw) & (dd <= max(min(20 * bandw, 0.05 * mean_t), 4 * bandw))
    beta = np.nan
    if sel.sum() >= 5:
        beta = line(amp[:k][sel], rate[:k][sel])[1]
    raw = env_a[run][k:] / DEPTH
    rmean, slope, tm = line(sm["tt"][k:], raw)
    resid = math.sqrt(((raw - rmean - slope * (sm["tt"][k:] - tm)) ** 2).mean())
    sxx = ((sm["tt"][k:] - tm) ** 2).sum()
    indep = max(len(raw) / max(corr, 1), 1)
    turns = any(q - p > NEGLIGIBLE * p for p, q in against_flow(tail))
    mean_error = resid / math.sqrt(indep)
    forward = slope < 0 if decay else slope > 0
    est = None
    if beta > 0:
        per = OMEGA * rmean * beta
        corr_c = slope / per
        noise_c = resid * math.sqrt(corr / sxx) / per
        if not turns and forward and abs(corr_c) > 3 * noise_c:
            est = (rmean + corr_c, math.hypot(mean_error, noise_c) + EXTRAPOLATION_ERROR * abs(corr_c))
        else:
            est = (rmean, mean_error)
    elif abs(amp[-1] / mean_t - 1) < 1e-4:
        est = (rmean, mean_error)
    if est and abs(est[0] - amp[-1]) <= MAX_EXTRAPOLATION * amp[-1]:
        entry = int(np.argmax(np.abs(amp - est[0]) <= bandw)) if (np.abs(amp - est[0]) <= bandw).any() else nn - 1
        settled = dict(amplitude=est[0], error=est[1], band=bandw, entry=entry)
if settled:
    margin = math.ceil(20 / (F0 * step))
    keep = settled["entry"] + max(settled["entry"] // 2, margin)
    if keep < nn - nn // 10:
        sm = smooth(run[:keep])
amp, rate = sm["amp"], sm["rate"]
lo, hi = amp.min(), amp.max()
turns_all = against_flow(amp)
end = None
if settled:
    near = np.abs(amp - settled["amplitude"]) <= 3 * settled["band"]
    frm = int(np.argmax(near)) if near.any() else len(amp) - 1
    st = first_turn(amp[frm:])
    if st is not None:
        rest = amp[frm + st:]
        s_a = settled["amplitude"]
        end = (min(lo, s_a), max(rest.max(), s_a)) if decay else (min(rest.min(), s_a), max(hi, s_a))
elif turns_all:
    cand = turns_all[0] if decay else turns_all[-1]
    if (decay and cand[0] <= lo) or (not decay and cand[1] >= hi):
        end = cand
if end:
    a_, b_ = end
    kept = []
    for p, q in turns_all:
        if p <= b_ and q >= a_:
            a_, b_ = min(a_, p), max(b_, q)
        else:
            kept.append((p, q))
    end, turns_all = (a_, b_), kept
und = sorted(turns_all + ([end] if end else []))
ga, gb = lo, hi
for p, q in und:
    if p <= ga:
        ga = max(ga, q)
for p, q in reversed(und):
    if q >= gb:
        gb = min(gb, p)


def uniform(a, b, m):
    return a + (b - a) * np.clip(np.arange(m) / max(m - 1, 1), 1e-9, 1 - 1e-9)


def inside(v):
    return np.array([any(p < x < q for p, q in und) for x in v], bool)


steady_at = None
if settled:
    s_a = settled["amplitude"]
    near_end, far = (max(ga, s_a), gb) if decay else (min(gb, s_a), ga)
    stp = abs(far - s_a) / max(POINTS - 1, 1)
    if abs(near_end - s_a) < stp:
        grid = uniform(s_a, far, POINTS)
        grid[0] = s_a
    else:
        grid = np.concatenate(([s_a], uniform(near_end, far, POINTS - 1)))
    grid = grid[(grid == s_a) | ~inside(grid)]
    if not decay:
        grid = grid[::-1]
    steady_at = int(np.flatnonzero(grid == s_a)[0])
else:
    grid = uniform(ga, gb, POINTS)
    grid = grid[~inside(grid)]


def at_crossings(A, Rt, levels):
    """xi at each level: the mean over the crossings of A (rows: replicates) of the rate,
    interpolated; all replicates at once, level by level (a (levels, replicates, samples)
    array at once was 100 MB a temporary and 3x slower)."""
    A = np.atleast_2d(A)
    Rt = np.atleast_2d(Rt)
    p, q = A[:, :-1], A[:, 1:]
    r0, dr = Rt[:, :-1], np.diff(Rt, axis=1)
    dq = q - p
    out = np.full((A.shape[0], len(levels)), np.nan)
    for i, lv in enumerate(levels):
        cross = ((p - lv) * (q - lv) <= 0) & (dq != 0)
        flat = (p == lv) & (q == lv)
        with np.errstate(divide="ignore", invalid="ignore"):
            val = np.where(cross, r0 + (lv - p) / dq * dr, 0.0)
        val = val.sum(1) + np.where(flat, Rt[:, 1:], 0.0).sum(1)
        cnt = cross.sum(1) + flat.sum(1)
        with np.errstate(invalid="ignore", divide="ignore"):
            out[:, i] = np.where(cnt > 0, val / cnt, np.nan)
    return out


xi = at_crossings(amp, rate, grid)[0]
if steady_at is not None:
    xi[steady_at] = 0.0
# the cross-check against the per-cycle peaks
tt = sm["tt"]
inr = (peak_t >= tt[0]) & (peak_t <= tt[-1])
zp = np.interp(peak_t[inr], env_t, env_a)
okp = zp > 0
peak_mismatch = math.sqrt(((peak_v[inr][okp] / zp[okp] - 1) ** 2).mean()) if okp.any() else math.nan
mark("settled end, grid and crossings")

# ---------------------------------------------------------------------------------------
# The bootstrap

fit = sm["fit"]
nt = len(tt)
sw = np.sqrt(sm["wv"])
e2 = ((fit.resid * sw) ** 2).sum()
rng = np.random.default_rng(SEED)
s_noise = sigma_t / step
half = math.ceil(4 * s_noise)
kernel = np.exp(-0.5 * ((np.arange(2 * half + 1) - half) / s_noise) ** 2)
kernel /= math.sqrt((kernel ** 2).sum())


def correlated(count):
    """`count` draws of the envelope noise: white noise through the kernel, by one batched
    real FFT along the rows (the direct convolution's first nt outputs)."""
    m = len(kernel)
    white = rng.standard_normal((count, nt + m))
    nf = sfft.next_fast_len(nt + 2 * m, real=True)
    kf = sfft.rfft(kernel[::-1], nf)
    full = sfft.irfft(sfft.rfft(white, nf, axis=1) * kf[None, :], nf, axis=1)
    return full[:, m - 1:m - 1 + nt]


pilots = correlated(6)
Yp = (pilots / sw[None, :]).T
Cp = fit.refit_fixed(Yp)
pilot = (((Yp - fit.B @ Cp) * sw[:, None]) ** 2).sum()
level = math.sqrt(e2 / (pilot / 6))
steady_slope = 0.0
if steady_at is not None:
    j = 1 if steady_at == 0 else steady_at - 1
    steady_slope = (xi[j] - xi[steady_at]) / (grid[j] - grid[steady_at])
draws = correlated(NBOOT)
Yb = sm["lnamp"][:, None] + level * (draws / sw[None, :]).T
near_l = math.log10(fit.lam / (fit.scale * UNDERSMOOTH))
_, Cb = fit.select(Yb, near_l)
Ab = (np.exp(fit.B @ Cb) / DEPTH).T
Rb = (-(fit.Dm @ Cb) / OMEGA).T
reps = at_crossings(Ab, Rb, grid)
if steady_at is not None:
    reps[:, steady_at] = steady_slope * settled["error"] * rng.standard_normal(NBOOT)
mark("bootstrap")

# ---------------------------------------------------------------------------------------
# H1* and its band (h1_curve.rs, bootstrap.rs)

h1 = K_H1 * (XI0 - xi)
h1_reps = K_H1 * (XI0 - reps)
alpha = 0.5 * (1 - LEVEL)
finite = np.isfinite(h1_reps)
enough = finite.sum(0) >= MIN_REPLICATES
q_lo = np.nanquantile(h1_reps, alpha, axis=0)
q_hi = np.nanquantile(h1_reps, 1 - alpha, axis=0)
med = np.nanquantile(h1_reps, 0.5, axis=0)
c = 2 * h1 - med
wd = WIDEN * 0.5 * (q_hi - q_lo)
band_lo = np.where(enough, np.minimum(c, h1) - wd, np.nan)
band_hi = np.where(enough, np.maximum(c, h1) + wd, np.nan)
mark("bands")

out = ["A,H1,low,high"]
out += [f"{a:.6g},{h:.6g},{l:.6g},{u:.6g}" for a, h, l, u in zip(grid, h1, band_lo, band_hi)]
print("\n".join(out))
print(f"# settled at {settled['amplitude'] if settled else None}; peak mismatch {peak_mismatch:.4f}; "
      f"{nt} envelope samples smoothed; lambda {fit.lam:.3e}")
if "--times" in sys.argv:
    prev = T_START
    for what, t in MARKS:
        print(f"{what}: {1e3 * (t - prev):.1f} ms", file=sys.stderr)
        prev = t
    print(f"total after start: {1e3 * (time.perf_counter() - T_START):.1f} ms", file=sys.stderr)
