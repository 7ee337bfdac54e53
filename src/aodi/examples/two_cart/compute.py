"""Example B computed once: :func:`compute` returns a :class:`TwoCartResults` tree.

The claims are judged from it (:mod:`~aodi.examples.two_cart.claims`); ``metrics.json``,
the report and the figures are views of it (:mod:`~aodi.examples.two_cart.report`); none of
them runs an analysis again.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from ...analysis import StabilityVerdict, closed_loop_stability, theorem2_curve
from ...analysis.stability import plant_is_stable
from ...controller import AODIDesign, lowpass
from ...delay import DelayedSystem
from ...errors import NumericalError
from ...identification import ApproximationResult, approximate
from ...loop import ClosedLoop, Plant
from ...models import TransferFunction
from ...noise import first_order_noise
from ...signals import DEFAULT_DT, time_grid
from ...simulation import simulate
from ...summary import LoopSummary, summarize
from ...tuning import TuneResult, tune
from . import model
from .model import (
    APPROX_BAND,
    CASES,
    EPS,
    NOISE_SEED,
    NOISE_SKIP,
    NOISE_T,
    NOMINAL,
    PADE_CHECK_ORDER,
    PERTURBED,
    PRINTED,
    REFERENCE_START,
    T_FINAL,
    TAU,
    XI_GAIN,
    XI_POLE,
    CartParameters,
    N,
    matrices,
    open_loop_tf,
    plant,
    primary_model,
    rational_plant,
)

__all__ = ["CaseResult", "ModelCheck", "TwoCartResults", "compute"]


@dataclass(frozen=True, kw_only=True)
class ModelCheck:
    """The model against the paper's printed numbers.

    Attributes
    ----------
    open_loop_max_real_part, printed_open_loop_max_real_part : float
        Largest real part of eig(A) with k2 = 1.0 and with the printed k2 = 0.15.
    G : TransferFunction
        The nominal delay-free plant ``c (sI - A - b K)^-1 b``.
    perturbed_max_pole : float
        Largest real part of the perturbed plant's poles (positive: unstable).
    """

    open_loop_max_real_part: float
    printed_open_loop_max_real_part: float
    G: TransferFunction
    perturbed_max_pole: float


@dataclass(frozen=True, kw_only=True)
class CaseResult:
    """One case: the loop summary, the plant's own stability, the noise run, the Pade check.

    Attributes
    ----------
    summary : LoopSummary
        The loop's verdicts and responses.
    plant_stable : bool
        Whether G is stable on its own.
    noise_rms : float or None
        RMS error of the noise run (None for an unstable loop).
    pade_unstable_poles : int or None
        Unstable poles with a Pade model of the delay (None without a delay).
    """

    summary: LoopSummary
    plant_stable: bool
    noise_rms: float | None
    pade_unstable_poles: int | None


@dataclass(frozen=True, kw_only=True)
class TwoCartResults:
    """Everything computed for Example B.

    Attributes
    ----------
    design : AODIDesign
        The paper's controller (Gp, Q = 1/(EPS s + 1)^N).
    model_check : ModelCheck
        The model against the printed numbers.
    cases : dict of str to CaseResult
        The four cases of :data:`CASES`.
    tuned : TuneResult
        Remark 5: eps and N tuned for the delayed nominal and perturbed carts.
    tuned_summaries : dict of str to LoopSummary
        The tuned loop on the two delayed plants.
    tuned_delay_in_gp : TuneResult
        Beyond the paper: the same tuning with the actuator delay in the internal
        model, ``Gp e^(-tau s)`` (issue 18's IMC generalisation).
    tuned_delay_in_gp_summaries : dict of str to LoopSummary
        That tuned loop on the two delayed plants.
    approximation : ApproximationResult
        A third-order approximation of G over [0, APPROX_BAND] rad/s.
    paper_gp_errors : tuple of float
        The paper's Gp against G over the same band: magnitude (dB), phase (deg).
    input_delay_only : StabilityVerdict
        The perturbed carts with only u delayed (``G0 e^{-s tau}``).
    omega : ndarray
        Fig. 5's frequencies (not in the JSON).
    curves : dict of str to ndarray
        Fig. 5's magnitudes: ``F``, ``G``, ``Gp``, ``H`` and ``H_delay`` (not in the JSON).
    """

    design: AODIDesign
    model_check: ModelCheck
    cases: dict[str, CaseResult]
    tuned: TuneResult
    tuned_summaries: dict[str, LoopSummary]
    tuned_delay_in_gp: TuneResult
    tuned_delay_in_gp_summaries: dict[str, LoopSummary]
    approximation: ApproximationResult
    paper_gp_errors: tuple[float, float]
    input_delay_only: StabilityVerdict
    omega: np.ndarray = field(metadata={"json": False})
    curves: dict[str, np.ndarray] = field(metadata={"json": False})


def _noise_run(design: AODIDesign, p: CartParameters, tau: float, dt: float) -> float:
    """Steady-state RMS of e with r = 0 and the coloured force xi acting on cart 2."""
    t = time_grid(NOISE_T, dt)
    xi = first_order_noise(t, gain=XI_GAIN, pole=XI_POLE, seed=NOISE_SEED)
    res = simulate(ClosedLoop(design, plant(p, tau=tau, with_load=True)), t, 0.0, load=xi)
    if res.diverged:
        raise NumericalError("the noise run diverged although the loop was found stable")
    keep = res.t >= NOISE_SKIP
    return float(np.sqrt(np.mean(res.e[keep] ** 2)))


def _pade_check(design: AODIDesign, G: Plant) -> int | None:
    """Unstable closed-loop poles with a Pade approximation in place of the delay."""
    form = DelayedSystem.of(G)
    if form.is_rational:
        return None
    rational = TransferFunction.from_ss(form.pade(PADE_CHECK_ORDER))
    return closed_loop_stability(ClosedLoop(design, rational)).unstable_poles


def _cases(design: AODIDesign, dt: float, progress: bool) -> dict[str, CaseResult]:
    cases: dict[str, CaseResult] = {}
    bar = tqdm(CASES.items(), desc="two-cart cases", unit="case", disable=not progress,
               leave=False, file=sys.stderr)  # fmt: skip
    for name, (p, tau) in bar:
        G = plant(p, tau=tau)
        s = summarize(design, G, t_final=T_FINAL, dt=dt, reference_start=REFERENCE_START)
        noise = _noise_run(design, p, tau, dt) if s.stability.stable else None
        cases[name] = CaseResult(summary=s, plant_stable=plant_is_stable(G), noise_rms=noise,
                                 pade_unstable_poles=_pade_check(design, G))  # fmt: skip
    return cases


def _tuning(
    dt: float, progress: bool, gp: TransferFunction
) -> tuple[TuneResult, dict[str, LoopSummary]]:
    """``aodi tune`` for the delayed nominal and perturbed carts with the primary model
    *gp*, and the tuned loop's summaries on both."""
    tune_set = {
        "nominal_delay": plant(NOMINAL, tau=TAU),
        "perturbed_delay": plant(PERTURBED, tau=TAU),
    }
    # the paper's tuning settings, one group in the model module
    tuned = tune(gp, list(tune_set.values()), orders=list(model.TUNE_ORDERS),
                 margin="delay", required=model.TUNE_MARGIN, eps_range=model.TUNE_EPS_RANGE,
                 points=model.TUNE_POINTS, progress=progress)  # fmt: skip
    design = AODIDesign(gp, lowpass(tuned.eps, tuned.N))
    summaries = {
        name: summarize(design, G, t_final=T_FINAL, dt=dt, reference_start=REFERENCE_START)
        for name, G in tune_set.items()
    }
    return tuned, summaries


def _model_check() -> ModelCheck:
    return ModelCheck(
        open_loop_max_real_part=float(np.max(np.linalg.eigvals(matrices(NOMINAL)[0]).real)),
        printed_open_loop_max_real_part=float(np.max(np.linalg.eigvals(matrices(PRINTED)[0]).real)),
        G=rational_plant(NOMINAL),
        perturbed_max_pole=float(np.max(rational_plant(PERTURBED).poles().real)),
    )


def _fig5(design: AODIDesign) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    omega = np.logspace(-2, 3, 2001)
    s = 1j * omega
    curves = {
        "F": np.abs(open_loop_tf(NOMINAL)(s)),
        "G": np.abs(rational_plant(NOMINAL)(s)),
        "Gp": np.abs(design.Gp(s)),
        "H": np.prod(theorem2_curve(ClosedLoop(design, plant(NOMINAL, tau=0.0)), omega), axis=0),
        "H_delay": np.prod(
            theorem2_curve(ClosedLoop(design, plant(NOMINAL, tau=TAU)), omega), axis=0
        ),
    }
    return omega, curves


def _band_errors(gp: TransferFunction) -> tuple[float, float]:
    """Worst magnitude (dB) and phase (deg) errors of *gp* against G over [0, APPROX_BAND]."""
    w = np.concatenate([[0.0], np.logspace(np.log10(APPROX_BAND) - 3, np.log10(APPROX_BAND), 300)])
    r = np.log(gp(1j * w) / plant(NOMINAL, tau=0.0).freqresp(w)[..., 0, 0])
    return float(np.max(np.abs(r.real)) * 20 / np.log(10)), float(
        np.degrees(np.max(np.abs(r.imag)))
    )


def compute(*, dt: float = DEFAULT_DT, progress: bool = False) -> TwoCartResults:
    """Run every analysis, simulation and the tuning of Example B.

    Parameters
    ----------
    dt : float, optional
        Simulation step (s).
    progress : bool, optional
        Show progress bars on stderr.

    Returns
    -------
    TwoCartResults
        The result tree.
    """
    design = AODIDesign(primary_model(), lowpass(EPS, N))
    tuned, tuned_summaries = _tuning(dt, progress, primary_model())
    imc, imc_summaries = _tuning(dt, progress, primary_model().with_delay(TAU))
    omega, curves = _fig5(design)
    return TwoCartResults(
        design=design,
        model_check=_model_check(),
        cases=_cases(design, dt, progress),
        tuned=tuned,
        tuned_summaries=tuned_summaries,
        tuned_delay_in_gp=imc,
        tuned_delay_in_gp_summaries=imc_summaries,
        approximation=approximate(plant(NOMINAL, tau=0.0), 3, 0, APPROX_BAND, Q=design.Q),
        paper_gp_errors=_band_errors(design.Gp),
        input_delay_only=closed_loop_stability(
            ClosedLoop(design, rational_plant(PERTURBED).with_delay(TAU))
        ),
        omega=omega,
        curves=curves,
    )
