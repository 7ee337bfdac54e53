"""Rohrs' example against the baselines (``aodi compare rohrs``) and the paper's motivation."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ...baselines.compare import (
    SCENARIOS,
    SWEEP_HORIZON,
    Comparison,
    adaptive_delay_tolerances,
    adaptive_run,
    delay_margin,
    linear_baselines,
    loop_run,
)
from ...baselines.l1 import L1Adaptive
from ...baselines.mrac import MRAC
from ...controller import AODIDesign
from ...loop import ClosedLoop, Loop
from ...response import TimeResponse
from . import model as rohrs

__all__ = ["compare_rohrs", "rohrs_motivation"]


def rohrs_motivation(*, dt: float = 1e-3) -> dict[str, dict[str, TimeResponse]]:
    """AOD-DI and MRAC on Rohrs' two scenarios only (the paper's motivation, for its report).

    Parameters
    ----------
    dt : float, optional
        Output step (s).

    Returns
    -------
    dict
        ``{"aodi" | "mrac": {"rohrs_sine" | "rohrs_disturbed": TimeResponse}}``.
    """
    loop = ClosedLoop(AODIDesign.from_eps(rohrs.primary_model(), rohrs.EPS), rohrs.plant())
    names = ("rohrs_sine", "rohrs_disturbed")
    return {"aodi": {n: loop_run(loop, n, dt) for n in names},
            "mrac": {n: adaptive_run(MRAC(), rohrs.plant(), n, dt) for n in names}}  # fmt: skip


def compare_rohrs(*, dt: float = 1e-3) -> Comparison:
    """AOD-DI, MRAC, L1 adaptive, PID, DOB and ADRC on Rohrs' plant (see the module docstring).

    Parameters
    ----------
    dt : float, optional
        Output step of the runs (s).

    Returns
    -------
    Comparison
        The runs.
    """
    design = AODIDesign.from_eps(rohrs.primary_model(), rohrs.EPS)
    law = MRAC()
    G = rohrs.plant()
    params: dict[str, dict[str, Any]] = {
        "aodi": {"Gp": "1.76/(s + 0.8761)", "eps": rohrs.EPS, "N": 1},
        "mrac": {**law.parameters(), "reference_model": "3/(s + 3)",
                 "adaptation": "k_r' = -gamma e r, k_y' = -gamma e y"},
    }  # fmt: skip
    loops: dict[str, Loop] = {"aodi": ClosedLoop(design, G)}
    runs = {"aodi": {n: loop_run(loops["aodi"], n, dt) for n in SCENARIOS},
            "mrac": {n: adaptive_run(law, G, n, dt) for n in SCENARIOS}}  # fmt: skip
    l1 = L1Adaptive(omega=1.0 / rohrs.EPS)
    params["l1"] = dict(l1.parameters())
    runs["l1"] = {n: adaptive_run(l1, G, n, dt) for n in SCENARIOS}
    for ctrl in linear_baselines(design):
        params[ctrl.name] = dict(ctrl.parameters)
        loops[ctrl.name] = Loop(ctrl, G)
        runs[ctrl.name] = {n: loop_run(loops[ctrl.name], n, dt) for n in SCENARIOS}
    margins: dict[str, float | None] = {n: delay_margin(loop) for n, loop in loops.items()}
    margins.update(adaptive_delay_tolerances(G, dt=dt))
    for name in ("mrac", "l1"):
        params[name]["delay_margin_method"] = (
            f"simulation: bounded for {SWEEP_HORIZON:g} s under a unit step (bisection)"
        )
    for name in loops:
        params[name]["delay_margin_method"] = "exact (gain crossovers of the loop)"
    order = ["aodi", "mrac", "l1", *(n for n in loops if n != "aodi")]
    out_params: dict[str, Mapping[str, Any]] = {n: params[n] for n in order}
    return Comparison(example="rohrs", parameters=out_params,
                      runs={n: runs[n] for n in order}, delay_margins=margins)  # fmt: skip
