"""Writes family.csv: a SYNTHETIC H1*(A, K) family for the B/D = 4 rectangle (not measured).

Its exact upper boundary at every tabulated amplitude is the Eq. 12 envelope fitted to the
Marra et al. (2015) peak amplitudes (examples/marra2015, `vivpeak run` there):
    E(A) = P0 + P1 exp(-A/c1) + P2 exp(-A/c2)
Curve k (Ur_k from 8.0 to 9.7) is  H_k(A) = P0 + (E(A) - P0) exp(-kappa ln^2(A/A_k)):
it touches E at A_k (geometric from the data's smallest to largest amplitude, larger
amplitudes at higher Ur as in the Marra tests) and lies below E elsewhere.
Run: python3 make_family.py > family.csv
"""
import math

P0, P1, C1, P2, C2 = -0.6007375220397368, 25063.131432395967, 0.001398001681499896, 74.74679687993105, 0.01811759773794742
KAPPA = 1.5
N = 21
LO, HI = 0.011, 0.06545


def env(a):
    return P0 + P1 * math.exp(-a / C1) + P2 * math.exp(-a / C2)


touch = [LO * (HI / LO) ** (k / (N - 1)) for k in range(N)]
# Amplitude grid: the touch points and the geometric midpoints between them.
grid = sorted(touch + [math.sqrt(touch[k] * touch[k + 1]) for k in range(N - 1)])
print("# SYNTHETIC family (see SOURCE.md): upper boundary = Eq. 12 fit to Marra et al. 2015")
print("ur,amplitude,h1")
for k in range(N):
    ur = 8.0 + 1.7 * k / (N - 1)
    for a in grid:
        h = P0 + (env(a) - P0) * math.exp(-KAPPA * math.log(a / touch[k]) ** 2)
        print(f"{ur:.4f},{a:.6g},{h:.8g}")
