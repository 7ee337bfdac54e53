"""Continuous-time transfer-function identification by SRIVC.

The simplified refined instrumental variable method for continuous-time
models (Young and Jakeman 1980; Garnier, Gilson, Young and Huselstein,
*Control Engineering Practice* 15, 2007) estimates

    y(t_k) = B(p) / A(p) u(t_k - tau) + e(t_k),
    A(p) = p^n + a_1 p^(n-1) + ... + a_n,   B(p) = b_0 p^m + ... + b_m,

from sampled ``u`` and ``y``, ``p`` the differential operator:

1. **initialise** by least squares on derivatives filtered by the state-variable
   filter ``1 / (p + lambda)^n`` (``lambda`` a bandwidth guess, default from the data);
2. **simulate the auxiliary model** ``x_hat = B_hat / A_hat u``;
3. **prefilter** ``y``, ``u`` and ``x_hat`` by ``1 / A_hat(p)``: the filtered
   derivatives ``p^i / A_hat(p)`` come from one ``n``-state filter per signal;
4. **instrumental-variable estimate** with the regressor built from the
   filtered ``y`` and the instrument from the filtered ``x_hat``;
5. **iterate** 2-4 until the relative parameter change is below ``tol``.

Continuous-time filters are discretised exactly for the chosen inter-sample
behaviour: ``hold="zoh"`` (input held between samples, as from a DAC) or
``"foh"`` (linear between samples); the output and the auxiliary model's
output are filtered with the first-order hold. The discretised filters run
in :func:`scipy.signal.lfilter`. Filtering starts from rest; the first
``discard`` seconds (default: ten time constants of the slowest filter pole)
are left out of the normal equations, so unknown initial conditions and
filter transients do not bias the estimate.

The parameter covariance is the usual SRIVC estimate
``sigma^2 [sum zeta_f zeta_f^T]^-1``, ``sigma^2`` the variance of the
simulation residual ``y - x_hat``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from ..errors import AodiError, SignalError
from ..models import TransferFunction

__all__ = ["SRIVC", "ConvergenceWarning", "IdentificationError", "fit_percent"]

FloatArray = NDArray[np.float64]
Hold = Literal["zoh", "foh"]


class IdentificationError(AodiError, ValueError):
    """The data cannot support the requested identification (too short, bad orders...)."""


class ConvergenceWarning(UserWarning):
    """SRIVC stopped before its parameters converged; the message says why."""


def fit_percent(y: ArrayLike, y_hat: ArrayLike) -> float:
    """``100 (1 - ||y - y_hat|| / ||y - mean(y)||)``: MATLAB's normalised fit."""
    yy = np.asarray(y, dtype=np.float64)
    yh = np.asarray(y_hat, dtype=np.float64)
    return float(100.0 * (1.0 - np.linalg.norm(yy - yh) / np.linalg.norm(yy - yy.mean())))


def _check_data(
    t: ArrayLike, u: ArrayLike, y: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    tt = np.asarray(t, dtype=np.float64)
    uu = np.asarray(u, dtype=np.float64)
    yy = np.asarray(y, dtype=np.float64)
    if tt.ndim != 1 or uu.shape != tt.shape or yy.shape != tt.shape:
        raise SignalError(
            f"t, u and y must be 1-D arrays of one length; got shapes {tt.shape}, {uu.shape}, "
            f"{yy.shape}"
        )
    for name, arr in (("t", tt), ("u", uu), ("y", yy)):
        if not np.all(np.isfinite(arr)):
            raise SignalError(f"{name} has NaN or infinite samples; remove or repair them")
    steps = np.diff(tt)
    if tt.size < 2 or np.any(steps <= 0):
        raise SignalError("time must be strictly increasing")
    dt = float(steps.mean())
    if np.max(np.abs(steps - dt)) > 1e-6 * dt:
        raise SignalError("time must be uniformly sampled (SRIVC discretises its filters once)")
    return tt, uu, yy, dt


def _filter_bank(a: FloatArray, dt: float, hold: Hold) -> list[tuple[FloatArray, FloatArray]]:
    """Discrete (b, a) pairs for ``p^i / A(p)``, ``i = 0..n``, exact for the hold."""
    n = a.size - 1
    # controllable canonical form of 1/A: states z, z', ..., z^(n-1); z^(n) = w - sum a z
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = -a[1:][::-1]
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    C = np.vstack([np.eye(n), -a[1:][::-1][None, :]])
    D = np.zeros((n + 1, 1))
    D[-1, 0] = 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.signal.BadCoefficients)  # rounding-level terms
        ad, bd, cd, dd, _ = scipy.signal.cont2discrete((A, B, C, D), dt, method=hold)
        out = []
        for i in range(n + 1):
            num, den = scipy.signal.ss2tf(ad, bd, cd[i : i + 1], dd[i : i + 1])
            out.append((np.asarray(num[0], dtype=np.float64), np.asarray(den, dtype=np.float64)))
    return out


def _filtered(signal: FloatArray, bank: list[tuple[FloatArray, FloatArray]]) -> FloatArray:
    """Columns ``p^i / A(p) signal`` for ``i = 0..n``."""
    return np.column_stack([scipy.signal.lfilter(b, a, signal) for b, a in bank])


def _simulate(num: FloatArray, den: FloatArray, u: FloatArray, dt: float, hold: Hold) -> FloatArray:
    """``B/A u`` from rest, exact for the hold (no stability requirement)."""
    n = den.size - 1
    full = np.zeros(n + 1)
    full[n + 1 - num.size :] = num
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.signal.BadCoefficients)  # rounding-level terms
        A, B, C, D = scipy.signal.tf2ss(full, den)
        ad, bd, cd, dd, _ = scipy.signal.cont2discrete((A, B, C, D), dt, method=hold)
        b, a = scipy.signal.ss2tf(ad, bd, cd, dd)
    return np.asarray(scipy.signal.lfilter(b[0], a, u), dtype=np.float64)


def _stabilise(a: FloatArray) -> tuple[FloatArray, bool]:
    """Mirror right-half-plane roots of A (so the prefilter 1/A is stable)."""
    roots = np.roots(a).astype(np.complex128)
    bad = roots.real >= 0
    if not np.any(bad):
        return a, False
    roots[bad] = -np.abs(roots[bad].real) - 1e-9 + 1j * roots[bad].imag
    return np.real(np.poly(roots)), True


@dataclass(frozen=True)
class ResidualCheck:
    """Whiteness and independence of the simulation residual (99 % bands, 25 lags)."""

    autocorrelation_ok: float
    cross_correlation_ok: float


class SRIVC:
    """SRIVC estimator of a continuous-time transfer function (scikit-learn style).

    Parameters
    ----------
    n, m
        Denominator and numerator orders (``0 <= m <= n``, ``n >= 1``).
    delay
        Known input delay (s); must be a whole number of sampling periods.
    hold
        Inter-sample behaviour of ``u``: ``"zoh"`` or ``"foh"``.
    max_iter, tol
        Iteration limit and relative parameter-change tolerance.
    lam
        Bandwidth (rad/s) of the initial state-variable filter; default a
        fiftieth of the Nyquist frequency, ``0.02 pi / dt`` (only the start of
        the iterations depends on it; set it near the expected bandwidth).
    discard
        Seconds at the start left out of the estimation (default: ten time
        constants of the slowest prefilter pole, re-evaluated per iteration).

    Attributes (after :meth:`fit`)
    --------------------------------
    model_ : TransferFunction
    theta_ : ndarray, ``[a_1..a_n, b_0..b_m]``
    covariance_ : ndarray
    std_ : ndarray (standard deviations of ``theta_``)
    fit_percent_ : float
    residual_variance_ : float
    residual_check_ : ResidualCheck
    n_iter_ : int
    converged_ : bool
    message_ : str

    >>> import numpy as np, scipy.signal
    >>> t = np.arange(0, 60, 0.01)
    >>> u = np.sign(np.sin(0.7 * t) + np.sin(2.3 * t))   # a two-tone square-ish input
    >>> sysd = scipy.signal.cont2discrete(([2.0], [1.0, 0.5]), 0.01, method="zoh")
    >>> y = scipy.signal.dlsim(sysd, u)[1][:, 0]
    >>> est = SRIVC(n=1, m=0).fit(t, u, y)
    >>> [round(float(x), 6) for x in est.theta_]   # a_1 = 0.5, b_0 = 2
    [0.5, 2.0]
    """

    def __init__(
        self,
        n: int,
        m: int,
        *,
        delay: float = 0.0,
        hold: Hold = "zoh",
        max_iter: int = 50,
        tol: float = 1e-8,
        lam: float | None = None,
        discard: float | None = None,
    ) -> None:
        self.n = n
        self.m = m
        self.delay = delay
        self.hold = hold
        self.max_iter = max_iter
        self.tol = tol
        self.lam = lam
        self.discard = discard

    # -- validation ---------------------------------------------------------------
    def _check_options(self) -> None:
        if int(self.n) != self.n or self.n < 1:
            raise IdentificationError(f"n must be an integer >= 1, got {self.n!r}")
        if int(self.m) != self.m or not 0 <= self.m <= self.n:
            raise IdentificationError(f"m must be an integer with 0 <= m <= n, got {self.m!r}")
        if self.hold not in ("zoh", "foh"):
            raise IdentificationError(f"hold must be 'zoh' or 'foh', got {self.hold!r}")
        if not (math.isfinite(self.delay) and self.delay >= 0):
            raise IdentificationError(f"delay must be finite and >= 0, got {self.delay!r}")

    # -- estimation ----------------------------------------------------------------
    def fit(self, t: ArrayLike, u: ArrayLike, y: ArrayLike) -> SRIVC:
        """Estimate the model from samples; returns ``self``."""
        self._check_options()
        tt, uu, yy, dt = _check_data(t, u, y)
        n, m = int(self.n), int(self.m)
        n_par = n + m + 1
        if tt.size < 10 * n_par:
            raise IdentificationError(
                f"{tt.size} samples are too few for {n_par} parameters; give at least {10 * n_par}"
            )
        shift = round(self.delay / dt)
        if abs(shift * dt - self.delay) > 1e-9 * max(1.0, self.delay):
            raise IdentificationError(
                f"delay {self.delay} s is not a whole number of sampling periods ({dt} s)"
            )
        ud = np.concatenate([np.zeros(shift), uu[: uu.size - shift]]) if shift else uu
        lam = float(self.lam) if self.lam is not None else 0.02 * math.pi / dt
        # 1. state-variable-filter least squares
        a_svf = np.real(np.poly(np.full(n, -lam)))
        theta = self._iv_step(a_svf, yy, ud, None, dt, tt)
        converged, message = False, ""
        it = 0
        self._k0: int | None = None
        for it in range(1, int(self.max_iter) + 1):
            a_hat = np.concatenate([[1.0], theta[:n]])
            b_hat = theta[n:]
            # an unstable estimate (likely in early iterations with noisy data) is
            # mirrored into the left half-plane for the prefilter and auxiliary model
            a_pre, _ = _stabilise(a_hat)
            x_hat = _simulate(b_hat, a_pre, ud, dt, self.hold)
            if not np.all(np.isfinite(x_hat)) or np.max(np.abs(x_hat)) > 1e12 * (
                1.0 + np.max(np.abs(yy))
            ):
                message = (
                    f"iteration {it}: the auxiliary model is unstable (roots "
                    f"{np.roots(a_hat)}); try other orders, a longer record or a richer input"
                )
                break
            if it == 2:
                # the discarded start is fixed from the first auxiliary model on, so that
                # the iterations work on one sample set and can settle
                self._k0 = self._discard_index(a_pre, tt)
            new = self._iv_step(a_pre, yy, ud, x_hat, dt, tt)
            change = float(np.linalg.norm(new - theta)) / max(float(np.linalg.norm(new)), 1e-300)
            theta = new
            if change < self.tol:
                converged = True
                message = f"converged in {it} iterations (relative change {change:.1e})"
                break
        else:
            message = (
                f"no convergence in {self.max_iter} iterations (last relative change "
                f"{change:.2e} > tol {self.tol:g}); the model orders may not suit the data"
            )
        if converged and np.any(np.roots(np.concatenate([[1.0], theta[:n]])).real >= 0):
            message += "; the estimated model is unstable"
        if not converged:
            warnings.warn(f"SRIVC: {message}", ConvergenceWarning, stacklevel=2)
        self._finish(theta, yy, ud, dt, tt, n, converged, message, it)
        return self

    def _discard_index(self, a: FloatArray, tt: FloatArray) -> int:
        k0 = getattr(self, "_k0", None)
        if k0 is not None:
            return int(k0)
        if self.discard is not None:
            seconds = float(self.discard)
        else:
            slowest = float(np.min(np.abs(np.roots(a).real))) if a.size > 1 else 1.0
            seconds = 10.0 / max(slowest, 1e-12)
        seconds = min(seconds, 0.5 * (tt[-1] - tt[0]))  # keep at least half the record
        return int(np.searchsorted(tt - tt[0], seconds))

    def _iv_step(
        self,
        a_pre: FloatArray,
        y: FloatArray,
        u: FloatArray,
        x_hat: FloatArray | None,
        dt: float,
        tt: FloatArray,
    ) -> FloatArray:
        n, m = int(self.n), int(self.m)
        bank_foh = _filter_bank(a_pre, dt, "foh")
        bank_u = _filter_bank(a_pre, dt, self.hold)
        yf = _filtered(y, bank_foh)  # columns p^0..p^n
        uf = _filtered(u, bank_u)
        k0 = self._discard_index(a_pre, tt)
        # regressor: [-p^(n-1) y_f, ..., -y_f, p^m u_f, ..., u_f]
        phi = np.column_stack([-yf[:, n - 1 :: -1][:, :n], uf[:, m::-1]])
        if x_hat is None:
            zeta = phi
        else:
            xf = _filtered(x_hat, bank_foh)
            zeta = np.column_stack([-xf[:, n - 1 :: -1][:, :n], uf[:, m::-1]])
        target = yf[:, n]
        # equilibrate the columns (filtered derivatives differ by powers of the bandwidth)
        scale = 1.0 / np.maximum(np.linalg.norm(phi[k0:], axis=0), 1e-300)
        ps, zs = phi[k0:] * scale, zeta[k0:] * scale
        lhs = zs.T @ ps
        rhs = zs.T @ target[k0:]
        if np.linalg.cond(lhs) > 1e14:
            raise IdentificationError(
                "the normal equations are singular: the input does not excite the model "
                "(use a richer input, e.g. a PRBS or multisine) or the orders are too high"
            )
        self._last_zeta = zeta[k0:]
        return np.asarray(np.linalg.solve(lhs, rhs) * scale, dtype=np.float64)

    def _finish(
        self,
        theta: FloatArray,
        y: FloatArray,
        u: FloatArray,
        dt: float,
        tt: FloatArray,
        n: int,
        converged: bool,
        message: str,
        n_iter: int,
    ) -> None:
        a_hat = np.concatenate([[1.0], theta[:n]])
        b_hat = theta[n:]
        with np.errstate(over="ignore", invalid="ignore"):
            x_hat = _simulate(b_hat, a_hat, u, dt, self.hold)
        if not np.all(np.isfinite(x_hat)):
            raise IdentificationError(
                f"the estimated model is unstable and its simulation diverges ({message}); "
                "try other orders or a longer, richer record"
            )
        k0 = self._discard_index(_stabilise(a_hat)[0], tt)
        resid = y - x_hat
        sigma2 = float(np.var(resid[k0:]))
        zeta = self._last_zeta
        cov = sigma2 * np.linalg.inv(zeta.T @ zeta)
        self.theta_ = theta
        self.model_ = TransferFunction(b_hat, a_hat, self.delay)
        self.covariance_ = cov
        self.std_ = np.sqrt(np.diag(cov))
        self.residual_variance_ = sigma2
        self.fit_percent_ = fit_percent(y[k0:], x_hat[k0:])
        self.y_hat_ = x_hat
        self.residual_check_ = _residual_check(resid[k0:], u[k0:])
        self.converged_ = converged
        self.message_ = message
        self.n_iter_ = n_iter

    def predict(self, t: ArrayLike, u: ArrayLike) -> FloatArray:
        """Simulate the fitted model (delay included) for input samples *u* from rest."""
        if not hasattr(self, "model_"):
            raise IdentificationError("call fit() before predict()")
        tt = np.asarray(t, dtype=np.float64)
        uu = np.asarray(u, dtype=np.float64)
        dt = float(np.mean(np.diff(tt)))
        shift = round(self.delay / dt)
        ud = np.concatenate([np.zeros(shift), uu[: uu.size - shift]]) if shift else uu
        return _simulate(self.model_.num, self.model_.den, ud, dt, self.hold)


def _residual_check(resid: FloatArray, u: FloatArray, lags: int = 25) -> ResidualCheck:
    """Fraction of autocorrelation (lags 1..25) and cross-correlation (lags 0..25) values
    inside the 99 % band ``2.58 / sqrt(N)`` of a white, input-independent residual."""
    n = resid.size
    r = resid - resid.mean()
    v = u - u.mean()
    band = 2.58 / math.sqrt(n)
    denom = float(np.sqrt(np.sum(r * r) * np.sum(v * v)))
    ac = [float(np.sum(r[k:] * r[: n - k]) / np.sum(r * r)) for k in range(1, lags + 1)]
    cc = [float(np.sum(r[k:] * v[: n - k]) / denom) for k in range(0, lags + 1)]
    return ResidualCheck(float(np.mean(np.abs(ac) <= band)), float(np.mean(np.abs(cc) <= band)))
