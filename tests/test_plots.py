"""Figures: every plot function writes non-empty PNG and PDF files, from synthetic data and a real run."""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pysph_driver.analysis import AnalysisConfig, analyze, analyze_files, write_analysis
from pysph_driver.errors import SphdriveWarning
from pysph_driver.legacy import write_particle_file
from pysph_driver.particles import ParticleSet
from pysph_driver.plots import (
    find_snapshot,
    plot_all,
    plot_gauge_timeseries,
    plot_height_setup,
    plot_mean_profiles,
    plot_mean_velocity_vectors,
    plot_particle_speed,
    plot_phase_eta,
    plot_phase_velocity,
    plot_turbulence_profiles,
    plot_velocity_snapshot,
)
from tests.helpers.records import T, synthetic

REPO = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def assert_figures(paths: list[Path], n: int = 2) -> None:
    assert len(paths) == n
    for p in paths:
        data = p.read_bytes()
        assert len(data) > 1000, p
        assert data.startswith(PNG_MAGIC if p.suffix == ".png" else b"%PDF"), p


@pytest.fixture(scope="module")
def synthetic_files(tmp_path_factory: pytest.TempPathFactory) -> tuple[xr.Dataset, Path, Path]:
    d = tmp_path_factory.mktemp("plots")
    eta_ds, prof = synthetic(dry=5, x=(1.0, 1.5, 2.0, 2.0, 2.6, 3.0, 3.4, 3.8, 4.0, 4.4, 4.8, 5.2, 5.6))
    eta_ds.to_netcdf(d / "gauges.nc")
    ds = analyze(eta_ds, prof, period=T)
    write_analysis(ds, d / "analysis.nc")
    return ds, d / "analysis.nc", d / "gauges.nc"


@pytest.fixture(scope="module")
def part_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small PART file: a bed row of boundary particles under a sloshing layer of fluid."""
    d = tmp_path_factory.mktemp("part")
    xb = np.arange(0.0, 2.0, 0.02)
    xf, zf = np.meshgrid(np.arange(0.01, 2.0, 0.02), np.arange(0.02, 0.3, 0.02))
    x = np.r_[xb, xf.ravel()]
    z = np.r_[np.zeros_like(xb), zf.ravel()]
    n, nb = x.size, xb.size
    u = np.r_[np.zeros(nb), 0.3 * np.cos(np.pi * xf.ravel())]
    w = np.r_[np.zeros(nb), 0.1 * zf.ravel() * np.sin(np.pi * xf.ravel())]
    ps = ParticleSet(x, z, u, w, np.full(n, 1000.0), np.zeros(n), np.full(n, 0.4), nb=nb, nbf=nb)
    return write_particle_file(d / "PART_0001", ps)


@pytest.mark.parametrize(
    "func",
    [
        plot_height_setup,
        plot_phase_eta,
        plot_phase_velocity,
        plot_mean_velocity_vectors,
        plot_mean_profiles,
        plot_turbulence_profiles,
    ],
)
@pytest.mark.slow
def test_each_analysis_figure_writes_png_and_pdf(func, synthetic_files, tmp_path: Path) -> None:  # noqa: ANN001
    ds, nc, _ = synthetic_files
    assert_figures(func(ds, tmp_path / "fig"))
    assert_figures(func(nc, tmp_path / "from_file", formats=("png",)), n=1)  # from the NetCDF file too


@pytest.mark.slow
def test_phase_eta_with_the_instantaneous_record_and_chosen_gauges(synthetic_files, tmp_path: Path) -> None:  # noqa: ANN001
    ds, _, gauges = synthetic_files
    assert_figures(plot_phase_eta(ds, tmp_path / "f3", gauges=["G02", 5, "G13"], eta=gauges))
    with pytest.raises(KeyError, match="G99"):
        plot_phase_eta(ds, tmp_path / "bad", gauges=["G99"])


@pytest.mark.slow
def test_gauge_timeseries(synthetic_files, tmp_path: Path) -> None:  # noqa: ANN001
    _, _, gauges = synthetic_files
    assert_figures(plot_gauge_timeseries(gauges, tmp_path / "ts", window=(4.0, 24.0)))


@pytest.mark.slow
def test_particle_figures(part_file: Path, tmp_path: Path) -> None:
    nb = 100
    assert_figures(plot_particle_speed(part_file, tmp_path / "f1", nb=nb, nbf=nb))
    assert_figures(plot_velocity_snapshot(part_file, tmp_path / "f4", nb=nb, nbf=nb, xlim=(0.5, 1.5)))
    with pytest.raises(ValueError, match="nb and nbf"):
        plot_particle_speed(part_file, tmp_path / "x")


@pytest.mark.slow
def test_plot_all_without_profiles_or_run(synthetic_files, tmp_path: Path) -> None:  # noqa: ANN001
    eta_ds, _ = synthetic()
    paths = plot_all(analyze(eta_ds, period=T), None, tmp_path, formats=("png",))
    assert [p.name for p in paths] == ["fig2_height_setup.png", "fig3_phase_eta.png"]


# ------------------------------------------------------------------------------------ a real run


@pytest.fixture(scope="module")
def sf2005_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real SF2005 run of 0.3 s (about 10 s)."""
    from pysph_driver.run.runner import run_case

    run_dir = tmp_path_factory.mktemp("sf2005") / "run"
    run_case(REPO / "inputs" / "SF2005.txt", run_dir, tmax=0.3, progress=False)
    return run_dir


@pytest.mark.slow
def test_short_real_run_is_refused_with_the_paddle_period(sf2005_run: Path) -> None:
    with xr.open_dataset(sf2005_run / "gauges.nc") as ds:
        duration = float((ds.time[-1] - ds.time[0]) / np.timedelta64(1, "s"))
    assert duration < 2.42  # the premise: less than one paddle period (T = 2.42 s)
    with pytest.raises(ValueError, match="shorter than one wave period"):
        analyze_files(sf2005_run / "gauges.nc")


@pytest.mark.slow
@pytest.mark.filterwarnings("error")
def test_plots_from_a_real_sf2005_run(sf2005_run: Path, tmp_path: Path) -> None:
    with xr.open_dataset(sf2005_run / "gauges.nc", decode_times=False) as ds:
        t = ds.time.values
    long_run = t[-1] - t[0] > 3 * 2.42
    period = 2.42 if long_run else (t[-1] - t[0]) / 2  # a mock period for a short run: two in the record
    # a short record is analysed from its start, which holds the start-up: analyze warns
    with pytest.warns(SphdriveWarning, match="start-up") if not long_run else contextlib.nullcontext():
        ds = analyze_files(
            sf2005_run / "gauges.nc",
            tmp_path / "analysis.nc",
            period=period,
            n_periods=2,
            t_start=None if long_run else float(t[0]),
            config=AnalysisConfig(n_phase_bins=8),
        )
    assert ds.sizes["gauge"] == 24 and (tmp_path / "analysis.csv").is_file()
    assert np.isfinite(ds.setup).all() and np.isfinite(ds.u_mean).any()
    paths = plot_all(
        tmp_path / "analysis.nc", sf2005_run / "gauges.nc", tmp_path / "figs", run_dir=sf2005_run
    )
    names = {p.name for p in paths}
    for stem in (
        "fig1_particles",
        "fig2_height_setup",
        "fig3_phase_eta",
        "fig4_velocity_snapshot",
        "fig5_phase_velocity",
        "fig6_mean_velocity",
        "fig7_mean_profiles",
        "turbulence_profiles",
        "gauge_timeseries",
    ):
        assert {f"{stem}.png", f"{stem}.pdf"} <= names, stem
    assert_figures(paths, n=len(paths))
    snap = find_snapshot(sf2005_run)
    assert snap.path.name.startswith("PART_") and snap.nb == 590
