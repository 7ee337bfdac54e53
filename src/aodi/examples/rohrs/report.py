"""Example A's views: ``metrics.json``, the report (Markdown and HTML) and the figures.

Every number comes from the :class:`~.compute.RohrsResults` or from a named
parameter in :mod:`~aodi.examples.rohrs.model`.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ...analysis._grid import POINTS_PER_DECADE
from ...report.document import Document
from ...report.plotting import plot_comparison, plot_magnitudes, plot_tracking
from ...response import STEADY_WINDOW
from ...signals import DEFAULT_DT
from ..claims import Reproduction, claims_table, model_settings, write_reproduction
from . import model
from .claims import bound, evaluate
from .compute import RohrsResults, compute
from .model import (
    DT_ID,
    EPS,
    ID_ORDERS,
    NOISE_REL,
    PRBS_FLAT_BAND,
    REFERENCE_START,
    T_ID,
    TC,
    primary_model,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["document", "figures", "reproduce"]

TITLE = "Rohrs' example (Quan & Cai 2012, Sec. IV.A), reproduced by aodi"


def document(rep: Reproduction) -> Document:
    """The report: models, method, results, claims, Gp from data, what was noticed, figures.

    Parameters
    ----------
    rep : Reproduction
        Rohrs' example computed (:class:`RohrsResults`) and the paper's claims judged.

    Returns
    -------
    Document
        The report's content, rendered as ``report.md`` and ``report.html``.
    """
    res = cast(RohrsResults, rep.results)  # a Reproduction of this example holds its results
    doc = Document(TITLE)
    doc.heading("Models")
    doc.bullets(_models(res))
    doc.heading("How the numbers were computed")
    doc.bullets(_method(res))
    doc.heading("Results")
    doc.table(["quantity", "value"], _results(res))
    doc.heading("The paper's claims")
    claims_table(doc, rep.claims, "paper, Sec. IV.A")
    doc.heading("Gp from data")
    doc.paragraph(_identification(res))
    doc.heading("Noticed")
    doc.bullets(_noticed(res))
    doc.heading("Figures")
    doc.figure("fig2.png", "|1 - G Gp^-1|, |Q| and |(1 - G Gp^-1) Q| (the paper's Fig. 2)")
    doc.figure("fig3.png", "Step and sine tracking: r and y above, e below (the paper's Fig. 3)")
    for name in res.motivation["aodi"]:
        doc.figure(f"{name}.png", f"The paper's motivation, {name}: AOD-DI and Rohrs' MRAC")
    return doc


def _models(res: RohrsResults) -> list[str]:
    d = res.design
    return [
        f"True plant (unknown to the designer): G(s) = 2/(s+1) * 229/(s^2+30s+229) = {res.G}.",
        f"Primary model: Gp = Go = {d.Gp}.",
        f"Filter: Q(s) = 1/({EPS:g} s + 1) = {d.Q} (N = 1, the relative degree of Gp).",
        f"References: r = yd/(s+1), yd a unit step or sin(t), both from t = "
        f"{REFERENCE_START:g} s; d = 0.",
    ]


def _method(res: RohrsResults) -> list[str]:
    sm = res.summary
    gp_pole = float(res.design.Gp.poles()[0].real)
    return [
        "Theorem 2 (small gain): sup_w |(1 - G Gp^-1) Q (jw)| on a logarithmic grid of "
        f"{POINTS_PER_DECADE} points per decade plus every pole and zero frequency, each local "
        "maximum refined by Chandrupatla's bracketing method; relative accuracy "
        f"{sm.small_gain.rtol:g} or better.",
        "Theorem 1 (exact verdict): eigenvalues of the unity-feedback loop C G (the loop is "
        "rational), each judged against its own rounding bound, plus the pole of Gp at "
        f"{gp_pole:.4f}, a fixed mode of the observer realisation (13)-(14).",
        "Margins of the equivalent loop L = C G, C = Q/((1 - Q) Gp): crossings bracketed on "
        "the grid and refined by Brent's root finder.",
        "Theorem 3: ||P||_L1 = |D| + int |C e^(At) B| dt by exact matrix-exponential stepping "
        f"with sign changes located by root finding; tail bound {bound(sm).tail_bound:.2g}.",
        "Responses: exact first-order-hold discretisation of the closed loop (matrix "
        f"exponential), step {sm.step.dt:g} s, 0 to {sm.step.t[-1]:g} s. The references are "
        "sampled from their closed forms.",
    ]


def _results(res: RohrsResults) -> list[list[str]]:
    sm = res.summary
    sg, st, m, b = sm.small_gain, sm.stability, sm.margins, bound(sm)
    pole_list = sorted([] if st.poles is None else st.poles, key=lambda p: p.real)
    step, sine = sm.step, sm.sine
    return [
        ["small-gain peak (Theorem 2)", f"{sg.peak:.6f} at w = {sg.omega:.4f} rad/s"],
        ["closed loop stable (Theorem 1, exact)", str(st.stable)],
        ["closed-loop poles", ", ".join(f"{p.real:.4f}{p.imag:+.4f}j" for p in pole_list)],
        ["gain margin", f"{m.gain_margin:.4f} ({m.gain_margin_db:.2f} dB) at "
                        f"{m.phase_crossover:.4f} rad/s"],
        ["phase margin", f"{m.phase_margin:.2f} deg at {m.gain_crossover:.4f} rad/s"],
        ["delay margin", f"{m.delay_margin:.4f} s"],
        ["||P||_L1 (Theorem 3)", f"{b.P_L1:.6f}"],
        ["step: max abs error / final abs error",
         f"{step.max_abs():.4f} / {step.final_abs():.2e}"],
        ["sine: max abs error / steady-state amplitude",
         f"{sine.max_abs():.4f} / {sine.amplitude(last=STEADY_WINDOW):.4f}"],
    ]  # fmt: skip


def _identification(res: RohrsResults) -> str:
    ident = res.identification
    best, sg = ident.ranking[0], ident.summary.small_gain
    orders = ", ".join(f"({n},{m})" for n, m in ID_ORDERS)
    return (
        'The paper says Go was "obtained from the input and output data" without giving either. '
        f"Here G is excited by a PRBS of amplitude 1 and clock period {TC} s for {T_ID:g} s, "
        f"sampled every {DT_ID} s (a PRBS of clock T_c has a flat spectrum to within 3 dB up to "
        f"about {PRBS_FLAT_BAND}/T_c = {PRBS_FLAT_BAND / TC:.0f} rad/s, which covers the band "
        f"where Gp must match G: up to the filter bandwidth 1/eps = {1 / EPS:g} rad/s). White "
        f"noise of {100 * NOISE_REL:g} % of the output's standard deviation is added. SRIVC "
        f"(first order, ZOH) gives {ident.model} (fit {ident.fit_percent:.1f} %, "
        f"standard deviations of [a1, b0]: {', '.join(f'{x:.2g}' for x in ident.std)}), against "
        f"the paper's Go = {primary_model()}. BIC over the orders {orders} prefers "
        f"({best.n},{best.m}); G has {res.G.order} poles and no zeros. With the identified "
        f"first-order Gp and the same Q, the small-gain peak is {sg.peak:.4f} at "
        f"{sg.omega:.3g} rad/s and the loop is "
        f"{'stable' if ident.summary.stability.stable else 'UNSTABLE'}."
    )


def _noticed(res: RohrsResults) -> list[str]:
    sm = res.summary
    st, m, b = sm.stability, sm.margins, bound(sm)
    return [
        "The loop is stable but lightly damped: the dominant closed-loop pair has damping "
        f"ratio {_damping(st.poles):.3f}, and the phase margin is {m.phase_margin:.1f} deg. An "
        f"extra input delay of only {1000 * m.delay_margin:.0f} ms would destabilise it; the "
        "paper does not discuss the delay robustness of this example.",
        f"||P||_L1 = {b.P_L1:.3f} makes Theorem 3's bound conservative by a factor of about "
        f"{b.bound(1.0) / max(sm.step.max_abs(), 1e-300):.0f} for the step.",
    ]


def _damping(poles: Any) -> float:
    p = np.asarray(poles)
    osc = p[np.abs(p.imag) > 1e-9]
    if osc.size == 0:
        return 1.0
    dom = osc[np.argmax(osc.real)]
    return float(-dom.real / abs(dom))


def figures(res: RohrsResults) -> dict[str, Figure]:
    """``fig2`` (the Theorem 2 magnitudes) and ``fig3`` (tracking), keyed by file stem.

    Parameters
    ----------
    res : RohrsResults
        The computed example.

    Returns
    -------
    dict of str to Figure
        ``fig2``, ``fig3`` and one comparison figure per motivation scenario.
    """
    sm = res.summary
    fig2 = plot_magnitudes(
        res.omega,
        {
            "$|1 - G G_p^{-1}|$": res.one_minus_ratio,
            "$|Q|$": res.q_mag,
            "$|(1 - G G_p^{-1}) Q|$": res.h_mag,
        },
        title="Rohrs' example: Fig. 2",
        marker=(sm.small_gain.omega, sm.small_gain.peak),
    )
    fig3 = plot_tracking(
        [("step: yd = 1(t - 1)", sm.step), ("sine: yd = sin(t), t >= 1", sm.sine)],
        title="Rohrs' example: Fig. 3 (r = yd/(s+1))",
    )
    out = {"fig2": fig2, "fig3": fig3}
    for name in res.motivation["aodi"]:
        out[name] = plot_comparison({c: runs[name] for c, runs in res.motivation.items()}, name)
    return out


def reproduce(out: Path, *, dt: float = DEFAULT_DT, progress: bool = False) -> Reproduction:
    """Compute Example A and write its figures, ``metrics.json`` and the report into *out*.

    *progress* prints a line on stderr before the computation (it takes a few seconds).
    The folder is written all at once; an error leaves nothing half-written.

    Parameters
    ----------
    out : Path
        The folder to write (``aodi reproduce rohrs --out`` gives ``OUT/rohrs``).
    dt : float, optional
        Simulation step (s) of the step and sine responses.
    progress : bool, optional
        One line on stderr before the computation.

    Returns
    -------
    Reproduction
        The results and the claims judged, as ``metrics.json`` holds them.
    """
    if progress:
        print("rohrs: computing ...", file=sys.stderr)
    res = compute(dt=dt)
    rep = Reproduction(example="rohrs", settings=model_settings(model), results=res,
                       claims=evaluate(res))  # fmt: skip

    write_reproduction(out, rep, figures(res), document(rep), dpi=120)
    return rep
