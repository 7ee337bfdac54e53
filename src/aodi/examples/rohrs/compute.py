"""Example A computed once: :func:`compute` returns a :class:`RohrsResults` tree.

The claims are judged from it (:mod:`~aodi.examples.rohrs.claims`); ``metrics.json``,
the report and the figures are views of it (:mod:`~aodi.examples.rohrs.report`); none of
them runs an analysis again.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.signal

from ...analysis import theorem2_curve
from ...controller import AODIDesign
from ...identification import SRIVC, Candidate, select_order
from ...models import TransferFunction
from ...response import TimeResponse
from ...signals import DEFAULT_DT
from ...summary import LoopSummary, summarize
from .compare import rohrs_motivation
from .model import (
    DT_ID,
    EPS,
    FIG2_DECADES,
    FIG2_POINTS,
    ID_ORDERS,
    ID_SEED,
    NOISE_REL,
    REFERENCE_START,
    T_FINAL,
    T_ID,
    TC,
    plant,
    primary_model,
)

__all__ = ["Identification", "RohrsResults", "compute", "identify_primary"]


@dataclass(frozen=True, kw_only=True)
class Identification:
    """Gp identified from simulated, noisy data of the true plant, and its loop's verdicts.

    Attributes
    ----------
    model : TransferFunction
        The first-order SRIVC estimate.
    std : ndarray
        Standard deviations of its parameters ``[a1, b0]``.
    fit_percent : float
        Output fit of the estimate (100 % is perfect).
    message : str
        SRIVC's convergence message.
    ranking : list of Candidate
        The orders of ``ID_ORDERS`` ranked by BIC, best first.
    summary : LoopSummary
        The loop with the identified Gp and the same filter.
    """

    model: TransferFunction
    std: np.ndarray
    fit_percent: float
    message: str
    ranking: list[Candidate]
    summary: LoopSummary


@dataclass(frozen=True, kw_only=True)
class RohrsResults:
    """Everything computed for Example A.

    Attributes
    ----------
    summary : LoopSummary
        The paper's loop: Gp = Go, Q = 1/(EPS s + 1), the true G.
    G : TransferFunction
        The true plant.
    identification : Identification
        Gp from data, and its loop.
    omega, one_minus_ratio, q_mag, h_mag : ndarray
        Fig. 2: ``|1 - G/Gp|``, ``|Q|`` and their product on *omega*.
    predicted_sine_amplitude : float
        Eq. (19)'s first-order prediction of the sine error, ``|1 - Q(j1)| / sqrt(2)``.
    motivation : dict
        AOD-DI and Rohrs' MRAC on Rohrs' two scenarios
        (:func:`aodi.examples.rohrs.compare.rohrs_motivation`).
    """

    summary: LoopSummary
    G: TransferFunction
    identification: Identification
    omega: np.ndarray = field(metadata={"json": False})
    one_minus_ratio: np.ndarray = field(metadata={"json": False})
    q_mag: np.ndarray = field(metadata={"json": False})
    h_mag: np.ndarray = field(metadata={"json": False})
    predicted_sine_amplitude: float
    motivation: dict[str, dict[str, TimeResponse]]

    @property
    def design(self) -> AODIDesign:
        """The paper's controller."""
        return self.summary.design


def identify_primary(
    *, seed: int = ID_SEED, dt: float = DEFAULT_DT, t_final: float = T_FINAL
) -> Identification:
    """Excite G with a PRBS, add noise, identify a first-order Gp by SRIVC and check it.

    The data come from scipy's exact ZOH discretisation of G (the input is
    piecewise constant), independent of aodi's own simulation. The loop with
    the identified Gp is simulated like the paper's (step *dt*, horizon *t_final*).

    Parameters
    ----------
    seed : int, optional
        Seed of the PRBS and the noise.
    dt : float, optional
        Simulation step of the loop check (s).
    t_final : float, optional
        Its horizon (s).

    Returns
    -------
    Identification
        The model, its uncertainty, the BIC ranking and the loop with it.
    """
    G = plant()
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, T_ID, DT_ID)
    u = np.repeat(rng.choice([-1.0, 1.0], size=int(T_ID / TC) + 1), round(TC / DT_ID))[: t.size]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.signal.BadCoefficients)
        sysd = scipy.signal.cont2discrete((G.num, G.den), DT_ID, method="zoh")
        y0 = scipy.signal.dlsim(sysd, u)[1][:, 0]
    y = y0 + NOISE_REL * np.std(y0) * rng.standard_normal(y0.size)
    est = SRIVC(1, 0).fit(t, u, y)
    ranking = select_order(t, u, y, list(ID_ORDERS), criterion="bic")
    design = AODIDesign.from_eps(est.model_, EPS)
    summary = summarize(design, G, t_final=t_final, dt=dt, reference_start=REFERENCE_START)
    return Identification(model=est.model_, std=est.std_, fit_percent=est.fit_percent_,
                          message=est.message_, ranking=ranking, summary=summary)  # fmt: skip


def compute(*, dt: float = DEFAULT_DT, t_final: float = T_FINAL) -> RohrsResults:
    """Run every analysis and simulation of Example A.

    Parameters
    ----------
    dt : float, optional
        Simulation step (s).
    t_final : float, optional
        Simulation horizon (s).

    Returns
    -------
    RohrsResults
        The result tree.
    """
    G = plant()
    design = AODIDesign.from_eps(primary_model(), EPS)
    summary = summarize(design, G, t_final=t_final, dt=dt, reference_start=REFERENCE_START)
    omega = np.logspace(*FIG2_DECADES, FIG2_POINTS)
    unc, q = theorem2_curve(summary.loop, omega)
    return RohrsResults(
        summary=summary, G=G, identification=identify_primary(dt=dt, t_final=t_final),
        omega=omega, one_minus_ratio=unc, q_mag=q, h_mag=unc * q,
        predicted_sine_amplitude=float(abs(1 - design.Q(1j)) / np.sqrt(2.0)),
        motivation=rohrs_motivation(dt=dt),
    )  # fmt: skip
