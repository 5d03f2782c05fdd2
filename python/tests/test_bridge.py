"""girder_modes and mode_peak against the command line's `modes` rows on the bundled
cable-stayed and suspension decks (girder shapes, the synthetic family, Eq. 12 and van der
Pol given)."""

import numpy as np
import pytest

import vivpeak
from conftest import EXAMPLES, load_toml, masked_to_list

FAMILY = EXAMPLES / "synthetic-b4" / "family.csv"


def as_json(key, value):
    """mode_peak's array as the JSON's list: masked → null, inf amplitude → null."""
    if isinstance(value, np.ma.MaskedArray):
        if value.dtype == bool:
            return [None if m else bool(v) for v, m in zip(value.data, np.ma.getmaskarray(value))]
        return masked_to_list(value)
    if value.dtype == bool:
        return value.tolist()
    return [None if np.isinf(v) else v for v in value.tolist()]


@pytest.mark.parametrize("name", ["cable-stayed", "suspension"])
def test_mode_peak_gives_the_command_line_rows(cli, name):
    path = EXAMPLES / name / "case.toml"
    case = load_toml(path)
    want = cli("run", path, "--json")
    e, v = case["aero"]["envelope"], case["aero"]["vdp"]
    env = vivpeak.Envelope(e["p0"], e["terms"], tuple(e["amplitude_range"]))
    vdp = vivpeak.VanDerPol(v["h0"], v["epsilon"])
    fam = vivpeak.Family.from_csv(FAMILY)
    g = case["bridge"]["girder"]
    omega, x, phi = vivpeak.girder_modes(
        g["spans"], g["stiffness"], g["mass"], g["modes"], g.get("tension", 0.0),
        elements=g["elements"],
    )
    assert phi.shape == (g["modes"], x.size)
    damping = np.array(case["bridge"]["damping"])
    sec = case["section"]
    checked = 0
    for k, mode in enumerate(case["bridge"]["mode"]):
        got = vivpeak.mode_peak(
            [env, fam, vdp], x, phi[mode["girder_mode"] - 1], mode["omega"], mode["mass"],
            damping, sec["width"], sec["depth"], case["air"]["density"],
        )
        rows = [r for r in want["modes"] if r["name"] == mode["name"]]
        assert len(rows) == damping.size
        for key, value in got.items():
            if key in ("u_lock_in_low", "u_lock_in_high"):
                i = 0 if key.endswith("low") else 1
                expect = [r["u_lock_in"][i] for r in rows]
            else:
                expect = [r[key] for r in rows]
            assert as_json(key, value) == expect, (mode["name"], key)
            checked += 1
    assert checked > 100


def test_girder_modes_of_a_simple_span_are_sines():
    omega, x, phi, mass = vivpeak.girder_modes([60.0], 2.0e11, 2.0e4, 2, return_mass=True)
    # ω_n = (nπ/L)² √(EI/m)
    exact = (np.arange(1, 3) * np.pi / 60.0) ** 2 * np.sqrt(2.0e11 / 2.0e4)
    np.testing.assert_allclose(omega, exact, rtol=1e-4)
    np.testing.assert_allclose(np.abs(phi[0]), np.sin(np.pi * x / 60.0), atol=1e-4)
    np.testing.assert_allclose(mass, 2.0e4, rtol=1e-9)


def test_one_model_gives_its_own_keys_only():
    env = vivpeak.Envelope(-0.6, [(25063.13, 0.001398), (74.75, 0.01812)], (0.011, 0.06545))
    x = np.linspace(0.0, 1000.0, 2001)
    phi = np.sin(np.pi * x / 1000.0)
    got = vivpeak.mode_peak(env, x, phi, 1.2, 3.0e4, [0.001, 0.003], 24.0, 6.0)
    assert "amax" in got and "amax_df" not in got and "amax_vdp" not in got
    assert got["amax"].shape == (2,) and not np.isnan(got["amax"]).any()
    vdp = vivpeak.mode_peak(vivpeak.VanDerPol(31.9, 1137.6), x, phi, 1.2, 3.0e4, 0.002, 24.0, 6.0)
    # λ_vdP of a sine is √(4/3).
    assert vdp["lambda_vdp"][0] == pytest.approx(np.sqrt(4.0 / 3.0), rel=1e-6)


def test_bad_bridge_inputs_are_refused():
    x = np.linspace(0.0, 100.0, 51)
    phi = np.sin(np.pi * x / 100.0)
    env = vivpeak.Envelope(-0.5, [(30.0, 0.015)])
    with pytest.raises(ValueError, match=r"damping\[1\]: 2 is a damping ratio of 200 %: a ratio, not a percentage"):
        vivpeak.mode_peak(env, x, phi, 1.0, 1e4, [0.001, 2.0], 24.0, 6.0)
    # A percentage typed as a ratio (0.5 for 0.5 %) is refused, not passed at 50 %.
    with pytest.raises(ValueError, match=r"damping\[0\]: 0.5 is a damping ratio of 50 %.*0.005"):
        vivpeak.mode_peak(env, x, phi, 1.0, 1e4, [0.5], 24.0, 6.0)
    with pytest.raises(ValueError, match=r"damping: 5 is a damping ratio of 500 %"):
        vivpeak.scruton_number(7.19, 5, 0.3, 0.075)
    with pytest.raises(ValueError, match=r"phi\[3\]: must be a finite number, got NaN"):
        vivpeak.mode_peak(env, x, np.where(x == x[3], np.nan, phi), 1.0, 1e4, 0.001, 24.0, 6.0)
    with pytest.raises(ValueError, match="omega: must be a positive number, got -1"):
        vivpeak.mode_peak(env, x, phi, -1.0, 1e4, 0.001, 24.0, 6.0)
    with pytest.raises(ValueError, match="x, phi: mode shape: φ is zero everywhere"):
        vivpeak.mode_peak(env, x, 0 * phi, 1.0, 1e4, 0.001, 24.0, 6.0)
    with pytest.raises(ValueError, match='below_data: must be "hold" or "extrapolate"'):
        vivpeak.mode_peak(env, x, phi, 1.0, 1e4, 0.001, 24.0, 6.0, below_data="keep")
    with pytest.raises(TypeError, match="model: must be a vivpeak.Envelope"):
        vivpeak.mode_peak("envelope", x, phi, 1.0, 1e4, 0.001, 24.0, 6.0)
    with pytest.raises(ValueError, match="stiffness: has 2 values for 3 spans"):
        vivpeak.girder_modes([100.0, 200.0, 100.0], [1e12, 2e12], 3e4, 3)
    with pytest.raises(ValueError, match="spans: span lengths must be positive, got NaN"):
        vivpeak.girder_modes([100.0, np.nan], 1e12, 3e4, 3)


def test_an_implausible_section_is_warned_as_the_command_line_warns():
    # depth = 3000 (mm meant as m) gave B/D = 0.008 unremarked.
    with pytest.warns(vivpeak.VivpeakWarning, match=r"B/D = 0.008 .* is outside 0.5 to 30"):
        vivpeak.scruton_number(7.19, 0.005, 24.0, 3000.0)
