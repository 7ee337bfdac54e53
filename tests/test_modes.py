"""The rightmost modes of delayed systems: located by Newton, certified by a shifted count.

Independent references: the scalar delay equation ``s + a + b e^{-s tau} = 0``,
whose roots are ``-a + W_k(-b tau e^{a tau}) / tau`` (Lambert W, branch k;
the principal branch gives the rightmost root, Shinozaki and Mori 2006),
and python-control's Pade-12 eigenvalues of the seed-67 loop of the
property tests, two real poles 0.13 % apart.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.special

from aodi.analysis import closed_loop_stability, count_rhp_zeros
from aodi.analysis._modes import (
    DelayedModes,
    _bracket,
    _right_of,
    certify_rightmost,
    delayed_modes,
)
from aodi.delay import DelayedSystem
from aodi.loop import ClosedLoop
from aodi.statespace import StateSpace
from random_loops import python_control_poles, random_case, scaled_time


def _scalar(a: float, b: float, tau: float) -> DelayedSystem:
    """x' = -a x - b x(t - tau) + w: chi(s) = s + a + b e^{-s tau}."""
    H = StateSpace([[-a]], [[1.0, -b]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]])
    return DelayedSystem(H, tau)


def _lambert_root(a: float, b: float, tau: float, k: int = 0) -> complex:
    return complex(-a + scipy.special.lambertw(-b * tau * np.exp(a * tau), k) / tau)


CASES = [(1.0, 2.0, 0.5), (0.5, 1.0, 2.0), (2.0, -1.5, 1.0), (0.2, 3.0, 0.9)]


@pytest.mark.parametrize(("a", "b", "tau"), CASES)
def test_shifted_system_moves_the_modes(a, b, tau):
    sys = _scalar(a, b, tau)
    s = np.array([0.3 + 1.0j, -0.2 + 4.0j, 1.5])
    sigma = -0.7
    np.testing.assert_allclose(
        sys.shifted(sigma).characteristic(s), sys.characteristic(s + sigma), rtol=1e-13
    )
    np.testing.assert_allclose(sys.shifted(sigma).evaluate(s), sys.evaluate(s + sigma), rtol=1e-13)
    root = _lambert_root(a, b, tau)
    # the count right of a line just left / right of the rightmost root (its conjugate too)
    pair = 2 if abs(root.imag) > 1e-12 else 1
    assert count_rhp_zeros(sys.shifted(root.real - 1e-3))[0] == pair
    assert count_rhp_zeros(sys.shifted(root.real + 1e-3))[0] == 0


@pytest.mark.parametrize(("a", "b", "tau"), CASES)
def test_certificate_finds_the_rightmost_root_from_nothing(a, b, tau):
    sys = _scalar(a, b, tau)
    empty = DelayedModes(roots=np.zeros(0, dtype=np.complex128), errors=np.zeros(0))
    cert = certify_rightmost(sys, empty)
    root = _lambert_root(a, b, tau)
    assert cert.certified
    assert cert.modes.rightmost.real == pytest.approx(root.real, rel=1e-9, abs=1e-12)
    assert abs(abs(cert.modes.rightmost.imag) - abs(root.imag)) < 1e-9 * abs(root)
    assert cert.line >= root.real and cert.error >= cert.line - cert.modes.rightmost.real


@pytest.mark.parametrize(("a", "b", "tau"), CASES)
def test_certificate_finds_the_rightmost_root_from_another_branch(a, b, tau):
    # only the root of Lambert W's branch 1 (further left) is "located" to begin with
    sys = _scalar(a, b, tau)
    other = _lambert_root(a, b, tau, 1)
    start = DelayedModes(
        roots=np.array([other, other.conjugate()]), errors=np.array([1e-14, 1e-14])
    )
    cert = certify_rightmost(sys, start)
    root = _lambert_root(a, b, tau)
    assert cert.certified
    assert cert.modes.rightmost.real == pytest.approx(root.real, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize(("a", "b", "tau"), CASES[:2])
def test_bracket_closes_in_on_the_abscissa(a, b, tau):
    sys = _scalar(a, b, tau)
    root = _lambert_root(a, b, tau)
    line = root.real - 2.0
    contour, _ = _right_of(sys, line)
    assert contour is not None and contour.count > 0
    lo, c = _bracket(sys, line, contour, 1.0)
    assert c.count > 0  # still modes right of the bracket's left end
    assert root.real - 1e-3 * max(abs(lo), 1.0) <= lo < root.real


@pytest.mark.parametrize("a", [0.1, 1.0, 10.0])
def test_seed67_rightmost_pole_certified_at_every_time_scale(a):
    # two real poles at -0.357536 and -0.358845 (python-control, Pade-12): at 10x time,
    # Newton from the Pade starts used to land on the second and report it as rightmost
    c = scaled_time(random_case(67), a)
    v = closed_loop_stability(ClosedLoop(c.design, c.G))
    ref = python_control_poles(c)
    assert v.stable and v.rightmost_certified
    assert v.max_real_part == pytest.approx(float(np.max(ref.real)), rel=1e-6)
    assert v.max_real_part_error <= 1e-6 * abs(v.max_real_part)


def test_missed_rightmost_pole_is_found_by_the_search():
    # the located modes without the rightmost one: the certificate must find it again
    c = scaled_time(random_case(67), 10.0)
    sys = ClosedLoop(c.design, c.G).system
    modes = delayed_modes(sys)
    keep = modes.roots.real < modes.roots.real[0] - 1e-6
    cert = certify_rightmost(sys, DelayedModes(roots=modes.roots[keep], errors=modes.errors[keep]))
    assert cert.certified
    assert cert.modes.rightmost.real == pytest.approx(
        float(np.max(python_control_poles(c).real)), rel=1e-6
    )


def _lambert_count(a: float, b: float, tau: float) -> int:
    """Roots of s + a + b e^{-s tau} in Re s > 0, from the Lambert W branches (each branch
    k gives one root; k and -1 - k are conjugates; the real parts fall with |k|)."""
    count = 0
    for k in range(-20000, 20000):
        if _lambert_root(a, b, tau, k).real > 0:
            count += 1
    return count


@pytest.mark.parametrize(("a", "b", "tau"), [(1.0, 40.0, 0.3), (0.5, -250.0, 0.05),
                                             (2.0, 900.0, 0.02)])  # fmt: skip
def test_many_unstable_modes_counted_exactly_through_the_bands(a, b, tau):
    # a delay loop with a gain far above one: |h| = |b|/|s + a| stays above 2 up to |b|/2,
    # where e^{-s tau} has turned b tau / (4 pi) times; the bands count that stretch
    # without sampling every turn. The independent count: the Lambert W branches.
    expected = _lambert_count(a, b, tau)
    assert expected >= 4
    assert count_rhp_zeros(_scalar(a, b, tau))[0] == expected
