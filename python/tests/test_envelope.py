"""Envelope, fit_envelope, VanDerPol and the sectional peaks against the command line."""

import time
import warnings

import numpy as np
import pytest

import vivpeak
from conftest import EXAMPLES, MARRA_A, MARRA_SC, inf_to_none

B, D = 0.3, 0.075


def marra_envelope(terms=2, fit="least-squares"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", vivpeak.VivpeakWarning)
        return vivpeak.fit_envelope(MARRA_A, vivpeak.damping_level(MARRA_SC, B, D), terms, fit)


@pytest.fixture(scope="module")
def marra_json(cli):
    return cli("run", EXAMPLES / "marra2015" / "case.toml", "--json")


def test_the_fit_is_the_command_line_fit(marra_json):
    env = marra_envelope()
    want = marra_json["envelope"]
    assert env.p0 == want["p0"]
    assert env.terms == [(t["p"], t["c"]) for t in want["terms"]]
    assert env.rmse == want["rmse"]
    assert list(env.amplitude_range) == want["amplitude_range"]
    assert env.fit == "least-squares"
    assert env.h1_at_zero == want["h1_at_zero"]
    # The whole JSON object, uncertainty and AICc included.
    assert env.summary == want


def test_the_fit_warns_as_the_command_line_does(marra_json):
    with pytest.warns(vivpeak.VivpeakWarning) as caught:
        vivpeak.fit_envelope(MARRA_A, vivpeak.damping_level(MARRA_SC, B, D))
    said = [str(w.message) for w in caught]
    assert said and all(w in marra_json["warnings"] for w in said)


def test_peaks_are_the_command_line_sweep(marra_json):
    env = marra_envelope()
    rows = marra_json["sectional"]
    sc = np.array([r["scruton"] for r in rows])
    a, x = env.peak_amplitude(sc, B, D, return_extrapolated=True)
    assert inf_to_none(a) == [r["amax"] for r in rows]
    assert x.tolist() == [r["extrapolated"] for r in rows]
    assert env.extrapolated(sc, B, D).tolist() == x.tolist()
    # A scalar gives a float, any shape its shape.
    assert isinstance(env.peak_amplitude(float(sc[3]), B, D), float)
    assert env.peak_amplitude(sc[3], B, D) == a[3]
    assert env.peak_amplitude(sc[:4].reshape(2, 2), B, D).shape == (2, 2)
    assert env.peak_amplitude(list(sc), B, D).tolist() == a.tolist()


@pytest.mark.parametrize("terms,fit", [("auto", "least-squares"), (1, "one-sided"), (2, "none")])
def test_other_fits_are_the_command_line_fits(cli, write_case, terms, fit):
    peaks = (EXAMPLES / "marra2015" / "peaks.csv").read_text()
    sc = [0.5, 1.9, 5.0, 20.0, 78.1, 120.0]
    t = f'"{terms}"' if isinstance(terms, str) else terms
    case = write_case(
        f'[air]\ndensity = 1.22\n[section]\nwidth = {B}\ndepth = {D}\n'
        f'[aero]\npeaks = "peaks.csv"\nterms = {t}\nfit = "{fit}"\n[sectional]\nscruton = {sc}\n',
        **{"peaks.csv": peaks},
    )
    want = cli("run", case, "--json")
    env = marra_envelope(terms, fit)
    assert env.summary == want["envelope"]
    # Below the measured boundary's data the command line says null ("below_range"); the
    # module gives the data's smallest amplitude, an upper bound, flagged as extrapolated.
    lo = want["envelope"]["amplitude_range"][0]
    a, x = env.peak_amplitude(sc, B, D, return_extrapolated=True)
    rows = want["sectional"]
    assert inf_to_none(a) == [lo if r["tail"] == "below_range" else r["amax"] for r in rows]
    assert all(bool(x[i]) for i, r in enumerate(rows) if r["tail"] == "below_range")
    assert (fit == "none") == any(r["tail"] == "below_range" for r in rows)


def test_a_given_envelope_is_the_case_envelope(cli, write_case):
    p0, terms, rng = -0.6, [(25063.13, 0.001398), (74.75, 0.01812)], (0.011, 0.06545)
    sc = [0.3, 2.0, 10.0, 40.0, 100.0, 500.0]
    case = write_case(
        f"[section]\nwidth = 24.0\ndepth = 6.0\n[aero.envelope]\np0 = {p0}\n"
        f"terms = [{{ p = {terms[0][0]}, c = {terms[0][1]} }}, {{ p = {terms[1][0]}, c = {terms[1][1]} }}]\n"
        f"amplitude_range = [{rng[0]}, {rng[1]}]\n[sectional]\nscruton = {sc}\n"
    )
    want = cli("run", case, "--json")
    env = vivpeak.Envelope(p0, terms, amplitude_range=rng)
    assert env.fit == "case" and env.rmse is None
    assert env.summary == want["envelope"]
    a, x = env.peak_amplitude(sc, 24.0, 6.0, return_extrapolated=True)
    assert inf_to_none(a) == [r["amax"] for r in want["sectional"]]
    assert x.tolist() == [r["extrapolated"] for r in want["sectional"]]
    # The JSON's terms as they are.
    again = vivpeak.Envelope(want["envelope"]["p0"], want["envelope"]["terms"], rng)
    assert again.terms == env.terms


def test_no_viv_is_zero_and_unbounded_growth_is_inf():
    # P0 = 2: below the level 2 the envelope never falls through it (unbounded growth);
    # above H1*max(0) = 2 + 30 there is no VIV.
    env = vivpeak.Envelope(2.0, [(30.0, 0.02)])
    level = vivpeak.damping_level(np.array([0.1, 10.0, 1000.0]), B, D)
    assert level[0] < 2.0 < level[1] < 32.0 < level[2]
    a = env.peak_amplitude([0.1, 10.0, 1000.0], B, D)
    assert a[0] == np.inf and 0 < a[1] < np.inf and a[2] == 0.0
    closed = -0.02 * np.log((level[1] - 2.0) / 30.0)
    assert a[1] == pytest.approx(closed, rel=1e-9)


def test_h1_is_eq12():
    env = vivpeak.Envelope(-0.5, [(30.0, 0.015), (5.0, 0.1)])
    a = np.linspace(0.0, 0.2, 11)
    want = -0.5 + 30 * np.exp(-a / 0.015) + 5 * np.exp(-a / 0.1)
    np.testing.assert_allclose(env.h1(a), want, rtol=1e-14)
    assert env.h1(0.0) == pytest.approx(env.h1_at_zero)


def test_van_der_pol_is_the_command_line_model(marra_json):
    v = vivpeak.fit_van_der_pol(MARRA_A, vivpeak.damping_level(MARRA_SC, B, D))
    assert (v.h0, v.epsilon, v.rmse) == (
        marra_json["vdp"]["h0"],
        marra_json["vdp"]["epsilon"],
        marra_json["vdp"]["rmse"],
    )
    rows = marra_json["sectional"]
    a = v.peak_amplitude([r["scruton"] for r in rows], B, D)
    assert a.tolist() == [r["amax_vdp"] for r in rows]
    assert vivpeak.VanDerPol(10.0, -1.0).peak_amplitude([1.0], B, D)[0] == np.inf


def test_nan_and_inf_inputs_are_refused():
    env = marra_envelope()
    with pytest.raises(ValueError, match=r"scruton\[1\]: Scruton numbers must be positive, got NaN"):
        env.peak_amplitude([1.0, np.nan], B, D)
    with pytest.raises(ValueError, match=r"scruton\[0\]: .* got inf"):
        env.peak_amplitude([np.inf], B, D)
    with pytest.raises(ValueError, match="width: must be a positive number, got NaN"):
        env.peak_amplitude([1.0], np.nan, D)
    with pytest.raises(ValueError, match=r"h1\[2\]: must be a finite number, got NaN"):
        vivpeak.fit_envelope([0.01, 0.02, 0.03], [3.0, 2.0, np.nan])
    with pytest.raises(ValueError, match=r"amplitude\[0\]: NaN must be zero or positive"):
        vivpeak.fit_envelope([np.nan, 0.02, 0.03], [3.0, 2.0, 1.0])
    with pytest.raises(ValueError, match=r"amplitude\[0\]: A = 10 is above 1; .* in mm"):
        vivpeak.fit_envelope([10.0, 20.0, 30.0], [3.0, 2.0, 1.0])
    with pytest.raises(ValueError, match=r"a\[0\]: inf must be zero or positive"):
        env.h1([np.inf])
    with pytest.raises(ValueError, match="p0: must be a finite number, got NaN"):
        vivpeak.Envelope(np.nan, [(1.0, 0.1)])
    with pytest.raises(ValueError, match=r"terms\[0\]\.c: must be a positive number, got inf"):
        vivpeak.Envelope(0.0, [(1.0, np.inf)])


def test_bad_choices_are_refused_with_the_command_line_words():
    h = vivpeak.damping_level(MARRA_SC, B, D)
    with pytest.raises(ValueError, match=r'terms: must be 1, 2, 3, 4 or "auto", got 5'):
        vivpeak.fit_envelope(MARRA_A, h, terms=5)
    with pytest.raises(ValueError, match=r'fit: must be "least-squares", "one-sided" or "none", got "lsq"'):
        vivpeak.fit_envelope(MARRA_A, h, fit="lsq")
    with pytest.raises(ValueError, match=r"cannot fit Eq. 12 to the 3 envelope point\(s\) of amplitude, h1"):
        vivpeak.fit_envelope(MARRA_A[:3], h[:3], terms=2)
    with pytest.raises(ValueError, match="terms: needs at least one"):
        vivpeak.Envelope(1.0, [])


def test_a_sweep_of_100_000_scruton_numbers_is_the_benchmark_sweep(cli, write_case, capsys):
    """The benchmark case (bench/README.md, `run`): the Marra peaks, two terms, 10^5
    Scruton numbers from 0.5 to 80; every peak equal to the command line's."""
    peaks = (EXAMPLES / "marra2015" / "peaks.csv").read_text()
    case = write_case(
        f'[air]\ndensity = 1.22\n[section]\nwidth = {B}\ndepth = {D}\n[aero]\npeaks = "peaks.csv"\n'
        "terms = 2\n[sectional]\nscruton = { from = 0.5, to = 80.0, count = 100000 }\n",
        **{"peaks.csv": peaks},
    )
    want = cli("run", case, "--json")["sectional"]
    sc = np.array([r["scruton"] for r in want])
    env = marra_envelope()
    env.peak_amplitude(sc[:10], B, D)  # the solver is prepared once, on first use
    best = np.inf
    for _ in range(7):
        t = time.perf_counter()
        a, x = env.peak_amplitude(sc, B, D, return_extrapolated=True)
        best = min(best, time.perf_counter() - t)
    assert a.shape == (100_000,) and not np.isnan(a).any()
    assert inf_to_none(a) == [r["amax"] for r in want]
    assert x.tolist() == [r["extrapolated"] for r in want]
    with capsys.disabled():
        print(f"\n  peak_amplitude on 10^5 Scruton numbers: {best * 1e3:.2f} ms (best of 7)")
    # A loose bound only (the machine is shared): the measured numbers are in README.md.
    assert best < 0.5
