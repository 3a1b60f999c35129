"""A small, deterministic run of the input fuzzer (``validation/fuzz/fuzz_inputs.py``).

About 200 mutated case files, INDAT, IPART and gauge files through ``sphdrive check``,
``generate`` and ``convert`` and the legacy readers, in-process (a few seconds). It fails on any
traceback, internal error (exit 70), exit status outside `EXIT_CODES`, hang (over the fuzzer's
per-example deadline) or malformed error message, and names each with its mutated line. The
full run (10,000 examples, ``--budget 10000``) and its results are in ``validation/fuzz/``.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from .conftest import REPO

BUDGET = 200


def _fuzzer():  # noqa: ANN202 - the module of a script outside the package
    path = REPO / "validation" / "fuzz" / "fuzz_inputs.py"
    spec = importlib.util.spec_from_file_location("fuzz_inputs", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("fuzz_inputs", module)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_mutated_inputs_give_clean_errors(tmp_path: Path) -> None:
    fuzz = _fuzzer()
    result = fuzz.fuzz(BUDGET, None, tmp_path, derandomize=True, shrink_budget=20, quiet=True, watchdog=False)
    assert result["meta"]["examples"] >= BUDGET // 2  # hypothesis ran (nearly) the whole budget
    failures = [f for f in result["findings"].values() if f.category in fuzz.FAILURES]
    report = "\n".join(
        f"{f.signature} (x{f.count}; seed {f.source}; {' / '.join(f.diff[:3])})" for f in failures
    )
    assert not failures, f"{len(failures)} kinds of failure, see {tmp_path}/FINDINGS.md:\n{report}"
