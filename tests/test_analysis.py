"""Surf-zone analysis: synthetic gauge records with known answers, windows, dry gauges, output files."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from pysph_driver.analysis import (
    SUMMARY_COLUMNS,
    AnalysisConfig,
    AnalysisError,
    analyze,
    analyze_files,
    celerity,
    crest_phase,
    depth_averaged_velocity,
    estimate_period,
    mass_transport,
    mean_level,
    phase_average,
    phase_lag_xcorr,
    profiles_path_for,
    resolve_window,
    time_mean_profile,
    turbulence,
    undertow,
    wave_statistics,
    wavemaker_period,
    write_analysis,
    zero_upcrossing,
)
from pysph_driver.netcdf import cf
from tests.helpers.records import (
    DEPTH,
    NEAR_BED,
    SETUP,
    U_ABOVE,
    U_BELOW,
    U_OSC,
    VORT,
    C,
    G,
    H,
    T,
    Z,
    synthetic,
)

# ------------------------------------------------------------------------------------ building blocks


def test_zero_upcrossing_of_a_regular_wave() -> None:
    t = np.linspace(0, 20, 2001)
    waves = zero_upcrossing(t, 0.02 + 0.05 * np.sin(2 * np.pi * t / 2.5))
    assert waves.n_waves == 6  # the up-crossing at t = 0 is not seen (no sample before it)
    np.testing.assert_allclose(waves.heights, 0.1, rtol=1e-3)
    np.testing.assert_allclose(waves.periods, 2.5, rtol=1e-6)
    np.testing.assert_allclose(waves.crossings[0], 2.5, atol=1e-3)  # the mean-level up-crossing


def test_mean_and_rms_height_of_alternating_waves() -> None:
    t = np.linspace(0, 16, 3201)[:-1]
    amp = np.where(np.floor(t / 2) % 2 == 0, 0.05, 0.1)
    stats = wave_statistics(t, (amp * np.sin(np.pi * t))[:, None], level=[0.0])
    assert stats.n_waves[0] == 6  # up-crossings at t = 2, 4, ..., 14
    heights = np.array([0.2, 0.1, 0.2, 0.1, 0.2, 0.1])
    np.testing.assert_allclose(stats.H_mean, heights.mean(), rtol=1e-3)
    np.testing.assert_allclose(stats.H_rms, math.sqrt(np.mean(heights**2)), rtol=1e-3)
    np.testing.assert_allclose(stats.H_max, 0.2, rtol=1e-3)
    np.testing.assert_allclose(stats.T_mean, 2.0, rtol=1e-6)


def test_a_wave_with_a_dry_sample_is_dropped_and_an_all_dry_gauge_gives_nan() -> None:
    t = np.linspace(0, 10, 1001)
    eta = 0.05 * np.sin(2 * np.pi * t / 2)
    eta[330] = np.nan
    waves = zero_upcrossing(t, eta, level=0.0)
    assert waves.n_waves == 2 and np.isfinite(waves.heights).all()  # 3 waves between t = 2 and 8, one dry
    stats = wave_statistics(t, np.full((t.size, 2), np.nan))
    assert np.isnan(stats.H_mean).all() and (stats.n_waves == 0).all()


def test_mean_level_and_wet_fraction() -> None:
    eta = np.column_stack(
        [np.full(10, 0.01), np.r_[np.full(5, 0.02), np.full(5, np.nan)], np.full(10, np.nan)]
    )
    setup, wet = mean_level(eta, min_wet_fraction=0.9)
    np.testing.assert_allclose(wet, [1.0, 0.5, 0.0])
    np.testing.assert_allclose(setup, [0.01, np.nan, np.nan])
    np.testing.assert_allclose(mean_level(eta, min_wet_fraction=0.5)[0], [0.01, 0.02, np.nan])


def test_period_estimate_and_failure_without_waves() -> None:
    t = np.arange(0, 30, 0.05)
    rng = np.random.default_rng(1)
    eta = 0.05 * np.cos(2 * np.pi * t[:, None] / 2.42 - np.arange(3)) + 1e-4 * rng.standard_normal(
        (t.size, 3)
    )
    assert estimate_period(t, eta) == pytest.approx(2.42, rel=0.01)
    with pytest.raises(AnalysisError, match="period"):
        estimate_period(t[:20], eta[:20])


def test_phase_average_of_a_cosine_is_the_bin_averaged_cosine() -> None:
    n_bins, per = 40, 2.0
    t = 0.3 + (np.arange(20 * 400) + 0.5) * per / 400  # 10 samples per bin, symmetric about its centre
    pa = phase_average(t, np.cos(2 * np.pi * (t - 0.3) / per)[:, None], per, t0=0.3, n_bins=n_bins)
    sinc = math.sin(10 * math.pi / 400) / (10 * math.sin(math.pi / 400))  # mean of cos over a bin's samples
    np.testing.assert_allclose(pa.mean[:, 0], sinc * np.cos(2 * np.pi * pa.phase), atol=1e-9)
    np.testing.assert_array_equal(pa.count, 200)
    assert crest_phase(pa.mean)[0] == pytest.approx(0.0, abs=1e-3) or crest_phase(pa.mean)[0] > 0.999


def test_phase_average_leaves_empty_and_thin_bins_nan() -> None:
    t = np.arange(8) * 0.5  # 4 samples per period of 2 s, 8 bins
    pa = phase_average(t, np.ones((8, 1)), 2.0, n_bins=8)
    assert np.isnan(pa.mean[1::2]).all() and (pa.mean[::2] == 1).all()
    x = np.ones(8)
    x[0] = np.nan
    assert np.isnan(phase_average(t, x, 2.0, n_bins=4, min_fraction=1.0).mean[0])


@pytest.mark.parametrize("phi0", [0.0, 0.123, 0.5, 0.97])
def test_crest_phase_and_xcorr_lag(phi0: float) -> None:
    ph = (np.arange(40) + 0.5) / 40
    a = np.cos(2 * np.pi * ph)[:, None]
    b = np.cos(2 * np.pi * (ph - phi0))[:, None]
    got = crest_phase(b)[0]
    assert min(abs(got - phi0), 1 - abs(got - phi0)) < 2e-3
    lag = phase_lag_xcorr(a[:, 0], b[:, 0])
    assert min(abs(lag - phi0), abs(lag - phi0 + 1), abs(lag - phi0 - 1)) < 2e-3


@pytest.mark.parametrize("method", ["crest", "xcorr"])
def test_celerity_of_a_progressive_wave(method: str) -> None:
    x = np.array([1.0, 1.5, 2.0, 2.0, 2.6, 3.0, 3.02, 4.1])
    ph = (np.arange(40) + 0.5) / 40
    eta = np.cos(2 * np.pi * (ph[:, None] - x[None, :] / (C * T)))
    eta[:, -1] = np.nan
    c, tau = celerity(x, eta, T, method=method)
    np.testing.assert_allclose(c[:-1], C, rtol=0.02)
    np.testing.assert_allclose(tau[:-1], (x[:-1] - 1.0) / C, atol=0.01)
    assert np.isnan(c[-1])
    with pytest.raises(AnalysisError):
        celerity(x, eta, T, method="bogus")  # type: ignore[arg-type]


def test_time_mean_of_a_shear_profile_and_its_vorticity() -> None:
    t = np.arange(480) * T / 48
    alpha = 1.5
    z = np.linspace(0.0, 0.3, 31)
    osc = 0.3 * np.sin(2 * np.pi * t / T)[:, None, None]
    u = alpha * z[None, None, :] + osc
    vort = -alpha + 0.0 * u + 0.1 * osc
    u[:, :, -3:] = np.nan  # out of the water
    mean, wet = time_mean_profile(u)
    np.testing.assert_allclose(mean[0, :-3], alpha * z[:-3], atol=1e-12)
    assert np.isnan(mean[0, -3:]).all() and (wet[0, -3:] == 0).all()
    np.testing.assert_allclose(time_mean_profile(vort)[0], -alpha, atol=1e-12)


def test_undertow_mass_transport_and_depth_average() -> None:
    z = np.arange(0.005, 0.4, 0.01)
    u_mean = np.where(z < 0.2, -0.04, 0.5)[None, :]
    u_mean[0, :2] = np.nan
    np.testing.assert_allclose(undertow(u_mean, z, [0.2]), -0.04)
    assert np.isnan(undertow(u_mean, z, [np.nan]))[0]
    u = np.where((z > 0.3) | (z < 0.2), np.nan, 0.5)[None, None, :].repeat(4, axis=0)
    np.testing.assert_allclose(mass_transport(u, z, [0.2]), 0.5 * 0.1)
    prof = np.where(z < 0.3, 1.0, np.nan)
    prof[z < 0.1] = 3.0
    np.testing.assert_allclose(depth_averaged_velocity(prof, z), (3 * 10 + 20) / 30)


def test_turbulence_of_correlated_gaussian_noise() -> None:
    rng = np.random.default_rng(42)
    n_per, spp = 200, 80
    t = np.arange(n_per * spp) * T / spp
    su, sw, rho = 0.05, 0.03, 0.6
    n1, n2 = rng.standard_normal((2, t.size))
    u = (0.3 * np.cos(2 * np.pi * t / T) + su * n1)[:, None, None]
    w = (0.1 * np.sin(2 * np.pi * t / T) + sw * (rho * n1 + math.sqrt(1 - rho**2) * n2))[:, None, None]
    turb = turbulence(t, u, w, T, n_bins=40)
    assert turb.u_var[0, 0] == pytest.approx(su**2, rel=0.05)
    assert turb.w_var[0, 0] == pytest.approx(sw**2, rel=0.05)
    assert turb.tke[0, 0] == pytest.approx(0.5 * (su**2 + sw**2), rel=0.05)
    assert turb.reynolds_stress[0, 0] == pytest.approx(rho * su * sw, rel=0.07)
    ph = (np.arange(40) + 0.5) / 40
    np.testing.assert_allclose(turb.u_phase[:, 0, 0], 0.3 * np.cos(2 * np.pi * ph), atol=0.02)


# ------------------------------------------------------------------------------------ windows


def test_default_window_skips_start_up_and_takes_whole_periods() -> None:
    t = np.arange(1, 1001) * 0.05  # 0.05 .. 50 s
    win = resolve_window(t, 2.42)
    assert win.n_periods == 10 and win.t_end == pytest.approx(50.0)
    assert win.t_start == pytest.approx(50.0 - 24.2)
    short = resolve_window(t[:400], 2.42)  # 20 s: 20 - 3 T = 12.7 s -> 5 periods
    assert short.n_periods == 5


def test_explicit_windows() -> None:
    t = np.arange(1, 1001) * 0.05
    win = resolve_window(t, 2.0, t_start=10.0, t_end=21.0)
    assert (win.t_start, win.t_end, win.n_periods) == (10.0, 20.0, 5)
    win = resolve_window(t, 2.0, n_periods=3, t_end=40.0)
    assert (win.t_start, win.t_end) == (34.0, 40.0)
    win = resolve_window(t, 2.0, n_periods=2, t_start=1.0)
    assert (win.t_start, win.t_end) == (1.0, 5.0)
    assert win.mask(t).sum() == 80


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"period": 2.0, "t_start": 10.0, "t_end": 11.5}, "shorter than 1 wave period"),
        ({"period": 60.0}, "shorter than one wave period"),
        ({"period": 2.0, "n_periods": 30}, "do not fit"),
        ({"period": 2.0, "t_start": -5.0}, "before the first record"),
        ({"period": 2.0, "t_end": 99.0}, "after the last record"),
        ({"period": 0.0}, "positive"),
        ({"period": 2.0, "n_periods": 0}, "at least 1"),
        ({"period": 2.0, "t_start": 40.0, "n_periods": 10}, "shorter than 10"),
    ],
)
def test_bad_windows_are_clear_value_errors(kwargs: dict, match: str) -> None:
    t = np.arange(1, 1001) * 0.05
    period = kwargs.pop("period")
    with pytest.raises(ValueError, match=match):
        resolve_window(t, period, **kwargs)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.3, 5.0), st.integers(1, 8), st.floats(0.0, 20.0))
def test_window_is_inside_the_record_and_whole_periods(period: float, n: int, start: float) -> None:
    t = np.arange(1, 1201) * 0.05
    try:
        win = resolve_window(t, period, n_periods=n, t_start=start)
    except AnalysisError:
        assert start + n * period > t[-1] - 1e-9 or start < t[0]
        return
    assert t[0] - 1e-9 <= win.t_start < win.t_end <= t[-1] + 1e-9
    assert win.t_end - win.t_start == pytest.approx(n * period)


def test_analyze_a_record_shorter_than_one_period_raises() -> None:
    eta_ds, prof = synthetic(n_periods=1, spp=30)
    with pytest.raises(ValueError, match="shorter than"):
        analyze(eta_ds, prof, period=T)


# ------------------------------------------------------------------------------------ analyze


@pytest.fixture(scope="module")
def result() -> xr.Dataset:
    eta_ds, prof = synthetic(dry=5)
    return analyze(eta_ds, prof, period=T)


def test_analyze_recovers_the_synthetic_wave(result: xr.Dataset) -> None:
    ok = slice(0, 5)
    assert result.attrs["analysis_n_periods"] == 10 and result.attrs["analysis_period"] == T
    assert result.sizes["phase"] == 40 and result.sizes["z"] == Z.size
    np.testing.assert_allclose(result.setup[ok], SETUP, atol=1e-6)
    np.testing.assert_allclose(result.H_mean[ok], H, rtol=0.01)
    np.testing.assert_allclose(result.H_rms[ok], H, rtol=0.01)
    np.testing.assert_allclose(result.H_phase[ok], H, rtol=0.01)
    np.testing.assert_allclose(result.T_mean[ok], T, rtol=1e-6)
    np.testing.assert_allclose(result.z_trough[ok], DEPTH + SETUP - H / 2, atol=1e-3)
    np.testing.assert_allclose(result.celerity[ok], C, rtol=0.02)
    np.testing.assert_allclose(result.celerity_ratio[ok], C / math.sqrt(G * DEPTH), rtol=0.02)
    np.testing.assert_allclose(result.undertow[ok], U_BELOW, atol=1e-9)
    np.testing.assert_allclose(result.mass_transport_velocity[ok], U_ABOVE, atol=1e-9)
    np.testing.assert_allclose(result.mass_transport[ok], U_ABOVE * H / 2, rtol=0.1)
    np.testing.assert_allclose(result.vorticity_mean[0].dropna("z"), VORT)
    below = (Z > NEAR_BED) & (Z < DEPTH + SETUP - H / 2)
    np.testing.assert_allclose(result.u_mean[0, below], U_BELOW, atol=1e-9)
    np.testing.assert_allclose(result.tke[0, below], 0.0, atol=1e-3 * U_OSC**2)
    assert float(np.nanmax(np.abs(result.u_depth_phase[:, 0]))) > 0.5 * U_OSC


def test_a_dry_gauge_gives_nan_not_zeros(result: xr.Dataset) -> None:
    dry = result.isel(gauge=5)
    for name, var in dry.data_vars.items():
        if name in (
            "gauge_name",
            "bed_elevation",
            "still_water_depth",
            "wet_fraction",
            "n_waves",
            "profile_wet_fraction",
        ):
            continue
        assert np.isnan(var.values).all(), name
    assert dry.wet_fraction == 0 and dry.n_waves == 0


@pytest.mark.filterwarnings("error")
def test_a_swash_gauge_that_goes_dry_is_fill_and_does_not_warn() -> None:
    eta_ds, prof = synthetic(swash=2)
    ds = analyze(eta_ds, prof, period=T)
    g = ds.isel(gauge=2)
    assert 0.5 < float(g.wet_fraction) < 0.9
    for name in ("setup", "H_mean", "H_rms", "H_phase", "undertow", "eta_trough", "mass_transport"):
        assert np.isnan(g[name]), name
    assert np.isnan(g.eta_phase).any() and np.isfinite(g.eta_phase).any()
    assert np.isfinite(ds.isel(gauge=1).undertow)


def test_decoded_times_and_estimated_period_give_the_same_answer(result: xr.Dataset) -> None:
    eta_ds, prof = synthetic(dry=5, decode_times=True)
    assert np.issubdtype(eta_ds.time.dtype, np.datetime64)
    ds = analyze(eta_ds, prof)
    assert ds.attrs["analysis_period"] == pytest.approx(T, rel=1e-6)
    assert ds.attrs["analysis_period_source"].startswith("estimated")
    np.testing.assert_allclose(ds.H_mean, result.H_mean, rtol=1e-6)
    np.testing.assert_allclose(ds.undertow, result.undertow, rtol=1e-6)


def test_analyze_without_profiles_and_mismatched_files() -> None:
    eta_ds, prof = synthetic()
    ds = analyze(eta_ds, period=T)
    assert "undertow" not in ds and "H_mean" in ds
    with pytest.raises(AnalysisError, match="belong together"):
        analyze(eta_ds, prof.isel(gauge=slice(0, 2)), period=T)
    with pytest.raises(AnalysisError, match="n_phase_bins"):
        AnalysisConfig(n_phase_bins=2)


# ------------------------------------------------------------------------------------ files


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory, result: xr.Dataset) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("analysis")
    nc, csv_path = write_analysis(result, d / "analysis.nc", d / "analysis.csv")
    assert csv_path is not None
    return nc, csv_path


def test_netcdf_opens_with_xarray_with_nan_in_memory_and_fill_on_disk(
    written: tuple[Path, Path], result: xr.Dataset
) -> None:
    with xr.open_dataset(written[0]) as ds:
        assert ds.sizes["gauge"] == 6 and list(ds.gauge_name.values[:2]) == ["G01", "G02"]
        np.testing.assert_allclose(ds.undertow, result.undertow)
        assert np.isnan(ds.undertow[5])
        assert ds.attrs["analysis_n_periods"] == 10 and ds.attrs["case_dx"] == 0.01
        assert "featureType" not in ds.attrs and "analysis" in ds.attrs["history"]
    with netCDF4.Dataset(written[0]) as nc:
        nc.set_auto_mask(False)
        assert nc["undertow"][5] == cf.FILL_VALUE and nc["undertow"]._FillValue == cf.FILL_VALUE
        for var in nc.variables.values():
            assert "long_name" in var.ncattrs(), var.name
            if var.dtype != np.dtype("S1"):
                assert "units" in var.ncattrs(), var.name


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_netcdf_passes_the_cf_checker(written: tuple[Path, Path]) -> None:
    from tests.helpers.netcdf import assert_cf_compliant

    assert_cf_compliant(written[0])


def test_csv_summary_has_one_row_per_gauge_and_the_expected_columns(written: tuple[Path, Path]) -> None:
    with written[1].open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6
    expected = [
        "name",
        "x",
        "depth",
        "H_mean",
        "H_rms",
        "T",
        "setup",
        "undertow",
        "mass_transport",
        "celerity",
        "celerity_ratio",
    ]
    assert set(expected) <= set(rows[0]) and list(rows[0]) == [c for c, _, _ in SUMMARY_COLUMNS]
    assert rows[0]["name"] == "G01" and float(rows[0]["H_mean"]) == pytest.approx(H, rel=0.01)
    assert rows[5]["undertow"] == "NaN" and rows[5]["n_waves"] == "0"


def test_analyze_files_finds_the_profile_file_and_the_wavemaker_period(tmp_path: Path) -> None:
    from pysph_driver.legacy import WaveComponent, Wavemaker, write_wavemaker

    eta_ds, prof = synthetic()
    eta_ds.to_netcdf(tmp_path / "gauges.nc")
    prof.to_netcdf(tmp_path / "gauges_profiles.nc")
    assert profiles_path_for(tmp_path / "gauges.nc") == tmp_path / "gauges_profiles.nc"
    assert wavemaker_period(tmp_path) is None
    write_wavemaker(tmp_path / "wavemaker", Wavemaker(1, 1, 1, 2, components=(WaveComponent(0.1, T, 0, 0),)))
    assert wavemaker_period(tmp_path) == T
    ds = analyze_files(tmp_path / "gauges.nc", tmp_path / "out" / "a.nc", n_periods=4)
    assert ds.attrs["analysis_period_source"].startswith("wavemaker")
    assert "undertow" in ds and (tmp_path / "out" / "a.csv").is_file()
    assert ds.attrs["analysis_t_end"] - ds.attrs["analysis_t_start"] == pytest.approx(4 * T)
