"""AOD-DI against SIMC PI/PID on the process test batch of Åström and Hägglund (2000).

The batch (K. J. Åström and T. Hägglund, "Benchmark systems for PID control", IFAC
PID'00, Terrassa, 2000), a subset of its parameter values (:data:`BATCH`):

* ``P1`` lag and dead time ``e^(-s)/(1 + s T)``, from delay-dominant to lag-dominant;
* ``P2`` two lags and dead time ``e^(-s)/(1 + s T)^2``;
* ``P3`` multiple lags ``1/(s + 1)^n``;
* ``P4`` four lags ``1/((1 + s)(1 + a s)(1 + a^2 s)(1 + a^3 s))``;
* ``P5`` non-minimum phase ``(1 - a s)/(s + 1)^3``;
* ``P6`` integrating with dead time ``e^(-s)/s``.

Left out, and said so in :data:`LEFT_OUT`: the conditionally stable, the oscillatory
(complex poles: outside the SIMC half rule) and the heat-conduction plant (not rational).

For each plant three controllers (:data:`CONTROLLERS`), each tuned to the same maximum
sensitivity ``Ms = max |1/(1 + L)| = 1.6`` (``1/`` the exact modulus margin of
:func:`aodi.analysis.stability_margins`, the loop's delays exact) by Brent's method on
``log eps`` or ``log tau_c``:

* ``aodi_imc``: AOD-DI with ``Gp = G``, dead time and zeros in its internal model (the
  IMC generalisation, :func:`aodi.controller.factorise`), ``Q = 1/(eps s + 1)^N``;
* ``aodi_paper``: AOD-DI as the paper allows, ``Gp = Gp_i`` (delay dropped, zeros
  mirrored), the delay and the zeros left to the lumped disturbance;
* ``simc``: SIMC PI or PID (:func:`aodi.baselines.simc.simc`, Skogestad's choice of form).

Where the target cannot be reached the row says how it was tuned instead: a plant with
neither dead time nor right-half-plane zero, modelled exactly, gives AOD-DI
``S = 1 - Q``, whose peak does not depend on ``eps`` (below 1.6 for every ``N``); its
``eps`` is then set so that the peak of ``|u/d|`` (the noise gain) equals SIMC's on the
same plant. The integrating plant has no stable ``Gp = G`` (IMC needs a stable internal
model): AOD-DI uses the stable approximant ``Gp = T_i e^(-s)/(T_i s + 1)`` with
``T_i = INTEGRATOR_LAG`` x the delay. Its controller ``C = Q/((1 - Q e^(-theta s)) Gp_i)``
still integrates (``1 - Q e^(-theta s)`` vanishes at ``s = 0``), so a constant input load
is rejected, but slowly: the integrated error is ``T_i (eps + theta)``, set by the
approximant's lag, where SIMC's is ``tau_I/Kc = 4 (tau_c + theta)^2``.

Each loop is measured on a unit setpoint step (``IAE = int |r - y| dt``) and a unit
step **load** disturbance at the plant input (``IAE = int |y| dt``), over a horizon of
:func:`horizon` (a few residence times ``T_ar``, long enough for a lag-dominant plant's
slow tail) at a step of ``1/STEPS`` of the shorter of ``T_ar`` and the dead time
(:func:`aodi.simulation.simulate`, whose error is second order in the step: the IAE of the
nominal IMC loops, ``N eps + theta`` in closed form, is met to 1e-4), with the exact delay
margin.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import scipy.optimize
from tqdm import tqdm

from ..analysis import closed_loop_stability, stability_margins
from ..analysis._grid import loop_grid
from ..analysis.smallgain import peak_magnitude
from ..controller import AODIDesign, factorise
from ..delay import DelayedSystem, connect
from ..errors import ModelError
from ..loop import ClosedLoop, Loop
from ..models import TransferFunction
from ..response import TimeResponse
from ..signals import time_grid
from ..simulation import simulate
from .simc import simc

__all__ = [
    "BATCH",
    "CONTROLLERS",
    "LEFT_OUT",
    "BatchComparison",
    "BatchPlant",
    "BatchRow",
    "compare_batch",
    "horizon",
    "residence_time",
    "tune_to_ms",
]

#: The maximum sensitivity every controller is tuned to.
TARGET_MS = 1.6
#: Simulation steps per ``min(T_ar, theta)`` (see :func:`horizon`).
STEPS = 400
#: The integrating plant's stable internal model: ``T_i = INTEGRATOR_LAG * theta``.
INTEGRATOR_LAG = 20.0
#: ``|e|`` over the run's last tenth below this counts as settled.
SETTLED = 1e-3

ControllerName = Literal["aodi_imc", "aodi_paper", "simc"]
CONTROLLERS: tuple[ControllerName, ...] = ("aodi_imc", "aodi_paper", "simc")


@dataclass(frozen=True, kw_only=True)
class BatchPlant:
    """One plant of the batch.

    Attributes
    ----------
    name : str
        Short name, e.g. ``"P1 T=1"``.
    family : str
        The batch's family (``"P1"`` ... ``"P6"``).
    G : TransferFunction
        The plant, its dead time exact.
    """

    name: str
    family: str
    G: TransferFunction


def _lags(*taus: float) -> list[float]:
    den = [1.0]
    for t in taus:
        den = np.polymul(den, [t, 1.0]).tolist()
    return den


def _batch() -> tuple[BatchPlant, ...]:
    out = [BatchPlant(name=f"P1 T={T:g}", family="P1",
                      G=TransferFunction([1.0], _lags(T), delay=1.0))
           for T in (0.1, 0.5, 1.0, 2.0, 10.0, 100.0)]  # fmt: skip
    out += [BatchPlant(name=f"P2 T={T:g}", family="P2",
                       G=TransferFunction([1.0], _lags(T, T), delay=1.0))
            for T in (0.1, 1.0, 10.0, 100.0)]  # fmt: skip
    out += [BatchPlant(name=f"P3 n={n}", family="P3", G=TransferFunction([1.0], _lags(*[1.0] * n)))
            for n in (3, 4, 8)]  # fmt: skip
    out += [BatchPlant(name=f"P4 a={a:g}", family="P4",
                       G=TransferFunction([1.0], _lags(1.0, a, a * a, a**3)))
            for a in (0.2, 0.5)]  # fmt: skip
    out += [BatchPlant(name=f"P5 a={a:g}", family="P5",
                       G=TransferFunction([-a, 1.0], _lags(1.0, 1.0, 1.0)))
            for a in (0.1, 0.5, 1.0, 2.0)]  # fmt: skip
    out.append(BatchPlant(name="P6", family="P6", G=TransferFunction([1.0], [1.0, 0.0], delay=1.0)))
    return tuple(out)


#: The plants compared (a subset of each family's parameter values in the paper).
BATCH: tuple[BatchPlant, ...] = _batch()

#: The batch's families not compared here, and why.
LEFT_OUT: dict[str, str] = {
    "conditionally stable": "not in this subset (its parameter values were not checked "
    "against the paper here; a batch of made-up plants would not be the batch)",
    "oscillatory (complex poles)": "the SIMC half rule is built for real poles only",
    "heat conduction e^(-sqrt(s))": "not rational: no finite-dimensional model",
}


@dataclass(frozen=True, kw_only=True)
class BatchRow:
    """One controller on one plant.

    Attributes
    ----------
    plant, controller : str
        The plant's and the controller's names.
    applicable : bool
        False if the controller could not be built; *reason* says why.
    reason : str
        Why not, or how it was tuned where the Ms target was out of reach.
    tuned_by : str
        ``"Ms"``, ``"noise gain"`` or ``""`` (not applicable).
    parameter : float or None
        ``eps`` (AOD-DI) or ``tau_c`` (SIMC).
    ms : float or None
        The loop's maximum sensitivity.
    delay_margin : float or None
        The exact delay margin (s).
    iae_setpoint, iae_load : float or None
        The IAE of the unit setpoint and unit load steps.
    settled_setpoint, settled_load : bool
        Whether each run had settled (``|e| < SETTLED`` over its last tenth).
    parameters : dict
        The controller's own parameters (the SIMC settings, the AOD-DI Gp and Q).
    """

    plant: str
    controller: str
    applicable: bool
    reason: str = ""
    tuned_by: str = ""
    parameter: float | None = None
    ms: float | None = None
    delay_margin: float | None = None
    iae_setpoint: float | None = None
    iae_load: float | None = None
    settled_setpoint: bool = False
    settled_load: bool = False
    parameters: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class BatchComparison:
    """Every controller on every plant of the batch.

    Attributes
    ----------
    target_ms : float
        The maximum sensitivity every loop was tuned to.
    rows : tuple of BatchRow
        Plant by plant, controller by controller.
    runs : dict
        Per plant, per controller, the ``(setpoint, load)`` responses (kept for the
        figures, not written to JSON).
    plants : dict
        Per plant, its transfer function as text.
    left_out : dict
        The batch's families not compared, and why.
    """

    target_ms: float
    rows: tuple[BatchRow, ...]
    runs: Mapping[str, Mapping[str, tuple[TimeResponse, TimeResponse]]] = field(
        metadata={"json": False}
    )
    plants: Mapping[str, str]
    left_out: Mapping[str, str]

    def row(self, plant: str, controller: str) -> BatchRow:
        """The row of *controller* on *plant*.

        Parameters
        ----------
        plant, controller : str
            Names.

        Returns
        -------
        BatchRow
            The row.

        Raises
        ------
        KeyError
            If there is none.
        """
        for r in self.rows:
            if r.plant == plant and r.controller == controller:
                return r
        raise KeyError(f"no row for {controller!r} on {plant!r}")


def residence_time(G: TransferFunction) -> float:
    """The average residence time ``T_ar = -G'(0)/G(0)`` (delay included), the batch's scale.

    For an integrating plant, ``T_ar`` of ``s G``, plus 1 (so that it is never 0).

    Parameters
    ----------
    G : TransferFunction
        A plant of the batch (its delay included).

    Returns
    -------
    float
        ``T_ar`` (s).

    Examples
    --------
    >>> round(residence_time(TransferFunction([1.0], [1.0, 1.0], delay=1.0)), 12)  # T + L
    2.0
    """
    num, den = G.rational().num, G.rational().den
    integrating = _integrates(G)
    if integrating:
        den = den[:-1]
    # -G'(0)/G(0) = d'(0)/d(0) - n'(0)/n(0) for G = n/d, plus the delay
    t = float(den[-2] / den[-1] if den.size > 1 else 0.0) - float(
        num[-2] / num[-1] if num.size > 1 else 0.0
    )
    return t + G.delay + (1.0 if integrating else 0.0)


def horizon(G: TransferFunction) -> tuple[float, float]:
    """The batch's horizon ``10 T_ar + 20 theta`` (four times that for an integrating
    plant) and step ``min(T_ar, theta)/STEPS``.

    Parameters
    ----------
    G : TransferFunction
        A plant of the batch.

    Returns
    -------
    (float, float)
        The horizon and the step (s).

    Examples
    --------
    >>> horizon(TransferFunction([1.0], [1.0, 1.0], delay=1.0))   # T_ar = 2, theta = 1
    (40.0, 0.0025)
    """
    tar, theta = residence_time(G), G.delay
    scale = min(tar, theta) if theta > 0 else tar
    slow = 4.0 if _integrates(G) else 1.0  # an integrating loop's integral mode is slow
    return slow * (10.0 * tar + 20.0 * theta), scale / STEPS


def _ms(loop: Loop) -> float:
    """``Ms`` of a stable loop, ``inf`` for an unstable one."""
    if not closed_loop_stability(loop).stable:
        return math.inf
    mm = stability_margins(loop).modulus_margin
    return math.inf if mm <= 0 else 1.0 / mm


def _log_root(f: Callable[[float], float], start: float, what: str) -> float:
    """The root in ``p`` of ``f(log p)``, positive for small ``p`` and negative for large:
    a bracket by doubling or halving from *start* (at most 2^40 either way), then Brent's
    method (:func:`scipy.optimize.brentq`) to 1e-6 in ``log p``."""
    a = math.log(start)
    fa = f(a)
    step = math.log(2.0) if fa > 0 else -math.log(2.0)
    for _ in range(40):
        b = a + step
        fb = f(b)
        if (fb > 0) != (fa > 0):
            lo, hi = min(a, b), max(a, b)
            return math.exp(scipy.optimize.brentq(f, lo, hi, xtol=1e-6))
        a, fa = b, fb
    raise ModelError(f"no {what} between {start * 2.0**-40:.3g} and {start * 2.0**40:.3g}")


def tune_to_ms(build: Callable[[float], Loop], start: float, *, target: float = TARGET_MS) -> float:
    """The parameter ``p`` (``eps`` or ``tau_c``) with ``Ms(build(p)) = target``.

    A small ``p`` is fast and fragile, a large one slow and robust; an unstable loop
    counts as ``Ms = inf``, so that ``1/target - 1/Ms`` is continuous through the
    stability boundary. The bracket is found by doubling or halving from *start*, the
    root by Brent's method (:func:`scipy.optimize.brentq`) on ``log p``, to 1e-6.

    Parameters
    ----------
    build : callable
        ``p -> Loop``.
    start : float
        Where to begin the bracket (s).
    target : float, optional
        The maximum sensitivity.

    Returns
    -------
    float
        ``p``.

    Raises
    ------
    ModelError
        If no ``p`` within ``start * 2^(+-40)`` gives *target*.

    Examples
    --------
    A PI ``Kc (1 + 1/s)`` on ``1/(s + 1)`` with ``Kc = 1/p`` has ``L = 1/(p s)``: ``Ms = 1``
    for every ``p``, never 1.6; with a delay of 1 s, ``Ms = 1.6`` has its own ``p``:

    >>> from aodi.controller import Controller
    >>> def build(p, tau):
    ...     c = Controller.error_feedback(TransferFunction([1 / p, 1 / p], [1.0, 0.0]))
    ...     return Loop(c, TransferFunction([1.0], [1.0, 1.0], delay=tau))
    >>> p = tune_to_ms(lambda p: build(p, 1.0), 1.0)
    >>> round(1 / stability_margins(build(p, 1.0)).modulus_margin, 6)
    1.6
    """

    def f(logp: float) -> float:
        return 1.0 / target - 1.0 / _ms(build(math.exp(logp)))

    return _log_root(f, start, f"parameter with Ms = {target}")


def _load_plant(G: TransferFunction) -> DelayedSystem:
    """*G* with a second input added to ``u``: ``y = G (u + l)``."""
    return connect(DelayedSystem.of(G), M=[[0.0]], N=[[1.0, 1.0]])


def _noise_gain(loop: Loop) -> float:
    """``max |u/d|`` over the loop's grid, refined at the peak (``w = 0`` taken just above
    0, where an integrating controller's own realisation is singular)."""
    grid, _ = loop_grid(loop, level=1e-6, factor=100.0)
    floor = 1e-6 * float(grid[0])
    return peak_magnitude(lambda w: loop.frequency_response(np.maximum(w, floor), "u", "d"),
                          grid).peak  # fmt: skip


def _integrates(G: TransferFunction) -> bool:
    den = G.rational().den
    return bool(abs(den[-1]) <= 1e-14 * float(np.max(np.abs(den))))


def _aodi_gp(G: TransferFunction) -> TransferFunction:
    """``Gp = G``, or for an integrating *G* its stable approximant (module docstring)."""
    rational = G.rational()
    if not _integrates(G):
        return G
    ti = INTEGRATOR_LAG * max(G.delay, 1e-3)
    return TransferFunction(np.asarray(rational.num) * ti, np.polymul(rational.den[:-1],
                            [ti, 1.0]), delay=G.delay)  # fmt: skip


def _measure(plant: BatchPlant, loop: Loop, load_loop: Loop, t: np.ndarray) -> dict[str, Any]:
    sp = simulate(loop, t, 1.0)
    ld = simulate(load_loop, t, 0.0, load=1.0)
    tail = t >= 0.9 * t[-1]
    e_sp, y_ld = 1.0 - sp.y, ld.y
    return {
        "iae_setpoint": float(np.trapezoid(np.abs(e_sp), t)),
        "iae_load": float(np.trapezoid(np.abs(y_ld), t)),
        "settled_setpoint": bool(np.max(np.abs(e_sp[tail])) < SETTLED),
        "settled_load": bool(np.max(np.abs(y_ld[tail])) < SETTLED),
        "runs": (sp, ld),
    }


Runs = tuple[TimeResponse, TimeResponse]


def _row(
    plant: BatchPlant, name: ControllerName, t: np.ndarray, simc_noise: float | None
) -> tuple[BatchRow, Runs]:
    G, tar = plant.G, residence_time(plant.G)
    Gl = _load_plant(G)
    reason, tuned = "", "Ms"
    params: dict[str, Any]
    if name == "simc":

        def build(p: float) -> Loop:
            return Loop(simc(G, p), G)

        p = tune_to_ms(build, tar)
        c = simc(G, p)
        loop, load_loop, params = Loop(c, G), Loop(c, Gl), dict(c.parameters)
    else:
        full = _aodi_gp(G)
        trivial = factorise(full).is_trivial
        gp = factorise(full).invertible if name == "aodi_paper" else full
        if name == "aodi_paper" and trivial:
            reason = "the same as aodi_imc: G has neither dead time nor right-half-plane zeros"

        def build(p: float) -> Loop:
            return ClosedLoop(AODIDesign.from_eps(gp, p), G)

        # an exact, delay-free, minimum-phase model: S = 1 - Q, whose peak has no eps in it
        exact = _aodi_gp(G) is G and trivial
        if exact and _ms(build(tar)) < TARGET_MS:
            if simc_noise is None:
                raise ModelError(f"{plant.name}: the noise-gain tuning needs SIMC's loop")
            tuned = "noise gain"
            why = (f"Ms < {TARGET_MS} for every eps (a delay-free, minimum-phase model, exact: "
                   "S = 1 - Q); eps set to SIMC's noise gain max |u/d|")  # fmt: skip
            reason = f"{reason}; {why}" if reason else why

            def g(logp: float) -> float:
                return math.log(_noise_gain(build(math.exp(logp))) / simc_noise)

            p = _log_root(g, tar, "eps with SIMC's noise gain")
        else:
            p = tune_to_ms(build, tar)
        design = AODIDesign.from_eps(gp, p)
        loop, load_loop = ClosedLoop(design, G), ClosedLoop(design, Gl)
        params = {"Gp": str(gp), "Q": str(design.Q), "eps": p}
        if _aodi_gp(G) is not G:
            params["note"] = (f"G integrates: Gp is its stable approximant T_i e^(-theta s)/"
                              f"(T_i s + 1), T_i = {INTEGRATOR_LAG:g} theta")  # fmt: skip
        if name == "aodi_paper" and not trivial:
            params["form"] = "the paper's: delay and zeros left to the lumped disturbance"
    m = _measure(plant, loop, load_loop, t)
    margins = stability_margins(loop)
    row = BatchRow(
        plant=plant.name, controller=name, applicable=True, reason=reason, tuned_by=tuned,
        parameter=float(p), ms=_ms(loop), delay_margin=float(margins.delay_margin),
        iae_setpoint=m["iae_setpoint"], iae_load=m["iae_load"],
        settled_setpoint=m["settled_setpoint"], settled_load=m["settled_load"],
        parameters=params,
    )  # fmt: skip
    return row, m["runs"]


def compare_batch(
    plants: Sequence[BatchPlant] = BATCH, *, progress: bool = False
) -> BatchComparison:
    """Every controller of :data:`CONTROLLERS` on every plant (see the module docstring).

    Parameters
    ----------
    plants : sequence of BatchPlant, optional
        The plants (the whole :data:`BATCH` by default).
    progress : bool, optional
        Show a progress bar on stderr.

    Returns
    -------
    BatchComparison
        The rows and the runs.
    """
    rows: list[BatchRow] = []
    runs: dict[str, dict[str, tuple[TimeResponse, TimeResponse]]] = {}
    bar = tqdm(total=len(plants) * len(CONTROLLERS), disable=not progress, unit="loop",
               desc="batch")  # fmt: skip
    with bar:
        for plant in plants:
            t = time_grid(*horizon(plant.G))
            runs[plant.name] = {}
            simc_noise = None
            for name in ("simc", "aodi_imc", "aodi_paper"):
                bar.set_postfix_str(f"{plant.name} {name}")
                try:
                    row, run = _row(plant, name, t, simc_noise)
                except ModelError as exc:
                    row, run = BatchRow(plant=plant.name, controller=name, applicable=False,
                                        reason=str(exc)), None  # fmt: skip
                if name == "simc" and row.applicable:
                    simc_noise = _noise_gain(Loop(simc(plant.G, row.parameter), plant.G))
                rows.append(row)
                if run is not None:
                    runs[plant.name][name] = run
                bar.update()
    order: dict[str, int] = {n: i for i, n in enumerate(CONTROLLERS)}
    rows.sort(key=lambda r: ([p.name for p in plants].index(r.plant), order[r.controller]))
    return BatchComparison(target_ms=TARGET_MS, rows=tuple(rows), runs=runs,
                           plants={p.name: str(p.G) for p in plants},
                           left_out=dict(LEFT_OUT))  # fmt: skip
