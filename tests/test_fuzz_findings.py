"""Every reproducer the fuzzer saved (validation/fuzz/findings) now ends in a clean, documented error.

The fuzzer (validation/fuzz/fuzz_inputs.py) shrinks each input that made sphdrive fail
with an internal error, a traceback or a malformed message and saves it. Each one must
now give exit 0 or a user-error code with one escaped line, never 70.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pysph_driver.cli import main

from .conftest import LEGACY, REPO

FINDINGS = REPO / "validation" / "fuzz" / "findings"
USER_ERRORS = {0, 2, 3, 4, 5, 8}


def _cases() -> list[Path]:
    return sorted(p for p in FINDINGS.iterdir() if p.is_file()) if FINDINGS.is_dir() else []


@pytest.mark.parametrize("path", _cases(), ids=lambda p: p.name)
def test_finding_is_a_clean_error(path: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    if path.name.endswith("_INDAT"):
        run = tmp_path / "case"
        shutil.copytree(LEGACY / "case1_dambreak", run)
        shutil.copyfile(path, run / "INDAT")
        (tmp_path / "g.csv").write_text("name,x\nG1,1.0\nG2,2.0\nG3,3.0\n")
        code = main(["convert", str(run), "--gauges", str(tmp_path / "g.csv"), "-o", str(tmp_path / "o.nc")])
    elif "_generate_" in path.name:
        code = main(["generate", str(path), "-o", str(tmp_path / "out")])
    else:
        code = main(["check", str(path)])
    err = capsys.readouterr().err
    assert code in USER_ERRORS, err
    assert "internal error" not in err and "Traceback" not in err
    assert all(c.isprintable() and c.isascii() for line in err.splitlines() for c in line)
