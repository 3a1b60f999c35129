"""The README is true: its Python blocks run as written, its exit-status table is `errors.EXIT_CODES`.

The Python blocks are run in order, in one namespace, in a temporary directory that holds a
copy of ``inputs/`` (what "from the repository root" gives them), so that they write nothing
into the repository. They run the flume for 0.06 s (about 200 steps of 5 095 particles).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.errors import EXIT_CODES

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
BLOCK = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)


def python_blocks() -> list[str]:
    """The ```python blocks of the README, in order."""
    return BLOCK.findall(README.read_text(encoding="utf-8"))


def test_the_readme_has_python_blocks() -> None:
    assert len(python_blocks()) >= 2


@pytest.mark.slow
def test_python_blocks_run_as_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copytree(ROOT / "inputs", tmp_path / "inputs")
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "__readme__"}
    for k, block in enumerate(python_blocks(), 1):
        exec(compile(block, f"README.md python block {k}", "exec"), namespace)  # noqa: S102
    out = capsys.readouterr().out
    assert "run directory : runs/SF2005-short" in out
    # what the blocks promise: the run's files, the converted gauges, eta by gauge name
    for name in (
        "runs/SF2005-short/PART_0001",
        "runs/SF2005-short/gauges.nc",
        "runs/SF2005-short/gauges_profiles.nc",
        "runs/sf-short.nc",
        "runs/sf-short_profiles.nc",
    ):
        assert (tmp_path / name).is_file(), name
    ds = namespace["ds"]
    assert ds.sizes["gauge"] == 24 and ds.sizes["time"] >= 1  # type: ignore[attr-defined]
    times = np.asarray(ds.time.values)  # type: ignore[attr-defined]
    # float seconds: the initial state (IPART) first, the final state (EPART, t = tmax) last
    assert times.dtype.kind == "f" and times[0] == 0.0 and 0.05 <= times[-1] <= 0.07
    g01 = ds.eta.sel(gauge="G01")  # type: ignore[attr-defined]
    assert g01.shape == (ds.sizes["time"],)  # type: ignore[attr-defined]
    assert namespace["u"].dims == ("time", "z")  # type: ignore[attr-defined]
    for name in ("ds", "profiles"):
        namespace[name].close()  # type: ignore[attr-defined]


def test_exit_status_table_is_the_exit_codes() -> None:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("| code | meaning |") :]
    rows = re.findall(r"^\| (\d+) \| (.+?) \|$", section.split("\n\n", 1)[0], re.MULTILINE)
    assert {int(code): meaning for code, meaning in rows} == EXIT_CODES
