"""The package's face: every ``__all__`` name exists, the lazy faces load nothing heavy, the layers hold.

The layout (CONTRIBUTING, "Layout and layering"): one subpackage per pipeline stage, the shared
modules and the command line at the top. These tests fail when a public name goes missing, when
a stage imports a later one, or when a loose module appears at the top.
"""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import pysph_driver

PACKAGE = Path(pysph_driver.__file__).resolve().parent

# The stages in import order: a module may import its own stage, the earlier ones and SHARED.
STAGES = (
    "legacy",
    "casefile",
    "generator",
    "solver",
    "check",
    "gauges",
    "netcdf",
    "paraview",
    "run",
    "analysis",
    "sweep",
    "plots",
    "experiments",
)
SHARED = ("_lazy", "constants", "errors", "options", "particles")
TOP = ("__init__", "cli", "cli_parser", "cli_sweep", *SHARED)
# Lazy imports that cross a layer on purpose, each with its reason.
EXCEPTIONS = {
    # the wedge's motion table is looked for beside the case file at generation; its file
    # name is the solver's (solver.motion reads it)
    ("generator", "solver"),
}
SUBPACKAGES = sorted(p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file())


def test_top_level_holds_only_the_shared_modules_and_the_cli() -> None:
    loose = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem not in TOP)
    assert not loose, f"loose modules at the top of pysph_driver (move them into a stage): {loose}"
    assert sorted(SUBPACKAGES) == sorted(STAGES), "a subpackage is missing from STAGES (or gone)"


@pytest.mark.parametrize("name", ["pysph_driver", *(f"pysph_driver.{p}" for p in SUBPACKAGES)])
def test_every_public_name_imports(name: str) -> None:
    module = importlib.import_module(name)
    public = module.__all__
    assert len(public) == len(set(public)), f"{name}.__all__ repeats a name"
    missing = [n for n in public if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ names that do not exist: {missing}"
    assert set(public) <= set(dir(module))
    with pytest.raises(AttributeError, match="no attribute"):
        _ = module.no_such_name  # type: ignore[attr-defined]


@pytest.mark.parametrize("name", [f"pysph_driver.{p}" for p in SUBPACKAGES])
def test_public_names_are_no_submodule_names(name: str) -> None:
    """A name equal to a submodule's would be replaced by the submodule once that is imported."""
    module = importlib.import_module(name)
    submodules = {p.stem for p in Path(module.__file__).parent.glob("*.py")}  # type: ignore[arg-type]
    assert not set(module.__all__) & submodules


def test_importing_the_faces_loads_neither_the_kernel_nor_xarray() -> None:
    faces = ", ".join(f"pysph_driver.{p}" for p in ("solver", "run", "netcdf", "experiments", "gauges"))
    code = (
        f"import sys, pysph_driver, {faces}\n"
        "heavy = [m for m in ('pysph_driver._sph', 'pysph_driver._sphwrap', 'xarray') if m in sys.modules]\n"
        "print(heavy)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def _imported_stages(path: Path) -> set[str]:
    """The pysph_driver top-level names a module imports (relative or absolute, lazy included)."""
    rel = path.relative_to(PACKAGE).with_suffix("").parts
    package = ["pysph_driver", *rel[:-1]]  # the package a relative import starts from
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        targets: list[list[str]] = []
        if isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            mod = base + (node.module.split(".") if node.module else [])
            if mod == ["pysph_driver"]:
                targets = [[*mod, alias.name] for alias in node.names]
            else:
                targets = [mod]
        elif isinstance(node, ast.Import):
            targets = [alias.name.split(".") for alias in node.names]
        found |= {t[1] for t in targets if len(t) > 1 and t[0] == "pysph_driver"}
    return found


@pytest.mark.parametrize("stage", STAGES)
def test_a_stage_imports_only_earlier_stages(stage: str) -> None:
    rank = STAGES.index(stage)
    later = set(STAGES[rank + 1 :]) | {"cli", "cli_parser", "cli_sweep"}
    bad = {}
    for path in sorted((PACKAGE / stage).rglob("*.py")):
        hits = sorted(s for s in _imported_stages(path) & later if (stage, s) not in EXCEPTIONS)
        if hits:
            bad[str(path.relative_to(PACKAGE))] = hits
    assert not bad, f"{stage} imports later stages: {bad}"


def test_shared_modules_import_no_stage() -> None:
    for name in SHARED:
        hits = _imported_stages(PACKAGE / f"{name}.py") - set(SHARED) - {"__version__"}
        assert not hits, f"pysph_driver/{name}.py imports {sorted(hits)}"


def _modules() -> set[str]:
    """Every module and package of pysph_driver, dotted."""
    out = set()
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        out.add(".".join(["pysph_driver", *(parts[:-1] if parts[-1] == "__init__" else parts)]))
    return out


def test_every_relative_import_resolves() -> None:
    """Lazy imports inside functions included: a module moved into a subpackage needs one dot more."""
    modules, bad = _modules(), []
    for path in sorted(PACKAGE.rglob("*.py")):
        package = ["pysph_driver", *path.relative_to(PACKAGE).parts[:-1]]
        for node in ast.walk(ast.parse(path.read_text())):
            if not (isinstance(node, ast.ImportFrom) and node.level):
                continue
            target = ".".join(package[: len(package) - node.level + 1] + (node.module or "").split("."))
            target = target.rstrip(".")
            names = [a.name for a in node.names] if node.module is None else []
            if target not in modules:
                bad.append(f"{path.relative_to(PACKAGE)}:{node.lineno}: {target}")
            for name in names:  # ``from .. import cf``: a module, or a name the package defines
                if f"{target}.{name}" not in modules and name != "_sphwrap":
                    if not hasattr(importlib.import_module(target), name):
                        bad.append(f"{path.relative_to(PACKAGE)}:{node.lineno}: {target}.{name}")
    assert not bad, f"relative imports of modules that do not exist: {bad}"


@pytest.mark.parametrize("top", ["tests", "validation", "benchmarks", "docs"])
def test_the_scripts_import_existing_modules(top: str) -> None:
    """``from pysph_driver.x import ...`` in the tests, validation and benchmark scripts and docs."""
    modules, public, bad = _modules(), set(pysph_driver.__all__), []
    compiled = {"pysph_driver._sph", "pysph_driver._sphwrap"}  # written at build time
    for path in sorted((PACKAGE.parent / top).rglob("*.py")):
        if "data" in path.relative_to(PACKAGE.parent).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names: list[str] = []
            if (
                isinstance(node, ast.ImportFrom)
                and not node.level
                and (node.module or "").startswith("pysph_driver")
            ):
                names = [node.module or ""]
                if node.module == "pysph_driver":
                    names = [f"pysph_driver.{a.name}" for a in node.names if a.name not in public]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names if a.name.startswith("pysph_driver")]
            bad += [f"{path.name}:{node.lineno}: {n}" for n in names if n not in modules | compiled]
    assert not bad, f"imports of pysph_driver modules that do not exist: {bad}"
