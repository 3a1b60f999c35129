"""Rules of the test suite itself: tiers, no imports between test modules, nothing outside the repo.

- Every test module has a tier in ``tests/tiers.py`` and every collected test carries exactly
  one tier marker; the markers are registered and ``--strict-markers`` is on.
- No test module imports another test module (shared code lives in ``tests/helpers/``), also
  not inside the source of a subprocess script.
- No test skips (``pytest.skip``, ``importorskip``, ``mark.skip``/``skipif``): a fresh clone
  with the ``test`` extra runs every test; what a test needs is in the repository.
- No test reaches outside the repository: no absolute path, no ``../shared``, no path read from
  the environment or the home directory, no ``parents[N]`` / ``.parent`` chain above the
  repository root. The exceptions are listed in `OUTSIDE_ALLOWED` with their reasons.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from tests.tiers import TESTS_DIR, TIER_NAMES, TIERS, TierError, module_key, tier_of, untiered_message

REPO = TESTS_DIR.parent

# (file below the repository root, string): why it is not a read outside the repository
OUTSIDE_ALLOWED = {
    (
        "tests/test_exit_codes.py",
        "/proc/sphdrive-test",
    ): "an output directory that cannot be created, to provoke the error; nothing is read there",
    (
        "tests/checked/check_fpe_traps.py",
        "/usr/bin:/bin",
    ): "the system PATH of a child process (a minimal environment); no file is read from it",
    ("tests/test_sweep_orphans.py", "/proc"): "the kernel's process table: finds a sweep's run processes",
    ("tests/test_sweep_orphans.py", "/proc/"): "the kernel's process table: the state of one process",
}


def python_files() -> list[Path]:
    """Every Python file of the test suite but this one (its strings are the scans' samples).

    ``tests/data`` holds data only.
    """
    return sorted(
        p
        for p in TESTS_DIR.rglob("*.py")
        if p.relative_to(TESTS_DIR).parts[0] != "data" and p != Path(__file__).resolve()
    )


def module_files() -> list[Path]:
    """The test modules: ``test_*.py`` anywhere below ``tests/``, and ``tests/{checked,mpi}/check_*.py``.

    (``tests/checked`` holds the modules only ``.ci/run_checked`` runs, against the checked kernel;
    ``tests/mpi`` those of ``.ci/run_mpi``, against the MPI kernel.)
    """
    found = [p for p in TESTS_DIR.rglob("test_*.py") if p.relative_to(TESTS_DIR).parts[0] != "data"]
    extra = [p for d in ("checked", "mpi") for p in (TESTS_DIR / d).glob("check_*.py")]
    return sorted(found + extra)


# ------------------------------------------------------------------------------------------ tiers


def test_every_test_module_has_a_known_tier() -> None:
    missing = sorted(module_key(p) for p in module_files() if module_key(p) not in TIERS)
    assert not missing, untiered_message(missing)
    unknown = {key: tier for key, tier in TIERS.items() if tier not in TIER_NAMES}
    assert not unknown, f"tests/tiers.py: expected one of {TIER_NAMES}, found {unknown}"


def test_every_tier_entry_is_a_test_module() -> None:
    on_disk = {module_key(p) for p in module_files()}
    stale = sorted(set(TIERS) - on_disk)
    assert not stale, f"tests/tiers.py: remove the entries of modules that do not exist: {stale}"


def test_every_collected_test_has_exactly_one_tier(request: pytest.FixtureRequest) -> None:
    items = request.session.items
    assert request.node in items
    wrong = {}
    for item in items:
        tiers = {m.name for m in item.iter_markers() if m.name in TIER_NAMES}
        if len(tiers) != 1:
            wrong[item.nodeid] = sorted(tiers)
    assert not wrong, wrong


def test_a_module_without_a_tier_is_refused_with_the_entry_to_add() -> None:
    with pytest.raises(TierError) as err:
        tier_of(TESTS_DIR / "test_not_in_the_table.py")
    text = str(err.value)
    assert text.startswith("tests/test_not_in_the_table.py: no test tier. Add to TIERS in tests/tiers.py")
    assert '    "test_not_in_the_table": "<unit|physics|io|regression>",' in text.splitlines()
    nested = TESTS_DIR / "regression" / "test_new.py"
    with pytest.raises(TierError, match='"regression/test_new": "<unit'):
        tier_of(nested)
    assert tier_of(TESTS_DIR / "test_kernel.py") == "unit"


def test_markers_are_registered_and_strict(pytestconfig: pytest.Config) -> None:
    registered = {line.split(":")[0].strip() for line in pytestconfig.getini("markers")}
    assert set(TIER_NAMES) | {"slow"} <= registered
    assert "--strict-markers" in pytestconfig.getini("addopts")
    assert pytestconfig.option.strict_markers


# -------------------------------------------------------------------- no imports of test modules

IMPORT_IN_TEXT = re.compile(r"^\s*(?:from\s+(\S+)\s+import\s+(.+)|import\s+(.+))$", re.MULTILINE)


def _is_test_module(dotted: str) -> bool:
    return any(part.startswith("test_") for part in dotted.split("."))


def imported_test_modules(source: str) -> list[str]:
    """Test modules that ``source`` imports, in its code or in the code of its string literals."""
    found = []
    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names if _is_test_module(a.name)]
        elif isinstance(node, ast.ImportFrom):
            base = "." * node.level + (node.module or "")
            if _is_test_module(base):
                found.append(base)
            sep = "" if base.endswith(".") else "."
            found += [f"{base}{sep}{a.name}" for a in node.names if a.name.startswith("test_")]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and "import" in node.value:
            for frm, names, plain in IMPORT_IN_TEXT.findall(node.value):
                modules = [frm] if frm else [m.strip().split(" ")[0] for m in plain.split(",")]
                found += [m for m in modules if _is_test_module(m)]
                names = [n.strip(" ()") for n in names.split(",")] if frm else []
                found += [f"{frm}.{n}" for n in names if n.startswith("test_")]
    return found


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("from tests.test_gauges import flume", ["tests.test_gauges"]),
        ("from .test_dambreak import A", [".test_dambreak"]),
        ("import test_x", ["test_x"]),
        ("from . import test_x, helpers", [".test_x"]),
        ("s = '''\nimport os\nfrom tests.test_netcdf import frames\n'''", ["tests.test_netcdf"]),
        ("from tests.helpers.flume import flume\nfrom .conftest import REPO", []),
        ("def test_x():\n    pass", []),
    ],
)
def test_the_import_scan_finds_imports_of_test_modules(source: str, expected: list[str]) -> None:
    assert imported_test_modules(source) == expected


def test_no_test_module_imports_another() -> None:
    bad = {}
    for path in python_files():
        found = imported_test_modules(path.read_text())
        if found:
            bad[str(path.relative_to(REPO))] = found
    assert not bad, f"move what is shared into tests/helpers/ and import it from there: {bad}"


def test_helpers_are_not_collected() -> None:
    helpers = TESTS_DIR / "helpers"
    assert (helpers / "__init__.py").is_file()
    assert not [p.name for p in helpers.rglob("test_*.py")]


# ------------------------------------------------------------------- nothing outside the repository

ABSOLUTE = re.compile(r"^(?:/(?!/)\S|~[/\\]|[A-Za-z]:[/\\])")
ENV_AND_HOME = ("os.getenv", "getenv", "os.environ.get", "environ.get", "Path.home", "os.path.expanduser")
OUTSIDE_TEXT = ("../shared", "..\\shared", "/work/", "/home/", "/Users/", "/tmp/")


def _skipped_strings(tree: ast.AST) -> set[int]:
    """Docstrings, and the parts of f-strings after the first (``f"{d}/x"`` is not absolute)."""
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                ids.add(id(body[0].value))
        if isinstance(node, ast.JoinedStr):
            ids.update(id(v) for v in node.values[1:])
    return ids


def _parent_chain(node: ast.AST) -> int:
    n = 0
    while isinstance(node, ast.Attribute) and node.attr == "parent":
        n, node = n + 1, node.value
    return n


def outside_references(source: str, depth: int) -> list[str]:
    """What in ``source`` (a file ``depth`` folders below the repository root) reaches outside it.

    Absolute paths and ``../shared`` in string literals (not in docstrings: they may say where
    data came from), reads of the environment (``os.environ.get``/``[...]``, ``os.getenv``),
    the home directory, and ``parents[N]`` / ``.parent`` chains that climb above the root.
    """
    tree = ast.parse(source)
    docs = _skipped_strings(tree)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
            text = node.value
            if ABSOLUTE.match(text) or any(s in text for s in OUTSIDE_TEXT):
                found.append(text)
        elif isinstance(node, ast.Call):
            name = ast.unparse(node.func)
            if name in ENV_AND_HOME or name.endswith(".expanduser"):
                found.append(name)
        elif isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Load):
            target = ast.unparse(node.value)
            if target in ("os.environ", "environ"):
                found.append(ast.unparse(node))
            elif (
                isinstance(node.value, ast.Attribute)
                and node.value.attr == "parents"
                and isinstance(node.slice, ast.Constant)
                and isinstance(node.slice.value, int)
                and node.slice.value > depth
            ):
                found.append(ast.unparse(node))
        if isinstance(node, ast.Attribute) and node.attr == "parent" and _parent_chain(node) > depth + 1:
            found.append(ast.unparse(node))
    return found


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("p = Path('/work/main/x')", ["/work/main/x"]),
        ("p = REPO / '..' / '../shared/docs'", ["../shared/docs"]),
        ("p = Path(os.environ.get('DATA', 'x'))", ["os.environ.get"]),
        ("p = os.environ['DATA']", ["os.environ['DATA']"]),
        ("p = Path(__file__).resolve().parents[2]", ["Path(__file__).resolve().parents[2]"]),
        ("p = Path(__file__).parent.parent.parent", ["Path(__file__).parent.parent.parent"]),
        ("p = Path.home() / 'x'", ["Path.home"]),
        ('"""Copied from ../shared/legacy (provenance)."""\nROOT = Path(__file__).resolve().parents[1]', []),
        ("env = dict(os.environ, OMP_NUM_THREADS='1')\nunit = 'm/s'", []),
    ],
)
def test_the_outside_scan_finds_what_leaves_the_repository(source: str, expected: list[str]) -> None:
    assert outside_references(source, depth=1) == expected


def test_no_test_reaches_outside_the_repository() -> None:
    bad = {}
    for path in python_files():
        rel = path.relative_to(REPO)
        found = [
            s
            for s in outside_references(path.read_text(), len(rel.parts) - 1)
            if (rel.as_posix(), s) not in OUTSIDE_ALLOWED
        ]
        if found:
            bad[rel.as_posix()] = found
    assert not bad, f"copy what a test needs into tests/data (provenance in its README): {bad}"


def test_case_files_of_the_tests_name_no_path_outside_the_repository() -> None:
    texts = [p for d in ("cases", "regression/cases") for p in (TESTS_DIR / d).iterdir() if p.is_file()]
    assert texts
    bad = [str(p.relative_to(REPO)) for p in texts if any(s in p.read_text() for s in OUTSIDE_TEXT)]
    assert not bad


# ------------------------------------------------------------------------------------------ no skips

SKIPS = {"skip", "skipif", "importorskip"}


def skip_calls(source: str) -> list[str]:
    """The ``pytest.skip``/``importorskip`` calls and ``mark.skip``/``skipif`` marks in ``source``."""
    return [
        ast.unparse(node)
        for node in ast.walk(ast.parse(source))
        if isinstance(node, ast.Attribute) and node.attr in SKIPS
    ]


def test_the_skip_scan_finds_skips() -> None:
    source = "import pytest\n@pytest.mark.skipif(True, reason='x')\ndef f():\n    pytest.skip('no data')\n"
    assert skip_calls(source) == ["pytest.mark.skipif", "pytest.skip"]
    assert skip_calls("m = pytest.importorskip('x')") == ["pytest.importorskip"]
    assert skip_calls("lines = [ln for ln in text if ln]  # blank lines are skipped") == []


def test_no_test_skips() -> None:
    bad = {p.relative_to(REPO).as_posix(): skip_calls(p.read_text()) for p in python_files()}
    bad = {k: v for k, v in bad.items() if v}
    assert not bad, f"a fresh clone runs every test: put what the test needs into the repository: {bad}"
