"""Output directories that sphdrive may write into, and the only files it ever deletes.

sphdrive deletes nothing but files it wrote itself. A directory it writes into
gets a manifest, ``sphdrive-manifest.json``, listing every file sphdrive put
there (the copied case and gauge files included). Replacing a directory
(``--overwrite``) removes the files of that manifest and files with the names
of sphdrive's own outputs (PART_####, DT, ENERGY, ..., the legacy inputs it
generates, its hidden temporary files) and nothing else: a directory that also
holds any other file or a subfolder is refused, and so are the current
directory, any folder above it, and a folder that holds the case file (or
another input of the run). The directory itself is kept, so its permissions
and any open shell in it survive.

`solve` writes its outputs next to the inputs of a legacy case directory: there
only the outputs of an earlier run (`OUTPUT_NAMES`) are removed, never INDAT,
IPART or any other input, and only with ``overwrite``; without it, a directory
that holds an earlier run's outputs is refused, so that stale PART files can
never be read as the new run's.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import threading
from collections.abc import Iterable
from pathlib import Path

from ..errors import InputPathError, RunDirectoryError
from ..legacy._common import atomic_write_text

__all__ = [
    "CASE_INPUTS",
    "INPUT_NAMES",
    "MANIFEST",
    "OUTPUT_NAMES",
    "Manifest",
    "copy_into",
    "prepare_output_dir",
    "remove_outputs",
    "require_input_dir",
    "stale_outputs",
]

MANIFEST = "sphdrive-manifest.json"
"""The file that lists what sphdrive wrote into a directory."""

OUTPUT_NAMES = re.compile(
    r"(PART_\d{4,}|EPART|DT|ENERGY|VORT_\d{4,}|DETPART_\d{4,}|run\.json|run\.log|gauges(_profiles)?\.nc"
    r"|MovingBodyHistory\.out|Floating_Bodies\.RESTART|sphdrive-checkpoint\.npz"
    r"|(IPART|PART_\d{4,}|EPART)\.vtp|particles\.pvd)"
)
"""Names of the files a solve writes (RESTART aside: in a legacy directory it may be an input)."""

INPUT_NAMES = re.compile(
    r"(INDAT|IPART|NORMALS\.init|wavemaker|gate|obstacle|matlabin|Floating_Bodies\.txt"
    r"|Tsunami_Landslide\.txt|RESTART)"
)
"""Names of the legacy input files that `generate` and `run` write."""

# The legacy inputs of a case directory that `solve -o` copies into the new run directory.
CASE_INPUTS = (
    "INDAT",
    "IPART",
    "NORMALS.init",
    "wavemaker",
    "gate",
    "obstacle",
    "matlabin",
    "Floating_Bodies.txt",
    "Tsunami_Landslide.txt",
    "Benchmark_4_run30.txt",
)

_TEMPORARY = re.compile(r"\..+\.tmp")  # the atomic writers' temporary files (legacy._common)


class Manifest:
    """The manifest of a directory: the names of the files sphdrive wrote there.

    `add` rewrites the file atomically; it is safe to call from the output thread.
    """

    def __init__(self, directory: Path) -> None:
        self.path = Path(directory) / MANIFEST
        self._lock = threading.Lock()
        self._names: set[str] = set(read_manifest(directory))

    def add(self, names: Iterable[str | Path]) -> None:
        """Record ``names`` (file names in the directory, or paths in it) as written by sphdrive."""
        with self._lock:
            new = {Path(n).name for n in names} - self._names
            if not new and self.path.exists():
                return
            self._names |= new
            atomic_write_text(
                self.path,
                json.dumps({"written_by": "sphdrive", "files": sorted(self._names | {MANIFEST})}, indent=1)
                + "\n",
            )

    @property
    def names(self) -> frozenset[str]:
        """The recorded file names."""
        return frozenset(self._names)


def read_manifest(directory: Path) -> list[str]:
    """The names listed in ``directory``'s manifest (empty if it has none or it is unreadable)."""
    try:
        data = json.loads((Path(directory) / MANIFEST).read_text())
        names = data["files"] if data.get("written_by") == "sphdrive" else []
        return [n for n in names if isinstance(n, str) and n == Path(n).name]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return []


def _is_within(inner: Path, outer: Path) -> bool:
    """``inner`` is ``outer`` or lies below it (both resolved)."""
    return inner == outer or outer in inner.parents


def _refuse_protected(directory: Path, protect: Iterable[Path]) -> None:
    resolved = directory.resolve()
    cwd = Path.cwd().resolve()
    if _is_within(cwd, resolved):
        what = "the current directory" if cwd == resolved else "a folder above the current directory"
        raise RunDirectoryError(
            f"{directory} is {what}; sphdrive will not replace it, choose a new directory for the run"
        )
    for path in protect:
        if _is_within(Path(path).resolve(), resolved):
            raise RunDirectoryError(
                f"{directory} holds {path}, an input of this run; sphdrive will not "
                "replace it, choose a new directory for the run"
            )


def _removable(
    directory: Path, names: Iterable[str], manifest: frozenset[str]
) -> tuple[list[str], list[str]]:
    """Split the entries of ``directory`` into sphdrive's own files and anything else."""
    own: list[str] = []
    other: list[str] = []
    for name in names:
        entry = directory / name
        known = OUTPUT_NAMES.fullmatch(name) or INPUT_NAMES.fullmatch(name) or _TEMPORARY.fullmatch(name)
        mine = name in manifest or name == MANIFEST or known is not None
        (own if mine and entry.is_file() and not entry.is_symlink() else other).append(name)
    return own, other


def prepare_output_dir(directory: Path | str, overwrite: bool, protect: Iterable[Path] = ()) -> Path:
    """Make ``directory`` ready for a new run: created, or emptied of sphdrive's files.

    Parameters
    ----------
    directory
        The run (or case) directory.
    overwrite
        Replace an existing non-empty directory; without it, only a missing or
        empty directory is accepted.
    protect
        Inputs of the run (case file, gauge file, paddle file): a directory that
        holds any of them is refused.

    Raises
    ------
    RunDirectoryError
        The directory is refused (exists, is a file, is or holds the current
        directory or an input, holds files sphdrive did not write) or cannot be
        created or written. Nothing has been deleted when this is raised.
    """
    directory = Path(directory)
    if directory.exists() or directory.is_symlink():
        if not directory.is_dir():
            raise RunDirectoryError(f"{directory} exists and is not a directory")
        entries = sorted(os.listdir(directory))
        if entries:
            if not overwrite:
                raise RunDirectoryError(
                    f"{directory} exists and is not empty; choose another directory "
                    "or pass --overwrite to replace the earlier run's files"
                )
            _refuse_protected(directory, protect)
            own, other = _removable(directory, entries, frozenset(read_manifest(directory)))
            if other:
                shown = ", ".join(other[:5]) + (f" and {len(other) - 5} more" if len(other) > 5 else "")
                raise RunDirectoryError(
                    f"{directory} holds files that sphdrive did not write ({shown}); "
                    "nothing was deleted, choose a new directory for the run"
                )
            _check_writable(directory)
            for name in own:
                (directory / name).unlink(missing_ok=True)
    else:
        try:
            directory.mkdir(parents=True)
        except FileExistsError as exc:  # a parent is a regular file
            where = exc.filename or directory
            raise RunDirectoryError(f"cannot create {directory}: {where} is a file") from None
        except NotADirectoryError:
            raise RunDirectoryError(f"cannot create {directory}: a folder on its path is a file") from None
        except OSError as exc:
            raise RunDirectoryError(f"cannot create {directory}: {exc.strerror}") from None
    _check_writable(directory)
    return directory


def _check_writable(directory: Path) -> None:
    if not os.access(directory, os.W_OK | os.X_OK):
        raise RunDirectoryError(f"{directory} is not writable")


def require_input_dir(directory: Path | str, needs: Iterable[str] = ("INDAT",)) -> Path:
    """``directory`` as a legacy case directory holding ``needs``, or an `InputPathError`."""
    directory = Path(directory)
    if not directory.exists():
        raise InputPathError(f"{directory}: no such directory")
    if not directory.is_dir():
        raise InputPathError(f"{directory} is a file; expected a directory with INDAT and IPART")
    missing = [n for n in needs if not (directory / n).is_file()]
    if missing:
        raise InputPathError(f"{directory} has no {' or '.join(missing)}; expected a legacy case directory")
    return directory


def stale_outputs(directory: Path) -> list[str]:
    """The files of an earlier run's outputs in ``directory`` (`OUTPUT_NAMES`), sorted."""
    return sorted(
        n
        for n in os.listdir(directory)
        if (OUTPUT_NAMES.fullmatch(n) or _TEMPORARY.fullmatch(n)) and (directory / n).is_file()
    )


def remove_outputs(directory: Path, overwrite: bool) -> None:
    """Before a solve in place: refuse, or (``overwrite``) remove, an earlier run's outputs.

    Raises
    ------
    RunDirectoryError
        ``directory`` holds outputs of an earlier run and ``overwrite`` is false,
        or it is not writable.
    """
    old = stale_outputs(directory)
    if old and not overwrite:
        shown = ", ".join(old[:4]) + (f" and {len(old) - 4} more" if len(old) > 4 else "")
        raise RunDirectoryError(
            f"{directory} holds the outputs of an earlier run ({shown}); pass "
            "--overwrite to replace them or -o DIR to write the new run elsewhere"
        )
    _check_writable(directory)
    for name in old:
        (directory / name).unlink(missing_ok=True)


def copy_into(source: Path, run_dir: Path, manifest: Manifest) -> Path:
    """Copy ``source`` into ``run_dir`` (atomically) and record it in the manifest."""
    target = run_dir / source.name
    tmp = target.with_name(f".{target.name}.copy.tmp")
    with open(source, "rb") as src, open(tmp, "wb") as dst:  # also from a pipe (<(...))
        shutil.copyfileobj(src, dst)
    tmp.replace(target)
    manifest.add([target.name])
    return target
