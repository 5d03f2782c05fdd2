"""simulate against `vivpeak simulate … --json` (and its `--out` record) on the bundled
sectional case, examples/simulate (the Marra section, Eq. 12 fitted to the peaks)."""

import warnings

import numpy as np
import pytest

import vivpeak
from conftest import EXAMPLES, MARRA_A, MARRA_SC

CASE = EXAMPLES / "simulate" / "case.toml"
ARGS = dict(
    scruton=21.7, mass=7.19, frequency=7.88, width=0.3, depth=0.075, density=1.22,
    strouhal=0.12, initial_amplitude=0.001, duration=100.0, output_interval=0.005, check=True,
)


def envelope():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", vivpeak.VivpeakWarning)
        return vivpeak.fit_envelope(MARRA_A, vivpeak.damping_level(MARRA_SC, 0.3, 0.075))


@pytest.fixture(scope="module")
def case_json(cli):
    return cli("simulate", CASE, "--json")


def test_a_case_gives_the_command_line_object(case_json):
    assert vivpeak.simulate(str(CASE)) == case_json


def test_arguments_give_the_command_line_simulation(case_json):
    got = vivpeak.simulate(envelope(), **ARGS)
    assert got.pop("warnings") == case_json["warnings"]
    assert got == case_json["simulation"]
    assert got["settled"] and abs(got["relative_difference"]) < 1e-3


def test_the_record_is_the_command_line_series(cli, tmp_path):
    out = tmp_path / "series.csv"
    cli("simulate", CASE, "--out", out)
    series = np.loadtxt(out, delimiter=",", skiprows=1)
    got = vivpeak.simulate(envelope(), record=True, **ARGS)
    assert got["t"].tolist() == series[:, 0].tolist()
    assert got["y"].tolist() == series[:, 1].tolist()
    assert got["v"].tolist() == series[:, 2].tolist()


def test_van_der_pol_runs_its_cubic_force(cli, write_case):
    case = write_case(
        "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n"
        "[aero.vdp]\nh0 = 31.88\nepsilon = 1137.6\n"
        "[simulate]\nscruton = 10.0\nmass = 7.19\nomega = 49.5\ninitial_amplitude = 0.002\n"
        "duration = 60.0\n"
    )
    want = cli("simulate", case, "--json")
    got = vivpeak.simulate(
        vivpeak.VanDerPol(31.88, 1137.6), scruton=10.0, mass=7.19, omega=49.5, width=0.3,
        depth=0.075, density=1.22, initial_amplitude=0.002, duration=60.0,
    )
    got.pop("warnings")
    assert got == want["simulation"]


def test_bad_arguments_get_the_command_line_messages(cli, write_case):
    case = write_case(
        "[section]\nwidth = 0.3\ndepth = 0.075\n[aero.vdp]\nh0 = 31.88\nepsilon = 1137.6\n"
        "[simulate]\nscruton = 10.0\nmass = 7.19\nomega = 49.5\ninitial_amplitude = 0.002\n"
        "duration = 60.0\ndt = 0.5\n"
    )
    message = cli("simulate", case, "--json", expect_error=True)
    problem = message.split("[simulate] dt: ", 1)[1]
    v = vivpeak.VanDerPol(31.88, 1137.6)
    base = dict(scruton=10.0, mass=7.19, omega=49.5, width=0.3, depth=0.075,
                initial_amplitude=0.002, duration=60.0)
    with pytest.raises(ValueError) as e:
        vivpeak.simulate(v, dt=0.5, **base)
    assert str(e.value) == "dt: " + problem
    with pytest.raises(ValueError, match="mass: must be a finite number, got NaN"):
        vivpeak.simulate(v, **{**base, "mass": float("nan")})
    with pytest.raises(ValueError, match="omega: give either omega .* or frequency .*, not both"):
        vivpeak.simulate(v, frequency=7.88, **base)
    with pytest.raises(ValueError, match='outside: must be "stop" or "hold", got "keep"'):
        vivpeak.simulate(v, outside="keep", **base)
    with pytest.raises(ValueError, match="width: must be a positive number, got -1"):
        vivpeak.simulate(v, **{**base, "width": -1.0})
    with pytest.raises(TypeError, match="missing keyword argument `duration`"):
        vivpeak.simulate(v, **{k: x for k, x in base.items() if k != "duration"})
    with pytest.raises(TypeError, match="pass no other arguments"):
        vivpeak.simulate(str(CASE), scruton=3.0)
