"""Figures a reader can read: ranges, phase wrapping and envelopes for delayed loops."""

from __future__ import annotations

import numpy as np

from aodi.analysis import stability_margins
from aodi.analysis.curves import loop_curves
from aodi.controller import AODIDesign
from aodi.loop import ClosedLoop
from aodi.models import TransferFunction
from aodi.report import plotting


def _delayed_loop():
    # examples/delayed_first_order.toml: 2/(s + 4) e^(-0.1 s), Gp without the delay, eps 0.1
    gp = TransferFunction([2.0], [1.0, 4.0])
    return ClosedLoop(AODIDesign.from_eps(gp, 0.1), gp.with_delay(0.1))


def test_bode_of_a_delayed_loop_shows_the_crossover_band():
    loop = _delayed_loop()
    m = stability_margins(loop)
    fig = plotting.plot_bode(loop_curves(loop), m)
    mag, ph = fig.axes[:2]
    w = mag.lines[0].get_xdata()
    # two decades below the lowest frequency of interest, one above the highest (a delay)
    lo = min(m.gain_crossover, m.phase_crossover, m.modulus_frequency)
    hi = max(m.gain_crossover, m.phase_crossover, m.modulus_frequency)
    assert w.min() >= lo / 100 * 0.99 and w.max() <= hi * 10 * 1.01
    phase = ph.lines[0].get_ydata()
    assert np.nanmin(phase) > -1100.0  # not the -600 000 deg of the computation grid's end


def test_comparison_window_follows_the_reference_period():
    t = np.arange(0.0, 60.0, 1e-3)
    assert abs(plotting._period(t, np.sin(16.1 * t)) - 2 * np.pi / 16.1) < 1e-3
    assert plotting._period(t, 1.0 - np.exp(-t)) is None
