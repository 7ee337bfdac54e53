"""A controller in discrete time, for a sample time ``Ts``: AOD-DI's, or any linear ``K``.

Every method gives one form, the one the runtime controller and the C code
execute::

    v[k]   = C x[k] + D [r[k]; y[k]]            (the unsaturated output)
    u[k]   = clamp(v[k], u_min, u_max)           (what is applied)
    x[k+1] = A x[k] + B [r[k]; y[k]] + L (u[k] - v[k]) + sum_j E_j u[k - taps_j]

``L`` carries the saturation back into the states that must see the
*applied* ``u``; ``E`` feeds past applied outputs (a delay line of whole
samples, a ring buffer at run time) to the states of an internal model with
a dead time. Methods:

``"imc"`` (the default)
    The internal-model structure kept in discrete time: the internal model
    ``Gp`` by its ZOH discretisation (exact for the piecewise-constant ``u``
    the plant receives, so with ``G = Gp`` the estimate ``d_l_hat = y -
    Gp_d u`` is exactly zero at the samples), and ``F = Gp_i^-1 Q`` by the
    bilinear (Tustin) map, which keeps ``F``'s fast stable poles stable at
    any ``Ts``. The internal model is driven by the applied ``u`` (``L``):
    the natural anti-windup of the IMC form. A dead time ``theta = l Ts + phi``
    of ``Gp`` (``0 <= phi < Ts``) is exact too (the modified z-transform,
    :func:`zoh_taps`): ``x_M[k+1] = Phi x_M + Gamma_0 u[k - l] + Gamma_1 u[k - l - 1]``,
    the past outputs from the delay line. It keeps the sampled loops of the
    paper's examples stable to the largest ``Ts`` of the three methods
    (README table).
``"tustin"``, ``"zoh"``
    The unity-feedback controller ``C = Q / ((1 - Q) Gp)`` discretised as one
    block, bilinear or zero-order hold; no internal model, so no anti-windup
    (``L = 0``); not for a ``Gp`` with a dead time (``C`` is then not
    rational). Given for comparison: ZOH of the block loses the two-cart
    loop already at a few ms. Any other controller ``u = K [r; y]`` (a
    :class:`~aodi.controller.Controller`, or a rational system; a PID or a
    baseline of :mod:`aodi.baselines`) is discretised this way, ``"tustin"``
    by default.

``computation_delay=True`` adds one sample between the measurement and the
output (``u[k]`` is computed from ``y[k-1]``; ``D = 0``). With ``"imc"`` the
internal model then sees the applied, delayed ``u``, so the delay is part of
what the structure compensates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import scipy.linalg
import scipy.signal
from numpy.typing import NDArray

from .._validate import as_float
from ..controller import AODIDesign, Controller
from ..delay import DelayedSystem
from ..errors import ModelError
from ..models import TransferFunction
from ..statespace import StateSpace
from ..system import System

__all__ = [
    "METHODS",
    "DigitalController",
    "Method",
    "controller_poles",
    "discretize",
    "zoh_taps",
]

Method = Literal["imc", "tustin", "zoh"]
#: The discretisation methods, the default first.
METHODS: tuple[Method, ...] = ("imc", "tustin", "zoh")
FloatArray = NDArray[np.float64]


@dataclass(frozen=True, kw_only=True)
class DigitalController:
    """A sampled AOD-DI controller: the matrices of the runtime form (module docstring).

    Attributes
    ----------
    A, B, C, D : ndarray
        ``x[k+1] = A x + B [r; y]``, ``v = C x + D [r; y]`` without saturation.
    L : ndarray
        Anti-windup injection: ``x[k+1] += L (u - v)``.
    ts : float
        The sample time (s).
    method : {"imc", "tustin", "zoh"}
        How it was discretised.
    computation_delay : bool
        Whether one sample of computation delay is included.
    design : AODIDesign or None
        The continuous AOD-DI design it comes from (None for another controller; not in
        the JSON).
    controller : Controller
        The continuous controller it comes from (not in the JSON).
    inputs : tuple of str
        What the columns of ``B`` and ``D`` act on.
    output : str
        What ``C x + D [r; y]`` is.
    taps : tuple of int
        The delays (whole samples, each >= 1) of the past applied outputs that
        enter the states; empty without a delay line.
    E : ndarray
        ``x[k+1] += E[:, j] u[k - taps[j]]`` (``n x len(taps)``).
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    L: FloatArray
    ts: float
    method: Method
    computation_delay: bool
    design: AODIDesign | None = field(metadata={"json": False})
    controller: Controller = field(metadata={"json": False})
    inputs: tuple[str, ...] = ("r", "y")
    output: str = "u"
    taps: tuple[int, ...] = ()
    E: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))

    def __post_init__(self) -> None:
        if self.E.shape != (self.n_states, len(self.taps)):
            object.__setattr__(self, "E", np.zeros((self.n_states, len(self.taps))))
        if any(t < 1 for t in self.taps):
            raise ModelError("a delay line's taps are whole samples of at least one")

    @property
    def n_states(self) -> int:
        """Number of states (the delay line not counted)."""
        return int(self.A.shape[0])

    @property
    def line_length(self) -> int:
        """How many past applied outputs the delay line keeps (``max(taps)``, 0 without)."""
        return max(self.taps, default=0)

    def augmented(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(A, B, C, D, L)`` with the delay line as states ``q_i = u[k - i]``.

        ``q_1[k+1] = u[k] = v[k] + (u[k] - v[k])``, ``q_{i+1}[k+1] = q_i[k]``: the form for
        eigenvalue verdicts and for any code that wants one state vector.

        Returns
        -------
        tuple of ndarray
            The matrices of the same runtime form without ``E``.
        """
        n, m = self.n_states, self.line_length
        if m == 0:
            return self.A, self.B, self.C, self.D, self.L
        A = np.zeros((n + m, n + m))
        A[:n, :n] = self.A
        for j, tap in enumerate(self.taps):
            A[:n, n + tap - 1] += self.E[:, j]
        A[n, :n] = self.C[0]  # q_1+ = v (+ the correction through L)
        A[n + 1 :, n : n + m - 1] = np.eye(m - 1)
        B = np.vstack([self.B, self.D, np.zeros((m - 1, self.B.shape[1]))])
        C = np.hstack([self.C, np.zeros((1, m))])
        L = np.vstack([self.L, np.ones((1, 1)), np.zeros((m - 1, 1))])
        return A, B, C, self.D, L

    @property
    def source(self) -> AODIDesign | Controller:
        """What :func:`discretize` was given: the design, or the controller."""
        return self.controller if self.design is None else self.design


def _c2d(tf: TransferFunction | StateSpace, ts: float, how: str) -> tuple[FloatArray, ...]:
    """``(A, B, C, D)`` of a (balanced) realisation discretised by *how* (scipy)."""
    ss = tf.to_ss()
    if ss.n_states == 0:
        return (np.zeros((0, 0)), np.zeros((0, ss.n_inputs)), np.zeros((ss.n_outputs, 0)),
                np.asarray(ss.D, dtype=float))  # fmt: skip
    method = "bilinear" if how == "tustin" else how
    a, b, c, d, _ = scipy.signal.cont2discrete((ss.A, ss.B, ss.C, ss.D), ts, method=method)
    return (np.asarray(a, dtype=float), np.asarray(b, dtype=float),
            np.asarray(c, dtype=float), np.asarray(d, dtype=float))  # fmt: skip


def zoh_taps(
    a: FloatArray, b: FloatArray, delay: float, ts: float
) -> tuple[FloatArray, dict[int, FloatArray]]:
    """The exact ZOH discretisation of ``x' = a x + b u(t - delay)``: ``Phi`` and the taps.

    With ``delay = l Ts + phi`` (``0 <= phi < Ts``) the modified z-transform
    (Franklin, Powell and Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
    Sec. 4.3.4) gives ``x[k+1] = Phi x[k] + Gamma_0 u[k - l] + Gamma_1 u[k - l - 1]``
    with ``Gamma_0 = int_0^(Ts - phi) e^(A s) ds b`` and
    ``Gamma_1 = e^(A (Ts - phi)) int_0^phi e^(A s) ds b``.

    Parameters
    ----------
    a, b : ndarray
        The continuous-time matrices.
    delay : float
        The input delay (s), ``>= 0``.
    ts : float
        The sample time (s).

    Returns
    -------
    Phi : ndarray
        ``e^(a Ts)``.
    taps : dict of int to ndarray
        ``{l: Gamma_0, l + 1: Gamma_1}`` (``{l: Gamma}`` for a whole number of samples).
    """
    whole = math.floor(delay / ts + 1e-9)
    frac = max(delay - whole * ts, 0.0)
    if frac <= 1e-9 * ts:
        frac = 0.0
    phi, gam = _integrals(a, b, ts)
    if not frac:
        return phi, {whole: gam}
    e_rest, g0 = _integrals(a, b, ts - frac)
    _, g_frac = _integrals(a, b, frac)
    return phi, {whole: g0, whole + 1: e_rest @ g_frac}


def _integrals(a: FloatArray, b: FloatArray, h: float) -> tuple[FloatArray, FloatArray]:
    """``(e^(A h), int_0^h e^(A s) ds B)`` from one matrix exponential."""
    n, m = b.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = a * h, b * h
    e = scipy.linalg.expm(big)
    return e[:n, :n], e[:n, n:]


Parts = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, tuple[int, ...],
              FloatArray]  # fmt: skip


def _imc(design: AODIDesign, ts: float) -> Parts:
    """``x = [x_F, x_M]``: ``e = r - y + C_M x_M``, ``v = C_F x_F + D_F e``, model fed by u."""
    af, bf, cf, df = _c2d(design.inverse_filter, ts, "tustin")
    if design.delay:  # the dead time: the modified z-transform of the rational part
        model = design.Gp.rational().to_ss()
        am, gammas = zoh_taps(np.asarray(model.A), np.asarray(model.B), design.delay, ts)
        cm, dm = np.asarray(model.C), np.asarray(model.D)
    else:
        am, bm, cm, dm = _c2d(design.Gp, ts, "zoh")
        gammas = {0: bm}
    if np.any(dm != 0):
        raise ModelError(
            "method 'imc' needs a strictly proper Gp (its feed-through would close an algebraic "
            "loop through the Tustin filter); use method 'tustin'"
        )
    nf, nm = af.shape[0], am.shape[0]
    A = np.block([[af, bf @ cm], [np.zeros((nm, nf)), am]])
    B = np.vstack([np.hstack([bf, -bf]), np.zeros((nm, 2))])
    C = np.hstack([cf, df @ cm])
    D = np.hstack([df, -df])
    L = np.zeros((nf + nm, 1))
    if 0 in gammas:  # the internal model: x_M+ = A_M x_M + B_M u with u = v + (u - v)
        g0 = gammas[0]
        A = A + np.vstack([np.zeros((nf, nf + nm)), g0 @ C])
        B = B + np.vstack([np.zeros((nf, 2)), g0 @ D])
        L = np.vstack([np.zeros((nf, 1)), g0])
    taps = tuple(sorted(t for t in gammas if t >= 1))
    E = np.hstack([np.vstack([np.zeros((nf, 1)), gammas[t]]) for t in taps]) if taps else (
        np.zeros((nf + nm, 0)))  # fmt: skip
    return A, B, C, D, L, taps, E


def _block(design: AODIDesign, ts: float, how: str) -> Parts:
    """``C = Q/((1 - Q) Gp)`` as one block acting on ``r - y``; no anti-windup."""
    if design.delay:
        raise ModelError(
            f"Gp has a dead time of {design.delay:g} s, so C = Q/((1 - Q Gp_n) Gp_i) is not "
            f"rational and cannot be discretised as one block ({how!r}); use method 'imc', "
            "which keeps the dead time as a delay line"
        )
    a, b, c, d = _c2d(design.equivalent_controller, ts, how)
    n = a.shape[0]
    return a, np.hstack([b, -b]), c, np.hstack([d, -d]), np.zeros((n, 1)), (), np.zeros((n, 0))


def _any(ctrl: Controller, ts: float, how: str) -> Parts:
    """A rational SISO ``u = K [r; y]`` discretised as one block; no anti-windup."""
    form = DelayedSystem.of(ctrl.K)
    if not form.is_rational:
        raise ModelError(
            "this controller has delays of its own; its sampled form (a delay line of whole "
            "samples) is not built yet: give a rational K"
        )
    if ctrl.n_u != 1 or ctrl.K.n_inputs != 2:
        raise ModelError("discretize takes a SISO controller here (inputs [r, y], output u)")
    a, b, c, d = _c2d(form.H.select([0], [0, 1]).balanced(), ts, how)
    n = a.shape[0]
    return a, b, c, d, np.zeros((n, 1)), (), np.zeros((n, 0))


def _with_delay(A: FloatArray, B: FloatArray, C: FloatArray, D: FloatArray, L: FloatArray,
                taps: tuple[int, ...], E: FloatArray) -> Parts:  # fmt: skip
    """One sample of computation delay: a state ``z`` holds ``v``; the output is ``z``."""
    n = A.shape[0]
    A2 = np.block([[A - L @ C, np.zeros((n, 1))], [C, np.zeros((1, 1))]])
    B2 = np.vstack([B - L @ D, D])
    C2 = np.hstack([np.zeros((1, n)), np.ones((1, 1))])
    # the states that saw the applied v now see the applied z: x+ = ... + L u with u = clamp(z)
    A2[:n, n:] = L
    L2 = np.vstack([L, np.zeros((1, 1))])
    E2 = np.vstack([E, np.zeros((1, E.shape[1]))])  # the delay line holds the applied u too
    return A2, B2, C2, np.zeros((1, 2)), L2, taps, E2


def discretize(
    controller: AODIDesign | Controller | System,
    ts: float,
    *,
    method: Method | None = None,
    computation_delay: bool = False,
) -> DigitalController:
    """The discrete controller of a design (or of any controller) at sample time *ts*.

    Parameters
    ----------
    controller : AODIDesign, Controller or System
        The AOD-DI design, or any rational controller ``u = K [r; y]``.
    ts : float
        Sample time (s), finite and positive.
    method : {"imc", "tustin", "zoh"}, optional
        See the module docstring; ``"imc"`` (the default for a design) keeps the
        internal-model structure; another controller is discretised by ``"tustin"``
        (its default) or ``"zoh"``.
    computation_delay : bool, optional
        Add one sample between measurement and output.

    Returns
    -------
    DigitalController
        The matrices of the runtime form.

    Raises
    ------
    ModelError
        For a sample time that is not finite and positive, an unknown method, ``"imc"``
        for a controller that is not AOD-DI's, or a controller with delays.

    Examples
    --------
    >>> d = discretize(AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), 0.1), 0.01)
    >>> d.method, d.n_states, d.D.shape
    ('imc', 2, (1, 2))
    >>> pi = Controller.error_feedback(TransferFunction([1.0, 2.0], [1.0, 0.0]))  # 1 + 2/s
    >>> discretize(pi, 0.01).method
    'tustin'
    """
    t = as_float(ts, "the sample time Ts", positive=True)
    if method is not None and method not in METHODS:
        raise ModelError(f"unknown discretisation method {method!r}; use one of {METHODS}")
    design: AODIDesign | None = None
    if isinstance(controller, AODIDesign):
        design, ctrl, method = controller, controller.controller, method or "imc"
        parts = _imc(design, t) if method == "imc" else _block(design, t, method)
    else:
        ctrl = controller if isinstance(controller, Controller) else Controller(K=controller)
        method = method or "tustin"
        if method == "imc":
            raise ModelError(
                "method 'imc' keeps AOD-DI's internal-model structure; discretise another "
                "controller by 'tustin' or 'zoh'"
            )
        parts = _any(ctrl, t, method)
    if computation_delay:
        parts = _with_delay(*parts)
    taps = parts[5]
    A, B, C, D, L, E = (np.ascontiguousarray(p, dtype=np.float64)
                        for p in (*parts[:5], parts[6]))  # fmt: skip
    if not all(np.all(np.isfinite(p)) for p in (A, B, C, D, L, E)):
        raise ModelError(f"the discretisation at Ts = {t:g} s is not finite; try a larger Ts")
    return DigitalController(A=A, B=B, C=C, D=D, L=L, ts=t, method=method,
                             computation_delay=bool(computation_delay), design=design,
                             controller=ctrl, taps=taps, E=E)  # fmt: skip


def controller_poles(ctrl: DigitalController) -> NDArray[np.complex128]:
    """Eigenvalues of the controller alone, its delay line included (one at ``z = 1``, the
    integral action; :meth:`DigitalController.augmented`).

    Parameters
    ----------
    ctrl : DigitalController
        The controller.

    Returns
    -------
    ndarray
        The poles in the z-plane.
    """
    A = ctrl.augmented()[0]
    if A.shape[0] == 0:
        return np.zeros(0, dtype=np.complex128)
    return np.asarray(np.linalg.eigvals(A), dtype=np.complex128)
