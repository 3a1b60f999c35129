"""Running a case: the pipeline from a case file to the legacy and NetCDF outputs.

:mod:`.runner` is the entry (`run_case`: case file -> generated case directory -> in-process
solve; `solve_directory` for an existing legacy case directory; `resume_run` from a
checkpoint), :mod:`.case_dir` writes the legacy case directory (``sphdrive generate``),
:mod:`.setup` builds the run's set-up (`RunSetup`: in memory from a generated case, or read from
a legacy case directory), :mod:`.loop` is the output loop (`solve`: the kernel advances, Python
writes the files; :mod:`.summary`: ``run.json``), with
its clocks (:mod:`.controls`, :mod:`.detail`), the checkpoint (:mod:`.checkpoint`), the settled
start (:mod:`.settle`), SPHysics' own restarts (:mod:`.legacy_restart`, their floating bodies
:mod:`.restart_bodies`), the threads
(:mod:`.threads`), the progress lines and ``run.log`` (:mod:`.progress`, :mod:`.runlog`) and
the output directories with their manifest (:mod:`.rundir`). :mod:`.convert` is
``sphdrive convert``: PART files of any run -> gauge files or a ParaView series.
The names below are imported on first use: importing this package does not load the kernel.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:
    from .case_dir import generate_case_directory, write_case_directory
    from .controls import RunControls
    from .convert import convert_run, convert_vtk
    from .loop import solve
    from .rundir import Manifest, prepare_output_dir
    from .runner import resume_run, run_case, solve_directory
    from .setup import RunSetup
    from .summary import RunSummary

_PUBLIC = {
    "Manifest": ".rundir",
    "RunControls": ".controls",
    "RunSetup": ".setup",
    "RunSummary": ".summary",
    "convert_run": ".convert",
    "convert_vtk": ".convert",
    "generate_case_directory": ".case_dir",
    "prepare_output_dir": ".rundir",
    "resume_run": ".runner",
    "run_case": ".runner",
    "solve": ".loop",
    "solve_directory": ".runner",
    "write_case_directory": ".case_dir",
}
__all__ = [
    "Manifest",
    "RunControls",
    "RunSetup",
    "RunSummary",
    "convert_run",
    "convert_vtk",
    "generate_case_directory",
    "prepare_output_dir",
    "resume_run",
    "run_case",
    "solve",
    "solve_directory",
    "write_case_directory",
]
__getattr__, __dir__ = lazy_exports(__name__, _PUBLIC)
