"""Progress reporting: a tqdm bar on a terminal, plain lines otherwise."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable


class Progress:
    """Report simulated time, steps per second and ETA.

    Parameters
    ----------
    tmax
        Simulated end time [s].
    enabled
        ``None``: a bar if stderr is a terminal, else plain lines about every
        10 % of the run; ``False``: nothing on the terminal.
    log
        Called with each plain progress line (about every 10 % of the run), whatever
        ``enabled`` says, e.g. `pysph_driver.run.runlog.RunLog.line`.
    label
        Prefix of the plain lines (e.g. ``"settling: "``).
    """

    def __init__(
        self,
        tmax: float,
        enabled: bool | None = None,
        log: Callable[[str], None] | None = None,
        label: str = "",
    ) -> None:
        self.tmax = tmax
        self.log = log
        self.label = label
        self.enabled = enabled is not False
        self.tty = enabled is not False and sys.stderr.isatty()
        self._t0 = time.perf_counter()
        self._last_line = -1
        self._bar = None
        if self.enabled and self.tty:
            from tqdm import tqdm

            self._bar = tqdm(
                total=tmax,
                unit="s sim",
                bar_format=("{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]"),
                file=sys.stderr,
            )

    def update(self, sim_time: float, steps: int) -> None:
        """Report that the run has reached ``sim_time`` after ``steps`` steps."""
        if not (self.enabled or self.log is not None):
            return
        wall = time.perf_counter() - self._t0
        rate = steps / wall if wall > 0 else 0.0
        if self._bar is not None:
            self._bar.n = min(sim_time, self.tmax)
            self._bar.set_postfix_str(f"{rate:.0f} steps/s", refresh=False)
            self._bar.refresh()
        decile = int(10 * min(sim_time, self.tmax) / self.tmax) if self.tmax > 0 else 10
        if decile > self._last_line:
            self._last_line = decile
            eta = max(wall * (self.tmax - sim_time) / sim_time, 0.0) if sim_time > 0 else float("nan")
            line = (
                f"{self.label}t = {sim_time:.4f} / {self.tmax:.4f} s, {steps} steps, {rate:.0f} steps/s, "
                f"ETA {eta:.0f} s"
            )
            if self.log is not None:
                self.log(line)
            if self.enabled and self._bar is None:
                print(line, file=sys.stderr, flush=True)

    def close(self) -> None:
        """Close the bar."""
        if self._bar is not None:
            self._bar.close()
