"""What a frequency plot shows (aodi.report.frequency): the band, the envelopes, the phase."""

from __future__ import annotations

import numpy as np

from aodi.analysis import small_gain, stability_margins
from aodi.analysis.curves import loop_curves
from aodi.config import load_config
from aodi.loop import ClosedLoop
from aodi.report.frequency import (
    NYQUIST_FLOOR,
    NYQUIST_STEP,
    bode_view,
    display_phase,
    log_upper_envelope,
    nyquist_view,
    theorem2_view,
)
from conftest import EXAMPLES


def test_phase_wraps_only_for_a_fast_turning_delay():
    w = np.logspace(-1, 3, 2000)
    slow, wrapped = display_phase(1.0 / (1j * w + 1.0))
    assert not wrapped and slow[-1] > -90.0  # a lag: unwrapped, as it is
    fast, wrapped = display_phase(np.exp(-1j * w * 0.1))  # 100 rad: 16 turns
    finite = fast[np.isfinite(fast)]
    assert wrapped and finite.min() > -360.0 and finite.max() <= 0.0
    assert np.count_nonzero(np.isnan(fast)) >= 15  # a break at every wrap, no vertical line


def test_upper_envelope_keeps_every_bin_maximum():
    w = np.logspace(0, 4, 100_000)
    y = np.abs(np.sin(w))  # oscillates far faster than a figure resolves at the top end
    ww, yy = log_upper_envelope(w, y, bins=100)
    assert ww.size <= 100 and np.all(np.diff(ww) > 0)
    assert yy[-50:].min() > 0.99  # the envelope is 1 where the curve oscillates
    assert np.isin(yy, y).all()  # samples of the curve, not smoothed values


def _fopdt():
    cfg = load_config(EXAMPLES / "fopdt_dead_time.toml")
    loop = ClosedLoop(cfg.design, cfg.G)
    return loop, loop_curves(loop), stability_margins(loop)


def test_the_dead_time_loops_views_stay_near_its_crossovers():
    # issue 28: the studio drew this loop's phase to -800 000 deg (the curves' grid runs to
    # 1e4 rad/s) and its Theorem 2 curve as a solid band above 10 rad/s
    loop, curves, m = _fopdt()
    assert curves.omega[-1] > 100.0  # the computation's grid runs far beyond the view
    v = bode_view(curves, m)
    points = [p for p in (m.gain_crossover, m.phase_crossover, m.modulus_frequency) if p]
    assert v.omega[0] >= min(points) / 100 * 0.999 and v.omega[-1] <= max(points) * 10 * 1.001
    finite = v.phase[np.isfinite(v.phase)]
    assert finite.min() > -360.0 - 1e-9 if v.wrapped else finite.min() > -1080.0 - 1e-9
    for w, db in v.magnitudes.values():
        assert w.size <= 300 and np.all(np.diff(w) > 0) and np.all(np.isfinite(db))
    t2 = theorem2_view(curves, small_gain(loop))
    assert t2.omega.size <= 300 and set(t2.curves) == {"|1 - G/Gp|", "|Q|", "|(1 - G/Gp) Q|"}
    # the envelope is the curve's own samples at its tops: never below the curve's value at
    # the same frequency, and its maximum is the sampled maximum
    prod = np.maximum(curves.theorem2, 1e-300)
    on_grid = np.interp(t2.omega, curves.omega, prod)
    assert np.all(t2.curves["|(1 - G/Gp) Q|"] >= on_grid * (1 - 1e-12))
    shown = (curves.omega >= t2.omega[0]) & (curves.omega <= t2.omega[-1])
    assert t2.curves["|(1 - G/Gp) Q|"].max() == prod[shown].max()


def test_the_nyquist_view_covers_the_curve_near_minus_one():
    # every sample of L that the view near -1 can show (|L + 1| < 2, above the floor radius,
    # from the Bode band on) is within one vertex spacing of a drawn vertex
    _, curves, m = _fopdt()
    L = nyquist_view(curves, m).L
    lowest = bode_view(curves, m).omega[0]
    seen = (np.abs(curves.L + 1) < 2.0) & (np.abs(curves.L) >= NYQUIST_FLOOR)
    seen &= curves.omega >= lowest
    assert np.count_nonzero(seen) > 100
    gap = np.min(np.abs(curves.L[seen][:, None] - L[None, :]), axis=1)
    assert gap.max() <= NYQUIST_STEP * 1.01
    assert L.size < 2000 < curves.L.size  # the 20 000 samples of the grid are not all sent
