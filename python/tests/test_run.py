"""vivpeak.run(case) is the object of `vivpeak run CASE --json`, on every bundled example."""

import pytest

import vivpeak
from conftest import CASES, EXAMPLES


@pytest.mark.parametrize("case", CASES, ids=[c.parent.name for c in CASES])
def test_run_equals_the_command_line_json(cli, case):
    # The same path for both: the JSON's `case` echoes it as given.
    assert vivpeak.run(str(case)) == cli("run", case, "--json")


def test_run_takes_a_path_object(cli):
    case = EXAMPLES / "marra2015" / "case.toml"
    assert vivpeak.run(case) == cli("run", case, "--json")


def test_a_missing_case_is_a_value_error_with_the_command_line_message(cli, tmp_path):
    missing = tmp_path / "nope.toml"
    message = cli("run", missing, "--json", expect_error=True)
    with pytest.raises(ValueError) as e:
        vivpeak.run(missing)
    assert str(e.value) == message
    assert "no such file" in message


def test_a_bad_key_is_named_as_the_command_line_names_it(cli, write_case):
    case = write_case("[section]\nwidth = 0.3\ndepth = -1\n[aero]\npeaks = \"p.csv\"\n",
                      **{"p.csv": "scruton,amplitude\n1,0.05\n"})
    message = cli("run", case, "--json", expect_error=True)
    with pytest.raises(ValueError) as e:
        vivpeak.run(case)
    assert str(e.value) == message
    assert "[section] depth" in message
