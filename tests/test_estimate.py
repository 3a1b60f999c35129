"""Tests of the particle-count and memory estimate (pysph_driver.check.estimate) and of `sphdrive check`."""

from __future__ import annotations

import dataclasses
import os
import tracemalloc
from pathlib import Path

import pytest

from pysph_driver.casefile import Case, Obstacle, parse_case_file, parse_case_text
from pysph_driver.check import estimate as est_mod
from pysph_driver.check.case import check_case_file
from pysph_driver.check.estimate import (
    DEFAULT_MAX_MEMORY_BYTES,
    SOLVE_BYTES_PER_PARTICLE,
    CaseEstimate,
    check_size,
    estimate_case,
)
from pysph_driver.errors import CaseTooLargeError
from pysph_driver.generator import counting, generate_all

from .conftest import LEGACY, REPO

DEMO = LEGACY / "demo_cases"
CASES = [*sorted(DEMO.glob("Case*.txt")), *sorted((REPO / "inputs").glob("*.txt")),
         REPO / "tests" / "cases" / "hydrostatic_tank.txt",
         *(LEGACY / f"beach_bcc_dx025_{k}" / "case.txt" for k in "ab")]  # fmt: skip


def generated_counts(case: Case) -> tuple[int, int, int, int]:
    p = generate_all(case).particles
    nbfm = p.nbfm if p.nbfm is not None else p.nbf
    return p.nbf, nbfm - p.nbf, p.nb - nbfm, p.n_fluid


def estimated_counts(e: CaseEstimate) -> tuple[int, int, int, int]:
    return e.n_fixed, e.n_moving, e.n_floating, e.n_fluid


def rescaled(case: Case, factor: float) -> Case:
    g = dataclasses.replace(case.geometry, dx=case.geometry.dx * factor, dz=case.geometry.dz * factor)
    return dataclasses.replace(case, geometry=g)


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.name)
def test_estimate_equals_the_generator_on_every_demo_case_and_input(path: Path) -> None:
    # Tolerance: none. The count uses the generator's own boundary routines and test
    # expressions (bisection per lattice column), so every count must be identical, also
    # for the paddles, gate, wedge (Case4), floating bodies (Case6, Case8), trapezoid (Case7).
    case = parse_case_file(path)
    e = estimate_case(case)
    assert e.exact and e.note == ""
    assert estimated_counts(e) == generated_counts(case)


@pytest.mark.parametrize("path", [DEMO / f"Case{n}.txt" for n in (3, 4, 6, 7, 8)], ids=lambda p: p.name)
@pytest.mark.parametrize("factor", [0.7, 1.37])
def test_estimate_is_exact_at_other_resolutions(path: Path, factor: float) -> None:
    # The object cases at other spacings move every lattice point relative to the objects.
    case = rescaled(parse_case_file(path), factor)
    assert estimated_counts(estimate_case(case)) == generated_counts(case)


def test_solid_obstacle_is_counted_by_columns() -> None:
    case = parse_case_file(DEMO / "Case8.txt")  # iBC = 2: a solid obstacle is allowed
    g = case.geometry
    ob = g.obstacles[0]
    assert isinstance(ob, Obstacle)
    for slope in (90.0, 70.0):
        solid = dataclasses.replace(ob, kind=1, slope_deg=slope)
        c = dataclasses.replace(case, geometry=dataclasses.replace(g, obstacles=(solid,)))
        assert estimated_counts(estimate_case(c)) == generated_counts(c)


def test_sampled_local_objects_within_stated_tolerance(monkeypatch: pytest.MonkeyPatch) -> None:
    # Above LOCAL_POINTS candidates in an object's box, every s-th column and row is tested and
    # scaled by s^2. With the limit forced down to 50 points (s ~ 3-6 on the Case6 bodies and the
    # Case4 wedge) the fluid count stays within 1 % (the cleared points are a few hundred of
    # several thousand; the sampling error is about s x the box perimeter in points).
    monkeypatch.setattr(counting, "LOCAL_POINTS", 50)
    for name in ("Case4", "Case6"):
        case = parse_case_file(DEMO / f"{name}.txt")
        e = estimate_case(case)
        want = generated_counts(case)
        assert not e.exact and "sampled" in e.note
        assert estimated_counts(e)[:3] == want[:3]
        assert abs(e.n_fluid - want[3]) <= 0.01 * want[3], (name, e.n_fluid, want[3])


def test_memory_model() -> None:
    e = estimate_case(parse_case_file(DEMO / "Case1.txt"))
    assert e.n_total == 5123 and e.n_boundary == 801
    assert SOLVE_BYTES_PER_PARTICLE == 56 + 431 + 56 + 930
    assert e.memory_bytes == 5123 * SOLVE_BYTES_PER_PARTICLE > e.generation_bytes
    total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    assert DEFAULT_MAX_MEMORY_BYTES == total // 2


def huge_case() -> Case:
    text = (DEMO / "Case1.txt").read_text().replace("0.03,0.03", "0.0002,0.0002")
    return parse_case_text(text, "huge.txt")


def test_huge_case_is_refused_before_any_allocation() -> None:
    # dx = 0.0002 in Case1's 4 x 4 m box: 10^8 particles. The refusal must not allocate the
    # particles: the traced peak stays below 50 MB (the particles would take 14 GB, and
    # generate_all about 40 GB), which also keeps it fast (no timing assertion, CONTRIBUTING).
    tracemalloc.start()
    try:
        with pytest.raises(CaseTooLargeError) as info:
            check_size(huge_case())
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50e6
    message = str(info.value)
    assert info.value.exit_code == 8
    assert (
        "huge.txt: the case is too large: about 97,122,067 particles (97,002,064 fluid, 120,003 boundary)"
    ) in message
    assert "143 GB of memory" in message
    assert "the limit is 5,000,000 particles" in message
    assert "pass --max-particles N to raise the limit" in message


def test_limits_can_be_raised_or_lifted() -> None:
    case = huge_case()
    e = check_size(case, max_particles=None, max_memory_bytes=None)
    assert e.n_total == 97_122_067 and e.exact
    with pytest.raises(CaseTooLargeError, match="the limit is 100 GB .*pass --max-particles N"):
        check_size(case, max_particles=None, max_memory_bytes=100_000_000_000)
    small = parse_case_file(DEMO / "Case1.txt")
    assert check_size(small, max_particles=5123).n_total == 5123
    with pytest.raises(CaseTooLargeError, match="the limit is 5,122 particles"):
        check_size(small, max_particles=5122)


def test_absurd_resolution_gives_a_rough_estimate() -> None:
    text = (DEMO / "Case1.txt").read_text().replace("0.03,0.03", "1e-9,1e-9")
    e = estimate_case(parse_case_text(text, "absurd.txt"))
    assert not e.exact and "too many to count" in e.note
    assert 1e18 < e.n_total < 1e19  # a 2 x 2 m column over (1e-9)^2 / 2 (BCC): 8e18


def test_check_does_not_generate(monkeypatch: pytest.MonkeyPatch) -> None:
    def forbidden(*args: object, **kwargs: object) -> None:
        raise AssertionError("check must not generate the particles")

    import pysph_driver.generator as generator
    import pysph_driver.generator.core as core

    monkeypatch.setattr(generator, "generate_all", forbidden)
    monkeypatch.setattr(core, "generate_all", forbidden)
    result = check_case_file(DEMO / "Case1.txt")
    assert result.estimate.n_total == 5123
    assert ("particles: 5123 (4322 fluid, 801 boundary: 801 fixed, 0 moving, 0 floating) "
            "(counted from the geometry, not generated)") in result.text  # fmt: skip
    assert "memory: about 7.55 MB (generation 2.1 MB, solve 7.55 MB)" in result.text
    assert result.text.rstrip().splitlines()[-1] == f"warning: {result.warnings[-1]}"
    with pytest.raises(CaseTooLargeError):
        check_case_file(DEMO / "Case1.txt", max_particles=1000)


def test_check_of_a_huge_case_reports_the_numbers(tmp_path: Path) -> None:
    path = tmp_path / "huge.txt"
    path.write_text((DEMO / "Case1.txt").read_text().replace("0.03,0.03", "0.0002,0.0002"))
    result = check_case_file(path, max_particles=None, max_memory_bytes=None)
    assert "particles: 97122067 (97002064 fluid, 120003 boundary" in result.text
    assert "memory: about 143 GB" in result.text


def test_estimate_module_constants_documented() -> None:
    doc = est_mod.__doc__ or ""
    for number in ("410", "56", "930", "431", "1473"):
        assert number in doc
