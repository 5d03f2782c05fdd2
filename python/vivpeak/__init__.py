"""vivpeak: the peak vertical vortex-induced vibration (VIV) amplitude of bridge decks.

Zhang, Xu & Yu's simplified model on NumPy arrays: the upper envelope H1*max(A) of the
aerodynamic describing function fitted with their Eq. 12, the peak amplitude at any Scruton
number from it (Eq. 10a), the describing-function (DF) model over a family of H1*(A, K)
curves and Scanlan's van der Pol model beside it, flexible bridge modes through their shape
(Eq. 10b), identification of H1* from wind-tunnel records (Sec. 4) and time-domain
simulation. The numbers are those of the ``vivpeak`` command line: the same Rust library
computes them.

Conventions: SI units (m, kg/m, rad/s or Hz, kg/m^3); amplitudes A = y/D; H1* is D-based;
Sc = 4 pi m xi0 / (rho B D); a steady amplitude sits where H1* = Sc B / (2 pi D) (Eq. 11).
Results never hold a NaN: a peak is 0 without VIV and ``inf`` for unbounded growth, and a
quantity without a value is masked (``numpy.ma``). Bad input raises ``ValueError`` with the
command line's message; warnings are issued as ``vivpeak.VivpeakWarning``.

>>> import numpy as np, vivpeak
>>> sc = np.array([1.9, 3.3, 6.0, 8.7, 13.0, 21.7, 38.7, 54.4, 78.1])
>>> a = np.array([0.06545, 0.06079, 0.05083, 0.04642, 0.03862, 0.0295, 0.01975, 0.01415, 0.011])
>>> env = vivpeak.fit_envelope(a, vivpeak.damping_level(sc, 0.3, 0.075), terms=2)
>>> peaks = env.peak_amplitude(np.linspace(0.5, 80.0, 100_000), 0.3, 0.075)
"""

from ._vivpeak import (
    Envelope,
    Family,
    VanDerPol,
    VivpeakWarning,
    __version__,
    damping_level,
    fit_envelope,
    fit_van_der_pol,
    girder_modes,
    identify,
    mode_peak,
    run,
    scruton_number,
    simulate,
)

__all__ = [
    "Envelope",
    "Family",
    "VanDerPol",
    "VivpeakWarning",
    "__version__",
    "damping_level",
    "fit_envelope",
    "fit_van_der_pol",
    "girder_modes",
    "identify",
    "mode_peak",
    "run",
    "scruton_number",
    "simulate",
]
