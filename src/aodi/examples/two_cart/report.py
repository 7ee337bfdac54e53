"""Example B's views: ``metrics.json``, the report (Markdown and HTML) and the figures.

Every number comes from the :class:`~.compute.TwoCartResults` or from a named
parameter in :mod:`~aodi.examples.two_cart.model`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, cast

from ...noise import stationary_variance
from ...report.document import Document
from ...report.plotting import plot_magnitudes, plot_tracking
from ...response import STEADY_WINDOW, TimeResponse
from ...signals import DEFAULT_DT
from ...summary import LoopSummary
from ...tuning import filter_bandwidth
from ..claims import Reproduction, claims_table, model_settings, write_reproduction
from . import model
from .claims import evaluate
from .compute import TwoCartResults, compute
from .model import (
    EPS,
    GAIN,
    NOISE_SEED,
    NOISE_SKIP,
    NOISE_T,
    NOMINAL,
    PADE_CHECK_ORDER,
    REFERENCE_START,
    T_FINAL,
    TAU,
    TUNE_EPS_RANGE,
    TUNE_MARGIN,
    TUNE_ORDERS,
    XI_GAIN,
    XI_POLE,
    N,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["document", "figures", "reproduce"]

TITLE = "The two-cart example (Quan & Cai 2012, Sec. IV.B), reproduced by aodi"


def document(rep: Reproduction) -> Document:
    """The report: models, method, cases, claims, tuning, what was noticed, figures.

    Parameters
    ----------
    rep : Reproduction
        The two carts computed (:class:`TwoCartResults`: the four cases, the tuning) and
        the paper's claims judged.

    Returns
    -------
    Document
        The sections, in the order above.
    """
    res = cast(TwoCartResults, rep.results)  # a Reproduction of this example holds its results
    doc = Document(TITLE)
    doc.heading("Models")
    doc.bullets(_models(res))
    doc.heading("How the numbers were computed")
    doc.bullets(_method(res))
    doc.heading("Cases")
    doc.table(
        ["case", "loop (Theorem 1)", "G stable", "small gain (Thm 2)", "delay margin (s)",
         "P_L1", "step max|e|", "sine amplitude", "noise RMS e"],
        _case_rows(res),
    )  # fmt: skip
    doc.heading("The paper's claims")
    claims_table(doc, rep.claims, "paper, Sec. IV.B")
    doc.heading("Tuning (Remark 5, aodi tune)")
    doc.paragraph(_tuning(res))
    doc.heading("Beyond the paper: the actuator delay in Gp")
    doc.paragraph(
        "Not in the paper, whose Theorem 1 needs a delay-free, minimum-phase Gp. With the "
        f"{TAU:g} s actuator delay put into the internal model, Gp e^(-{TAU:g} s) (the IMC "
        "generalisation of Theorems 1-3; the carts' delay acts inside their state feedback, "
        "so the model is still not exact), the same tuning (both delayed carts, delay margin "
        f">= {TUNE_MARGIN} s) reaches the bandwidth below. The paper's own claims above keep "
        "the paper's delay-free Gp and their verdicts."
    )
    doc.table(["internal model", "eps", "N", "bandwidth (rad/s)", "delay margins (s)",
               "step max|e| (nominal, perturbed)", "sine amplitude of e (nominal, perturbed)"],
              _beyond_rows(res))  # fmt: skip
    doc.paragraph(_beyond_text(res))
    doc.heading("Noticed")
    doc.bullets(_noticed(res))
    doc.heading("Figures")
    doc.figure("fig5.png", "|F|, |G|, |Gp| and |(1 - G Gp^-1) Q| with and without the delay "
                           "(the paper's Fig. 5)")  # fmt: skip
    doc.figure("fig6.png", f"Tracking with the {TAU:g} s delay, nominal and perturbed carts "
                           "(the paper's Fig. 6)")  # fmt: skip
    doc.figure("fig7.png", "Tracking with the tuned filter (Remark 5)")
    doc.figure("fig8.png", "Beyond the paper: tracking with the delay in Gp and its tuned filter")
    return doc


def _models(res: TwoCartResults) -> list[str]:
    mc = res.model_check
    return [
        "Carts from Newton's law (states x1, x2, x1', x2'; force v on cart 1, disturbance xi "
        f"on cart 2; y = x2). k2 = {NOMINAL.k2:g}, not the printed 0.15: with the printed list "
        f"the largest real part of eig(A) is {mc.printed_open_loop_max_real_part:.4f}, not the "
        f"printed -0.0369, and G(s) does not come out; with k2 = {NOMINAL.k2:g} both do "
        f"(claims B1, B3): G(s) = {mc.G}.",
        f"State feedback v = K x + u, K = {list(GAIN)}. The actuator delays the whole force by "
        f"tau = {TAU:g} s, so the feedback acts through the delay: x' = A x + b v(t - tau). G "
        "with the delay is therefore not G0 e^(-s tau); it is handled exactly as a system with "
        "an internal delay.",
        f"Gp = {res.design.Gp}, Q = 1/({EPS:g} s + 1)^{N}.",
        f"r = yd/(s+1), yd a unit step or sin t from t = {REFERENCE_START:g} s, 0 to "
        f"{T_FINAL:g} s.",
        f"Noise: xi = {XI_GAIN:g}/(s+{XI_POLE:g}) eps, unit-intensity white eps, exact "
        f"discretisation (variance {stationary_variance(XI_GAIN, XI_POLE):g} at any step), seed "
        f"{NOISE_SEED}; RMS of e with r = 0 over {NOISE_SKIP:g}-{NOISE_T:g} s.",
    ]


def _method(res: TwoCartResults) -> list[str]:
    dt = res.cases["nominal_delay"].summary.step.dt
    return [
        "Theorem 1: eigenvalues (delay-free) or the argument principle on the exact "
        "characteristic function with exp(-s tau) (delay), cross-checked with a "
        f"{PADE_CHECK_ORDER}th-order Pade approximation and by simulation.",
        "Theorem 2: sup of |(1 - G Gp^-1) Q| with G's exact frequency response (delay inside).",
        "Margins of L = C G, exact frequency response; L1 norms by matrix exponentials "
        "(delay-free) or the total variation of the step response simulated with the exact "
        "delay (delay).",
        f"Responses: exact discretisation, method of steps for the delay, dt = {dt:g} s.",
    ]


def _case_rows(res: TwoCartResults) -> list[list[str]]:
    rows: list[list[str]] = []
    for name, cr in res.cases.items():
        s = cr.summary
        st = s.stability
        amp = "diverged" if s.sine.diverged else f"{s.sine.amplitude(last=STEADY_WINDOW):.4f}"
        rows.append([
            name,
            "stable" if st.stable else f"UNSTABLE ({st.unstable_poles} RHP)",
            "yes" if cr.plant_stable else "no",
            f"{s.small_gain.peak:.4f} @ {s.small_gain.omega:.3g}",
            f"{s.delay_margin:.4f}",
            f"{s.bound.P_L1:.3f}" if s.bound else "inf",
            "diverged" if s.step.diverged else f"{s.step.max_abs():.4f}",
            amp,
            f"{cr.noise_rms:.4f}" if cr.noise_rms is not None else "-",
        ])  # fmt: skip
    return rows


def _tuning(res: TwoCartResults) -> str:
    t = res.tuned
    lo, hi = TUNE_EPS_RANGE
    return (
        "Widest filter bandwidth such that the nominal and the perturbed carts, both with the "
        f"{TAU:g} s delay, keep a delay margin of at least {TUNE_MARGIN} s; N in "
        f"{set(TUNE_ORDERS)}, eps scanned over [{lo:g}, {hi:g}] and refined by bisection: "
        f"eps = {t.eps:.4f}, N = {t.N} (bandwidth {t.bandwidth:.2f} rad/s; the paper's "
        f"eps = {EPS:g}, N = {N} has bandwidth {filter_bandwidth(EPS, N):.2f} rad/s but "
        "destabilises the perturbed carts). Delay margins with the tuned filter: "
        f"{', '.join(f'{c.margin:.4f} s' for c in t.checks)}. fig7.png shows the tuned loop's "
        "responses."
    )


def _errors(summaries: Mapping[str, LoopSummary]) -> tuple[str, str]:
    """Step max|e| and the sine's steady amplitude of e, nominal then perturbed."""
    step, sine = [], []
    for carts in ("nominal", "perturbed"):
        s = summaries[f"{carts}_delay"]
        step.append("diverged" if s.step.diverged else f"{s.step.max_abs():.4f}")
        sine.append("diverged" if s.sine.diverged else
                    f"{s.sine.amplitude(last=STEADY_WINDOW):.4f}")  # fmt: skip
    return ", ".join(step), ", ".join(sine)


def _beyond_rows(res: TwoCartResults) -> list[list[str]]:
    rows = []
    for label, t, sums in (("Gp (the paper's form)", res.tuned, res.tuned_summaries),
                           (f"Gp e^(-{TAU:g} s)", res.tuned_delay_in_gp,
                            res.tuned_delay_in_gp_summaries)):  # fmt: skip
        step, sine = _errors(sums)
        rows.append([label, f"{t.eps:.4f}", str(t.N), f"{t.bandwidth:.2f}",
                     ", ".join(f"{c.margin:.4f}" for c in t.checks), step, sine])  # fmt: skip
    return rows


def _beyond_text(res: TwoCartResults) -> str:
    a, b = res.tuned, res.tuned_delay_in_gp
    amp = {}
    for key, sums in (("paper", res.tuned_summaries), ("imc", res.tuned_delay_in_gp_summaries)):
        s = sums["nominal_delay"].sine
        amp[key] = None if s.diverged else s.amplitude(last=STEADY_WINDOW)
    gain = (f"; the nominal sine's error amplitude goes from {amp['paper']:.4f} to "
            f"{amp['imc']:.4f} ({amp['paper'] / amp['imc']:.1f}x smaller)"
            if amp["paper"] and amp["imc"] else "")  # fmt: skip
    # the dead time itself: y -> e^(-j w tau) r at best, so |e| >= |1 - e^(-j w tau)| |r|,
    # with |r| = 1/sqrt(2) for yd = sin t through 1/(s + 1), at w = 1 rad/s
    floor = 2.0 * math.sin(TAU / 2.0) / math.sqrt(2.0)
    return (f"Modelling the delay raises the widest admissible bandwidth from "
            f"{a.bandwidth:.2f} to {b.bandwidth:.2f} rad/s ({b.bandwidth / a.bandwidth:.1f}x)"
            f"{gain}. Tracking gains less than the bandwidth because the delay stays: at "
            f"best y = e^(-{TAU:g} s) r, an error amplitude of |1 - e^(-j {TAU:g})| |r| = "
            f"{floor:.4f} on this sine. fig8.png shows the tuned loop with the delay in "
            "Gp.")  # fmt: skip


def _noticed(res: TwoCartResults) -> list[str]:
    return [
        "The perturbed carts are unstable under the paper's state feedback (a real pole at "
        f"{res.model_check.perturbed_max_pole:+.4f}), so the AOD-DI loop must stabilise them; "
        "it does without the delay, and the window of eps that does it with the delay is "
        "narrow (see aodi tune).",
        'The paper\'s "unmodelled high-frequency gain" is never specified and is not modelled.',
    ]


def _delayed_panels(
    summaries: Mapping[str, LoopSummary], letters: str
) -> list[tuple[str, TimeResponse]]:
    """Step then sine, nominal then perturbed, both with the delay; panels labelled (a)..."""
    panels = [(f"{kind}, {carts}, delay", getattr(summaries[f"{carts}_delay"], kind))
              for kind in ("step", "sine") for carts in ("nominal", "perturbed")]  # fmt: skip
    if letters:
        panels = [(f"({k}) {label}", run) for k, (label, run) in zip(letters, panels, strict=True)]
    return panels


def figures(res: TwoCartResults) -> dict[str, Figure]:
    """``fig5`` (magnitudes), ``fig6`` (tracking with the delay), ``fig7`` (tuned filter),
    ``fig8`` (beyond the paper: the delay in Gp, tuned).

    Parameters
    ----------
    res : TwoCartResults
        The computed example.

    Returns
    -------
    dict of str to Figure
        ``fig5`` to ``fig8``.
    """
    sg0 = res.cases["nominal_no_delay"].summary.small_gain
    fig5 = plot_magnitudes(
        res.omega,
        {
            "$|F|$": res.curves["F"],
            "$|G|$": res.curves["G"],
            "$|G_p|$": res.curves["Gp"],
            "$|(1 - G G_p^{-1}) Q|$": res.curves["H"],
            "$|(1 - G G_p^{-1}) Q|$, delay in $G$": res.curves["H_delay"],
        },
        title=f"Two carts: Fig. 5 (nominal, k2 = {NOMINAL.k2:g})",
        marker=(sg0.omega, sg0.peak),
    )
    fig6 = plot_tracking(
        _delayed_panels({name: cr.summary for name, cr in res.cases.items()}, "abcd"),
        title=f"Two carts: Fig. 6 (tau = {TAU:g} s, eps = {EPS:g}, N = {N})",
    )
    fig7 = plot_tracking(
        _delayed_panels(res.tuned_summaries, ""),
        title=f"Two carts, tuned filter: eps = {res.tuned.eps:.4f}, N = {res.tuned.N}",
    )
    fig8 = plot_tracking(
        _delayed_panels(res.tuned_delay_in_gp_summaries, ""),
        title=f"Two carts, beyond the paper: Gp e^(-{TAU:g} s), eps = "
        f"{res.tuned_delay_in_gp.eps:.4f}, N = {res.tuned_delay_in_gp.N}",
    )
    return {"fig5": fig5, "fig6": fig6, "fig7": fig7, "fig8": fig8}


def reproduce(out: Path, *, dt: float = DEFAULT_DT, progress: bool = False) -> Reproduction:
    """Compute Example B and write its figures, ``metrics.json`` and the report into *out*.

    The folder is written all at once; an error leaves nothing half-written.

    Parameters
    ----------
    out : Path
        The folder to write (``OUT/two-cart`` for ``aodi reproduce two-cart``).
    dt : float, optional
        Simulation step (s) of every case's responses.
    progress : bool, optional
        Progress bars on stderr (the cases, the tuning).

    Returns
    -------
    Reproduction
        The four cases, the tuning and the claims judged (``metrics.json``).
    """
    res = compute(dt=dt, progress=progress)
    rep = Reproduction(example="two-cart", settings=model_settings(model), results=res,
                       claims=evaluate(res))  # fmt: skip

    write_reproduction(out, rep, figures(res), document(rep), dpi=110)
    return rep
