"""The notebook example (examples/notebook) runs headless and draws its figure."""

import os
import subprocess
import sys

from conftest import REPO

SCRIPT = REPO / "examples" / "notebook" / "marra_peak_vs_sc.py"


def test_the_marra_notebook_runs_and_plots(tmp_path):
    out = tmp_path / "peak_vs_sc.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run(
        [sys.executable, str(SCRIPT), str(out)], capture_output=True, text=True, env=env,
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 20_000
    # The measured-against-predicted table: nine tests, each within 3.5 % with Eq. 12.
    rows = [l.split() for l in p.stdout.splitlines() if l[:6].strip().replace(".", "").isdigit()]
    assert len(rows) == 9
    assert all(abs(float(r[3].rstrip("%"))) <= 3.5 for r in rows)
