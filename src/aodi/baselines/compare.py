"""AOD-DI beside a baseline on the same scenarios: the runs, computed once.

Rohrs' example (:func:`aodi.examples.rohrs.compare.compare_rohrs`): AOD-DI (the
paper's Gp and Q), MRAC in Rohrs' setting (:mod:`.mrac`, integrated as the
nonlinear system it is) and the linear baselines of :mod:`.linear` tuned from
Gp at AOD-DI's bandwidth, on

* ``step``, ``sine``: the paper's references ``yd/(s + 1)`` from ``t = 1`` s, 0-20 s;
* ``rohrs_sine``: ``r = 0.3 + 1.85 sin(16.1 t)``, 0-60 s (Rohrs' excitation);
* ``rohrs_disturbed``: ``r = 2`` with the output disturbance ``0.5 sin(16.1 t)``, 0-120 s.

Every linear controller (AOD-DI among them) is a :class:`~aodi.loop.Loop`
around the plant: the same exact simulation (:func:`aodi.simulation.simulate`)
and the same exact verdict and delay margin (:mod:`aodi.analysis`) serve all
of them, so the comparison is like for like.

A run whose ``|y|`` passes :data:`THRESHOLD` counts as diverged and stops there.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..analysis import closed_loop_stability, stability_margins
from ..controller import AODIDesign, Controller
from ..loop import ClosedLoop, Loop
from ..models import TransferFunction
from ..response import TimeResponse
from ..signals import Signal, constant, filtered_sine, filtered_step, sinusoid, time_grid
from ..simulation import simulate
from ..system import System
from ..tuning import filter_bandwidth
from .l1 import L1Adaptive, simulate_l1
from .linear import adrc, dob
from .mrac import MRAC, simulate_mrac
from .simc import simc, simc_applies

__all__ = [
    "SCENARIOS",
    "THRESHOLD",
    "Comparison",
    "Scenario",
    "adaptive_delay_tolerances",
    "adaptive_run",
    "compare_loop",
    "cut",
    "delay_margin",
    "delay_tolerance",
    "linear_baselines",
    "linear_left_out",
    "loop_response",
    "loop_run",
    "not_applicable",
    "scenario_signals",
]

#: ``|y|`` beyond which a run counts as diverged (it stops there).
THRESHOLD = 1e3
FloatArray = NDArray[np.float64]


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A reference (and an output disturbance) over a horizon.

    Attributes
    ----------
    horizon : float
        The run's length (s).
    r : Signal
        The reference (vectorised).
    d : Signal or None
        The output disturbance.
    """

    horizon: float
    r: Signal
    d: Signal | None = None


#: The named scenarios of the comparisons.
SCENARIOS: dict[str, Scenario] = {
    "step": Scenario(horizon=20.0, r=filtered_step(1.0)),
    "sine": Scenario(horizon=20.0, r=filtered_sine(1.0)),
    "rohrs_sine": Scenario(horizon=60.0, r=sinusoid(1.85, 16.1, 0.3)),
    "rohrs_disturbed": Scenario(horizon=120.0, r=constant(2.0), d=sinusoid(0.5, 16.1)),
}


@dataclass(frozen=True, kw_only=True)
class Comparison:
    """Every controller on every scenario of one example.

    Attributes
    ----------
    example : str
        The example's name.
    parameters : dict
        Per controller, its parameters.
    runs : dict
        Per controller, per scenario, the :class:`~aodi.response.TimeResponse`.
    delay_margins : dict
        Per controller, the extra input delay its loop with the nominal plant tolerates
        (exact for the linear ones; None where not computed).
    left_out : dict
        Per controller not run, ``{"applicable": False, "reason": ...}``: why its
        theory or its rule does not apply to this plant.
    threshold : float
        ``|y|`` beyond which a run counted as diverged.
    """

    example: str
    parameters: Mapping[str, Mapping[str, Any]]
    runs: Mapping[str, Mapping[str, TimeResponse]]
    delay_margins: Mapping[str, float | None]
    left_out: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    threshold: float = THRESHOLD


def cut(res: TimeResponse) -> TimeResponse:
    """The response cut where ``|y|`` first passes :data:`THRESHOLD` (then it diverged).

    Parameters
    ----------
    res : TimeResponse
        The run.

    Returns
    -------
    TimeResponse
        The run up to that sample.
    """
    bad = np.flatnonzero(np.abs(res.y) > THRESHOLD)
    if bad.size == 0:
        return res
    k = int(bad[0]) + 1
    keep = {n: v[:k] for n, v in res.signals.items()}
    return TimeResponse(t=res.t[:k], signals=keep, diverged=True, dt=res.dt)


def scenario_signals(name: str, dt: float) -> tuple[FloatArray, Signal, Signal | None]:
    """Scenario *name*'s grid and signals.

    Parameters
    ----------
    name : str
        A key of :data:`SCENARIOS`.
    dt : float
        Step (s).

    Returns
    -------
    (ndarray, Signal, Signal or None)
        ``t``, ``r`` and ``d``.
    """
    sc = SCENARIOS[name]
    return time_grid(sc.horizon, dt), sc.r, sc.d


def loop_response(
    loop: Loop, t: FloatArray, r: Signal | FloatArray, d: Signal | FloatArray | None = None
) -> TimeResponse:
    """A linear loop's exact response (delays included), cut at :data:`THRESHOLD`.

    The simulation itself runs until a value is no longer finite, so that every
    controller is cut by the same rule, on ``|y|``.

    Parameters
    ----------
    loop : Loop
        AOD-DI, a baseline or any controller around the plant.
    t : ndarray
        The grid.
    r, d : Signal or ndarray
        The reference and an optional output disturbance.

    Returns
    -------
    TimeResponse
        The run.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return cut(simulate(loop, t, r, d, divergence_limit=math.inf))


def loop_run(loop: Loop, name: str, dt: float) -> TimeResponse:
    """A linear loop on scenario *name* (:func:`loop_response`).

    Parameters
    ----------
    loop : Loop
        Any controller around its plant.
    name : str
        The scenario (``step``, ``sine``, ...: a key of :data:`SCENARIOS`).
    dt : float
        The simulation's step (s).

    Returns
    -------
    TimeResponse
        The run, cut at :data:`THRESHOLD`.
    """
    return loop_response(loop, *scenario_signals(name, dt))


def adaptive_run(law: L1Adaptive | MRAC, G: TransferFunction, name: str, dt: float) -> TimeResponse:
    """An adaptive controller (L1 or MRAC, each its own nonlinear simulator) on scenario *name*.

    Parameters
    ----------
    law : L1Adaptive or MRAC
        The adaptive law and its parameters (:func:`~aodi.baselines.l1.simulate_l1` or
        :func:`~aodi.baselines.mrac.simulate_mrac` runs it).
    G : TransferFunction
        The plant.
    name : str
        A key of :data:`SCENARIOS`.
    dt : float
        Output step (s).

    Returns
    -------
    TimeResponse
        The run, cut at :data:`THRESHOLD`.
    """
    signals = scenario_signals(name, dt)
    if isinstance(law, L1Adaptive):
        return cut(simulate_l1(law, G, *signals, limit=THRESHOLD))
    return cut(simulate_mrac(law, G, *signals, limit=THRESHOLD))


def delay_margin(loop: Loop) -> float:
    """The extra input delay the loop tolerates: its exact delay margin, 0 if unstable.

    Parameters
    ----------
    loop : Loop
        Any SISO loop.

    Returns
    -------
    float
        The margin (s); ``inf`` without a gain crossover.
    """
    if not closed_loop_stability(loop).stable:
        return 0.0
    return stability_margins(loop).delay_margin


def not_applicable(reason: str) -> dict[str, Any]:
    """The ``left_out`` entry of a controller whose theory does not apply.

    Parameters
    ----------
    reason : str
        Why.

    Returns
    -------
    dict
        ``{"applicable": False, "reason": reason}``.
    """
    return {"applicable": False, "reason": reason}


#: Why MRAC is run on Rohrs' plant only.
MRAC_SCOPE = ("MRAC here is Rohrs' law (reference model 3/(s + 3), the two gains k_r, k_y), "
              "whose matching conditions need a plant of relative degree one with a known "
              "sign of its high-frequency gain")  # fmt: skip


def linear_left_out(design: AODIDesign) -> dict[str, dict[str, Any]]:
    """The linear baselines whose rule does not take this ``Gp``, and why.

    Parameters
    ----------
    design : AODIDesign
        The AOD-DI design.

    Returns
    -------
    dict
        Name -> :func:`not_applicable` entry (empty when all apply).
    """
    out: dict[str, dict[str, Any]] = {}
    if not simc_applies(design.Gp):
        out["pid"] = not_applicable(
            "the SIMC half rule here takes real poles (and at most one integrator) only; "
            "Gp has complex poles or a zero outside its rules"
        )
    if not design.factorisation.is_trivial:
        what = "a dead time" if design.delay else "a right-half-plane zero"
        out["dob"] = not_applicable(
            f"the disturbance observer inverts Gp (Q Gp^-1 y), which {what} in Gp forbids; "
            "its delay-compensating variants are not built here"
        )
        out["adrc"] = not_applicable(
            f"linear ADRC's extended state observer is built from Gp's order and gain, "
            f"without {what}; its variants for one are not built here"
        )
    return out


def linear_baselines(design: AODIDesign) -> list[Controller]:
    """PID (where SIMC applies), DOB and ADRC, tuned from Gp at AOD-DI's bandwidth.

    Parameters
    ----------
    design : AODIDesign
        The AOD-DI design whose Gp, Q and bandwidth the baselines use.

    Returns
    -------
    list of Controller
        The controllers; those :func:`linear_left_out` names are left out.
    """
    left = linear_left_out(design)
    out = []
    if "pid" not in left:
        out.append(simc(design.Gp, tau_c=_eps(design), form="PID"))
    if "dob" not in left:
        out.append(dob(design))
    if "adrc" not in left:
        out.append(adrc(design.Gp, filter_bandwidth(_eps(design), design.Q.order)))
    return out


def _eps(design: AODIDesign) -> float:
    """The filter's eps, from Q = 1/(eps s + 1)^N."""
    q = design.Q
    return float(abs(q.poles()[0]) ** -1)


def compare_loop(
    name: str, design: AODIDesign, G: System, *, t_final: float = 20.0, dt: float = 1e-3,
    reference_start: float = 1.0,
) -> Comparison:  # fmt: skip
    """AOD-DI and the linear baselines tuned from its Gp, on the paper's references.

    For a user's own loop (``aodi compare CONFIG.toml``): scenarios ``step`` and ``sine``
    (``yd/(s + 1)`` from *reference_start*), the plant's delay exact.

    Parameters
    ----------
    name : str
        The comparison's name (the file).
    design : AODIDesign
        AOD-DI.
    G : System
        The true plant.
    t_final, dt, reference_start : float, optional
        Horizon, step and the references' start (s).

    Returns
    -------
    Comparison
        The runs and the delay margins.
    """
    t = time_grid(t_final, dt)
    refs = {"step": filtered_step(reference_start), "sine": filtered_sine(reference_start)}
    loops: dict[str, Loop] = {"aodi": ClosedLoop(design, G)}
    params: dict[str, Mapping[str, Any]] = {"aodi": {"Gp": "the file's", "Q": "the file's"}}
    for c in linear_baselines(design):
        loops[c.name], params[c.name] = Loop(c, G), c.parameters
    runs = {n: {s: loop_response(loop, t, r) for s, r in refs.items()} for n, loop in loops.items()}
    margins: dict[str, float | None] = {n: delay_margin(loop) for n, loop in loops.items()}
    left = {"mrac": not_applicable(f"{MRAC_SCOPE}; it is run on Rohrs' plant only"),
            "l1": not_applicable("L1 adaptive control is run on the examples only, where its "
                                 "parameters are chosen for the plant")}  # fmt: skip
    left.update(linear_left_out(design))
    return Comparison(example=name, parameters=params, runs=runs, delay_margins=margins,
                      left_out=left)  # fmt: skip


#: The delay sweep of the nonlinear baselines: a unit step for this long must stay bounded.
SWEEP_HORIZON = 30.0


def delay_tolerance(
    bounded: Callable[[float], bool], *, hi: float = 0.5, tol: float = 2e-3
) -> float:
    """The largest extra input delay for which *bounded* holds, by bisection to *tol*.

    For the nonlinear baselines, whose loops have no exact margin: *bounded(tau)*
    simulates the loop with ``tau`` more delay and says whether it stayed bounded. It
    assumes one transition (bounded below it, not above); ``hi`` is returned when even
    ``hi`` stays bounded.

    Parameters
    ----------
    bounded : callable
        ``tau -> bool``.
    hi : float, optional
        The largest delay tried (s).
    tol : float, optional
        Resolution (s).

    Returns
    -------
    float
        The delay (s); 0 if the loop is not bounded without extra delay.
    """
    if not bounded(0.0):
        return 0.0
    if bounded(hi):
        return hi
    good, bad = 0.0, hi
    while bad - good > tol:
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if bounded(mid) else (good, mid)
    return good


def adaptive_delay_tolerances(G: TransferFunction, *, dt: float = 1e-3,
                              tol: float = 2e-3) -> dict[str, float]:  # fmt: skip
    """MRAC's and L1's delay tolerance around *G* by simulation (:func:`delay_tolerance`).

    Parameters
    ----------
    G : TransferFunction
        The plant (its own delay kept, the extra one added).
    dt : float, optional
        Output step of the runs (s).
    tol : float, optional
        Resolution of the bisection (s).

    Returns
    -------
    dict of str to float
        ``{"mrac": ..., "l1": ...}`` in seconds.
    """
    t = time_grid(SWEEP_HORIZON, dt)
    l1, step = L1Adaptive(), constant(1.0)

    def mrac_ok(tau: float) -> bool:
        G1 = G.with_delay(G.delay + tau)
        return not simulate_mrac(MRAC(), G1, t, step, limit=THRESHOLD).diverged

    def l1_ok(tau: float) -> bool:
        return not simulate_l1(l1, G.with_delay(G.delay + tau), t, step, limit=THRESHOLD).diverged

    return {"mrac": delay_tolerance(mrac_ok, tol=tol), "l1": delay_tolerance(l1_ok, tol=tol)}
