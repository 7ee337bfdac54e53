"""The rightmost modes of a delayed system: located by Newton's method, then certified.

Newton's method on the exact characteristic function ``chi`` (through its
logarithmic derivative) finds modes near its starts, the eigenvalues of a
Pade model; nothing in it guarantees that no mode lies further right (two
close modes can draw both starts to one of them, and a long delay's modes
are far from where Pade is accurate). :func:`certify_rightmost` therefore
counts, by the argument principle on the shifted line ``Re s = sigma``
(:meth:`aodi.delay.DelayedSystem.shifted`), the modes right of the located
rightmost one. Where that count is not zero, it searches again (Newton from
higher-order Pade eigenvalues and from the dips of ``|chi|`` along the line;
then, if that fails, it brackets the spectral abscissa by counting on lines
further right and starts Newton next to it) until the count is zero. The
line of the last count is the certificate: no mode lies right of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..delay import DelayedSystem
from ..errors import ModelError, NumericalError, ResourceLimitError
from ._argument import Contour, mode_contour
from ._grid import characteristic_frequencies

__all__ = ["DelayedModes", "RightmostCertificate", "certify_rightmost", "delayed_modes"]

#: Order of the Pade approximation whose eigenvalues start Newton's method.
PADE_START_ORDER = 8
#: How many of the rightmost Pade eigenvalues (upper half-plane) start Newton's method.
NEWTON_STARTS = 12
#: Newton's method on chi stops when the step is below this, relative to max(1, |s|).
NEWTON_TOL = 1e-11
#: ... or when its last NEWTON_STALL_STEPS steps are all below NEWTON_STALL_TOL (relative)
#: and no longer shrink (an ill-conditioned root that rounding keeps from converging further).
NEWTON_STALL_TOL = 1e-7
NEWTON_STALL_STEPS = 4
#: The certificate line lies right of the located rightmost mode by this, relative to the
#: larger of that mode's modulus and the system's slowest corner frequency (time-covariant).
CERTIFY_GAP = 1e-8
#: How many searches for a missed rightmost mode are made before giving up.
CERTIFY_ROUNDS = 6
#: Pade orders whose eigenvalues restart Newton's method when a mode was missed (above
#: about 18 python-control's Pade coefficients span too many decades to be balanced).
SEARCH_PADE_ORDERS = (12, 16)
#: How many dips of |chi| along a certificate line start Newton's method.
LINE_STARTS = 8
#: Bracketing the abscissa stops when the bracket is this narrow (relative).
BRACKET_RTOL = 1e-3
#: How the reason for a neutral chain right of a line begins (no line further right helps).
NEUTRAL_CHAIN = "the delayed signals feed through to themselves"


@dataclass(frozen=True, kw_only=True)
class DelayedModes:
    """Modes of a delayed system located by Newton's method on its exact ``chi``.

    ``roots`` are distinct (conjugates included), sorted by decreasing real
    part; ``errors`` the size of the last Newton step of each.

    Attributes
    ----------
    roots : ndarray
        The modes, by decreasing real part.
    errors : ndarray
        The last Newton step of each.
    """

    roots: NDArray[np.complex128]
    errors: NDArray[np.float64]

    @property
    def rightmost(self) -> complex | None:
        """The located mode with the largest real part (None if none converged)."""
        return complex(self.roots[0]) if self.roots.size else None

    def right_half_plane(self) -> int:
        """How many located modes lie right of the axis by more than their error."""
        return int(np.sum(self.roots.real > self.errors))


def _newton(
    sys: DelayedSystem, starts: NDArray[np.complex128], max_iter: int = 60
) -> list[tuple[complex, float] | None]:
    """Newton's method on ``chi`` via its logarithmic derivative, from every start at once.

    Each start iterates on its own (the batch only shares the evaluations);
    its entry is ``(root, last step)``, or None if it did not converge. An
    iterate converges when its step falls below :data:`NEWTON_TOL` (relative),
    or, for an ill-conditioned root (two roots close together, where rounding
    keeps the steps from shrinking that far), when its steps have stopped
    shrinking below :data:`NEWTON_STALL_TOL`: the largest of its last
    :data:`NEWTON_STALL_STEPS` steps is then its error. The iterations run in compiled
    code (:meth:`aodi.delay.DelayedSystem.newton_roots`).
    """
    roots, errors, ok = sys.newton_roots(
        starts, max_iter=max_iter, tol=NEWTON_TOL, stall_tol=NEWTON_STALL_TOL,
        stall_steps=NEWTON_STALL_STEPS,
    )  # fmt: skip
    return [(complex(r), float(e)) if good else None
            for r, e, good in zip(roots, errors, ok, strict=True)]  # fmt: skip


def delayed_modes(sys: DelayedSystem, *, starts: int = NEWTON_STARTS) -> DelayedModes:
    """The rightmost modes of a delayed system, by Newton's method on the exact ``chi``.

    Started from the *starts* rightmost eigenvalues (upper half-plane and real
    axis) of a Pade approximation of order :data:`PADE_START_ORDER`. Every
    returned root is a zero of the exact characteristic function to the
    Newton step reported; the set need not contain every mode, so the largest
    real part is a lower bound on the spectral abscissa.
    :func:`closed_loop_stability` certifies it (no mode to its right) by
    counting the modes right of it.

    Parameters
    ----------
    sys : DelayedSystem
        The system.
    starts : int, optional
        How many Pade eigenvalues start a Newton iteration.

    Returns
    -------
    DelayedModes
        The roots found and their last Newton steps.
    """
    return _locate(sys, _pade_starts(sys, PADE_START_ORDER, starts))


def _pade_starts(sys: DelayedSystem, order: int, count: int) -> NDArray[np.complex128]:
    """The *count* rightmost eigenvalues (upper half-plane) of a Pade model of *order*."""
    approx = sys.pade_modes(order)
    approx = approx[approx.imag >= 0]
    return np.asarray(approx[np.argsort(-approx.real)[:count]], dtype=np.complex128)


def _locate(sys: DelayedSystem, starts: NDArray[np.complex128]) -> DelayedModes:
    """Newton from every start; the distinct roots (conjugates added), rightmost first."""
    found: list[complex] = []
    errs: list[float] = []
    for res in _newton(sys, starts):
        if res is None:
            continue
        root, err = res
        for cand in (root, root.conjugate()) if abs(root.imag) > err else (complex(root.real),):
            scale = max(1.0, abs(cand))
            if all(abs(cand - f) > 1e-7 * scale for f in found):
                found.append(cand)
                errs.append(max(err, 1e-14 * scale))
    return _sorted_modes(found, errs)


def _sorted_modes(found: list[complex], errs: list[float]) -> DelayedModes:
    if not found:
        return DelayedModes(roots=np.zeros(0, dtype=np.complex128), errors=np.zeros(0))
    roots = np.asarray(found, dtype=np.complex128)
    idx = np.argsort(-roots.real, kind="stable")
    return DelayedModes(roots=roots[idx], errors=np.asarray(errs, dtype=np.float64)[idx])


def _merge(a: DelayedModes, b: DelayedModes) -> DelayedModes:
    """The modes of *a* and those of *b* that are not already in *a*."""
    found, errs = a.roots.tolist(), a.errors.tolist()
    for root, err in zip(b.roots.tolist(), b.errors.tolist(), strict=True):
        if all(abs(root - f) > 1e-7 * max(1.0, abs(root)) for f in found):
            found.append(root)
            errs.append(err)
    return _sorted_modes(found, errs)


@dataclass(frozen=True, kw_only=True)
class RightmostCertificate:
    """The located modes and a line right of which the system has none.

    Attributes
    ----------
    modes : DelayedModes
        Every mode located, the rightmost first.
    line : float or None
        No mode lies in ``Re s > line`` (counted by the argument principle);
        None if that could not be certified.
    contour : Contour or None
        The count on that line.
    reason : str
        Why the rightmost mode is not certified (empty if it is).
    """

    modes: DelayedModes
    line: float | None
    contour: Contour | None
    reason: str

    @property
    def certified(self) -> bool:
        """True if no mode lies right of :attr:`line`."""
        return self.line is not None

    @property
    def error(self) -> float | None:
        """Bound on ``|max Re - rightmost.real|``: the Newton step and the line's distance."""
        rm = self.modes.rightmost
        if rm is None:
            return None
        err = float(self.modes.errors[0])
        return err if self.line is None else max(err, self.line - rm.real)


def _right_of(sys: DelayedSystem, line: float) -> tuple[Contour | None, str]:
    """The argument principle for the modes in ``Re s > line``, or None and the reason."""
    try:
        shifted = sys.shifted(line)
    except ModelError as exc:
        return None, str(exc)
    if shifted.is_neutral and shifted.neutral_radius >= 1.0:
        return None, (
            f"{NEUTRAL_CHAIN} with gain {shifted.neutral_radius:.4g} >= 1 on the line "
            f"Re s = {line:.6g}: a neutral chain of infinitely many modes lies right of it"
        )
    try:
        return mode_contour(shifted), ""
    except (NumericalError, ResourceLimitError) as exc:
        return None, str(exc)


def _bracket(
    sys: DelayedSystem, line: float, contour: Contour, w_ref: float
) -> tuple[float, Contour] | None:
    """A line within :data:`BRACKET_RTOL` left of the spectral abscissa, with modes right of it.

    *line* has modes right of it (its *contour* counts them); lines further
    right are counted until one has none, then the bracket is bisected.
    """
    lo, lo_c = line, contour
    step = max(abs(line), w_ref) * 0.05
    for _ in range(60):
        c, _ = _right_of(sys, lo + step)
        if c is None:
            return None
        if c.count == 0:
            break
        lo, lo_c = lo + step, c
        step *= 2.0
    else:
        return None
    hi = lo + step
    while hi - lo > BRACKET_RTOL * max(abs(lo), w_ref):
        mid = 0.5 * (lo + hi)
        c, _ = _right_of(sys, mid)
        if c is None:
            return None
        if c.count > 0:
            lo, lo_c = mid, c
        else:
            hi = mid
    return lo, lo_c


def _search(sys: DelayedSystem, line: float, contour: Contour) -> DelayedModes:
    """Newton from the dips of ``|chi|`` along the line and from higher-order Pade models."""
    starts = [line + 1j * contour.dips(LINE_STARTS)]
    starts += [_pade_starts(sys, order, 3 * NEWTON_STARTS) for order in SEARCH_PADE_ORDERS]
    return _locate(sys, np.concatenate(starts))


def certify_rightmost(sys: DelayedSystem, modes: DelayedModes) -> RightmostCertificate:
    """Certify that no mode of *sys* lies right of the rightmost of *modes*, searching for
    the ones that were missed until none is (see the module docstring).

    Parameters
    ----------
    sys : DelayedSystem
        The system.
    modes : DelayedModes
        Modes located so far (from :func:`delayed_modes`).

    Returns
    -------
    RightmostCertificate
        The modes (with any found on the way) and the certified line.
    """
    corners = characteristic_frequencies([sys])
    w_ref = float(corners[0]) if corners.size else 1.0 / max(sys.delays)
    widen = 1.0
    reason = "no mode of the characteristic function was located"
    for attempt in range(CERTIFY_ROUNDS):
        rm = modes.rightmost
        if rm is None:
            modes = _merge(modes, _locate(sys, _pade_starts(sys, SEARCH_PADE_ORDERS[0], 36)))
            if modes.rightmost is None:
                break
            continue
        err = float(modes.errors[0])
        line = rm.real + widen * max(10.0 * err, CERTIFY_GAP * max(abs(rm), w_ref))
        contour, reason = _right_of(sys, line)
        if contour is None:
            if reason.startswith(NEUTRAL_CHAIN):
                return RightmostCertificate(modes=modes, line=None, contour=None, reason=reason)
            # rounding dominates chi so close to the mode (a multiple or ill-conditioned
            # one): count on a line further right, the bound on max Re growing with it
            widen *= 30.0
            continue
        if contour.count == 0:
            return RightmostCertificate(modes=modes, line=line, contour=contour, reason="")
        where = line, contour
        if attempt >= 1:  # the starts did not reach it: close in on the abscissa first
            where = _bracket(sys, line, contour, w_ref) or where
        found = _merge(modes, _search(sys, *where))
        assert found.rightmost is not None
        if found.rightmost.real <= line:
            widen *= 30.0  # nothing further right: perhaps rm itself lies right of the line
        modes = found
        reason = (
            f"{contour.count} mode(s) lie right of Re s = {line:.6g} and the search did not "
            "locate them"
        )
    return RightmostCertificate(modes=modes, line=None, contour=None, reason=reason)
