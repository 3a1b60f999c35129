"""The machine a benchmark runs on: its description, and the CPU other processes take meanwhile.

Shared by ``bench_dambreak.py`` and ``bench_peer.py`` (and importable from their folder).
"""

from __future__ import annotations

import os
import platform
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

# ----------------------------------------------------------------------------------------------
# machine
# ----------------------------------------------------------------------------------------------


def _first_line(cmd: list[str]) -> str | None:
    """First line of a command's output, or None when it cannot be run."""
    if shutil.which(cmd[0]) is None:
        return None
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=30, check=False).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return out.splitlines()[0].strip() if out.strip() else None


def cpu_model() -> str:
    """CPU model name from ``lscpu``, else ``/proc/cpuinfo``, else `platform`.

    Returns
    -------
    str
        For example ``"Intel(R) Xeon(R) Processor"``.
    """
    if shutil.which("lscpu"):
        try:
            out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=30, check=False).stdout
        except (OSError, subprocess.SubprocessError):
            out = ""
        for line in out.splitlines():
            if line.strip().startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info() -> dict[str, Any]:
    """Describe the machine: CPU model, core count, memory, OS, compilers.

    Returns
    -------
    dict
        Keys ``cpu``, ``cores``, ``memory_gib``, ``system``, ``python``, ``gfortran``
        and ``description`` (one line of all of them).
    """
    try:
        mem_gib = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    except (ValueError, OSError, AttributeError):
        mem_gib = float("nan")
    info: dict[str, Any] = {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "memory_gib": round(mem_gib, 1),
        "system": platform.platform(),
        "python": platform.python_version(),
        "gfortran": _first_line(["gfortran", "--version"]),
    }
    info["description"] = (
        f"{info['cpu']}, {info['cores']} cores, {info['memory_gib']} GiB, {info['system']}, "
        f"{info['gfortran'] or 'gfortran not found'}"
    )
    return info


def machine_cpu_s() -> float | None:
    """Busy CPU seconds of the whole machine since boot (``/proc/stat``: all but idle and iowait).

    Returns
    -------
    float or None
        None where ``/proc/stat`` cannot be read.
    """
    try:
        fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]
    except OSError:
        return None
    ticks = [int(f) for f in fields]  # user nice system idle iowait irq softirq steal
    return (sum(ticks) - ticks[3] - ticks[4]) / os.sysconf("SC_CLK_TCK")


def own_cpu_s() -> float:
    """CPU seconds of this process and of its children that have been waited for."""
    me, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + children.ru_utime + children.ru_stime


class OtherCpu:
    """How many cores other processes used while a measurement ran (its subprocesses excluded).

    Start it before the measurement, read `cores` after the measuring subprocess has been
    waited for. Anything above ~0.1 means that the timings are not those of an idle machine.
    """

    def __init__(self) -> None:
        self._t = time.perf_counter()
        self._machine = machine_cpu_s()
        self._own = own_cpu_s()

    def cores(self) -> float | None:
        """Mean cores used by other processes since construction (None without ``/proc/stat``)."""
        machine = machine_cpu_s()
        if machine is None or self._machine is None:
            return None
        wall = time.perf_counter() - self._t
        return max(0.0, (machine - self._machine - (own_cpu_s() - self._own)) / wall)


def fmt_cores(cores: float | None) -> str:
    """Cores used by other processes, for printing."""
    return "n/a" if cores is None else f"{cores:.2f}"


def warn_if_busy(cores: list[float | None]) -> None:
    """Print a warning when other processes used the cores during some measurement."""
    busy = [c for c in cores if c is not None and c > 0.1]
    if busy:
        print(
            f"# WARNING: other processes used up to {max(busy):.2f} cores during a measurement "
            "('others' column): rerun on an idle machine, or with --repeat"
        )


# ----------------------------------------------------------------------------------------------
# one measurement, in its own process
# ----------------------------------------------------------------------------------------------


def _reset_peak_rss() -> bool:
    """Reset the process's peak-RSS mark (Linux >= 4.0); True when it worked."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        return False
    return True


def _maxrss_bytes() -> int:
    """``ru_maxrss`` of this process in bytes (kiB on Linux, bytes on macOS)."""
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(rss) if sys.platform == "darwin" else int(rss) * 1024
