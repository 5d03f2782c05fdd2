"""Family: from arrays and CSV, its upper boundary, its fitted envelope and the DF peak
over Ur, against the command line on the synthetic B/D = 4 family."""

import numpy as np
import pytest

import vivpeak
from conftest import EXAMPLES, inf_to_none, masked_to_list

FAMILY = EXAMPLES / "synthetic-b4" / "family.csv"
SC = [0.5, 2.0, 5.0, 10.0, 20.0, 40.0, 80.0, 200.0]


@pytest.fixture(scope="module")
def family_json(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("family")
    case = d / "case.toml"
    case.write_text(
        f'[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = "{FAMILY}"\n'
        f"[sectional]\nscruton = {SC}\n"
    )
    return cli("run", case, "--json")


def family_arrays():
    data = np.loadtxt(FAMILY, delimiter=",", comments="#", skiprows=2)
    return data[:, 0], data[:, 1], data[:, 2]


def test_from_csv_and_from_arrays_give_the_same_curves():
    a = vivpeak.Family.from_csv(FAMILY)
    b = vivpeak.Family.from_arrays(*family_arrays())
    assert len(a) == len(b) == 21
    assert a.ur.tolist() == b.ur.tolist()
    for (u1, a1, h1), (u2, a2, h2) in zip(a.curves, b.curves):
        assert u1 == u2 and a1.tolist() == a2.tolist() and h1.tolist() == h2.tolist()


def test_the_upper_boundary_is_the_command_line_points(family_json):
    a, h, ur = vivpeak.Family.from_csv(FAMILY).upper_envelope()
    pts = family_json["points"]
    assert a.tolist() == [p["amplitude"] for p in pts]
    assert h.tolist() == [p["h1"] for p in pts]
    assert ur.tolist() == [p["ur"] for p in pts]


def test_the_fitted_envelope_is_the_command_line_envelope(family_json):
    fam = vivpeak.Family.from_csv(FAMILY)
    env = fam.fit_envelope()
    assert env.summary == family_json["envelope"]
    rows = family_json["sectional"]
    assert inf_to_none(env.peak_amplitude(SC, 0.3, 0.075)) == [r["amax"] for r in rows]
    # The same points through vivpeak.fit_envelope give the same least-squares fit.
    a, h, _ = fam.upper_envelope()
    assert vivpeak.fit_envelope(a, h).terms == env.terms


def test_one_sided_fit_is_the_command_line_fit(cli, write_case):
    case = write_case(
        f'[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = "{FAMILY}"\nfit = "one-sided"\n'
    )
    want = cli("run", case, "--json")["envelope"]
    assert vivpeak.Family.from_csv(FAMILY).fit_envelope(fit="one-sided").summary == want


def test_the_df_peak_over_ur_is_the_command_line_one(family_json):
    fam = vivpeak.Family.from_csv(FAMILY)
    rows = family_json["sectional"]
    a, ur = fam.peak_amplitude(SC, 0.3, 0.075, return_ur=True)
    # A DF peak above its curve's data is not known: inf here, null on the command line;
    # below every curve's data (at Sc = 80 and 200 each curve is below the level over its
    # amplitudes), the curves' first amplitude, an upper bound, null on the command line.
    want = [fam.known_from if r["df_tail"] == "below_range" else r["amax_df"] for r in rows]
    assert inf_to_none(a) == want
    assert fam.known_from == 0.011
    assert any(r["df_tail"] == "above_range" for r in rows)
    assert [r["df_tail"] for r in rows][-2:] == ["below_range", "below_range"]
    assert masked_to_list(ur) == [r["ur_peak"] for r in rows]
    assert np.ma.is_masked(ur)  # nothing known at Sc = 200
    assert fam.peak_amplitude(SC, 0.3, 0.075).tolist() == a.tolist()
    # A long sweep (split over the threads) gives the same rows as a short one.
    many = np.repeat(SC, 2000)
    assert fam.peak_amplitude(many, 0.3, 0.075).tolist() == np.repeat(a, 2000).tolist()


def test_family_errors_are_the_command_line_messages(cli, write_case, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("ur,amplitude,h1\n8,0.01,5\n8,0.01,4\n")
    case = write_case(f'[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = "{bad}"\n')
    message = cli("run", case, "--json", expect_error=True)
    with pytest.raises(ValueError) as e:
        vivpeak.Family.from_csv(bad)
    assert str(e.value) == message
    with pytest.raises(ValueError, match=r"amplitude\[1\]: 0.01 repeats the previous amplitude 0.01 of curve Ur = 8"):
        vivpeak.Family.from_arrays([8, 8], [0.01, 0.01], [5, 4])
    with pytest.raises(ValueError, match=r"ur\[0\]: the curve Ur = 8 has a single point"):
        vivpeak.Family.from_arrays([8, 9, 9], [0.01, 0.01, 0.02], [5, 4, 3])
    with pytest.raises(ValueError, match=r"h1\[1\]: must be a finite number, got NaN"):
        vivpeak.Family.from_arrays([8, 8], [0.01, 0.02], [5, np.nan])
    # Amplitudes in mm (A = y/D above 1) are refused, as the command line refuses such files.
    with pytest.raises(ValueError, match=r"amplitude\[0\]: A = 11 is above 1; .* in mm"):
        vivpeak.Family.from_arrays([8, 8], [11, 20], [5, 4])
    with pytest.raises(ValueError, match=r"ur\[0\]: Ur values must be positive, got -8"):
        vivpeak.Family.from_arrays([-8, -8], [0.01, 0.02], [5, 4])
    with pytest.raises(ValueError, match="no such file"):
        vivpeak.Family.from_csv(tmp_path / "missing.csv")


def test_a_peak_where_the_curve_on_top_ends_is_the_command_line_s(cli, tmp_path):
    # Ur 8 measured to A = 0.03 only (10 -> 8), Ur 9 below it to 0.05 (7 -> 3): with
    # fit="none" the boundary joins the end of Ur 8 to Ur 9 between 0.03 and 0.04, and a
    # peak there is Ur 8's, above its data: 0.03 flagged, as the command line says.
    a8 = 0.01 + 0.005 * np.arange(5)
    a9 = 0.01 + 0.01 * np.arange(5)
    ur = np.r_[np.full(5, 8.0), np.full(5, 9.0)]
    amp = np.r_[a8, a9]
    h1 = np.r_[10 - 100 * (a8 - 0.01), 7 - 100 * (a9 - 0.01)]
    csv = tmp_path / "family.csv"
    csv.write_text("ur,amplitude,h1\n" + "".join(f"{u},{a},{h}\n" for u, a, h in zip(ur, amp, h1)))
    levels = np.array([9.0, 6.0, 3.5])
    sc = levels * 2 * np.pi * 0.075 / 0.3
    case = tmp_path / "case.toml"
    case.write_text(
        f'[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = "{csv}"\nfit = "none"\n'
        f"[sectional]\nscruton = {sc.tolist()}\n"
    )
    rows = cli("run", case, "--json")["sectional"]
    # Level 3.5 settles on Ur 9 past the gap, but Ur 8 is above it where its data end: the
    # maximum over Ur is not known (a lower bound, flagged).
    assert [r["tail"] for r in rows] == ["settles", "above_range", "above_range"]
    with pytest.warns(vivpeak.VivpeakWarning, match="joins the end of the curve on top"):
        env = vivpeak.Family.from_arrays(ur, amp, h1).fit_envelope(fit="none")
    a, x = env.peak_amplitude(sc, 0.3, 0.075, return_extrapolated=True)
    assert a.tolist() == [r["amax"] for r in rows]
    assert a[1] == 0.03 and x.tolist() == [False, True, True]
