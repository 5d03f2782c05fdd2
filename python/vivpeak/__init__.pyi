"""Type stubs of vivpeak: the peak vertical VIV amplitude of bridge decks on NumPy arrays.

Units: SI (m, kg/m, rad/s or Hz, kg/m^3). Amplitudes A = y/D (dimensionless). H1* is
D-based. Sc = 4 pi m xi0 / (rho B D). Damping level of a steady amplitude: Sc B / (2 pi D)
(Eq. 11). No result is ever NaN: 0 = no VIV, inf = unbounded growth, masked = no value.
"""

import os
from typing import Any, Literal, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Floats = npt.NDArray[np.float64]
Bools = npt.NDArray[np.bool_]
Masked = np.ma.MaskedArray
PathLike = Union[str, "os.PathLike[str]"]
TermsChoice = Union[Literal[1, 2, 3, 4], Literal["auto"], int]
FitChoice = Literal["least-squares", "one-sided", "none"]

class VivpeakWarning(UserWarning):
    """What the command line prints as `warning:`."""

class Envelope:
    """The upper envelope H1*max(A) (Eq. 12: p0 + sum p_i exp(-A/c_i)), or with fit="none"
    the data's upper boundary itself (PCHIP over the data's amplitude range)."""

    def __init__(
        self,
        p0: float,
        terms: Sequence[Union[Tuple[float, float], dict[str, float]]],
        amplitude_range: Union[Tuple[float, float], None] = None,
    ) -> None:
        """Eq. 12 given directly: terms as (p, c) pairs (c > 0, units of A = y/D) or
        {"p": ..., "c": ...}; amplitude_range = (lo, hi) of the data it was fitted to."""
    @property
    def p0(self) -> Union[float, None]:
        """P0 = H1*max(A -> inf); None with fit="none"."""
    @property
    def terms(self) -> list[Tuple[float, float]]:
        """(P_i, c_i) of Eq. 12, c_i in units of A = y/D; empty with fit="none"."""
    @property
    def rmse(self) -> Union[float, None]:
        """RMS residual in H1* at the fitted points (None when given directly)."""
    @property
    def amplitude_range(self) -> Union[Tuple[float, float], None]:
        """(min, max) amplitude A = y/D of the data."""
    @property
    def fit(self) -> str:
        """"least-squares", "one-sided", "none" or "case" (given directly)."""
    @property
    def h1_at_zero(self) -> float:
        """H1*max(0) = P0 + sum P_i: no VIV above this damping level."""
    @property
    def summary(self) -> dict[str, Any]:
        """The command line's JSON `envelope` object (uncertainty, aicc, undershoot, ...)."""
    @overload
    def h1(self, a: float) -> float: ...
    @overload
    def h1(self, a: ArrayLike) -> Floats:
        """H1*max at amplitudes a = y/D >= 0 (-inf outside the data with fit="none")."""
    @overload
    def peak_amplitude(
        self, scruton: float, width: float, depth: float, return_extrapolated: Literal[False] = ...
    ) -> float: ...
    @overload
    def peak_amplitude(
        self, scruton: ArrayLike, width: float, depth: float, return_extrapolated: Literal[False] = ...
    ) -> Floats: ...
    @overload
    def peak_amplitude(
        self, scruton: ArrayLike, width: float, depth: float, return_extrapolated: Literal[True]
    ) -> Tuple[Floats, Bools]:
        """Peak A = y/D of the rigid section at each Sc (Eq. 10a) for a section B x D (m):
        0 without VIV, inf for unbounded growth (fit="none": the data's smallest amplitude
        where the peak lies below it, flagged); optionally the extrapolation flags."""
    def extrapolated(self, scruton: ArrayLike, width: float, depth: float) -> Bools:
        """Whether each peak lies outside the data's amplitude range."""

class VanDerPol:
    """Scanlan's van der Pol-type model H1*(A) = h0 (1 - epsilon A^2 / 4)."""

    def __init__(self, h0: float, epsilon: float) -> None: ...
    @property
    def h0(self) -> float: ...
    @property
    def epsilon(self) -> float: ...
    @property
    def rmse(self) -> Union[float, None]: ...
    def h1(self, a: ArrayLike) -> Floats:
        """H1* at amplitudes a = y/D >= 0."""
    def peak_amplitude(self, scruton: ArrayLike, width: float, depth: float) -> Floats:
        """A = 2 sqrt((1 - h/h0)/epsilon) at h = Sc B/(2 pi D): 0 without VIV, inf if epsilon <= 0."""

class Family:
    """Tabulated H1*(A, K) curves, one per reduced speed Ur = U/(f0 D), PCHIP in A."""

    @staticmethod
    def from_arrays(ur: ArrayLike, amplitude: ArrayLike, h1: ArrayLike) -> "Family":
        """One row per point; the rows of one Ur form a curve (A strictly increasing, >= 2 points)."""
    @staticmethod
    def from_csv(path: PathLike) -> "Family":
        """A family file (columns ur,amplitude,h1) read as the command line reads it."""
    @property
    def ur(self) -> Floats:
        """The curves' Ur, increasing."""
    @property
    def known_from(self) -> float:
        """The largest of the curves' first amplitudes: below it not every curve is known."""
    @property
    def curves(self) -> list[Tuple[float, Floats, Floats]]:
        """(ur, amplitude, h1) of each curve."""
    def __len__(self) -> int: ...
    def upper_envelope(self) -> Tuple[Floats, Floats, Floats]:
        """(amplitude, h1, ur) of the upper boundary H1*max (Eq. 9) on the union of the grids, curves held below their data."""
    def fit_envelope(self, terms: TermsChoice = "auto", fit: FitChoice = "least-squares") -> Envelope:
        """The envelope as the command line makes it from `[aero] family`."""
    @overload
    def peak_amplitude(
        self, scruton: ArrayLike, width: float, depth: float, return_ur: Literal[False] = ...
    ) -> Floats: ...
    @overload
    def peak_amplitude(
        self, scruton: ArrayLike, width: float, depth: float, return_ur: Literal[True]
    ) -> Tuple[Floats, Masked]:
        """The DF peak over Ur at each Sc (inf where it lies above its curve's data: not
        known; `known_from`, an upper bound, where every curve is below the level over its
        data); optionally its Ur (masked where none)."""

def fit_envelope(
    amplitude: ArrayLike,
    h1: ArrayLike,
    terms: TermsChoice = "auto",
    fit: FitChoice = "least-squares",
) -> Envelope:
    """Eq. 12 fitted to envelope points (A = y/D, H1*); warnings as VivpeakWarning."""

def fit_van_der_pol(amplitude: ArrayLike, h1: ArrayLike) -> VanDerPol:
    """H1* = c0 + c2 A^2 fitted to envelope points (h0 = c0, epsilon = -4 c2/c0)."""

def damping_level(scruton: ArrayLike, width: float, depth: float) -> Floats:
    """Sc B / (2 pi D) = 2 m xi0 / (rho D^2) (Eq. 11)."""

def scruton_number(
    mass: ArrayLike, damping: ArrayLike, width: float, depth: float, density: float = 1.225
) -> Floats:
    """Sc = 4 pi m xi0 / (rho B D); m kg/m, xi0 damping ratio, B and D m, rho kg/m^3."""

def run(case_path: PathLike) -> dict[str, Any]:
    """The object of `vivpeak run CASE --json`."""

def mode_peak(
    model: Union[Envelope, Family, VanDerPol, Sequence[Union[Envelope, Family, VanDerPol]]],
    x: ArrayLike,
    phi: ArrayLike,
    omega: float,
    mass: float,
    damping: ArrayLike,
    width: float,
    depth: float,
    density: float = 1.225,
    *,
    allowable: Union[float, None] = None,
    allowable_acceleration: Union[float, None] = None,
    below_data: Literal["hold", "extrapolate"] = "hold",
    strouhal: Union[float, None] = None,
) -> dict[str, Any]:
    """One mode through its shape (Eq. 10b) at each damping ratio: the `modes` rows as a
    dict of arrays (omega rad/s, mass = equivalent kg/m, B, D m; amax A at the antinode,
    amax_m m, acceleration m/s^2, u_peak m/s, damping_required, passes, lambda, ...)."""

@overload
def girder_modes(
    spans: ArrayLike,
    stiffness: ArrayLike,
    mass: ArrayLike,
    modes: int,
    tension: float = 0.0,
    *,
    elements: Union[int, None] = None,
    return_mass: Literal[False] = ...,
) -> Tuple[Floats, Floats, Floats]: ...
@overload
def girder_modes(
    spans: ArrayLike,
    stiffness: ArrayLike,
    mass: ArrayLike,
    modes: int,
    tension: float = 0.0,
    *,
    elements: Union[int, None] = None,
    return_mass: Literal[True],
) -> Tuple[Floats, Floats, Floats, Floats]:
    """(omega rad/s, x m, phi (modes, points)[, equivalent mass kg/m]) of a pinned
    continuous Euler-Bernoulli girder (spans m, EI N m^2, mass kg/m, tension N)."""

def identify(
    t: ArrayLike,
    y: ArrayLike,
    mass: float,
    omega: float,
    damping: Union[float, None],
    depth: float,
    density: float = 1.225,
    kind: Union[Literal["decay", "grow"], None] = None,
    bootstrap: int = 200,
    *,
    bandwidth: float = 0.1,
    points: int = 25,
    seed: int = 1,
    still_air: Union[Tuple[ArrayLike, ArrayLike], None] = None,
) -> dict[str, Any]:
    """H1*(A) from one decay/grow record y(t) (s, m): amplitude, h1, h1_low, h1_high
    (90 % band, masked where none; None without bootstrap), kind, source,
    steady_amplitude, amplitude_range, warnings."""

@overload
def simulate(model: PathLike) -> dict[str, Any]: ...
@overload
def simulate(
    model: Union[Envelope, VanDerPol],
    *,
    scruton: float,
    mass: float,
    omega: Union[float, None] = None,
    frequency: Union[float, None] = None,
    width: float,
    depth: float,
    initial_amplitude: float,
    duration: float,
    density: float = 1.225,
    strouhal: Union[float, None] = None,
    dt: Union[float, None] = None,
    output_interval: Union[float, None] = None,
    outside: Union[Literal["stop", "hold"], None] = None,
    check: bool = False,
    noise: Union[float, None] = None,
    lift: Union[float, None] = None,
    lift_phase: Union[float, None] = None,
    wind_speed: Union[float, None] = None,
    ur: Union[float, None] = None,
    h4: Union[float, None] = None,
    buffeting: Union[float, None] = None,
    buffeting_time: Union[float, None] = None,
    seed: Union[int, None] = None,
    record: bool = False,
) -> dict[str, Any]:
    """Time-domain record of a section (RK4), its steady amplitude beside harmonic
    balance's: the command line's `simulation` object (+ warnings, + t, y, v arrays with
    record=True). With a case path: the object of `vivpeak simulate CASE --json`."""
