"""Shared helpers of the Python module's tests: the repository, its bundled examples and the
`vivpeak` command line, whose answers every function is checked against.

The command line is `$VIVPEAK_BIN` if set, else the first of `target/release/vivpeak` and
`target/debug/vivpeak` (under `$CARGO_TARGET_DIR` when set) that exists, else it is built
with `cargo build --release -p vivpeak-cli`.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
CASES = sorted(EXAMPLES.glob("*/case.toml"))

# Marra et al. (2015), examples/marra2015/peaks.csv: (Sc, A).
MARRA = np.loadtxt(EXAMPLES / "marra2015" / "peaks.csv", delimiter=",", skiprows=1, usecols=(0, 1))
MARRA_SC, MARRA_A = MARRA[:, 0], MARRA[:, 1]


def _find_cli():
    given = os.environ.get("VIVPEAK_BIN")
    if given:
        return Path(given)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("release", "debug"):
        exe = target / profile / "vivpeak"
        if exe.exists():
            return exe
    subprocess.run(
        ["cargo", "build", "--release", "-p", "vivpeak-cli", "--locked"], cwd=REPO, check=True
    )
    return target / "release" / "vivpeak"


@pytest.fixture(scope="session")
def cli():
    """A function running the command line: cli("run", path, "--json") -> parsed JSON."""
    exe = _find_cli()

    def call(*args, expect_error=False):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if expect_error:
            assert p.returncode != 0, p.stdout[:500]
            msg = p.stderr.strip().splitlines()[-1]
            assert msg.startswith("error: "), p.stderr
            return msg[len("error: "):]
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout) if "--json" in args else p.stdout

    call.exe = exe
    return call


@pytest.fixture
def write_case(tmp_path):
    """Writes a case file (and data files beside it) into a temporary directory."""

    def write(text, **files):
        for name, content in files.items():
            (tmp_path / name).write_text(content)
        path = tmp_path / "case.toml"
        path.write_text(text)
        return path

    return write


def masked_to_list(a):
    """A masked array as a list with None where masked (as the JSON's null)."""
    a = np.ma.asarray(a)
    return [None if m else float(v) for v, m in zip(a.data, np.ma.getmaskarray(a))]


def inf_to_none(a):
    """An array with inf as None (the JSON's null for unbounded growth)."""
    return [None if np.isinf(v) else float(v) for v in np.asarray(a, dtype=float)]


def load_toml(path):
    """A TOML file as a dict."""
    with open(path, "rb") as f:
        return tomllib.load(f)
