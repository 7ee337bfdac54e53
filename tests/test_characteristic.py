"""The compiled characteristic function of a delayed system against 50 digits and closed forms."""

import numpy as np
import pytest

from aodi._characteristic import characteristic_log_derivative, characteristic_values
from aodi.delay import DelayedSystem
from aodi.statespace import StateSpace
from precise import mp_characteristic


@pytest.mark.parametrize("seed", range(10))
def test_the_compiled_characteristic_function_against_fifty_digits(seed):
    # chi = det [[s I - A, -B_z E], [-C_z, I - D_zz E]] and chi'/chi = trace(M^-1 M') of a
    # random system with 1-3 delay channels (D_zz nonzero in half of them), at points on
    # and off the axis, against mpmath at 50 digits. Tolerance: both evaluations are
    # backward stable (partial pivoting), so the relative error
    # is a few hundred eps times the condition of chi at the point; the points are kept
    # away from its zeros (|chi| not below 1e-3 of the size of its terms' product).
    rng = np.random.default_rng(500 + seed)
    n, m, p, k = (int(rng.integers(1, 9)), int(rng.integers(1, 3)), int(rng.integers(1, 3)),
                  int(rng.integers(1, 4)))  # fmt: skip
    A = rng.normal(size=(n, n)) - 2.0 * np.eye(n)
    B, C = rng.normal(size=(n, m + k)), rng.normal(size=(p + k, n))
    d_zz = 0.3 * rng.normal(size=(k, k)) * (seed % 2)
    taus = rng.uniform(0.05, 2.0, size=k)
    s = np.concatenate(
        [1j * np.array([0.0, 0.3, 2.0, 15.0]), rng.normal(size=4) + 3j * rng.normal(size=4)]
    )
    chi = characteristic_values(A, B[:, m:], C[p:], d_zz, taus, s)
    ld = characteristic_log_derivative(A, B[:, m:], C[p:], d_zz, taus, s)
    for i, z in enumerate(s):
        ref_chi, ref_ld = mp_characteristic(A, B[:, m:], C[p:], d_zz, taus, complex(z))
        scale = np.prod(np.abs(z) + np.abs(np.linalg.eigvals(A))) * max(1.0, np.max(np.abs(B))) ** k
        if abs(ref_chi) < 1e-3 * scale:
            continue  # too near a zero for a relative check of this tolerance
        assert abs(chi[i] - ref_chi) <= 1e-11 * abs(ref_chi), (z, chi[i], ref_chi)
        assert abs(ld[i] - ref_ld) <= 1e-9 * max(1.0, abs(ref_ld)), (z, ld[i], ref_ld)


def test_the_characteristic_function_of_one_delay_loop_in_closed_form():
    # x' = -a x + b x(t - tau): chi = s + a - b e^(-s tau) (a closed form), at points where
    # chi is far from zero; and a gain without states (the dense path)
    a, b, tau = 1.5, 0.7, 0.4
    A, B_z, C_z = np.array([[-a]]), np.array([[b]]), np.array([[1.0]])
    s = np.array([0.0, 1j, 5j, -0.5 + 2j])
    exact = s + a - b * np.exp(-s * tau)
    chi = characteristic_values(A, B_z, C_z, np.zeros((1, 1)), np.array([tau]), s)
    np.testing.assert_allclose(chi, exact, rtol=1e-15)
    ld = characteristic_log_derivative(A, B_z, C_z, np.zeros((1, 1)), np.array([tau]), s)
    np.testing.assert_allclose(ld, (1 + b * tau * np.exp(-s * tau)) / exact, rtol=1e-14)
    # no states: chi = 1 - d e^(-s tau) is the dense path of DelayedSystem
    gain = DelayedSystem(StateSpace(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((2, 0)),
                                    [[0.0, 1.0], [1.0, 0.5]]), (tau,))  # fmt: skip
    np.testing.assert_allclose(gain.characteristic(s), 1 - 0.5 * np.exp(-s * tau), rtol=1e-15)


@pytest.mark.parametrize("seed", range(6))
def test_the_bands_give_the_direct_turn(seed):
    # one delay channel, chi = det(s I - A)(1 - h e): the turn of Phi over a grid counted
    # through R (where |h| >= 2) and R0 (where |h| <= 0.5) equals the turn from Phi sampled
    # densely everywhere (the same compiled bisection, no bands). Tolerance: both sum the
    # same continuous phase to rounding (1e-9 rad over thousands of steps).
    from aodi._characteristic import DIRECT, HIGH, LOW, refined_turn

    rng = np.random.default_rng(900 + seed)
    n = int(rng.integers(1, 6))
    A = rng.normal(size=(n, n)) - 3.0 * np.eye(n)
    b_z = rng.normal(size=(n, 1))
    c_z = rng.normal(size=(1, n))
    b_z *= 10.0 ** rng.uniform(1, 2) / abs((c_z @ np.linalg.solve(-A, b_z))[0, 0])  # |h(0)|
    d_zz = np.zeros((1, 1))
    tau = float(rng.uniform(0.05, 1.0))
    grid = np.linspace(0.0, 2000.0, 100001)
    s = 1j * grid
    h = np.array([(c_z @ np.linalg.solve(x * np.eye(n) - A, b_z))[0, 0] for x in s])
    g = np.abs(h)
    modes = np.where(
        (g[:-1] >= 2) & (g[1:] >= 2), HIGH, np.where((g[:-1] <= 0.5) & (g[1:] <= 0.5), LOW, DIRECT)
    ).astype(np.int8)
    kw = dict(w0=1.0, n=n, max_step=np.pi / 8, noise_width=1e-9, lo=1e-3, max_depth=40,
              max_points=10**6)  # fmt: skip
    st1, *_, direct = refined_turn(A, b_z, c_z, d_zz, np.array([tau]), grid,
                                   np.zeros(grid.size - 1, dtype=np.int8), **kw)  # fmt: skip
    st2, w, phi, _, banded = refined_turn(A, b_z, c_z, d_zz, np.array([tau]), grid, modes, **kw)
    assert st1 == st2 == 0
    assert np.sum(modes == HIGH) > 100 and np.sum(modes == LOW) > 100  # both kinds used
    assert abs(direct - banded) < 1e-9 * max(1.0, abs(direct))
    # Phi at the band points is chi / (s + w0)^n all the same
    ref = characteristic_values(A, b_z, c_z, d_zz, np.array([tau]), 1j * w) / (1j * w + 1.0) ** n
    np.testing.assert_allclose(phi, ref, rtol=1e-9)


def test_a_band_whose_premise_fails_is_reported():
    # |h| = 20/|jw + 1| falls to 1 near w = 20: a HIGH band across it must be refused
    from aodi._characteristic import BAND_BROKEN, HIGH, refined_turn

    grid = np.linspace(0.0, 40.0, 401)
    status, *_ = refined_turn(np.array([[-1.0]]), np.array([[20.0]]), np.array([[1.0]]),
                              np.zeros((1, 1)), np.ones(1), grid,
                              np.full(400, HIGH, dtype=np.int8), w0=1.0, n=1,
                              max_step=np.pi / 8, noise_width=1e-9, lo=1e-3, max_depth=40,
                              max_points=10**5)  # fmt: skip
    assert status == BAND_BROKEN
