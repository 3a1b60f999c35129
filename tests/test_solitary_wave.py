"""The BEACH solitary wave (``i_wave = 1``): sphdrive's wave and the original's under compat."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.casefile import SolitaryWave, parse_case_file, parse_case_text, render_case, validate_case
from pysph_driver.casefile.model import BeachGeometry, Case
from pysph_driver.check.estimate import estimate_case
from pysph_driver.cli import main
from pysph_driver.constants import G
from pysph_driver.errors import CaseFileError
from pysph_driver.generator import generate_all
from pysph_driver.generator.lattice import hydrostatic, tait_b
from pysph_driver.generator.solitary import count_wave, elevation, length_scale
from pysph_driver.legacy import read_indat

from .conftest import LEGACY

CASE3 = LEGACY / "case3_flap_beach" / "Case3.txt"


def _with(case: Case, **geometry: object) -> Case:
    """``case`` with geometry fields replaced, rendered and parsed again (lines as for a file)."""
    assert isinstance(case.geometry, BeachGeometry)
    changed = dataclasses.replace(case, geometry=dataclasses.replace(case.geometry, **geometry))
    return parse_case_text(render_case(changed), "wave.txt")


@pytest.fixture(scope="module")
def case3() -> Case:
    return parse_case_file(CASE3)


@pytest.fixture(scope="module")
def own_wave(case3: Case) -> Case:
    """Case3 with the flat fill cut at 0.6 m and a wave on 0.61-1.0 m riding on its 0.18 m of water."""
    assert isinstance(case3.geometry, BeachGeometry) and case3.geometry.fill_flat is not None
    flat = dataclasses.replace(case3.geometry.fill_flat, x_max=0.6)
    wave = SolitaryWave(0.61, 1.0, 0.0, 0.0, 0.01, 0.18, 0.03, 0.9)
    return _with(case3, fill_flat=flat, solitary_wave=wave)


def test_length_scales() -> None:
    # first-order solitary wave: l = sqrt(4 D^3 / (3 A)) (Dean & Dalrymple 1991, Eq. 4.87); the original's 3/4
    assert length_scale(0.18, 0.03) == pytest.approx(math.sqrt(4 * 0.18**3 / 0.09), rel=1e-15)
    assert length_scale(0.15, 0.03, sphysics_compat=True) == pytest.approx(0.2904737509655563, rel=1e-15)


def test_original_wave_under_compat(case3: Case) -> None:
    """The reference's Case3 variant ([V], docs/spec/generator.md §other-inputs): a wave on 2.0-2.5 m,
    D = 0.15, A = 0.03, x0 = 2.25 adds 102 particles, all at z = 0 and 0.005, and u(2.0) = 0.12489."""
    case = _with(case3, solitary_wave=SolitaryWave(2.0, 2.5, 0.0, 0.0, 0.0, 0.15, 0.03, 2.25))
    base = generate_all(case3).particles
    p = generate_all(case, sphysics_compat=True).particles
    assert p.np - base.np == 102
    new = slice(base.np, p.np)
    assert set(np.round(p.z[new], 9)) == {0.0, 0.005}
    first = np.flatnonzero(np.isclose(p.x[new], 2.0))[0]
    # the reference prints 5 digits of the original's single-precision value; ours (double) is
    # 0.1248838: one unit of the last printed digit (1e-5) covers both roundings
    assert p.u[new][first] == pytest.approx(0.12489, abs=1e-5)
    assert np.all(p.w[new] == 0.0)
    assert count_wave(case.geometry.solitary_wave, case.geometry, 1, 0.18, sphysics_compat=True) == 102  # type: ignore[arg-type,union-attr]


def test_own_wave_columns(own_wave: Case) -> None:
    """Every column of the wave holds the rows ZZmin + k dz up to its own surface D + eta(x)."""
    g = own_wave.geometry
    assert isinstance(g, BeachGeometry) and g.solitary_wave is not None
    s = g.solitary_wave
    base = generate_all(_with(own_wave, solitary_wave=None)).particles
    gen = generate_all(own_wave)
    p = gen.particles
    new = slice(base.np, p.np)
    x, z, u, rho = p.x[new], p.z[new], p.u[new], p.rho[new]
    cols = np.unique(np.round(x, 9))
    assert cols[0] == pytest.approx(0.61) and cols[-1] == pytest.approx(1.0) and len(cols) == 40
    for xc in cols:
        zc = np.sort(z[np.isclose(x, xc)])
        top = s.depth + float(elevation(s, xc))
        # rows from ZZmin in steps of dz (to round-off), the last one within dz of the surface
        assert zc[0] == pytest.approx(s.z_min, abs=1e-12)
        assert np.allclose(np.diff(zc), g.dz, atol=1e-12)
        assert zc[-1] <= top + 1e-12 and zc[-1] > top - g.dz
    eta = s.amplitude / np.cosh((x - s.x0) / math.sqrt(4 * s.depth**3 / (3 * s.amplitude))) ** 2
    assert np.allclose(u, eta * math.sqrt(G / s.depth), rtol=1e-14)
    assert np.all(p.w[new] == 0.0)
    b = tait_b(own_wave.numerics.coef, own_wave.numerics.h_SWL)
    rho_ref, _ = hydrostatic(z, s.depth + eta, b, legacy_precision=True)
    assert np.array_equal(rho, rho_ref)
    # the excess over still water, sum over columns of (rows - still rows) dz dx, against the
    # integral of eta dx: the rows are cut at the surface (D - ZZmin is a whole number of rows
    # here), so each column loses less than one row and none gains one
    still_rows = math.floor((s.depth - s.z_min) / g.dz + 1e-9) + 1
    excess = (len(z) - still_rows * len(cols)) * g.dx * g.dz
    integral = float(np.sum(elevation(s, cols))) * g.dx
    assert 0.0 <= integral - excess < len(cols) * g.dx * g.dz
    # the count the memory estimate takes without building the particles
    est = estimate_case(own_wave)
    assert est.n_fluid == p.np - p.nb


def test_bcc_wave(own_wave: Case) -> None:
    case = dataclasses.replace(own_wave, numerics=dataclasses.replace(own_wave.numerics, lattice=2))
    case = parse_case_text(render_case(case), "bcc.txt")
    base = generate_all(_with(case, solitary_wave=None)).particles
    p = generate_all(case).particles
    assert estimate_case(case).n_fluid == p.np - p.nb
    x, z = p.x[base.np :], p.z[base.np :]
    shifted = np.isclose((x - 0.61) / 0.01 % 1.0, 0.5)
    # BCC: the staggered columns 0.615 ... 0.995 inside XXmax, each row half a spacing up
    assert len(np.unique(np.round(x[shifted], 9))) == 39 and x[shifted].max() < 1.0
    rows = (z - 0.01) / 0.01
    assert np.allclose(rows[shifted] % 1.0, 0.5) and np.allclose(rows[~shifted], np.round(rows[~shifted]))


def test_wave_over_fill_water_is_an_error(case3: Case) -> None:
    case = _with(case3, solitary_wave=SolitaryWave(0.3, 0.8, 0.0, 0.0, 0.01, 0.18, 0.03, 0.5))
    with pytest.raises(
        CaseFileError, match=r"wave.txt:\d+: expected particles at least 0.1 dx .*on top of another"
    ):
        generate_all(case)


@pytest.mark.parametrize(
    ("wave", "match"),
    [
        (SolitaryWave(0.61, 1.0, 0, 0, 0.01, 0.18, 0.0, 0.9), r"A \(solitary wave amplitude\) > 0"),
        (
            SolitaryWave(0.61, 1.0, 0, 0, 0.01, 0.0, 0.03, 0.9),
            r"D \(water depth under the solitary wave",
        ),
        (SolitaryWave(1.0, 0.61, 0, 0, 0.01, 0.18, 0.03, 0.9), r"solitary wave XXmin, XXmax: min < max"),
        (SolitaryWave(0.61, 1.0, 0, 0, 0.01, 0.18, 0.15, 0.9), r"A \(amplitude\) at most 0.78 D"),
    ],
)
def test_bad_wave_values(case3: Case, wave: SolitaryWave, match: str) -> None:
    with pytest.raises(CaseFileError, match=match):
        validate_case(_with(case3, solitary_wave=wave))


def test_wave_warnings(case3: Case) -> None:
    assert isinstance(case3.geometry, BeachGeometry) and case3.geometry.fill_flat is not None
    flat = dataclasses.replace(case3.geometry.fill_flat, x_max=0.6)
    case = _with(case3, fill_flat=flat, solitary_wave=SolitaryWave(0.61, 1.0, 0, 0, 0.01, 0.15, 0.06, 0.9))
    text = "\n".join(generate_all(case).warnings)
    assert "A/D = 0.4" in text and "differs from the fills' top 0.18 m" in text


def test_generate_command_compat_flag(
    case3: Case, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`sphdrive generate --sphysics-compat` builds the original's wave; without the flag the same
    case is refused, because sphdrive's wave fills the column above the sloping bed, where the
    inclined fill's water already is (exit status 2 of a case-file error, with its line)."""
    case = _with(case3, solitary_wave=SolitaryWave(2.0, 2.5, 0.0, 0.0, 0.0, 0.15, 0.03, 2.25))
    case_file = tmp_path / "wave.txt"
    case_file.write_text(render_case(case))
    assert main(["generate", str(case_file), "-o", str(tmp_path / "compat"), "--sphysics-compat"]) == 0
    assert read_indat(tmp_path / "compat" / "INDAT").np == 4063 + 102  # Case3's 4,063 + the original's 102
    assert main(["generate", str(case_file), "-o", str(tmp_path / "own")]) == 2
    assert "on top of another" in capsys.readouterr().err
