"""The Hessenberg-form evaluator against LAPACK's dense solve and against closed forms."""

import numpy as np
import pytest

from aodi._resolvent import HessenbergForm
from aodi.models import TransferFunction
from aodi.statespace import StateSpace
from precise import mp_transfer


def _dense(A, B, C, s):
    """The independent check: a fresh LU (numpy.linalg.solve, LAPACK gesv) at every point."""
    lhs = s[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    return C[None] @ np.linalg.solve(lhs, np.broadcast_to(B, (s.size, *B.shape)))


@pytest.mark.parametrize("seed", range(12))
def test_random_systems_match_a_dense_solve(seed):
    # tolerance: both are backward-stable solves of the same systems, so they agree to
    # a few hundred eps times the condition number of s I - A (which we bound below)
    rng = np.random.default_rng(seed)
    n, m, p = int(rng.integers(1, 16)), int(rng.integers(1, 4)), int(rng.integers(1, 4))
    A = rng.normal(size=(n, n)) * 10.0 ** rng.uniform(-3, 3, size=(n, 1))  # badly scaled rows
    B, C = rng.normal(size=(n, m)), rng.normal(size=(p, n))
    off_axis = rng.normal(size=20) + 1j * rng.normal(size=20)
    s = np.concatenate([1j * np.logspace(-3, 4, 60), off_axis])
    got, bad = HessenbergForm.of(A, B, C).evaluate(s)
    assert not bad.any()
    ref = _dense(A, B, C, s)
    cond = np.linalg.cond(s[:, None, None] * np.eye(n)[None] - A[None])
    scale = (
        np.linalg.norm(C)
        * np.linalg.norm(B)
        * np.array([np.linalg.norm(np.linalg.inv(k * np.eye(n) - A), 2) for k in s])
    )
    err = np.max(np.abs(got - ref), axis=(1, 2))
    assert np.all(err <= 1e3 * np.finfo(float).eps * cond * scale)


def test_a_jordan_block_matches_its_closed_form():
    # Q = 1/(eps s + 1)^N has one pole of multiplicity N: a defective A (no eigenbasis)
    eps, N = 0.02, 4
    sys = TransferFunction([1.0], np.poly(np.full(N, -1.0 / eps)) * eps**N).to_ss()
    w = np.logspace(-2, 5, 300)
    exact = 1.0 / (1j * w * eps + 1.0) ** N
    np.testing.assert_allclose(sys.freqresp(w)[:, 0, 0], exact, rtol=1e-12, atol=0)


def test_an_exact_pole_on_the_grid_still_raises_as_numpy_does():
    integrator = StateSpace([[0.0]], [[1.0]], [[1.0]], [[0.0]])
    _, bad = HessenbergForm.of(integrator.A, integrator.B, integrator.C).evaluate(
        np.array([0.0j, 1.0j])
    )
    assert bad.tolist() == [True, False]
    with pytest.raises(np.linalg.LinAlgError):
        integrator.evaluate(np.array([0.0, 1.0j]))
    np.testing.assert_allclose(integrator.evaluate(np.array([2.0j]))[0, 0, 0], -0.5j)


def test_the_state_space_keeps_its_form_and_stays_immutable():
    sys = TransferFunction([1.0, 3.0], [1.0, 2.0, 5.0]).to_ss()
    w = np.array([0.0, 1.0, 10.0])
    first = sys.freqresp(w)
    assert sys.hessenberg_form() is sys.hessenberg_form()  # computed once
    np.testing.assert_array_equal(sys.freqresp(w), first)
    with pytest.raises(AttributeError):
        sys._hessenberg = None  # type: ignore[misc]
    # closed form (s + 3)/(s^2 + 2 s + 5) at s = j w
    s = 1j * w
    np.testing.assert_allclose(first[:, 0, 0], (s + 3) / (s**2 + 2 * s + 5), rtol=1e-13)


@pytest.mark.parametrize("w", [1e-3, 0.3, 10.0, 1e3])
def test_the_two_cart_loop_against_fifty_digits(w):
    # The rational part of the delayed two-cart loop (11 states: carts with their rigid-body
    # mode, Gp's observer, Q of order 4) against a 50-digit evaluation. The bound is norm-wise,
    # relative to the largest entry, which is what a backward-stable method guarantees (the
    # orthogonal reduction mixes the states, so an entry rolled off far below the others,
    # 1e-10 of the largest at 1e3 rad/s here, is only accurate relative to the largest one;
    # MATLAB's and SLICOT's Hessenberg method have the same property). At 1e-3 rad/s numpy's
    # dense LU is off by 8e-7 of the largest entry on this matrix, and this method by 1.5e-12.
    from aodi.controller import AODIDesign
    from aodi.examples.two_cart import model as carts
    from aodi.loop import ClosedLoop

    design = AODIDesign.from_eps(carts.primary_model(), 0.02, order=4)
    H = ClosedLoop(design, carts.cart_plant(k2=1.2, b1=0.12)).system.H
    exact = mp_transfer(H.A, H.B, H.C, H.D, w)
    got = H.freqresp(np.array([w]))[0]
    assert np.max(np.abs(got - exact)) <= 1e-11 * np.max(np.abs(exact))
