"""``run.log``: the progress lines and messages of a run, kept in its run directory.

Every line is stamped with the UTC wall time. The log receives the start of the
run, the plain progress lines (about every 10 % of the run, also when the
terminal shows a bar), every warning issued while the run is set up or runs,
and the end: the summary, or the error or signal that stopped the run. A
resumed run appends to the log of the run it continues. The file is appended
line by line and flushed, so it is readable while the run goes on and after
SIGKILL.
"""

from __future__ import annotations

import threading
import time
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType

__all__ = ["RUN_LOG", "RunLog", "held_warnings"]

RUN_LOG = "run.log"


def _clean(text: str) -> str:
    """``text`` with control characters escaped (the log stays one line per entry)."""
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


class RunLog:
    """Append-only text log of a run (thread safe).

    Parameters
    ----------
    path
        The log file; created if missing, else appended to.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._lock = threading.Lock()
        self._fh = open(self.path, "a", encoding="utf-8")  # noqa: SIM115 - closed by close()

    def line(self, text: str) -> None:
        """Append one stamped line per line of ``text`` (non-printable characters escaped)."""
        stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        with self._lock:
            if self._fh.closed:
                return
            for part in str(text).splitlines() or [""]:
                self._fh.write(f"{stamp} {_clean(part)}\n")
            self._fh.flush()

    @contextmanager
    def warnings_logged(self) -> Iterator[RunLog]:
        """While active, every warning shown is also written to the log (and still shown)."""
        with warnings.catch_warnings():
            shown = warnings.showwarning

            def show(
                message: Warning | str,
                category: type[Warning],
                filename: str,
                lineno: int,
                file: object = None,
                line: str | None = None,
            ) -> None:
                self.line(f"warning: {message}")
                shown(message, category, filename, lineno, file, line)  # type: ignore[arg-type]

            warnings.showwarning = show
            yield self

    def close(self) -> None:
        """Close the file (idempotent)."""
        with self._lock:
            self._fh.close()

    def __enter__(self) -> RunLog:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


@contextmanager
def held_warnings() -> Iterator[list[warnings.WarningMessage]]:
    """Collect the warnings issued in the block (for a log not opened yet); show them at its end."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            yield caught
        finally:
            held = list(caught)
    for w in held:
        warnings.showwarning(w.message, w.category, w.filename, w.lineno)
