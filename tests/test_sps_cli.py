"""``--sps`` of ``sphdrive run``/``solve`` (config ``i_sps``; the dynamic SPS model, issue 16)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pysph_driver.options import SpsModel
from pysph_driver.run.checkpoint import CHECKPOINT, read_checkpoint
from tests.helpers.cli import run_cli

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_sps_dynamic_runs_resumes_and_is_refused_without_sps(tmp_path: Path) -> None:
    # SF2005 (laminar + SPS) for a few steps with --sps dynamic: the checkpoint's
    # configuration says i_sps = 1, and --resume goes on with it (a resume with another
    # i_sps would be refused as changed inputs). The dam break has artificial viscosity:
    # --sps dynamic is refused on one line with the solver's set-up exit code 5.
    out = tmp_path / "sf"
    res = run_cli(
        "run", str(REPO / "inputs" / "SF2005.txt"), "-o", str(out), "--tmax", "0.0006", "--sps", "dynamic"
    )
    assert res.returncode == 0, res.stderr
    assert read_checkpoint(out / CHECKPOINT).config["i_sps"] == SpsModel.DYNAMIC
    again = run_cli("run", "--resume", str(out), "--tmax", "0.0012")
    assert again.returncode == 0, again.stderr
    cp = read_checkpoint(out / CHECKPOINT)
    assert cp.config["i_sps"] == SpsModel.DYNAMIC and cp.time >= 0.0012
    bad = run_cli(
        "run",
        str(REPO / "inputs" / "dambreak.txt"),
        "-o",
        str(tmp_path / "db"),
        "--tmax",
        "0.001",
        "--sps",
        "dynamic",
    )
    assert bad.returncode == 2  # an input error, at the case file's viscosity line (run.refusals)
    assert "dynamic SPS model needs i_viscos = 3" in bad.stderr and "Traceback" not in bad.stderr
    assert bad.stderr.strip().endswith("(dambreak.txt:7)") and "--sps dynamic: " in bad.stderr
    assert bad.stderr.strip().count("\n") == 0
