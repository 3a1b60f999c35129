"""Shared helpers of the legacy-file tests: the reference SPHysics files and small utilities."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from tests.conftest import LEGACY

CASES = ["case1_dambreak", "case3_flap_beach"]
FIXED_FILES = ["IPART", "PART_0001", "PART_0002", "EPART", "ENERGY"]


def _copy_case(case: str, tmp_path: Path) -> Path:
    dst = tmp_path / case
    shutil.copytree(LEGACY / case, dst)
    for p in dst.iterdir():
        p.chmod(0o644)
    dst.chmod(0o755)
    return dst


def _write_lines(path: Path, lines: list[str]) -> Path:
    path.write_text("\n".join(lines) + "\n")
    return path


def _assert_same(a: object, b: object) -> None:
    if isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b)
    elif hasattr(a, "__dataclass_fields__"):
        assert type(a) is type(b)
        for f in a.__dataclass_fields__:
            _assert_same(getattr(a, f), getattr(b, f))
    else:
        assert a == b
