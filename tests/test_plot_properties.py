"""Figures a coastal engineer can publish: checked on the matplotlib figures themselves.

Every figure of a real (short) SF2005 run is drawn and kept (a spy on ``save``), then checked for
units on every labelled axis, one scale across gauge panels, legends that list exactly the
artists drawn, the bed drawn from the bathymetry, no overprinted text and honest titles.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.axis import Axis
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text
from matplotlib.transforms import Bbox

from pysph_driver.analysis import AnalysisConfig, analyze_files, run_bathymetry
from pysph_driver.plots import _common, gauges, particles, plot_all, plot_height_setup, profiles
from pysph_driver.plots._common import n_periods_text

REPO = Path(__file__).resolve().parents[1]
UNIT = re.compile(r"\[[^\]]+\]")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 0.3 s SF2005 run (about 10 s): the real bathymetry (a 1:35 beach) and 24 gauges, some 5 cm apart."""
    from pysph_driver.run.runner import run_case

    d = tmp_path_factory.mktemp("sf2005") / "run"
    run_case(REPO / "inputs" / "SF2005.txt", d, tmax=0.3, progress=False)
    return d


@pytest.fixture(scope="module")
def analysis(run_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    with xr.open_dataset(run_dir / "gauges.nc", decode_times=False) as ds:
        t = ds.time.values
    out = tmp_path_factory.mktemp("analysis") / "analysis.nc"
    # A mock period (two in the 0.3 s record): the figures' geometry, not the waves, is under test.
    analyze_files(
        run_dir / "gauges.nc",
        out,
        period=float(t[-1] - t[0]) / 2,
        n_periods=2,
        t_start=float(t[0]),
        config=AnalysisConfig(n_phase_bins=8),
    )
    return out


@pytest.fixture(scope="module")
def figures(run_dir: Path, analysis: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Figure]:
    """Every figure of ``plot_all``, by file stem, as drawn (a spy on ``save`` keeps them)."""
    kept: dict[str, Figure] = {}
    original = _common.save

    def spy(fig: Figure, stem: str | Path, formats: tuple[str, ...] = ("png",)) -> list[Path]:
        kept[Path(stem).name] = fig
        return original(fig, stem, formats)

    with pytest.MonkeyPatch.context() as mp:
        for module in (gauges, profiles, particles):
            mp.setattr(module, "save", spy)
        plot_all(
            analysis,
            run_dir / "gauges.nc",
            tmp_path_factory.mktemp("figs"),
            run_dir=run_dir,
            formats=("png",),
        )
    assert len(kept) == 9, sorted(kept)
    return kept


def _axes(fig: Figure) -> list[Axes]:
    return [ax for ax in fig.axes if ax.get_visible()]


def _shown_tick_labels(axis: Axis) -> list[Text]:
    """The tick labels that a draw puts on the page: visible axis, tick inside the view, text set."""
    if not axis.get_visible():
        return []
    lo, hi = sorted(axis.get_view_interval())
    eps = 1e-9 * max(abs(lo), abs(hi), 1.0)
    out = []
    for tick in axis.get_major_ticks() + axis.get_minor_ticks():
        if not lo - eps <= tick.get_loc() <= hi + eps:
            continue
        out += [lab for lab in (tick.label1, tick.label2) if lab.get_visible() and lab.get_text()]
    return out


def _shows_tick_labels(axis: Axis) -> bool:
    return bool(_shown_tick_labels(axis))


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_every_axis_with_numbers_has_a_label_with_units(figures: dict[str, Figure]) -> None:
    for name, fig in figures.items():
        fig.draw_without_rendering()
        for ax in _axes(fig):
            for which, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
                if _shows_tick_labels(axis):
                    label = axis.get_label_text()
                    shared = (
                        [
                            o
                            for o in _axes(fig)
                            if o is not ax and o.get_position().bounds[0] == ax.get_position().bounds[0]
                        ]
                        if which == "x"
                        else []
                    )
                    labels = [label] + [o.xaxis.get_label_text() for o in shared]
                    assert any(UNIT.search(lab) for lab in labels), f"{name}: {which} axis {label!r}"


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_gauge_panels_share_one_scale(figures: dict[str, Figure]) -> None:
    for name in ("fig3_phase_eta", "fig5_phase_velocity", "gauge_timeseries"):
        axes = [ax for ax in _axes(figures[name]) if ax.lines]
        assert len(axes) >= 4, name
        assert len({ax.get_ylim() for ax in axes}) == 1, name
        assert len({ax.get_xlim() for ax in axes}) == 1, name
    for name in ("fig7_mean_profiles", "turbulence_profiles"):
        axes = _axes(figures[name])
        bottom = [ax for ax in axes if ax.xaxis.get_ticks_position() == "bottom"]
        top = [ax for ax in axes if ax.xaxis.get_ticks_position() == "top"]
        assert len(bottom) == len(top) == 12, name
        for group in (bottom, top):
            assert len({ax.get_xlim() for ax in group}) == 1, name
        assert len({ax.get_ylim() for ax in bottom}) == 1, name


def _drawn_labels(axes: list[Axes]) -> set[str]:
    """Labels of the artists that show on the page: a line shows a marker at a finite point, or
    a segment between two consecutive finite points."""
    labels = set()
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if isinstance(h, Line2D):
                x, y = np.asarray(h.get_xdata(), float), np.asarray(h.get_ydata(), float)
                ok = np.isfinite(x) & np.isfinite(y)
                marker = h.get_marker() not in (None, "None", "none", "", " ")
                if not (ok.any() if marker else (ok[1:] & ok[:-1]).any()):
                    continue
            labels.add(lab)
    return labels


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_legends_list_exactly_what_is_drawn(figures: dict[str, Figure]) -> None:
    n_legends = 0
    for name, fig in figures.items():
        for ax in _axes(fig):
            if (leg := ax.get_legend()) is not None:
                n_legends += 1
                assert {t.get_text() for t in leg.get_texts()} == _drawn_labels([ax]), f"{name}"
        for leg in fig.legends:
            n_legends += 1
            assert {t.get_text() for t in leg.get_texts()} == _drawn_labels(_axes(fig)), f"{name}"
    assert n_legends >= 6
    # A short run has no waves: no H line is drawn, so the H panel has no legend at all.
    ax_h = _axes(figures["fig2_height_setup"])[0]
    assert ax_h.get_legend() is None


def _bed_fill(ax: Axes) -> np.ndarray:
    fills = [c for c in ax.collections if isinstance(c, PolyCollection) and c.get_label() == "bed"]
    assert len(fills) == 1
    return fills[0].get_paths()[0].vertices


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_the_bed_is_the_bathymetry_not_the_gauge_points(
    run_dir: Path, analysis: Path, figures: dict[str, Figure]
) -> None:
    bx, bz = run_bathymetry(run_dir)
    with xr.open_dataset(analysis) as ds:
        np.testing.assert_array_equal(ds.bed_x.values, bx)
        np.testing.assert_array_equal(ds.bed_profile.values, bz)
        gx, gz = ds.x.values, ds.bed_elevation.values
    # The bathymetry: every dx = 2 cm over the whole flume, up the 1:35 beach (z from 0 to the beach top).
    assert bx.size > 20 * gx.size and bx.min() < gx.min() and bx.max() > gx.max()
    assert np.all(np.diff(bx) > 0) and bz.min() == pytest.approx(0.0, abs=1e-9) and bz.max() > 0.4
    # The gauges' bed lies on it: the same method, so only the linear interpolation between profile
    # points differs (zero on the uniform slope; at most slope * dx = 0.6 mm at the toe).
    np.testing.assert_allclose(np.interp(gx, bx, bz), gz, atol=1e-3)
    ax_bed = _axes(figures["fig2_height_setup"])[2]
    poly = _bed_fill(ax_bed)  # the polygon: along the bed, then back along the baseline below it
    top = np.array([poly[poly[:, 0] == xi, 1].max() for xi in bx])
    np.testing.assert_allclose(top, bz, atol=1e-12)
    brown = [ln for ln in ax_bed.lines if ln.get_color() == "saddlebrown"]
    assert len(brown) == 1 and np.array_equal(brown[0].get_xdata(), bx)
    # Fig. 6 draws the same bathymetry under its gauges.
    ax6 = _axes(figures["fig6_mean_velocity"])[0]
    fill6 = _bed_fill(ax6)
    lo, hi = ax6.get_xlim()
    in_view = bx[(bx >= lo) & (bx <= hi)]
    assert in_view.size > 50 and np.array_equal(np.unique(fill6[:, 0]), in_view)


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_without_a_bathymetry_the_bed_is_only_marked_at_the_gauges(analysis: Path, tmp_path: Path) -> None:
    with xr.open_dataset(analysis) as ds:
        bare = ds.drop_vars(["bed_profile", "bed_x"]).load()
    kept: list[Figure] = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(gauges, "save", lambda fig, stem, formats: kept.append(fig) or [])
        plot_height_setup(bare, tmp_path / "f2")
    ax_bed = kept[0].axes[2]
    marks = [ln for ln in ax_bed.lines if ln.get_label() == "bed at the gauges"]
    assert len(marks) == 1 and marks[0].get_linestyle() == "None"  # points, no line joining them
    assert not [c for c in ax_bed.collections if c.get_label() == "bed"]


def _texts(fig: Figure) -> list[tuple[str, Bbox]]:
    """The texts a draw puts on the page and their boxes [pixels] (tick labels: those in view)."""
    fig.draw_without_rendering()
    ticks: set[int] = set()
    shown: list[Text] = []
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                ticks.update({id(tick.label1), id(tick.label2)})
            if ax.get_visible():
                shown += _shown_tick_labels(axis)
    for t in fig.findobj(Text):
        if id(t) in ticks or not (t.get_visible() and t.get_text().strip()):
            continue
        if t.axes is not None and not t.axes.get_visible():
            continue
        shown.append(t)
    return [(t.get_text(), t.get_window_extent()) for t in shown]


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_no_text_overprints_another(figures: dict[str, Figure]) -> None:
    for name, fig in figures.items():
        texts = _texts(fig)
        for (s1, b1), (s2, b2) in itertools.combinations(texts, 2):
            assert not b1.overlaps(b2), f"{name}: {s1!r} overprints {s2!r}"


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_gauge_labels_are_thinned_not_dropped_where_there_is_room(figures: dict[str, Figure]) -> None:
    ax_bed = _axes(figures["fig2_height_setup"])[2]
    labels = [t for t in ax_bed.texts if t.get_gid() == _common.GAUGE_LABEL]
    shown = [t for t in labels if t.get_visible()]
    assert len(labels) == 24 and 8 <= len(shown) < 24  # G01-G06 are 0.5-1 m apart: all of them shown
    assert {"G01", "G02", "G03", "G04", "G05", "G06"} <= {t.get_text() for t in shown}


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_titles_are_honest_about_the_window(figures: dict[str, Figure]) -> None:
    assert n_periods_text(1) == "1 period" and n_periods_text(10) == "10 periods"
    title = _axes(figures["fig2_height_setup"])[0].get_title()
    assert "2 periods" in title and "T = " in title
    # Fig. 3 draws the phase average twice over: its label says so.
    assert "phase average (2 cycles)" in {ln.get_label() for ln in _axes(figures["fig3_phase_eta"])[0].lines}
    assert "vertical exaggeration 4:1" in _axes(figures["fig1_particles"])[0].get_title()


@pytest.mark.slow  # the module's run and figures: ~10 s of set-up
def test_one_period_is_one_period(analysis: Path, tmp_path: Path) -> None:
    with xr.open_dataset(analysis) as ds:
        one = ds.load()
    one.attrs["analysis_n_periods"] = np.int32(1)
    kept: list[Figure] = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(gauges, "save", lambda fig, stem, formats: kept.append(fig) or [])
        plot_height_setup(one, tmp_path / "f2")
    title = kept[0].axes[0].get_title()
    assert "1 period," in title and "1 periods" not in title
