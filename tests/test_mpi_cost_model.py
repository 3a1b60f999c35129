"""The arithmetic of the MPI cost model (benchmarks/mpi_cost_model.py) and of the halo counts
(benchmarks/mpi_halo.py), against hand-computed answers. Tolerance: 1e-12 relative (the
answers are exact in real arithmetic; only rounding separates them)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def _load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"_bench_{name}", BENCHMARKS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


model = _load("mpi_cost_model")
halo = _load("mpi_halo")

IDEAL = model.Network("ideal", 0.0, float("inf"))


def kernel(**changes: float) -> object:
    values = dict(
        t_ps=1e-6, f_split=1.0, f_rep=0.0, c_ghost=0.0, evaluations=2.0, rebuilds=0.05, collectives=6.0
    )
    values.update(changes)
    return model.Kernel(**values)


def test_lattice_halo_counts_columns_within_the_width() -> None:
    # 40 columns x 5 rows at spacing 0.01 into 4 slabs of 10 columns; the cuts lie midway
    # between columns, so a width of 2.2 spacings reaches 2 columns of the next slab.
    xs, _ = np.meshgrid(0.01 * np.arange(40), np.arange(5), indexing="ij")
    h = halo.halo(xs.ravel(), 4, 0.022)
    assert h.owned_mean == 50.0
    assert h.ghosts_max == 2 * 2 * 5  # an interior slab: two sides of 2 columns of 5
    assert h.ghosts_mean == pytest.approx((2 * 10 + 2 * 20) / 4, rel=1e-12)
    assert h.narrowest_slab == pytest.approx(0.095, rel=1e-12)  # x0 to the first cut
    assert np.isnan(h.work_imbalance)


def test_equal_count_cuts_and_the_work_imbalance() -> None:
    x = np.arange(100, dtype=float)
    assert list(halo.equal_count_cuts(x, 4)) == [24.5, 49.5, 74.5]
    work = np.ones(100)
    assert halo.halo(x, 4, 1.0, work).work_imbalance == 1.0
    work[75:] = 3.0  # the last slab does three times the work: sums 25, 25, 25, 75
    assert halo.halo(x, 4, 1.0, work).work_imbalance == pytest.approx(75 / 37.5, rel=1e-12)


def test_stages_of_a_collective() -> None:
    assert [model.stages(p) for p in (1, 2, 3, 16, 64)] == [0, 1, 2, 4, 6]


def test_one_rank_and_an_ideal_network_are_fully_efficient() -> None:
    s1 = model.Slabs(particles=1000, ranks=1, ghosts=0.0, imbalance=1.0)
    net = model.NETWORKS[0]
    assert model.efficiency("a", kernel(f_split=0.9, f_rep=0.1), s1, net) == 1.0
    assert model.efficiency("b", kernel(c_ghost=0.2), s1, net) == 1.0
    s = model.Slabs(particles=1000, ranks=10, ghosts=50.0, imbalance=1.0)
    assert model.efficiency("a", kernel(), s, IDEAL) == pytest.approx(1.0, rel=1e-12)
    assert model.efficiency("b", kernel(), s, IDEAL) == pytest.approx(1.0, rel=1e-12)


def test_the_replicated_part_and_the_ghosts_bound_the_efficiency() -> None:
    s = model.Slabs(particles=1000, ranks=10, ghosts=50.0, imbalance=1.2)
    # (a): every rank repeats 10 %: E = 1 / (10 (0.9 x 1.2 / 10 + 0.1))
    e = model.efficiency("a", kernel(f_split=0.9, f_rep=0.1), s, IDEAL)
    assert e == pytest.approx(1 / (10 * (0.9 * 1.2 / 10 + 0.1)), rel=1e-12)
    # (b): 100 owned x 1.2 plus 50 ghosts at 0.2 of a particle: E = 100 / 130
    assert model.efficiency("b", kernel(c_ghost=0.2), s, IDEAL) == pytest.approx(100 / 130, rel=1e-12)


def test_the_communication_terms_by_hand() -> None:
    net = model.Network("test", 2e-6, 1e9)
    s = model.Slabs(particles=8000, ranks=8, ghosts=100.0, imbalance=1.0)
    k = kernel()
    t = model.step_time("a", k, s, net)
    assert t["p2p"] == pytest.approx(2.0 * (2 * 2e-6 + 104 * 100 / 1e9), rel=1e-12)
    assert t["collectives"] == pytest.approx(6.0 * 2e-6 * 3, rel=1e-12)
    assert t["rebuild"] == pytest.approx(0.05 * (2e-6 * 3 + 32 * 8000 * 7 / 8 / 1e9), rel=1e-12)
    tb = model.step_time("b", k, s, net, collectives=1.0)
    assert tb["collectives"] == pytest.approx(2e-6 * 3, rel=1e-12)
    assert tb["rebuild"] == pytest.approx(0.05 * (2 * 2e-6 + 320 * 100 * 0.1 / 1.1 / 1e9), rel=1e-12)
    with pytest.raises(ValueError, match="design: expected 'a' or 'b', found 'c'"):
        model.step_time("c", k, s, net)


def test_the_replicated_fraction_fit() -> None:
    ranks = [1, 2, 3]
    f_split, f_rep = model.fit_replicated(ranks, [100 + 900 / p for p in ranks])
    assert f_split == pytest.approx(0.9, rel=1e-12)
    assert f_rep == pytest.approx(0.1, rel=1e-12)
