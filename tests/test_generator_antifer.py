"""The antifer floating body on the lattice (docs/spec/generator.md §body-particles).

No original SPHysics output holds an antifer, so these tests check the placement rules of the
reference (§6.4) one by one on Case6 with its bodies made antifers, and the inertia against an
independent computation: the second moments of the lattice polygon by Green's theorem.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pysph_driver.casefile import Case, FloatingBody, parse_case_file
from pysph_driver.check.estimate import estimate_case
from pysph_driver.errors import CaseFileError
from pysph_driver.generator import generate_all
from pysph_driver.generator.floating import antifer_inertia, antifer_lattice, make_body
from pysph_driver.options import BodyShape

from .conftest import LEGACY

CASE6 = LEGACY / "demo_cases" / "Case6.txt"
DX = 0.01


def antifer(angle: float = 0.0, **kw: object) -> FloatingBody:
    sizes = (0.10, 0.04, 0.06)  # bottom, top, height
    spec = FloatingBody(BodyShape.ANTIFER, sizes, 1.0, 2.383, 0.162, 0.0, 0.0, 0.0, 0.0, angle, 0.0, 0.2)
    return dataclasses.replace(spec, **kw)  # type: ignore[arg-type]


def with_bodies(*bodies: FloatingBody) -> Case:
    case = parse_case_file(CASE6)
    return dataclasses.replace(case, geometry=dataclasses.replace(case.geometry, floating_bodies=bodies))


def polygon_polar_moment(pts: np.ndarray) -> tuple[float, float, float, float]:
    """Area, centroid and polar moment about the centroid of a simple polygon (Green's theorem)."""
    x, z = pts[:, 0], pts[:, 1]
    x1, z1 = np.roll(x, -1), np.roll(z, -1)
    cross = x * z1 - x1 * z
    area = cross.sum() / 2
    cx = ((x + x1) * cross).sum() / (6 * area)
    cz = ((z + z1) * cross).sum() / (6 * area)
    ixx = ((z * z + z * z1 + z1 * z1) * cross).sum() / 12  # about the origin
    izz = ((x * x + x * x1 + x1 * x1) * cross).sum() / 12
    polar = ixx + izz - area * (cx * cx + cz * cz)
    return abs(area), cx, cz, abs(polar)


def test_faces_follow_the_lattice_rules() -> None:
    spec = antifer()
    r, nsb, nfb, nst, nft, ls, lf = antifer_lattice(spec, DX, DX)
    body = make_body(spec, DX, DX)
    left, top, right, bottom = body.sides
    rise = lf - ls
    assert (nsb, nfb, nst, nft, ls, lf) == (238, 248, 241, 245, 16, 22)
    # the left edge starts at the lattice corner and rises one dz per point
    assert left[0][0] == pytest.approx(nsb * DX) and left[1][0] == pytest.approx(ls * DX)
    np.testing.assert_allclose(np.diff(left[1]), DX, rtol=1e-12)
    np.testing.assert_allclose(np.diff(left[0]), r * (nfb - nsb) * DX / rise, rtol=1e-12)
    assert len(left[0]) == len(right[0]) == rise + 1
    assert len(top[0]) == nft - nst + 1
    np.testing.assert_allclose(np.diff(top[0]), DX, rtol=1e-12)
    np.testing.assert_allclose(np.diff(right[1]), -DX, rtol=1e-12)
    # the bottom runs back towards x_m and stops before it: three doubled corners, not four
    assert bottom[0][0] == pytest.approx(right[0][-1])
    assert bottom[0].min() > nsb * DX
    pts = np.concatenate([np.stack(s, axis=1) for s in body.sides])
    distinct = np.unique(np.round(pts / DX * 1e6).astype(np.int64), axis=0)
    assert len(pts) - len(distinct) == 3


def test_mass_centre_and_inertia_from_the_lattice_sizes() -> None:
    spec = antifer()
    body = make_body(spec, DX, DX)
    area, cx, cz, polar = polygon_polar_moment(body.corners)
    # The faces' polygon is the lattice trapezoid (b = 0.10, a = 0.04, H = 0.06 on this lattice):
    # Green's theorem gives its area, centroid and polar moment independently of the formula.
    assert body.area == pytest.approx(area, rel=1e-12)
    assert body.centre == pytest.approx((cx, cz), rel=1e-12)
    assert body.area * body.inertia_c == pytest.approx(polar, rel=1e-12)
    b, a, h = 0.10, 0.04, 0.06
    assert antifer_inertia(b, a, h) == pytest.approx(polar, rel=1e-12)
    # the original's expression (compat) lacks the factor H and has 6a^2 b + 6ab^2
    orig = (16 * h * h * a * b + 4 * h * h * (a * a + b * b) + 3 * a**4 + 6 * a * a * b * b
            + 6 * a * a * b + 6 * a * b * b + 3 * b**4) / (144 * (a + b))  # fmt: skip
    compat = make_body(spec, DX, DX, sphysics_compat=True)
    assert compat.area * compat.inertia_c == pytest.approx(orig, rel=1e-12)
    assert compat.centre == body.centre


def test_rotation_is_about_the_bottom_left_corner() -> None:
    flat, tilted = make_body(antifer(), DX, DX), make_body(antifer(angle=25.0), DX, DX)
    assert tilted.pivot == flat.pivot
    # the centre of gravity turns with the body about (x_m, z_m)
    a = math.radians(25.0)
    dxc, dzc = flat.centre[0] - flat.pivot[0], flat.centre[1] - flat.pivot[1]
    expect = (flat.pivot[0] + math.cos(a) * dxc - math.sin(a) * dzc,
              flat.pivot[1] + math.sin(a) * dxc + math.cos(a) * dzc)  # fmt: skip
    assert tilted.centre == pytest.approx(expect, rel=1e-12)
    gen = generate_all(with_bodies(antifer(angle=25.0))).particles
    x, z = gen.x[gen.nbfm : gen.nb], gen.z[gen.nbfm : gen.nb]
    # the first body particle is the pivot itself, in single precision
    assert (x[0], z[0]) == pytest.approx(flat.pivot, abs=1e-6)
    r = np.hypot(x - flat.pivot[0], z - flat.pivot[1])
    xf, zf = np.concatenate([s[0] for s in flat.sides]), np.concatenate([s[1] for s in flat.sides])
    np.testing.assert_allclose(r, np.hypot(xf - flat.pivot[0], zf - flat.pivot[1]), atol=2e-6)


@pytest.mark.parametrize("angle", [0.0, 25.0])
def test_fluid_clears_the_body_and_the_estimate_counts_it(angle: float) -> None:
    case = with_bodies(antifer(angle=angle), antifer(angle=-10.0, x_bottom_left=3.55, z_bottom_left=0.22))
    gen = generate_all(case)
    p = gen.particles
    fx, fz = p.x[p.nb :], p.z[p.nb :]
    bx, bz = p.x[p.nbfm : p.nb], p.z[p.nbfm : p.nb]
    gap = np.hypot(fx[:, None] - bx[None, :], fz[:, None] - bz[None, :]).min()
    assert gap > 0.5 * DX  # no fluid particle sits on or inside a body's outline
    e = estimate_case(case)
    assert (e.n_floating, e.n_fluid) == (p.nb - p.nbfm, p.n_fluid)
    blocks = gen.floating_bodies.bodies
    first = blocks[0]
    assert (first.Xdim, first.Zdim) == pytest.approx((0.10, 0.06), rel=1e-6)  # the input bottom, height
    assert first.bigMass == pytest.approx(1000.0 * 0.5 * (0.10 + 0.04) * 0.06, rel=1e-6)


def test_an_antifer_lower_than_one_row_is_refused() -> None:
    from pysph_driver.casefile import validate_case

    with pytest.raises(CaseFileError, match=r"Case6.txt:\d+: expected antifer height of at least one dz"):
        validate_case(with_bodies(antifer(dims=(0.10, 0.04, 0.002))))
