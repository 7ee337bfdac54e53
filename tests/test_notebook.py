"""Results in a notebook: each type's ``_repr_html_`` shows its own numbers (closed forms)."""

from __future__ import annotations

import aodi  # noqa: F401  (installs the display hooks)
from aodi.analysis import closed_loop_stability, small_gain, stability_margins
from aodi.controller import AODIDesign
from aodi.loop import ClosedLoop
from aodi.models import TransferFunction
from aodi.report.notebook import design_html, summary_html
from aodi.summary import summarize

GP = TransferFunction([1.0], [1.0, 1.0])


def test_a_summary_shows_its_verdicts_and_its_bode_plot():
    # G = Gp = 1/(s + 1), eps = 0.1: L = 1/(0.1 s), crossover 10 rad/s, PM 90 deg, stable
    s = summarize(AODIDesign.from_eps(GP, 0.1), GP, t_final=3.0)
    html = s._repr_html_()
    assert html == summary_html(s)
    assert "<table" in html and "<svg" in html
    assert "90 deg at 10 rad/s" in html
    assert 'color:#2e7d32;font-weight:bold">stable' in html
    assert "<svg" not in summary_html(s, figure=False)


def test_an_unstable_verdict_is_red_and_says_so():
    # G = Gp e^(-0.3 s), eps = 0.1: L = e^(-0.3 s)/(0.1 s) crosses at 10 rad/s with a phase
    # of -90 - 172 deg: unstable (stable only for a delay below (pi/2) 0.1 = 0.157 s)
    G = TransferFunction([1.0], [1.0, 1.0], 0.3)
    loop = ClosedLoop(AODIDesign.from_eps(GP, 0.1), G)
    v = closed_loop_stability(loop)
    assert not v.stable
    html = v._repr_html_()
    assert 'color:#c62828;font-weight:bold">UNSTABLE' in html
    assert "Theorem 2 peak" in small_gain(loop)._repr_html_()
    assert "gain margin" in stability_margins(loop)._repr_html_()


def test_a_design_with_a_right_half_plane_zero_shows_its_factorisation():
    gp = TransferFunction.from_zpk([2.0], [-1.0, -3.0], -1.5)
    html = AODIDesign.from_eps(gp, 0.5)._repr_html_()
    assert html == design_html(AODIDesign.from_eps(gp, 0.5))
    assert "all-pass A" in html and "inverted part Gp_i" in html
    assert "all-pass" not in design_html(AODIDesign.from_eps(GP, 0.1))
