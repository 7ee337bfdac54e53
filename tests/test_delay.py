"""DelayedSystem: a rational part closed through an exact delay."""

import numpy as np
import pytest

from aodi.analysis import count_rhp_zeros
from aodi.analysis.stability import plant_is_stable
from aodi.delay import DelayedSystem
from aodi.errors import ModelError
from aodi.models import TransferFunction
from aodi.signals import time_grid
from aodi.simulation import simulate_system
from aodi.statespace import StateSpace


def _delayed_feedback(k: float, tau: float) -> DelayedSystem:
    """x' = -k x(t - tau) + w, y = x: the classic scalar delay equation.

    H: inputs [w, z_del], outputs [y, z] with z = x and x' = w - k z_del.
    """
    H = StateSpace([[0.0]], [[1.0, -k]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]])
    return DelayedSystem(H, tau)


@pytest.mark.parametrize(("k", "tau"), [(1.0, 1.0), (1.0, 1.5), (1.0, 1.6), (2.0, 1.0)])
def test_scalar_delay_equation_stability_closed_form(k, tau):
    # x' = -k x(t - tau) is stable iff k tau < pi/2 (Hayes 1950; the classical result).
    sys = _delayed_feedback(k, tau)
    assert plant_is_stable(sys) == (k * tau < np.pi / 2)


def test_frequency_response_closed_form():
    # y/w = 1 / (s + k e^{-s tau})
    sys = _delayed_feedback(0.7, 0.4)
    w = np.logspace(-2, 2, 30)
    s = 1j * w
    np.testing.assert_allclose(
        sys.freqresp(w)[:, 0, 0], 1 / (s + 0.7 * np.exp(-0.4 * s)), rtol=1e-12
    )
    np.testing.assert_allclose(sys.characteristic(s), s + 0.7 * np.exp(-0.4 * s), rtol=1e-12)


def test_from_tf_matches_input_delay():
    G = TransferFunction([3.0, 1.0], [1.0, 2.0, 5.0], delay=0.3)
    ds = DelayedSystem.from_tf(G)
    w = np.logspace(-2, 2, 25)
    np.testing.assert_allclose(ds.freqresp(w)[:, 0, 0], G(1j * w), rtol=1e-11)
    assert not ds.is_neutral
    with pytest.raises(ModelError):
        DelayedSystem.from_tf(G.rational())


def test_pade_approximation_and_rhp_count():
    sys = _delayed_feedback(1.0, 1.6)  # unstable: one complex pair crossed (k tau > pi/2)
    count, _ = count_rhp_zeros(sys)
    assert count == 2
    approx = sys.pade(8)
    assert int(np.sum(approx.poles().real > 0)) == 2
    w = np.linspace(0.1, 1.5, 15)  # w tau <= 2.4, where an 8th-order Pade is accurate
    np.testing.assert_allclose(
        approx.freqresp(w)[:, 0, 0], sys.freqresp(w)[:, 0, 0], rtol=1e-6, atol=1e-8
    )


def test_simulation_matches_the_method_of_steps_solution():
    # x' = -x(t - 1) + 0, from rest but driven by w = 1: on [0, 1] x = t, on [1, 2]
    # x = t - (t - 1)^2 / 2 (integrate the delayed term by hand).
    sys = _delayed_feedback(1.0, 1.0)
    t = time_grid(2.0, 1e-3)
    y = simulate_system(sys, t, np.ones_like(t))[:, 0]
    exact = np.where(t <= 1, t, t - (t - 1) ** 2 / 2)
    np.testing.assert_allclose(y, exact, atol=1e-9)


def test_validation():
    H = StateSpace([[0.0]], [[1.0, -1.0]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]])
    with pytest.raises(ModelError, match="tau"):
        DelayedSystem(H, 0.0)
    with pytest.raises(ModelError, match="n_delay"):
        DelayedSystem(H, 1.0, n_delay=2)
    sys = DelayedSystem(H, 1.0)
    with pytest.raises(AttributeError):
        sys.tau = 2.0  # type: ignore[misc]


def test_a_delayed_system_and_its_loop_pickle():
    import pickle

    from aodi.controller import AODIDesign
    from aodi.examples.two_cart.model import cart_plant, primary_model
    from aodi.loop import ClosedLoop

    loop = ClosedLoop(AODIDesign.from_eps(primary_model(), 0.02, order=4), cart_plant())
    w = np.logspace(-2, 2, 7)
    copy = pickle.loads(pickle.dumps(loop))
    assert copy.G.tau == loop.G.tau and copy.G.n_delay == loop.G.n_delay
    np.testing.assert_array_equal(copy.G.freqresp(w), loop.G.freqresp(w))
    np.testing.assert_array_equal(copy.loop_gain(w), loop.loop_gain(w))
