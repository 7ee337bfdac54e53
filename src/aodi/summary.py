"""One call that runs the paper's three theorems and the standard responses on a loop.

:func:`summarize` is what ``aodi analyze`` and the reproductions report:
Theorem 2 (small gain), Theorem 1 (exact verdict and margins), Theorem 3
(``||P||_L1``, only where the loop is stable) and the step and sine
responses to ``r = yd / (s + 1)``. :func:`summary_json` gives the JSON
sections ``small_gain``, ``closed_loop``, ``error_bound`` and ``responses``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .analysis import (
    Margins,
    SmallGainResult,
    StabilityVerdict,
    TrackingBound,
    closed_loop_stability,
    small_gain,
    stability_margins,
    tracking_error_bound,
)
from .analysis.curves import LoopCurves, loop_curves
from .controller import AODIDesign
from .loop import ClosedLoop, Plant
from .reporting import small_gain_json, stability_json
from .signals import DEFAULT_DT, filtered_sine, filtered_step, time_grid
from .simulation import SimulationResult, simulate

__all__ = ["STEADY_WINDOW", "LoopSummary", "summarize", "summary_json"]

#: The sine's steady-state amplitude is measured over this final window (one period of sin t).
STEADY_WINDOW = 2 * np.pi


@dataclass(frozen=True)
class LoopSummary:
    """Theorem verdicts and responses of one loop."""

    loop: ClosedLoop
    small_gain: SmallGainResult
    stability: StabilityVerdict
    margins: Margins
    bound: TrackingBound | None
    step: SimulationResult
    sine: SimulationResult
    t_final: float
    curves: LoopCurves

    @property
    def design(self) -> AODIDesign:
        return self.loop.design

    @property
    def G(self) -> Plant:
        return self.loop.G

    def bound_holds(self) -> bool | None:
        """Whether every simulated ``||e||_inf`` respects Theorem 3 (None without a bound)."""
        if self.bound is None:
            return None
        return all(
            sim.max_abs_error() <= self.bound.bound(float(np.max(np.abs(sim.r))))
            for sim in (self.step, self.sine)
            if not sim.diverged
        )


def summarize(
    design: AODIDesign,
    G: Plant,
    *,
    t_final: float = 20.0,
    dt: float = DEFAULT_DT,
    reference_start: float = 1.0,
) -> LoopSummary:
    """Run Theorems 1-3 and the step and sine responses for *design* around *G*."""
    loop = ClosedLoop(design, G)
    sg = small_gain(design, G)
    verdict = closed_loop_stability(loop)
    margins = stability_margins(loop)
    bound = tracking_error_bound(loop) if verdict.stable else None
    t = time_grid(t_final, dt)
    step = simulate(loop, t, filtered_step(reference_start))
    sine = simulate(loop, t, filtered_sine(reference_start))
    curves = loop_curves(loop)
    return LoopSummary(loop, sg, verdict, margins, bound, step, sine, float(t[-1]), curves)


def _response_json(sim: SimulationResult, kind: str) -> dict[str, Any]:
    if sim.diverged:
        base: dict[str, Any] = {"diverged": True, "diverged_at": float(sim.t[-1])}
        if kind == "step":
            return {"max_abs_error": None, "final_abs_error": None, **base}
        return {"max_abs_error": None, "steady_state_amplitude": None, **base}
    if kind == "step":
        return {
            "max_abs_error": sim.max_abs_error(),
            "final_abs_error": sim.final_abs_error(),
            "diverged": False,
        }
    return {
        "max_abs_error": sim.max_abs_error(),
        "steady_state_amplitude": sim.amplitude(last=STEADY_WINDOW),
        "steady_state_window": STEADY_WINDOW,
        "diverged": False,
    }


def summary_json(s: LoopSummary) -> dict[str, Any]:
    """The JSON sections ``small_gain``, ``closed_loop``, ``error_bound``, ``responses``."""
    if s.bound is None:
        bound: dict[str, Any] = {
            "P_L1": None,
            "note": "the closed loop is unstable: ||P||_L1 is infinite and Theorem 3 gives "
            "no bound",
        }
    else:
        bound = {
            "P_L1": s.bound.P_L1,
            "accuracy": s.bound.tail_bound,
            "P_dc": s.bound.P_dc,
            "constant_error_vanishes": s.bound.constant_error_vanishes,
            "simulated_errors_within_bound": s.bound_holds(),
        }
    return {
        "small_gain": small_gain_json(s.small_gain),
        "closed_loop": stability_json(s.stability, s.margins),
        "error_bound": bound,
        "responses": {
            "t_final": s.t_final,
            "dt": s.step.dt,
            "reference": "r = yd/(s+1), yd = 1(t - t0) or sin(t) for t >= t0",
            "step": _response_json(s.step, "step"),
            "sine": _response_json(s.sine, "sine"),
        },
    }
