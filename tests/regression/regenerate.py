"""Regenerate the kernel regression references: ``reference/<name>.npz`` and ``reference/PROVENANCE.json``.

Run it with the interpreter whose *installed* ``pysph_driver`` is the kernel to freeze, from a
directory where the working tree is not on ``sys.path``, e.g. for the pre-rewrite kernel::

    cd /tmp && OMP_NUM_THREADS=1 /work/ref-venv/bin/python /work/main/tests/regression/regenerate.py \\
        --commit c983bba8cd03e56711124f31d353fc54d6d5848c

Per case it runs the case, runs it again (the two runs must agree bit for bit), then the two
round-off probes of `measure_roundoff`, and stores the results with the measured round-off
levels. It refuses a case whose round-off grows beyond `CHAOS_LIMIT` of a field's scale:
such a case is chaotic over its steps and has to be shortened.

Give case names to regenerate only those (the other entries of PROVENANCE.json are kept).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import platform
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from cases import (
    CASES,
    PERMUTATION_SEED,
    PERTURBATION,
    REFERENCE_DIR,
    RegressionCase,
    case_digest,
    config_json,
    run,
    tolerance,
)
from numpy.typing import NDArray

CHAOS_LIMIT = 1.0e-6
"""Largest allowed round-off growth, relative to the largest value of the field."""

PROVENANCE = REFERENCE_DIR / "PROVENANCE.json"


def deviation(a: NDArray[np.float64], b: NDArray[np.float64], name: str) -> NDArray[np.float64]:
    """|a - b|: per component for the run-level vectors, the maximum over particles for a field."""
    d = np.abs(np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64))
    return d if name in ("dt_record", "energy") else np.array(np.max(d) if d.size else 0.0)


def measure_roundoff(case: RegressionCase, base: dict[str, NDArray[Any]]) -> dict[str, NDArray[np.float64]]:
    """Round-off level of every stored float result of a case.

    Two probes, each compared with the unperturbed run ``base`` after the same steps:
    the initial fluid positions multiplied by ``1 + PERTURBATION`` (a few ulp), and the
    fluid particles shuffled (the same physics with another summation order in every
    cell sum). The level is the larger deviation of the two, per field.
    """
    probes = [run(case, perturbation=PERTURBATION), run(case, permute=True)]
    levels: dict[str, NDArray[np.float64]] = {}
    for name, ref in base.items():
        if ref.dtype.kind != "f" or name == "time":
            continue
        levels[name] = np.maximum.reduce([deviation(ref, p[name], name) for p in probes])
    for p in probes:
        for name in ("itime", "nlost", "np"):
            if int(p[name]) != int(base[name]):
                raise RuntimeError(
                    f"{case.name}: a round-off probe changed {name} "
                    f"({int(base[name])} -> {int(p[name])}); shorten or change the case"
                )
    levels["time"] = np.array(max(abs(float(p["time"]) - float(base["time"])) for p in probes))
    return levels


def regenerate_case(case: RegressionCase) -> dict[str, Any]:
    """Run, check and store one case; return its PROVENANCE.json entry."""
    t0 = time.perf_counter()
    base = run(case)
    wall = time.perf_counter() - t0
    again = run(case)
    for name, value in base.items():
        if not np.array_equal(value, again[name]):
            raise RuntimeError(
                f"{case.name}: two identical runs differ in {name}: the kernel is not deterministic"
            )
    roundoff = measure_roundoff(case, base)
    for name, level in roundoff.items():
        scale = np.abs(base[name]) if name in ("dt_record", "energy") else np.max(np.abs(base[name]))
        rel = np.max(np.divide(level, scale, out=np.zeros_like(level, dtype=float), where=scale > 0))
        if rel > CHAOS_LIMIT:
            raise RuntimeError(
                f"{case.name}: round-off grows to {rel:.1e} of {name}; the case is chaotic "
                "over its steps, shorten it"
            )
    payload: dict[str, Any] = dict(base)
    payload.update({f"roundoff__{k}": v for k, v in roundoff.items()})
    payload["case_digest"] = np.array(case_digest(case))
    payload["config_json"] = np.array(config_json(case))
    REFERENCE_DIR.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(case.reference_file, **payload)
    tols = {k: tolerance(k, base[k], roundoff[k]) for k in roundoff}
    return {
        "covers": case.covers,
        "np": int(base["np"]),
        "steps": int(base["itime"]),
        "time": float(base["time"]),
        "nlost": int(base["nlost"]),
        "wall_s": round(wall, 4),
        "case_digest": case_digest(case),
        "roundoff": {k: np.asarray(v).tolist() for k, v in roundoff.items()},
        "tolerance": {k: np.asarray(v).tolist() for k, v in tols.items()},
    }


def main(argv: list[str] | None = None) -> int:
    """Command line: ``regenerate.py [NAME ...] [--commit SHA]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="cases to regenerate (default: all)")
    parser.add_argument(
        "--commit",
        default="unknown",
        help="git commit of the kernel the installed pysph_driver was built from",
    )
    args = parser.parse_args(argv)
    unknown = sorted(set(args.names) - set(CASES))
    if unknown:
        parser.error(f"unknown case(s): {', '.join(unknown)}; known: {', '.join(CASES)}")
    import pysph_driver
    from pysph_driver.solver.core import get_num_threads

    package = Path(pysph_driver.__file__).resolve().parent
    repo = Path(__file__).resolve().parents[2]
    if repo in package.parents:
        print(
            f"warning: pysph_driver is imported from the working tree ({package}), "
            "not from an installed copy",
            file=sys.stderr,
        )
    prov: dict[str, Any] = json.loads(PROVENANCE.read_text()) if PROVENANCE.exists() and args.names else {}
    cases = prov.get("cases", {})
    for name in args.names or list(CASES):
        entry = regenerate_case(CASES[name])
        cases[name] = entry
        print(
            f"{name:22s} np {entry['np']:4d}  steps {entry['steps']:4d}  t {entry['time']:.4f} s  "
            f"{entry['wall_s']:.3f} s"
        )
    prov.update(
        {
            "what": "committed reference outputs of the sphdrive kernel (tests/regression/README.md)",
            "kernel_commit": args.commit,
            "kernel_package": str(package),
            "kernel_version": getattr(pysph_driver, "__version__", "unknown"),
            "date_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "command": " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]),
            "cwd": str(Path.cwd()),
            "python": platform.python_version(),
            "numpy": np.__version__,
            "platform": platform.platform(),
            "omp_threads": get_num_threads(),
            "perturbation": PERTURBATION,
            "permutation_seed": PERMUTATION_SEED,
            "tolerance_rule": "per field max(100 * roundoff, 1e-12 * max|reference|); time, energy[0] and "
            "dt_record also at least 1e-9 relative; itime, nlost, np exact",
            "cases": {k: cases[k] for k in CASES if k in cases},
        }
    )
    PROVENANCE.write_text(json.dumps(prov, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
