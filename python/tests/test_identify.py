"""identify against the command line's `identified` rows of a one-record case, on the
bundled synthetic records (examples/identification)."""

import numpy as np
import pytest

import vivpeak
from conftest import EXAMPLES, masked_to_list

REC = EXAMPLES / "identification"


def load(name):
    d = np.loadtxt(REC / name, delimiter=",", skiprows=1)
    return d[:, 0], d[:, 1]


def one_record_case(write_case, entry):
    return write_case(
        "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nterms = 1\n"
        f"[[aero.signal]]\n{entry}\n"
    )


def same_rows(got, rows):
    assert got["amplitude"].tolist() == [r["amplitude"] for r in rows]
    assert got["h1"].tolist() == [r["h1"] for r in rows]
    assert masked_to_list(got["h1_low"]) == [r["h1_low"] for r in rows]
    assert masked_to_list(got["h1_high"]) == [r["h1_high"] for r in rows]
    assert got["source"] == rows[0]["source"]


def test_a_decay_record_gives_the_command_line_curve(cli, write_case):
    case = one_record_case(
        write_case,
        f'file = "{REC / "decay-8.14.csv"}"\nur = 8.14\nmass = 7.3\nomega = 49.5\n'
        'damping = 0.005\nkind = "decay"\nbootstrap = 50\nseed = 1',
    )
    want = cli("run", case, "--json")
    t, y = load("decay-8.14.csv")
    got = vivpeak.identify(t, y, 7.3, 49.5, 0.005, 0.075, 1.22, "decay", 50)
    same_rows(got, want["identified"])
    rec = want["records"][0]
    assert got["kind"] == rec["kind"] == "decay"
    assert got["steady_amplitude"] == rec["steady_amplitude"]
    assert list(got["amplitude_range"]) == rec["amplitude_range"]
    # The identified curve is close to the true one, −4 + 30 e^(−A/0.015) + 10 e^(−A/0.05).
    a = got["amplitude"]
    true = -4 + 30 * np.exp(-a / 0.015) + 10 * np.exp(-a / 0.05)
    assert np.max(np.abs(got["h1"] - true)) < 0.1 * np.max(np.abs(true))


def test_a_still_air_record_gives_the_command_line_curve(cli, write_case):
    case = one_record_case(
        write_case,
        f'file = "{REC / "decay-9.00.csv"}"\nur = 9.0\nmass = 7.3\nfrequency = 7.878\n'
        f'still_air = "{REC / "wind-off.csv"}"\nbootstrap = 20',
    )
    want = cli("run", case, "--json")
    t, y = load("decay-9.00.csv")
    got = vivpeak.identify(
        t, y, 7.3, 2 * np.pi * 7.878, None, 0.075, 1.22, bootstrap=20,
        still_air=load("wind-off.csv"),
    )
    same_rows(got, want["identified"])


def test_without_bootstrap_there_are_no_bands():
    t, y = load("grow-8.14.csv")
    got = vivpeak.identify(t, y, 7.3, 49.5, 0.003, 0.075, 1.22, bootstrap=0)
    assert got["h1_low"] is None and got["h1_high"] is None
    assert got["kind"] == "grow"


def test_bad_records_are_refused_with_the_command_line_words():
    t, y = load("decay-8.14.csv")
    t2 = t.copy()
    t2[100] = t2[99]
    with pytest.raises(ValueError, match=r"t\[100\]: time 0.99 does not increase \(previous 0.99\)"):
        vivpeak.identify(t2, y, 7.3, 49.5, 0.005, 0.075)
    y2 = y.copy()
    y2[7] = np.nan
    with pytest.raises(ValueError, match=r"y\[7\]: must be a finite number, got NaN"):
        vivpeak.identify(t, y2, 7.3, 49.5, 0.005, 0.075)
    with pytest.raises(ValueError, match=r"damping: 0.7 is a damping ratio of 70 %: a ratio, not a percentage"):
        vivpeak.identify(t, y, 7.3, 49.5, 0.7, 0.075)
    with pytest.raises(ValueError, match='kind: must be "decay" or "grow", got "up"'):
        vivpeak.identify(t, y, 7.3, 49.5, 0.005, 0.075, kind="up")
    with pytest.raises(ValueError, match="the record is too short"):
        vivpeak.identify(t[:10], y[:10], 7.3, 49.5, 0.005, 0.075)
    with pytest.raises(ValueError, match=r"bootstrap: must be a whole number from 0 to \d+, got 1000000000"):
        vivpeak.identify(t, y, 7.3, 49.5, 0.005, 0.075, bootstrap=10**9)
    with pytest.raises(ValueError, match="damping: missing"):
        vivpeak.identify(t, y, 7.3, 49.5, None, 0.075)
    # y in mm for m (the command line refuses the same file), and a clipped record.
    with pytest.raises(ValueError, match=r"y\[\d+\]: y = .* more than the deck depth .* was it given in mm\?"):
        vivpeak.identify(t, 1000.0 * y, 7.3, 49.5, 0.005, 0.075, bootstrap=0)
    c = 0.6 * np.abs(y).max()
    with pytest.raises(ValueError, match=r"y\[\d+\]: the record is clipped: .* cut the record to start after t = "):
        vivpeak.identify(t, np.clip(y, -c, c), 7.3, 49.5, 0.005, 0.075, bootstrap=0)
