"""The fuzzer's findings and their reports: results.json, RESULTS.md, FINDINGS.md (``fuzz_inputs.py``)."""

from __future__ import annotations

import dataclasses
import difflib
import json
import re
from collections import Counter
from pathlib import Path

from fuzz_sources import Source, sources


def bug_site(tb: str) -> str:
    """``file:line`` of the innermost pysph_driver frame of a traceback text."""
    sites = re.findall(r'File "[^"]*/(pysph_driver/[^"]+)", line (\d+)', tb)
    return f"{sites[-1][0]}:{sites[-1][1]}" if sites else "?"


FAILURES = ("internal-error", "traceback", "hang", "bad-exit-code", "bad-message")


@dataclasses.dataclass
class Finding:
    """One signature: how often it was seen, and its first example (shrunk)."""

    signature: str
    category: str
    source: str
    command: str
    exit: int | None
    message: str
    traceback: str
    ops: list
    count: int = 1
    reproducer: str = ""
    reproducer_size: int = 0
    diff: list[str] = dataclasses.field(default_factory=list)


def short_diff(seed: bytes, data: bytes, limit: int = 12) -> list[str]:
    """The changed lines of ``data`` against ``seed`` (escaped), at most ``limit`` lines."""
    a = [repr(x)[2:-1] for x in seed.splitlines(keepends=True)]
    b = [repr(x)[2:-1] for x in data.splitlines(keepends=True)]
    lines = [
        ln
        for ln in difflib.unified_diff(a, b, "seed", "mutated", n=0, lineterm="")
        if not ln.startswith(("---", "+++"))
    ]
    return [ln[:200] for ln in lines[:limit]] + (["..."] if len(lines) > limit else [])


def how_to_reproduce(source: Source, command: str, name: str) -> str:
    """The command line that replays a saved reproducer."""
    if source.kind == "case":
        extra = " -o OUTDIR" if command == "generate" else ""
        return f"sphdrive {command} {name}{extra}"
    if source.kind == "gauges":
        return (
            "sphdrive generate inputs/SF2005.txt -o D && cp D/IPART D/PART_0001 && (DT with one line) && "
            f"sphdrive convert D --gauges {name} -o out.nc"
            if command == "convert"
            else f"python -c \"from pysph_driver.gauges import read_gauges; read_gauges('{name}', 0.12)\""
        )
    run = f"tests/data/legacy_sphysics/{source.run}"
    target = "INDAT" if source.kind == "indat" else "PART_0001"
    if command == "convert":
        return (
            f"cp -r {run} D && cp {name} D/{target} && sphdrive convert D --gauges G -o out.nc "
            "(G: name,x with three gauges at 1/4, 1/2, 3/4 of vlx)"
        )
    if source.kind == "indat":
        return f"python -c \"from pysph_driver.legacy import read_indat; read_indat('{name}')\""
    return (
        f'python -c "from pysph_driver.legacy import read_indat; from pysph_driver.legacy.particles_io '
        f"import read_particle_file as r; i = read_indat('{run}/INDAT'); "
        f"r('{name}', i.nb, i.nbf, n_particles=i.np)\""
    )


def write_reports(out: Path, meta: dict, counts: dict, findings: dict[str, Finding], warns: Counter) -> None:
    """``results.json``, ``RESULTS.md`` and ``FINDINGS.md`` in ``out``."""
    failures = sum(f.count for f in findings.values() if f.category in FAILURES)
    by_cat = Counter()
    for f in findings.values():
        by_cat[f.category] += f.count
    result = {
        **meta,
        "counts": counts,
        "failing_commands": failures,
        "findings_by_category": dict(by_cat),
        "findings": [
            dataclasses.asdict(f) | {"traceback": f.traceback.splitlines()[-12:]} for f in findings.values()
        ],
        "python_warnings": dict(warns.most_common()),
    }
    (out / "results.json").write_text(json.dumps(result, indent=1, default=str) + "\n")
    lines = [
        "# Fuzz results",
        "",
        f"`{meta['command']}`: {meta['examples']} mutated files, {meta['commands_run']} commands, "
        f"{meta['wall_s']:.0f} s (seed {meta['seed']}, hypothesis {meta['hypothesis']}).",
        "",
        f"**{by_cat['traceback']} tracebacks, {by_cat['internal-error']} internal errors (exit 70), "
        f"{by_cat['hang']} hangs, {by_cat['bad-message']} malformed messages, "
        f"{by_cat['bad-exit-code']} unknown exit codes** "
        f"({len([f for f in findings.values() if f.category in FAILURES])} distinct; see FINDINGS.md).",
        "",
        "| command | "
        + " | ".join(f"exit {c}" for c in meta["exit_columns"])
        + " | returned (reader) | traceback | hang |",
        "|---|" + "---|" * (len(meta["exit_columns"]) + 3),
    ]
    for command, row in counts["by_command"].items():
        lines.append(
            f"| {command} | "
            + " | ".join(str(row.get(str(c), 0)) for c in meta["exit_columns"])
            + f" | {row.get('none:ok', 0)} | {row.get('none:traceback', 0)} | {row.get('none:hang', 0)} |"
        )
    lines += [
        "",
        "A reader (`read_indat`, `read_particle_file`, `read_gauges`) called directly has no exit status: "
        "it returns or raises a `SphdriveError` (counted under that error's exit status) or anything else "
        "(a traceback).",
    ]
    lines += [
        "",
        "Examples per seed file: " + ", ".join(f"{k} {v}" for k, v in counts["by_source"].items()) + ".",
        "",
        "Exit codes: "
        + "; ".join(
            f"{c} {d}"
            for c, d in meta["exit_codes"].items()
            if str(c) in {str(x) for x in meta["exit_columns"]}
        )
        + ".",
    ]
    if warns:
        lines += [
            "",
            "Python warnings shown to the user (not counted as failures): "
            + "; ".join(f"`{w}` ({n})" for w, n in warns.most_common(8))
            + ".",
        ]
    (out / "RESULTS.md").write_text("\n".join(lines) + "\n")

    md = [
        "# Fuzz findings",
        "",
        f"From `{meta['command']}` ({meta['examples']} examples, seed {meta['seed']}). Generated by "
        "`validation/fuzz/fuzz_inputs.py`; each reproducer is the first example of its kind, shrunk "
        "while it keeps failing the same way, and saved under `findings/`.",
        "",
    ]
    real = sorted(
        [f for f in findings.values() if f.category in FAILURES], key=lambda f: (-f.count, f.signature)
    )
    if not real:
        md += ["No tracebacks, internal errors, hangs or malformed messages.", ""]
    else:
        md += [
            "| # | kind | command | seed file | where | belongs to | examples |",
            "|---|---|---|---|---|---|---|",
        ]
        md += [
            f"| {k} | {f.category} | {f.command} | {'/'.join(Path(f.source).parts[-2:])} | `{bug_site(f.traceback)}` | "
            f"{owner(bug_site(f.traceback)).split(' (')[0].split(':')[0]} | {f.count} |"
            for k, f in enumerate(real, start=1)
        ]
        md += [""]
    for k, f in enumerate(real, start=1):
        md += [
            f"## {k}. {f.category}: `{f.command}` ({f.count} of the examples)",
            "",
            f"- seed file: `{f.source}`, mutations {f.ops}",
            f"- exit status: {f.exit}; message: `{f.message[:300]}`",
            f"- where: `{bug_site(f.traceback)}` ({owner(bug_site(f.traceback))})",
            f"- reproducer: `{f.reproducer}` ({f.reproducer_size} bytes); replay: "
            f"`{how_to_reproduce_text(f)}`",
            "",
        ]
        if f.diff:
            md += [
                "The mutated example against its seed file (before shrinking):",
                "",
                "```diff",
                *f.diff,
                "```",
                "",
            ]
        if f.reproducer_size <= 600:
            text = (out / f.reproducer).read_bytes() if f.reproducer else b""
            md += ["```", repr(text)[2:-1][:1500], "```", ""]
        if f.traceback:
            md += ["```", "\n".join(f.traceback.strip().splitlines()[-14:]), "```", ""]
    (out / "FINDINGS.md").write_text("\n".join(md) + "\n")


OWNERS = {
    "input checks (casefile, generator, legacy, gauge definitions, describe/support/check/estimate)": (
        "pysph_driver/casefile/",
        "pysph_driver/generator/",
        "pysph_driver/legacy/",
        "pysph_driver/gauges/definitions.py",
        "pysph_driver/check/describe.py",
        "pysph_driver/check/support.py",
        "pysph_driver/check/case.py",
        "pysph_driver/check/estimate.py",
    ),
    "CLI and runs (cli, runner, solve, errors)": (
        "pysph_driver/cli.py",
        "pysph_driver/run/runner.py",
        "pysph_driver/run/loop.py",
        "pysph_driver/errors.py",
    ),
}


def owner(site: str) -> str:
    """Which part of issue 14's work a bug site belongs to (``unassigned`` when neither)."""
    for who, prefixes in OWNERS.items():
        if site.startswith(prefixes):
            return who
    return "unassigned: outside both lists of files being changed for issue 14"


def how_to_reproduce_text(f: Finding) -> str:
    src = next(s for s in sources() if s.label == f.source)
    return how_to_reproduce(src, f.command, f.reproducer)
