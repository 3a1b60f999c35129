"""Gauges: CSV definitions, free surface, profiles, vorticity and bed from particle frames."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pysph_driver.gauges import Gauge, GaugeFileError, GaugeSampler, read_gauges, write_gauges
from pysph_driver.particles import ParticleSet
from tests.helpers.flume import DX, DZ, GAUGES, RHO0, H, flume, params

# ------------------------------------------------------------------------------------------ CSV


def test_read_gauges_roundtrip_and_comments(tmp_path: Path) -> None:
    f = tmp_path / "g.csv"
    f.write_text('# header comment\n  # indented comment\n\nname,x\nWG1, 1.0\n"WG, 2",2.5e0\n')
    assert read_gauges(f) == [Gauge("WG1", 1.0), Gauge("WG, 2", 2.5)]
    assert read_gauges(write_gauges(read_gauges(f), tmp_path / "h.csv")) == read_gauges(f)


@pytest.mark.parametrize(
    ("text", "line", "found"),
    [
        ("# c\nWG1,1.0\nWG2\n", 3, "WG2"),
        ("WG1,1.0,2.0\n", 1, "WG1,1.0,2.0"),
        ("WG1,abc\n", 1, "abc"),
        ("WG1,nan\n", 1, "nan"),
        (",1.0\n", 1, ""),
        ("WG1,1\n# x\nWG1,2\n", 3, "WG1"),
        ("# only comments\n", 0, "end of file"),
    ],
)
def test_read_gauges_errors_name_file_and_line(tmp_path: Path, text: str, line: int, found: str) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(GaugeFileError) as info:
        read_gauges(f)
    assert info.value.line == line and info.value.found == found
    assert str(info.value).startswith(f"{f}:{line}:")


# ------------------------------------------------------------------------------------ free surface


@pytest.mark.parametrize("i_kernel", [1, 2, 3, 5])
def test_still_lattice_eta_within_quarter_dx(i_kernel: int) -> None:
    depth = 0.2
    ps = flume(lambda x: np.full_like(x, depth))
    sampler = GaugeSampler(GAUGES, params(depth, i_kernel), ps)
    out = sampler.sample(ps)
    np.testing.assert_allclose(sampler.bed, 0.0, atol=1e-12)
    np.testing.assert_allclose(sampler.still_water_depth, depth)
    assert np.all(np.abs(out["eta"]) <= DX / 4), out["eta"] / DX


def test_standing_wave_eta_within_quarter_dx() -> None:
    depth, a, k = 0.2, 3 * DX, 2 * np.pi / 1.0
    ps = flume(lambda x: depth + a * np.cos(k * x))
    gauges = [Gauge(f"g{i}", x) for i, x in enumerate(np.linspace(0.12, 0.88, 11))]
    out = GaugeSampler(gauges, params(depth), ps).sample(ps)
    exact = a * np.cos(k * np.array([g.x for g in gauges]))
    assert np.max(np.abs(out["eta"] - exact)) <= DX / 4, (out["eta"] - exact) / DX


def test_still_water_level_override_and_dry_gauge() -> None:
    ps = flume(lambda x: np.where(x < 0.6, 0.2, 0.0) + 0.0 * x, n_rows=20)
    keep = np.ones(ps.np, bool)
    keep[ps.nb :] = ps.x[ps.nb :] < 0.6
    cols = ("x", "z", "u", "w", "rho", "p", "mass")
    ps = ParticleSet(*(getattr(ps, c)[keep] for c in cols), nb=ps.nb, nbf=ps.nb)
    sampler = GaugeSampler([Gauge("wet", 0.3), Gauge("dry", 0.8)], params(0.25), ps, still_water_level=0.2)
    out = sampler.sample(ps)
    assert abs(out["eta"][0]) <= DX / 4
    assert np.isnan(out["eta"][1])
    assert np.all(np.isnan(out["u"][1]))


# ------------------------------------------------------------------------------------ profiles


def interior(sampler: GaugeSampler, depth: float) -> np.ndarray:
    return (sampler.z > 2 * H + DZ) & (sampler.z < depth - 2 * H - DZ)


def test_linear_velocity_profile_within_one_percent_and_nan_in_air() -> None:
    depth = 0.2
    ps = flume(
        lambda x: np.full_like(x, depth),
        u_of=lambda x, z: 0.3 + 2.0 * z,
        w_of=lambda x, z: -0.1 + 0.5 * z,
        p_of=lambda x, z: RHO0 * 9.81 * (depth - z),
    )
    sampler = GaugeSampler(GAUGES, params(depth), ps)
    out = sampler.sample(ps)
    inside = interior(sampler, depth)
    assert inside.sum() > 10
    z = sampler.z[inside]
    shape = (len(GAUGES), z.size)
    np.testing.assert_allclose(out["u"][:, inside], np.broadcast_to(0.3 + 2.0 * z, shape), rtol=0.01)
    np.testing.assert_allclose(out["w"][:, inside], np.broadcast_to(-0.1 + 0.5 * z, shape), rtol=0.01)
    hydrostatic = np.broadcast_to(RHO0 * 9.81 * (depth - z), shape)
    np.testing.assert_allclose(out["p"][:, inside], hydrostatic, rtol=0.02)
    air = sampler.z > depth + 2 * H
    assert air.sum() > 5
    for name in ("u", "w", "p", "vorticity"):
        assert np.all(np.isnan(out[name][:, air])), name
        assert np.all(np.isfinite(out[name][:, inside])), name
    assert sampler.z[0] == pytest.approx(1.5 * H)


def test_vorticity_of_simple_shear() -> None:
    depth, shear = 0.2, 1.7
    ps = flume(lambda x: np.full_like(x, depth), u_of=lambda x, z: shear * z)
    sampler = GaugeSampler(GAUGES, params(depth), ps)
    out = sampler.sample(ps)
    inside = interior(sampler, depth)
    np.testing.assert_allclose(out["vorticity"][:, inside], -shear, rtol=0.03)


def test_vorticity_of_solid_rotation_sign() -> None:
    # u = -W (z - zc), w = W (x - xc): omega = dw/dx - du/dz = 2 W
    depth, rate = 0.2, 0.8
    ps = flume(
        lambda x: np.full_like(x, depth),
        u_of=lambda x, z: -rate * (z - 0.1),
        w_of=lambda x, z: rate * (x - 0.5),
    )
    sampler = GaugeSampler(GAUGES, params(depth), ps)
    out = sampler.sample(ps)
    np.testing.assert_allclose(out["vorticity"][:, interior(sampler, depth)], 2 * rate, rtol=0.03)


# ------------------------------------------------------------------------------------ bed


def test_bed_elevation_on_sloping_bed() -> None:
    x_toe, slope = 0.4, np.tan(np.radians(10.0))
    flat = np.arange(-3, 41) * DX
    s = np.arange(1, 70) * DX  # along the slope, spacing dx
    xb = np.concatenate([flat, x_toe + s * np.cos(np.arctan(slope))])
    zb = np.concatenate([0.0 * flat, s * np.sin(np.arctan(slope))])
    # a second, lower layer offset by dx/2 (as double-layer dynamic boundaries) must be ignored
    xb2, zb2 = xb + 0.5 * DX, zb - DZ
    bed = lambda x: np.where(x > x_toe, (x - x_toe) * slope, 0.0)  # noqa: E731
    ps = flume(
        lambda x: np.maximum(0.3 - bed(x), 0.02),
        bed_of_x=bed,
        bed_points=(np.concatenate([xb, xb2]), np.concatenate([zb, zb2])),
    )
    gauges = [Gauge("flat", 0.2), Gauge("s1", 0.55), Gauge("s2", 0.673), Gauge("s3", 0.8)]
    sampler = GaugeSampler(gauges, params(0.3), ps)
    expected = bed(np.array([g.x for g in gauges]))
    np.testing.assert_allclose(sampler.bed, expected, atol=1e-9)
    np.testing.assert_allclose(sampler.still_water_depth, 0.3 - expected, atol=1e-9)
    # profile levels start 1.5 h above each gauge's own bed
    first = sampler.z[np.argmax(sampler.profile_valid, axis=1)]
    assert np.all(first >= expected + 1.5 * H - 1e-9) and np.all(first < expected + 1.5 * H + DZ / 2 + 1e-9)


def test_gauge_outside_flume_is_an_error() -> None:
    ps = flume(lambda x: np.full_like(x, 0.2))
    with pytest.raises(ValueError, match="far"):
        GaugeSampler([Gauge("far", 5.0)], params(0.2), ps)


def test_a_pair_expansion_beyond_the_limit_is_a_gauge_error(monkeypatch: pytest.MonkeyPatch) -> None:
    # An INDAT with h swapped for another value (the fuzzer's finding 02) made every particle a
    # neighbour of every point: 5.7e8 pairs and a MemoryError. The query refuses before allocating.
    from pysph_driver.errors import GaugeError
    from pysph_driver.gauges import neighbours

    x, z = np.meshgrid(np.arange(40) * 0.03, np.arange(20) * 0.03)
    grid = neighbours.CellGrid(x.ravel(), z.ravel(), cell=4.0)  # 800 particles, all in one cell
    assert grid.pairs(np.array([0.5, 0.6]), np.array([0.2, 0.2])).point.size == 1600
    monkeypatch.setattr(neighbours, "MAX_PAIRS", 1000)
    with pytest.raises(GaugeError, match=r"needs 1,600 particle pairs within 4 m .* is h in INDAT right\?"):
        grid.pairs(np.array([0.5, 0.6]), np.array([0.2, 0.2]))
