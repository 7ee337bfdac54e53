import control
import numpy as np
import pytest

from aodi.controller import AODIDesign
from aodi.errors import DelayError
from aodi.loop import ClosedLoop
from aodi.models import TransferFunction


def test_state_space_loop_matches_exact_maps(rohrs_design, rohrs_G):
    loop = ClosedLoop(rohrs_design, rohrs_G)
    w = np.logspace(-3, 3, 60)
    H = loop.state_space.freqresp(w)
    assert loop.outputs == ("e", "u", "y", "d_l_hat") and loop.inputs == ("r", "d")
    for i, out in enumerate(loop.outputs):
        for j, inp in enumerate(loop.inputs):
            exact = loop.frequency_response(w, out, inp)  # the paper's (15)-(17), factor by factor
            np.testing.assert_allclose(H[:, i, j], exact, rtol=1e-9, atol=1e-12)


def test_paper_identity_for_P(rohrs_design, rohrs_G):
    # (17): P = (1 - (1 - G/Gp) Q)^-1 (1 - Q), written directly from the paper
    loop = ClosedLoop(rohrs_design, rohrs_G.with_delay(0.03))
    w = np.logspace(-2, 2, 30)
    g, gp, q = (m(1j * w) for m in (loop.G, rohrs_design.Gp, rohrs_design.Q))
    np.testing.assert_allclose(loop.sensitivity(w), (1 - q) / (1 - (1 - g / gp) * q), rtol=1e-12)
    # and the unity-feedback form 1/(1 + C G) away from w = 0
    L = loop.loop_gain(w)
    np.testing.assert_allclose(loop.sensitivity(w), 1 / (1 + L), rtol=1e-10)


def test_closed_loop_poles_agree_with_python_control(rohrs_design, rohrs_G):
    loop = ClosedLoop(rohrs_design, rohrs_G)
    c = rohrs_design.equivalent_controller
    ref = control.feedback(control.tf(c.num, c.den) * control.tf(rohrs_G.num, rohrs_G.den), 1)
    ours = np.sort_complex(loop.poles())
    # python-control's minimal loop lacks the observer's fixed mode at -0.8761 (Gp's pole)
    expected = np.sort_complex(np.append(ref.poles(), -0.8761))
    np.testing.assert_allclose(ours, expected, rtol=1e-8)


def test_characteristic_function_vanishes_at_the_poles(rohrs_design, rohrs_G):
    loop = ClosedLoop(rohrs_design, rohrs_G)
    poles = loop.poles()
    poles = poles[np.abs(poles + 0.8761) > 1e-6]
    scale = np.abs(loop.characteristic(1j * np.array([1.0, 10.0]))).max()
    assert np.abs(loop.characteristic(poles)).max() < 1e-9 * scale


def test_delayed_loop_has_no_state_space(rohrs_design, rohrs_G):
    loop = ClosedLoop(rohrs_design, rohrs_G.with_delay(0.05))
    with pytest.raises(DelayError, match="pade"):
        _ = loop.state_space
    assert loop.system.n_inputs == 2 and loop.system.delays == (0.05,)


def test_perfect_model_gives_P_equal_one_minus_Q():
    Gp = TransferFunction([2.0], [1.0, 3.0, 2.0])
    design = AODIDesign.from_eps(Gp, 0.05)
    loop = ClosedLoop(design, Gp)
    w = np.logspace(-2, 3, 20)
    np.testing.assert_allclose(loop.sensitivity(w), 1 - design.Q(1j * w), rtol=1e-12)


# -- Loop(K, G): any controller, shapes (p, m) ------------------------------------------------


def _mimo_case(delay: float = 0.0):
    """A 2 x 2 plant (stable, coupled) and a diagonal PI controller u = C (r - y)."""
    from aodi.statespace import StateSpace

    A = np.array([[-1.0, 0.4, 0.0], [0.0, -2.0, 0.5], [0.3, 0.0, -3.0]])
    B = np.array([[1.0, 0.0], [0.2, 1.0], [0.0, 0.7]])
    C = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.0]])
    G = StateSpace(A, B, C, np.zeros((2, 2)), delay=delay)
    kp, ki = np.diag([2.0, 1.5]), np.diag([1.0, 2.0])
    # C(s) = kp + ki / s on each channel: x' = e, u = ki x + kp e
    Cs = StateSpace(np.zeros((2, 2)), np.eye(2), ki, kp)
    return G, Cs, (A, B, C, kp, ki)


def test_a_2x2_loop_verdict_equals_python_control_eigenvalues():
    from aodi.analysis import closed_loop_stability
    from aodi.controller import Controller
    from aodi.loop import Loop

    G, Cs, (A, B, C, kp, ki) = _mimo_case()
    loop = Loop(Controller.error_feedback(Cs), G)
    assert loop.outputs == ("e1", "e2", "u1", "u2", "y1", "y2")
    v = closed_loop_stability(loop)
    ref = control.feedback(control.ss(A, B, C, 0) * control.ss(np.zeros((2, 2)), np.eye(2), ki, kp),
                           np.eye(2)).poles()  # fmt: skip
    np.testing.assert_allclose(np.sort_complex(v.poles), np.sort_complex(ref), rtol=1e-9)
    assert v.stable == bool(np.all(ref.real < 0))


def test_a_2x2_loop_with_a_delay_against_a_high_order_pade_model():
    from aodi.analysis import closed_loop_stability
    from aodi.controller import Controller
    from aodi.loop import Loop

    for tau in (0.1, 0.6, 1.5):  # stable, stable, two poles in the right half-plane
        G, Cs, (A, B, C, kp, ki) = _mimo_case(delay=tau)
        v = closed_loop_stability(Loop(Controller.error_feedback(Cs), G))
        n, d = control.pade(tau, 12)
        pade = control.append(control.ss(control.tf(n, d)), control.ss(control.tf(n, d)))
        plant = control.ss(A, B, C, 0) * pade
        cl = control.feedback(plant * control.ss(np.zeros((2, 2)), np.eye(2), ki, kp), np.eye(2))
        ref = cl.poles()
        assert v.stable == bool(np.all(ref.real < 0)), tau
        assert v.unstable_poles == int(np.sum(ref.real > 0)), tau
        assert v.rightmost_certified
        assert v.max_real_part == pytest.approx(float(np.max(ref.real)), rel=1e-6), tau


def test_a_users_own_controller_from_python_control():
    # the README's example: a PI controller from python-control around a delayed plant
    from aodi.analysis import closed_loop_stability, stability_margins
    from aodi.controller import Controller
    from aodi.convert import from_control
    from aodi.loop import Loop

    C = from_control(control.tf([2.0, 1.0], [1.0, 0.0]))  # 2 + 1/s
    G = TransferFunction([1.0], [1.0, 1.0], delay=0.2)
    loop = Loop(Controller.error_feedback(C, name="pi"), G)
    v, m = closed_loop_stability(loop), stability_margins(loop)
    # L = (2 s + 1)/(s (s + 1)) e^{-0.2 s}: |L| = 1 at w^4 - 3 w^2 - 1 = 0 (closed form)
    wc = np.sqrt((3 + np.sqrt(13)) / 2)
    pm = np.pi + np.arctan(2 * wc) - np.pi / 2 - np.arctan(wc) - 0.2 * wc
    assert v.stable and m.gain_crossover == pytest.approx(wc, rel=1e-10)
    assert m.delay_margin == pytest.approx(pm / wc, rel=1e-9)


def test_is_rational_reads_the_parts_without_realising_the_loop():
    from aodi.controller import AODIDesign

    Gp = TransferFunction([1.0], [1.0, 1.0])
    design = AODIDesign.from_eps(Gp, 0.1)
    for G in (TransferFunction([2.0], [1.0, 3.0]), TransferFunction([2.0], [1.0, 3.0], delay=0.2)):
        loop = ClosedLoop(design, G)
        assert loop.is_rational == (G.delay == 0)
        assert "system" not in loop.__dict__  # not realised by the question
        assert loop.is_rational == loop.system.is_rational
