"""Fuzz sphdrive's inputs: mutated case files, INDAT, IPART and gauge files through the CLI.

Every example takes one seed file (the SPHysics demo case files, ``inputs/*.txt``,
``inputs/*.gauges.csv``, and the INDAT and IPART of the two reference SPHysics runs in
``tests/data/legacy_sphysics``), applies one to three mutations drawn by hypothesis (line
deletion, duplication, swap, insertion; token replacement by random numbers, words, huge,
negative, NaN/Inf values; truncation; byte flips; a UTF-8 BOM; NUL, ESC and binary bytes; CRLF,
lone CR or LF line ends; the empty file) and runs it in-process:

- case files: ``sphdrive check FILE`` and, when the parsed case's box holds at most
  ``SMALL_CASE`` lattice points, ``sphdrive generate FILE -o DIR``;
- INDAT: `read_indat`, then ``sphdrive convert`` of a copy of the reference run with that INDAT;
- IPART: `read_particle_file` with INDAT's counts, then ``sphdrive convert`` with the mutated
  file as PART_0001;
- gauge files: `read_gauges`, then ``sphdrive convert`` of a one-frame SF2005 run directory.

Each command's exit status and stderr line are recorded. A *finding* is an exit status of 70
(internal error) or one not in `EXIT_CODES`, an exception escaping `main` or raised by a reader
that is not a `SphdriveError` (a traceback), an example over the per-example deadline (a hang),
or an error message that is empty, longer than one line or holds a raw control or non-ASCII
character. Python warnings shown during an example are listed too (not counted as failures).
Findings are grouped by signature; the first of each is shrunk (line, then byte deletion while
the signature stays) and saved with its traceback under ``findings/``.

Usage::

    python validation/fuzz/fuzz_inputs.py --budget 10000 --seed 14      # 8-11 min on one core
    python validation/fuzz/fuzz_inputs.py --budget 300 --out runs/fuzz  # a quick look

Writes ``results.json``, ``RESULTS.md``, ``FINDINGS.md`` and ``findings/`` into ``--out``
(default: this folder).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import io
import os
import re
import resource
import shutil
import signal
import sys
import tempfile
import threading
import time
import traceback
import warnings
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis import seed as hypothesis_seed  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the sibling modules, also when loaded by path
from fuzz_report import FAILURES, Finding, bug_site, short_diff, write_reports  # noqa: E402
from fuzz_sources import DEMO, EXAMPLE, HERE, LEGACY, REPO, Source, mutate, sources  # noqa: E402

SMALL_CASE = 30_000  # lattice points in the box: at most this many, `generate` runs too
SOFT_DEADLINE_S = 15.0  # per command: a Deadline is raised in the example (a hang finding)
HARD_DEADLINE_S = 60.0  # per example: the watchdog writes what it has and ends the process
MEMORY_LIMIT_GB = 4.0  # address-space limit, so that a huge case fails fast instead of swapping


class Deadline(BaseException):  # noqa: N818 - not an Exception, so that `main` cannot swallow it
    """Raised by the interval timer when a command runs past the per-example deadline."""


# --- running one example --------------------------------------------------------------------------


@dataclasses.dataclass
class Outcome:
    """What one command did with one mutated file."""

    command: str
    exit: int | None  # None: no exit status (a reader call, a traceback or a hang)
    message: str  # the stderr text (or the exception) as the user would see it
    category: str  # "ok" or one of FAILURES
    signature: str = ""
    traceback: str = ""
    warnings: list[str] = dataclasses.field(default_factory=list)
    seconds: float = 0.0


def _normalise(text: str) -> str:
    """A message without paths, numbers and quoted input: groups findings of one kind."""
    text = re.sub(r"'[^']*'", "'…'", text)
    text = re.sub(r"\S*/\S*", "PATH", text)
    return re.sub(r"[-+]?\d[\d.eE+-]*", "N", text)[:160]


def _message_problem(message: str, exit_code: int) -> str:
    """Why an error message is malformed ('' if it is fine)."""
    text = message.rstrip("\n")
    if exit_code != 0 and not text:
        return "empty message"
    if "\n" in text:
        return "more than one line"
    if "Traceback" in text:
        return "a traceback"
    bad = [c for c in text if not (c.isascii() and c.isprintable())]
    if bad:
        return f"raw character {bad[0]!r}"
    return ""


class Runner:
    """Runs commands in-process with a deadline and classifies what they do."""

    def __init__(self, work: Path, deadline: float = SOFT_DEADLINE_S) -> None:
        self.work = work
        self.deadline = deadline
        self.started = 0.0  # start of the current example (for the watchdog)

    @contextlib.contextmanager
    def _timer(self):  # noqa: ANN202
        def on_alarm(signum: int, frame: object) -> None:
            raise Deadline(f"over the {self.deadline:g} s deadline")

        previous = signal.signal(signal.SIGALRM, on_alarm)
        signal.setitimer(signal.ITIMER_REAL, self.deadline)
        try:
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)

    def _guarded(self, command: str, func: Callable[[], int | None], cli: bool) -> Outcome:
        from pysph_driver.errors import EXIT_CODES, SphdriveError

        out, err = io.StringIO(), io.StringIO()
        t0 = time.perf_counter()
        code: int | None = None
        tb = ""
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                with self._timer(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    code = func()
                category = "ok"
            except Deadline as exc:
                category, tb = "hang", "".join(traceback.format_exception(exc))
                err.write(f"{exc}\n")
            except SphdriveError as exc:  # from a reader called directly: a deliberate error
                category = "ok" if not cli else "traceback"
                err.write(f"sphdrive: {exc}\n")
                code = exc.exit_code if not cli else None
                tb = "".join(traceback.format_exception(exc)) if cli else ""
            except SystemExit as exc:  # argparse: never for the fixed command lines used here
                code = exc.code if isinstance(exc.code, int) else 2
                category = "ok"
            except BaseException as exc:  # noqa: BLE001 - a traceback is what is being looked for
                if isinstance(exc, KeyboardInterrupt):
                    raise
                category, tb = "traceback", "".join(traceback.format_exception(exc))
                err.write(f"{type(exc).__name__}: {exc}\n")
        seconds = time.perf_counter() - t0
        message = err.getvalue()
        shown = [f"{w.category.__name__}: {w.message}" for w in caught]
        if any(c not in "\n\t" and not c.isprintable() for c in out.getvalue()):
            shown.append(f"{command}: raw control character in stdout")
        if category == "ok" and code is not None:
            if code == 70:
                category = "internal-error"
            elif code not in EXIT_CODES:
                category = "bad-exit-code"
            elif cli and _message_problem(message, code):
                category = "bad-message"
        first = message.strip().splitlines()[0] if message.strip() else ""
        if category == "internal-error" and cli:
            tb = self._debug_traceback(func)
        signature = ""
        if category != "ok":
            detail = _message_problem(message, code or 0) if category == "bad-message" else _normalise(first)
            site = bug_site(tb) if tb else ""
            signature = f"{category} | {command} | {detail} | {site}"
        return Outcome(command, code, message.strip(), category, signature, tb, shown, seconds)

    def _debug_traceback(self, func: Callable[[], int | None]) -> str:
        """The traceback of an internal error: the command again with SPHDRIVE_DEBUG=1."""
        os.environ["SPHDRIVE_DEBUG"] = "1"
        try:
            with (
                self._timer(),
                contextlib.redirect_stdout(io.StringIO()),
                contextlib.redirect_stderr(io.StringIO()),
            ):
                func()
        except BaseException as exc:  # noqa: BLE001
            if isinstance(exc, KeyboardInterrupt):
                raise
            return "".join(traceback.format_exception(exc))
        finally:
            del os.environ["SPHDRIVE_DEBUG"]
        return "(no exception on the second run)"

    # -- per kind ---------------------------------------------------------------------------------

    def commands(self, source: Source, path: Path) -> list[tuple[str, Callable[[], int | None], bool]]:
        """The commands an example runs: (label, callable, through the CLI?)."""
        from pysph_driver.cli import main

        out_dir = path.parent / "out"
        if source.kind == "case":
            cmds = [("check", lambda: main(["check", str(path)]), True)]
            if case_is_small(path):
                cmds.append(
                    (
                        "generate",
                        lambda: _fresh(out_dir, False) or main(["generate", str(path), "-o", str(out_dir)]),
                        True,
                    )
                )
            return cmds
        fixture = self.fixtures()
        if source.kind == "gauges":
            run_dir, paddle_x = fixture["sf2005"], fixture["sf2005_paddle"]
            return [
                ("read_gauges", lambda: _read_gauges(path, paddle_x), False),
                (
                    "convert",
                    lambda: (
                        _fresh(out_dir, True)
                        or main(["convert", str(run_dir), "--gauges", str(path), "-o", str(out_dir / "g.nc")])
                    ),
                    True,
                ),
            ]
        run_dir = path.parent / "run"
        run_dir.mkdir()
        ref = Path(fixture[source.run])
        for f in ref.iterdir():
            (run_dir / f.name).symlink_to(f)
        gauges = fixture[source.run + "_gauges"]
        convert = (
            "convert",
            lambda: (
                _fresh(out_dir, True)
                or main(["convert", str(run_dir), "--gauges", str(gauges), "-o", str(out_dir / "g.nc")])
            ),
            True,
        )
        if source.kind == "indat":
            (run_dir / "INDAT").unlink()
            shutil.copyfile(path, run_dir / "INDAT")
            return [("read_indat", lambda: _read_indat(path), False), convert]
        (run_dir / "PART_0001").unlink()
        shutil.copyfile(path, run_dir / "PART_0001")
        return [("read_particle_file", lambda: _read_ipart(path, ref / "INDAT"), False), convert]

    _fixtures: dict | None = None

    def fixtures(self) -> dict:
        """Reference run directories (built once): the two SPHysics runs and a one-frame SF2005 run."""
        if self._fixtures is None:
            self._fixtures = build_fixtures(self.work / "fixtures")
        return self._fixtures

    def example(self, source: Source, ops: Sequence[tuple], index: int) -> tuple[bytes, list[Outcome]]:
        """Mutate ``source`` with ``ops`` and run its commands; the mutated bytes and the outcomes."""
        data = mutate(source.path.read_bytes(), ops)
        return data, self.run_bytes(source, data, index)

    def run_bytes(self, source: Source, data: bytes, index: int) -> list[Outcome]:
        """Run the commands of ``source`` on ``data`` in a fresh directory, then remove it."""
        d = self.work / f"ex{index}"
        d.mkdir()
        try:
            path = d / source.path.name
            path.write_bytes(data)
            if source.kind == "case":  # data files named by the demo cases (a wavemaker from a file)
                for extra in DEMO.glob("*.dat"):
                    (d / extra.name).symlink_to(extra)
            self.started = time.monotonic()
            return [self._guarded(label, func, cli) for label, func, cli in self.commands(source, path)]
        finally:
            shutil.rmtree(d, ignore_errors=True)


def _fresh(directory: Path, create: bool) -> None:
    """Remove ``directory`` (a previous try's output) and create it again if ``create``."""
    shutil.rmtree(directory, ignore_errors=True)
    if create:
        directory.mkdir()


def _read_gauges(path: Path, paddle_x: float) -> None:
    from pysph_driver.gauges import read_gauges

    read_gauges(path, paddle_x=paddle_x)


def _read_indat(path: Path) -> None:
    from pysph_driver.legacy import read_indat

    read_indat(path)


def _read_ipart(path: Path, indat_path: Path) -> None:
    from pysph_driver.legacy import read_indat
    from pysph_driver.legacy.particles_io import read_particle_file

    indat = read_indat(indat_path)
    read_particle_file(path, indat.nb, indat.nbf, n_particles=indat.np)


def case_is_small(path: Path) -> bool:
    """Whether the case parses and its box holds at most `SMALL_CASE` lattice points (else no `generate`)."""
    from pysph_driver.casefile import parse_case_file
    from pysph_driver.errors import SphdriveError

    try:
        case = parse_case_file(path)
        g = case.geometry
        points = (g.vlx / case.dx + 1) * (g.vlz / case.dz + 1) * (2 if case.numerics.lattice == 2 else 1)
    except (SphdriveError, AttributeError, ArithmeticError, ValueError, TypeError):
        return False  # check already reports what is wrong (a traceback of parse shows up there)
    return bool(0 < points <= SMALL_CASE)


def build_fixtures(root: Path) -> dict:
    """Copies of the reference runs with gauge files inside their domains, and a one-frame SF2005 run."""
    from pysph_driver.legacy import read_indat
    from pysph_driver.legacy.text_outputs import DtLog, write_dt
    from pysph_driver.run.case_dir import generate_case_directory
    from pysph_driver.solver.motion import paddle_mean_x

    root.mkdir(parents=True, exist_ok=True)
    fx: dict = {}
    for run in ("case1_dambreak", "case3_flap_beach"):
        dst = root / run
        if not dst.exists():
            shutil.copytree(LEGACY / run, dst)
        indat = read_indat(dst / "INDAT")
        gauges = root / f"{run}.gauges.csv"
        gauges.write_text("name,x\n" + "".join(f"g{k},{indat.vlx * k / 4:.4f}\n" for k in (1, 2, 3)))
        fx[run], fx[run + "_gauges"] = dst, gauges
    sf = root / "sf2005"
    if not sf.exists():
        generate_case_directory(REPO / "inputs" / "SF2005.txt", sf)
        shutil.copyfile(sf / "IPART", sf / "PART_0001")
        write_dt(sf / "DT", DtLog([0.05], [1e-4], [1e-4], [2e-5]))
    fx["sf2005"], fx["sf2005_paddle"] = sf, paddle_mean_x(sf)
    return fx


# --- shrinking and reporting ----------------------------------------------------------------------


def shrink(
    runner: Runner, source: Source, data: bytes, command: str, signature: str, budget: int = 80
) -> bytes:
    """Delete chunks of lines, then of bytes, while ``command`` keeps giving ``signature`` (ddmin-like)."""
    calls = [0]

    def same(candidate: bytes) -> bool:
        if calls[0] >= budget:
            return False
        calls[0] += 1
        outcomes = runner.run_bytes(source, candidate, 10**7 + calls[0])
        return any(o.command == command and o.signature == signature for o in outcomes)

    for unit in ("lines", "bytes"):
        parts = data.splitlines(keepends=True) if unit == "lines" else [bytes([b]) for b in data]
        if unit == "bytes" and len(parts) > 400:
            break
        chunk = max(len(parts) // 2, 1)
        while chunk >= 1 and calls[0] < budget:
            i, changed = 0, False
            while i < len(parts) and calls[0] < budget:
                candidate = parts[:i] + parts[i + chunk :]
                if candidate != parts and same(b"".join(candidate)):
                    parts, changed = candidate, True
                else:
                    i += chunk
            if not changed:
                chunk //= 2
        data = b"".join(parts)
    return data


# --- main -----------------------------------------------------------------------------------------


def fuzz(
    budget: int,
    seed: int | None,
    out: Path,
    *,
    derandomize: bool = False,
    shrink_budget: int = 80,
    quiet: bool = False,
    watchdog: bool = True,
) -> dict:
    """Run ``budget`` examples; write the reports into ``out``; return the results dictionary.

    ``watchdog`` ends the process (exit 3) when one example runs past `HARD_DEADLINE_S`, i.e.
    when the soft deadline could not interrupt it (a hang in compiled code); off in the tests.
    """
    import hypothesis

    from pysph_driver.errors import EXIT_CODES

    out.mkdir(parents=True, exist_ok=True)
    found_dir = out / "findings"
    shutil.rmtree(found_dir, ignore_errors=True)
    found_dir.mkdir()
    srcs = sources()
    work = Path(tempfile.mkdtemp(prefix="sphdrive-fuzz-"))
    runner = Runner(work)
    runner.fixtures()
    counts: dict = {"by_command": {}, "by_source": Counter(), "by_category": Counter()}
    findings: dict[str, Finding] = {}
    warns: Counter = Counter()
    state = {"examples": 0, "commands": 0, "current": None}
    t_start = time.perf_counter()

    def hard_deadline() -> None:
        while True:
            time.sleep(2.0)
            if state["current"] is not None and time.monotonic() - runner.started > HARD_DEADLINE_S:
                src, data = state["current"]
                (found_dir / "hang_hard").mkdir(exist_ok=True)
                (found_dir / "hang_hard" / src.path.name).write_bytes(data)
                sys.stderr.write(
                    f"fuzz: example {state['examples']} ({src.label}) ran past {HARD_DEADLINE_S} s; "
                    f"saved to {found_dir / 'hang_hard'}\n"
                )
                os._exit(3)

    if watchdog:
        threading.Thread(target=hard_deadline, daemon=True).start()

    def one(ops: list[tuple]) -> None:
        index = state["examples"]
        source = srcs[index % len(srcs)]
        data = mutate(source.path.read_bytes(), ops)
        state["current"] = (source, data)
        outcomes = runner.run_bytes(source, data, index)
        state["current"] = None
        state["examples"] += 1
        counts["by_source"][source.label] += 1
        for o in outcomes:
            state["commands"] += 1
            row = counts["by_command"].setdefault(o.command, Counter())
            row[str(o.exit) if o.exit is not None else f"none:{o.category}"] += 1
            counts["by_category"][o.category] += 1
            warns.update(o.warnings)
            if o.category == "ok":
                continue
            if o.signature in findings:
                findings[o.signature].count += 1
                continue
            small = shrink(runner, source, data, o.command, o.signature, shrink_budget)
            name = f"findings/{len(findings) + 1:02d}_{o.category}_{o.command}_{source.path.name}"
            (out / name).write_bytes(small)
            findings[o.signature] = Finding(
                o.signature,
                o.category,
                source.label,
                o.command,
                o.exit,
                o.message,
                o.traceback,
                [list(map(str, op)) for op in ops],
                1,
                name,
                len(small),
                short_diff(source.path.read_bytes(), data),
            )
            if not quiet:
                print(f"fuzz: [{index}] {o.signature}", flush=True)
        if not quiet and state["examples"] % 500 == 0:
            print(
                f"fuzz: {state['examples']} examples, {time.perf_counter() - t_start:.0f} s, "
                f"{dict(counts['by_category'])}",
                flush=True,
            )

    test = settings(
        max_examples=budget,
        database=None,
        deadline=None,
        derandomize=derandomize,
        phases=[Phase.generate],
        suppress_health_check=list(HealthCheck),
    )(given(EXAMPLE)(one))
    if seed is not None and not derandomize:
        test = hypothesis_seed(seed)(test)
    try:
        test()
    finally:
        shutil.rmtree(work, ignore_errors=True)
    codes = sorted({int(c) for row in counts["by_command"].values() for c in row if not c.startswith("none")})
    meta = {
        "command": "python validation/fuzz/fuzz_inputs.py " + " ".join(sys.argv[1:])
        if Path(sys.argv[0]).name == "fuzz_inputs.py"
        else f"fuzz(budget={budget}, seed={seed})",
        "budget": budget,
        "seed": seed,
        "examples": state["examples"],
        "commands_run": state["commands"],
        "wall_s": time.perf_counter() - t_start,
        "hypothesis": hypothesis.__version__,
        "exit_columns": codes,
        "exit_codes": EXIT_CODES,
    }
    counts = {
        "by_command": {k: dict(v) for k, v in counts["by_command"].items()},
        "by_source": dict(counts["by_source"]),
        "by_category": dict(counts["by_category"]),
    }
    write_reports(out, meta, counts, findings, warns)
    return {"meta": meta, "counts": counts, "findings": findings, "warnings": warns}


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget", type=int, default=10_000, help="mutated files (examples) in all")
    ap.add_argument("--seed", type=int, default=14, help="hypothesis seed")
    ap.add_argument("--out", type=Path, default=HERE, help="where the reports go (default: this folder)")
    ap.add_argument("--memory-gb", type=float, default=MEMORY_LIMIT_GB, help="address-space limit [GB]")
    ap.add_argument("--shrink-budget", type=int, default=80, help="replays per finding while shrinking")
    args = ap.parse_args(argv)
    limit = int(args.memory_gb * 2**30)
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    res = fuzz(args.budget, args.seed, args.out, shrink_budget=args.shrink_budget)
    cats = res["counts"]["by_category"]
    print(
        f"fuzz: {res['meta']['examples']} examples, {res['meta']['commands_run']} commands in "
        f"{res['meta']['wall_s']:.0f} s: {cats}; reports in {args.out}"
    )
    return 1 if any(cats.get(c) for c in FAILURES) else 0


if __name__ == "__main__":
    sys.exit(main())
