"""Theorem functions against closed forms, python-control and independent algorithms."""

import itertools
import math
import re

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.signal
from scipy.optimize import brentq

from aodi.analysis import (
    closed_loop_stability,
    l1_norm,
    l1_norm_delayed,
    relative_peak,
    small_gain,
    stability_margins,
    tracking_error_bound,
)
from aodi.analysis.smallgain import peak_magnitude
from aodi.controller import AODIDesign
from aodi.errors import AssumptionError
from aodi.loop import ClosedLoop
from aodi.models import TransferFunction
from aodi.statespace import StateSpace

# -- Theorem 2 ------------------------------------------------------------------


@pytest.mark.parametrize(("T", "eps"), [(0.1, 0.1), (0.5, 0.02), (0.01, 1.0)])
def test_small_gain_peak_closed_form(T, eps):
    # Gp = 1/(s+1), G = Gp/(T s + 1): (1 - G/Gp) Q = T s / ((T s + 1)(eps s + 1)),
    # whose magnitude peaks at w* = 1/sqrt(T eps) with value T / (T + eps) (calculus).
    Gp = TransferFunction([1.0], [1.0, 1.0])
    G = TransferFunction([1.0 / T], [1.0, 1.0 + 1.0 / T, 1.0 / T])
    res = small_gain(ClosedLoop(AODIDesign.from_eps(Gp, eps), G))
    assert res.peak == pytest.approx(T / (T + eps), rel=1e-9)
    assert res.omega == pytest.approx(1 / np.sqrt(T * eps), rel=1e-4)
    assert res.holds and res.applicable


def test_small_gain_peak_with_exact_delay():
    # G = Gp e^{-s tau}, Q = 1/(eps s + 1): |H| = 2|sin(w tau/2)| / sqrt(1 + eps^2 w^2).
    # Stationary point: tau cot(w tau / 2) = 2 eps^2 w / (1 + eps^2 w^2), solved by brentq on
    # the first lobe (0, 2 pi / tau), where the envelope is largest.
    tau, eps = 0.5, 0.1
    Gp = TransferFunction([3.0], [1.0, 2.0])
    res = small_gain(ClosedLoop(AODIDesign.from_eps(Gp, eps), Gp.with_delay(tau)))

    def dlog(w):
        return tau / np.tan(w * tau / 2) - 2 * eps**2 * w / (1 + eps**2 * w**2)

    w_star = brentq(dlog, 1e-6, 2 * np.pi / tau - 1e-9, xtol=1e-14)
    peak = 2 * abs(np.sin(w_star * tau / 2)) / np.sqrt(1 + eps**2 * w_star**2)
    assert res.peak == pytest.approx(peak, rel=1e-9)
    assert res.omega == pytest.approx(w_star, rel=1e-5)
    assert res.peak > 1 and not res.holds


def _augmented_response(sys, w):
    """``y / u`` of a DelayedSystem by one dense solve of its augmented equations at each w.

    ``(s I - A) x - e B_z z = B_w u`` and ``(I - e D_zz) z - C_z x = D_zw u``, ``e = exp(-s
    tau)``: independent of ``DelayedSystem.evaluate`` and of the Hessenberg form.
    """
    H, m, p, k, n = sys.H, sys.n_inputs, sys.n_outputs, sys.n_delay, sys.H.n_states
    s = 1j * w
    (tau,) = sys.delays  # one channel
    e = np.exp(-s * tau)[:, None, None]
    M = np.zeros((w.size, n + k, n + k), dtype=complex)
    M[:, :n, :n] = s[:, None, None] * np.eye(n) - H.A
    M[:, :n, n:] = -e * H.B[:, m:]
    M[:, n:, :n] = -H.C[p:]
    M[:, n:, n:] = np.eye(k) - e * H.D[p:, m:]
    rhs = np.concatenate(
        [np.broadcast_to(H.B[:, :m], (w.size, n, m)), np.broadcast_to(H.D[p:, :m], (w.size, k, m))],
        axis=1,
    )
    xz = np.linalg.solve(M, rhs)
    y = H.C[:p] @ xz[:, :n] + H.D[:p, :m] + e * (H.D[:p, m:] @ xz[:, n:])
    return y[:, 0, 0]


@pytest.mark.parametrize("seed", range(6))
def test_delayed_small_gain_peak_against_a_dense_grid(seed):
    # Random carts from the campaign's box with a random actuator delay inside the state
    # feedback, and a random filter: the refined peak against |(1 - G/Gp) Q| on a dense grid
    # (22 000 points a decade plus a linear grid 2x finer than the analysis' delay grid) that
    # goes on until |Q| < 1e-10, well past where the analysis' delay grid stops.
    from aodi.examples.two_cart.model import cart_plant, primary_model

    rng = np.random.default_rng(seed)
    tau = rng.uniform(0.01, 0.1)
    G = cart_plant(k1=rng.uniform(0.05, 0.3), k2=rng.uniform(0.4, 1.6),
                   b1=rng.uniform(0.05, 0.25), b2=rng.uniform(0.05, 0.25), delay=tau)  # fmt: skip
    eps, N = rng.uniform(0.02, 0.06), int(rng.integers(3, 5))
    design = AODIDesign.from_eps(primary_model(), eps, order=N)
    res = small_gain(ClosedLoop(design, G))
    top = 1e10 ** (1 / N) / eps
    w = np.union1d(np.logspace(-4, np.log10(top), 200_001), np.arange(0.1, top, np.pi / (32 * tau)))
    h = np.abs((1 - _augmented_response(G, w) / design.Gp(1j * w)) * design.Q(1j * w))
    dense = max(
        float(h.max()), float(abs(1 - _augmented_response(G, np.zeros(1))[0] / design.Gp(0)))
    )
    assert res.peak >= dense * (1 - 1e-12)  # the refined supremum is never below a sample
    assert res.peak <= dense * (1 + 1e-4)  # and the dense grid comes within 1e-4 of it


def test_rohrs_small_gain_matches_paper_claim_and_dense_grid(rohrs_design, rohrs_G):
    # Paper, Sec. IV.A: the peak of |(1 - G Gp^-1) Q| is below 1, around w = 10 rad/s.
    res = small_gain(ClosedLoop(rohrs_design, rohrs_G))
    assert res.holds and 5.0 < res.omega < 20.0
    # Independent estimate: a dense linear grid of 2e6 points over [0, 200] rad/s.
    w = np.linspace(0.0, 200.0, 2_000_001)
    s = 1j * w
    h = (1 - (458 / ((s + 1) * (s**2 + 30 * s + 229))) / (1.76 / (s + 0.8761))) / (0.1 * s + 1)
    assert res.peak == pytest.approx(np.abs(h).max(), rel=1e-8)
    assert res.peak >= np.abs(h).max()
    rel = relative_peak(ClosedLoop(rohrs_design, rohrs_G))
    assert rel.peak == pytest.approx(res.peak, rel=1e-10)  # (1 - G/Gp) Q = -Delta Q


def test_small_gain_not_applicable_to_unstable_plant():
    Gp = TransferFunction([1.0], [1.0, 1.0])
    res = small_gain(ClosedLoop(AODIDesign.from_eps(Gp, 0.1), TransferFunction([1.0], [1.0, -0.1])))
    assert not res.applicable and not res.proves_stability


# -- margins ----------------------------------------------------------------------


def test_margins_match_python_control_without_delay(rohrs_design, rohrs_G):
    m = stability_margins(ClosedLoop(rohrs_design, rohrs_G))
    c = rohrs_design.equivalent_controller
    L = control.tf(c.num, c.den) * control.tf(rohrs_G.num, rohrs_G.den)
    gm, pm, _sm, wpc, wgc, _wms = control.stability_margins(L)
    assert m.gain_margin == pytest.approx(gm, rel=1e-8)
    assert m.phase_margin == pytest.approx(pm, rel=1e-8)
    assert m.phase_crossover == pytest.approx(wpc, rel=1e-8)
    assert m.gain_crossover == pytest.approx(wgc, rel=1e-8)
    assert m.delay_margin == pytest.approx(np.radians(pm) / wgc, rel=1e-8)


@pytest.mark.parametrize("tau", [0.0, 0.1])
def test_delay_margin_closed_form(tau):
    # G = Gp e^{-s tau}, Q = 1/(eps s + 1): L = e^{-s tau} / (eps s), so w_c = 1/eps,
    # PM = 90 deg - w_c tau, delay margin = pi/2 eps - tau (closed form).
    eps = 0.1
    Gp = TransferFunction([1.0], [1.0, 1.0])
    m = stability_margins(ClosedLoop(AODIDesign.from_eps(Gp, eps), Gp.with_delay(tau)))
    assert m.gain_crossover == pytest.approx(1 / eps, rel=1e-10)
    assert m.phase_margin == pytest.approx(90 - np.degrees(tau / eps), rel=1e-9)
    assert m.delay_margin == pytest.approx(np.pi / 2 * eps - tau, rel=1e-9)
    if tau:
        # phase crossover where w tau = pi/2: GM = eps w_p = eps pi / (2 tau)
        assert m.phase_crossover == pytest.approx(np.pi / (2 * tau), rel=1e-9)
        assert m.gain_margin == pytest.approx(eps * np.pi / (2 * tau), rel=1e-9)


# -- Theorem 1 ----------------------------------------------------------------------


@pytest.mark.parametrize(("tau", "eps"), [(0.1, 0.1), (0.1, 0.07), (0.1, 0.06), (0.3, 0.1)])
def test_delay_stability_closed_form(tau, eps):
    # L = e^{-s tau}/(eps s): the loop is stable iff tau/eps < pi/2 (classical result for an
    # integrator with delay).
    Gp = TransferFunction([2.0], [1.0, 4.0])
    v = closed_loop_stability(ClosedLoop(AODIDesign.from_eps(Gp, eps), Gp.with_delay(tau)))
    assert v.method == "argument-principle"
    assert v.stable == (tau / eps < np.pi / 2)
    if not v.stable:
        assert v.unstable_poles == 2  # one complex pair crosses first


@pytest.mark.parametrize("eps", [0.5, 0.1, 0.03, 0.01, 0.003])
def test_argument_principle_agrees_with_eigenvalues(eps, rohrs_G):
    # Two different algorithms on a rational loop: the count of right-half-plane poles.
    Gp = TransferFunction([1.76], [1.0, 0.8761])
    for G in (rohrs_G, TransferFunction.from_zpk([2.0], [-1.0, -3.0], -1.5)):
        loop = ClosedLoop(AODIDesign.from_eps(Gp, eps), G)
        from aodi.analysis import count_rhp_zeros

        count, _ = count_rhp_zeros(loop)
        eig = closed_loop_stability(loop)
        assert eig.method == "eigenvalues"
        assert count == eig.unstable_poles


@pytest.mark.parametrize("eps", [0.1, 0.03, 0.01])
def test_rohrs_verdict_matches_python_control_poles(rohrs_G, eps):
    # A faster filter inverts Gp over a band where G and Gp differ; python-control's
    # feedback() of C G (a different realisation and eigen-solver) decides independently.
    Gp = TransferFunction([1.76], [1.0, 0.8761])
    design = AODIDesign.from_eps(Gp, eps)
    c = design.equivalent_controller
    ref = control.feedback(control.tf(c.num, c.den) * control.tf(rohrs_G.num, rohrs_G.den), 1)
    expected = bool(np.all(ref.poles().real < 0))
    assert closed_loop_stability(ClosedLoop(design, rohrs_G)).stable == expected
    if eps == 0.01:
        assert not expected  # the case the simulation tests rely on


@pytest.mark.parametrize("tau", [0.03, 0.06, 0.07, 0.12])
def test_delayed_rohrs_verdict_agrees_with_high_order_pade(rohrs_design, rohrs_G, tau):
    exact = closed_loop_stability(ClosedLoop(rohrs_design, rohrs_G.with_delay(tau)))
    pade = closed_loop_stability(ClosedLoop(rohrs_design, rohrs_G.with_delay(tau).pade(10)))
    assert exact.stable == pade.stable
    assert exact.unstable_poles == pade.unstable_poles


# -- Theorem 3 ----------------------------------------------------------------------


def test_l1_of_perfect_model_is_two():
    # G = Gp gives P = 1 - Q = 1 - 1/(eps s + 1): impulse response delta(t) - e^{-t/eps}/eps,
    # so ||P||_L1 = 1 + 1 = 2 (closed form).
    Gp = TransferFunction([1.0], [1.0, 2.0, 5.0])
    bound = tracking_error_bound(ClosedLoop(AODIDesign.from_eps(Gp, 0.05, order=2), Gp))
    # with N = 2: P = 1 - 1/(eps s+1)^2, h = delta - t e^{-t/eps}/eps^2 >= 0 part: L1 = 1 + 1
    assert bound.P_L1 == pytest.approx(2.0, rel=1e-9)
    assert bound.constant_error_vanishes
    assert bound.bound(0.5) == pytest.approx(1.0, rel=1e-9)


def test_l1_of_oscillating_impulse_response():
    # H = (s+1)/((s+1)^2+1): h(t) = e^{-t} cos t. With F(t) = e^{-t}(sin t - cos t)/2 an
    # antiderivative, ||H||_L1 = sum over the intervals between zeros (pi/2 + k pi) of |dF|.
    sys = TransferFunction([1.0, 1.0], [1.0, 2.0, 2.0]).to_ss()

    def F(t):
        return np.exp(-t) * (np.sin(t) - np.cos(t)) / 2

    edges = np.concatenate([[0.0], np.pi / 2 + np.pi * np.arange(60)])
    expected = np.sum(np.abs(np.diff(F(edges))))
    res = l1_norm(sys)
    assert res.value == pytest.approx(expected, rel=1e-10)
    assert res.tail_bound <= 1e-9 * res.value


def test_rohrs_l1_agrees_with_quadrature_of_impulse_response(rohrs_design, rohrs_G):
    # Independent: scipy.signal.impulse on a fine grid, |h| integrated by quad on a spline.
    bound = tracking_error_bound(ClosedLoop(rohrs_design, rohrs_G))
    p = ClosedLoop(rohrs_design, rohrs_G).state_space.select([0], [0])
    t = np.linspace(0.0, 60.0, 600_001)
    _, h = scipy.signal.impulse((p.A, p.B, p.C, np.zeros((1, 1))), T=t)
    reg = scipy.integrate.trapezoid(np.abs(h), t)
    assert bound.P_L1 == pytest.approx(abs(p.D[0, 0]) + reg, rel=1e-6)


def test_l1_rejects_unstable(rohrs_G):
    with pytest.raises(AssumptionError, match="not stable"):
        l1_norm(StateSpace([[0.5]], [[1.0]], [[1.0]], [[0.0]]))
    Gp = TransferFunction([1.76], [1.0, 0.8761])
    with pytest.raises(AssumptionError, match="unstable"):
        tracking_error_bound(ClosedLoop(AODIDesign.from_eps(Gp, 0.01), rohrs_G))
    with pytest.raises(AssumptionError, match="diverges"):
        l1_norm_delayed(ClosedLoop(AODIDesign.from_eps(Gp, 0.1), rohrs_G.with_delay(0.1)))


def test_step_variation_l1_agrees_with_expm_l1(rohrs_design, rohrs_G):
    # Two algorithms for the same number: total variation of the simulated step response
    # (used for delayed loops) against exact expm stepping (delay-free loops).
    loop = ClosedLoop(rohrs_design, rohrs_G)
    exact = tracking_error_bound(loop).P_L1
    tv = l1_norm_delayed(loop)
    assert abs(tv.value - exact) <= tv.tail_bound
    assert tv.tail_bound < 1e-4 * exact


def test_delayed_l1_converges_to_delay_free_value(rohrs_design, rohrs_G):
    # ||P||_L1 is continuous in the delay: a 1 ms delay changes it by little, and by more
    # for 10 ms (the loop loses phase margin).
    base = tracking_error_bound(ClosedLoop(rohrs_design, rohrs_G)).P_L1
    small = tracking_error_bound(ClosedLoop(rohrs_design, rohrs_G.with_delay(1e-3))).P_L1
    larger = tracking_error_bound(ClosedLoop(rohrs_design, rohrs_G.with_delay(1e-2))).P_L1
    assert base < small < larger
    assert small - base < 0.05 * base


def test_corollary2_operator_is_P_and_signal_bound(rohrs_design, rohrs_G):
    # Corollary 2: (1 - Q)(1 + Delta Q)^-1 with Delta = G/Gp - 1, written from the paper.
    loop = ClosedLoop(rohrs_design, rohrs_G)
    w = np.logspace(-2, 3, 40)
    q = rohrs_design.Q(1j * w)
    delta = rohrs_G(1j * w) / rohrs_design.Gp(1j * w) - 1
    np.testing.assert_allclose(loop.sensitivity(w), (1 - q) / (1 + delta * q), rtol=1e-12)
    b = tracking_error_bound(loop)
    t = np.linspace(0, 3 * np.pi, 301)  # holds 3 pi / 2, where sin t - 0.5 = -1.5
    assert b.bound_for_signals(np.sin(t), 0.5 * np.ones_like(t)) == pytest.approx(1.5 * b.P_L1)
    with pytest.raises(ValueError):
        b.bound_for_signals(np.array([np.nan]))


@pytest.mark.parametrize(("eps", "stable"), [(0.2, False), (0.5, False), (1.0, True), (2.0, True)])
def test_neutral_delay_loop(eps, stable):
    # G = (0.5 s + 1)/(s + 1) e^{-0.1 s} is biproper and C = (s + 1)/(eps s) too, so the loop
    # is neutral with |L(j inf)| = 0.5/eps: it cannot be stable for 0.5/eps >= 1 (the
    # difference operator is unstable). Above that, 12th-order Pade eigenvalues decide.
    Gp = TransferFunction([1.0], [1.0, 1.0])
    G = TransferFunction([0.5, 1.0], [1.0, 1.0], delay=0.1)
    design = AODIDesign.from_eps(Gp, eps)
    loop = ClosedLoop(design, G)
    assert loop.is_neutral
    verdict = closed_loop_stability(loop)
    pade = closed_loop_stability(ClosedLoop(design, G.pade(12)))
    assert verdict.stable == stable == pade.stable


@pytest.mark.parametrize("case", ["rohrs_10ms", "rohrs_30ms", "two_cart"])
def test_delayed_l1_error_estimate_covers_the_true_error(case, rohrs_G):
    # Reference: the exact (expm) L1 norm of the loop with the delay replaced by Pade
    # approximants of order 12 and 14 - a different algorithm on a different model; the
    # Pade sequence converges, and twice the last step bounds its own error.
    from aodi.controller import lowpass
    from aodi.examples.two_cart import primary_model
    from aodi.examples.two_cart.model import NOMINAL, plant

    Gp = TransferFunction([1.76], [1.0, 0.8761])
    loop = {
        "rohrs_10ms": ClosedLoop(AODIDesign.from_eps(Gp, 0.1), rohrs_G.with_delay(0.01)),
        "rohrs_30ms": ClosedLoop(AODIDesign.from_eps(Gp, 0.1), rohrs_G.with_delay(0.03)),
        "two_cart": ClosedLoop(AODIDesign(primary_model(), lowpass(0.02, 4)), plant(NOMINAL)),
    }[case]

    def pade_l1(order: int) -> float:
        approx = loop.G.pade(order)
        G = approx if isinstance(approx, TransferFunction) else TransferFunction.from_ss(approx)
        return tracking_error_bound(ClosedLoop(loop.design, G)).P_L1

    ref12, ref14 = pade_l1(12), pade_l1(14)
    ref_error = 2 * abs(ref14 - ref12)
    est = l1_norm_delayed(loop)
    assert abs(est.value - ref14) <= est.tail_bound + ref_error
    assert est.tail_bound < 2e-3 * est.value


def _modal_l1(A, B, C, D, *, per_period=30, horizon_decays=60.0):
    """``||D delta + C e^(At) B||_L1`` from the modal form, independently of aodi.analysis.l1:
    the zeros of ``h`` bracketed on a grid with *per_period* samples per period of the
    fastest mode still alive (each mode dropped after *horizon_decays* of its own time
    constants), refined by bisection, and ``|int h|`` between consecutive zeros from the
    closed-form primitive ``F = Re sum r_i e^(lam_i t)/lam_i``."""
    lam, V = np.linalg.eig(A)
    r = (C @ V) * np.linalg.solve(V, B)

    def h(t):
        return np.real(np.exp(np.outer(t, lam)) @ r)

    def F(t):
        return np.real(np.exp(np.outer(t, lam)) @ (r / lam))

    T = horizon_decays / np.min(-lam.real)
    edges = np.unique(np.concatenate([[0.0, T], horizon_decays / -lam.real]))
    pieces = []
    for a, b in itertools.pairwise(edges):
        alive = -lam.real * a < horizon_decays * (1 - 1e-9)
        speed = np.max(np.abs(lam[alive]))
        pieces.append(
            np.linspace(a, b, int(np.ceil((b - a) * speed / (2 * np.pi) * per_period)) + 2)
        )
    g = np.unique(np.concatenate(pieces))
    hv = h(g)
    k = np.flatnonzero(hv[:-1] * hv[1:] < 0)
    lo, hi, flo = g[k], g[k + 1], hv[k]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        fm = h(mid)
        left = np.sign(fm) == np.sign(flo)
        lo, hi, flo = np.where(left, mid, lo), np.where(left, hi, mid), np.where(left, fm, flo)
    Fz = F(np.concatenate([[0.0], 0.5 * (lo + hi), [T]]))
    return float(abs(D) + np.sum(np.abs(np.diff(Fz))) + abs(Fz[-1]))


def test_l1_splits_a_fast_oscillation_from_slow_modes_whose_moments_vanish():
    # Seed 2367 of tests/random_loops.py: a closed-loop pair at -96.8 +- 52730j beside modes
    # at -0.08 +- 0.24j. P's first Markov parameter and its DC value are 0, which made the
    # split's moment check fail on rounding; one group then needed 2e7 steps (a give-up).
    # Against the modal reference above (per_period 30 and 60 agree to 1e-12).
    from random_loops import random_case

    case = random_case(2367)
    loop = ClosedLoop(case.design, case.G)
    t = loop.feedback_state_space
    ref = _modal_l1(np.asarray(t.A), np.asarray(t.B)[:, 0], -np.asarray(t.C)[0],
                    1.0 - float(t.D[0, 0]))  # fmt: skip
    b = tracking_error_bound(loop)
    assert b.P_L1 == pytest.approx(ref, rel=1e-9)
    assert abs(b.P_L1 - ref) <= b.tail_bound + 1e-9 * ref


def test_l1_answers_the_stiff_loop_of_issue_28_within_the_default_limits():
    # issue 28's give-up from a hidden run of 220 random loops: a closed-loop pair near
    # -118 +- 206 690j beside slow modes down to -0.26. The split was refused on rounding
    # (its moment check's scale ignored the parts' own size), and one group then needed
    # 2e7 steps of 1.9e-6 s. Against the modal reference above (per_period 30 and 60 agree
    # to the last digit here: 1117.5819377603045).
    G = TransferFunction.from_zpk([-0.261151], [-4.788899, -0.799332 + 0.793327j,
                                                -0.799332 - 0.793327j], 156.750137)  # fmt: skip
    Gp = TransferFunction.from_zpk([], [-0.288517 + 0.165249j, -0.288517 - 0.165249j,
                                        -2.338745, -0.351003], 0.042119)  # fmt: skip
    loop = ClosedLoop(AODIDesign.from_eps(Gp, 0.01718, 4), G)
    lam = closed_loop_stability(loop).poles
    fast = lam[np.argmax(np.abs(lam))]
    assert fast.real == pytest.approx(-117.84, abs=0.01) and abs(fast.imag) > 2e5
    t = loop.feedback_state_space
    ref = _modal_l1(np.asarray(t.A), np.asarray(t.B)[:, 0], -np.asarray(t.C)[0],
                    1.0 - float(t.D[0, 0]))  # fmt: skip
    b = tracking_error_bound(loop)  # the default limits
    assert b.P_L1 == pytest.approx(ref, rel=1e-9)
    assert abs(b.P_L1 - ref) <= b.tail_bound + 1e-9 * ref


def test_a_limit_message_names_a_need_above_its_limit():
    # issue 28: "needs 2e+07 but the limit max_l1_steps is 20000000" read as a contradiction
    from aodi.errors import ResourceLimitError
    from aodi.limits import check_limit, override

    with override(max_l1_steps=20_000_000), pytest.raises(ResourceLimitError) as info:
        check_limit("max_l1_steps", 20_000_512, "the L1-norm integration")
    need = float(re.search(r"needs (\S+) but", str(info.value)).group(1))
    assert need > 20_000_000 and "needs 2.0001e+07 but" in str(info.value)  # 5 digits: 20 001 000


@pytest.mark.parametrize("others", [0, 2])  # one bracket (Brent) or three (Chandrupatla)
def test_a_narrow_resonance_at_high_frequency_is_refined_to_its_height(others):
    # 1 / (1 - (w/w0)^2 + 2 j zeta w/w0): closed form, peak 1 / (2 zeta sqrt(1 - zeta^2)) at
    # w0 sqrt(1 - 2 zeta^2). zeta = 1e-6 at 13 398 rad/s is 0.013 rad/s wide, about the
    # sharpest modulus peak of the random loops (seed 44). On log w itself Brent's and
    # Chandrupatla's relative tolerance sqrt(eps) |log w| = 1.4e-7 lost 5.7e-5 of it.
    w0, zeta = 13_398.0, 1e-6
    centres = [w0, 50.0, 700.0][: 1 + others]

    def response(w):
        out = np.zeros(np.shape(w), dtype=complex)
        for c in centres:
            out = out + 1.0 / (1.0 - (w / c) ** 2 + 2j * zeta * w / c)
        return out

    grid = np.union1d(np.logspace(0, 5, 251), [c * (1 + 2e-6) for c in centres])
    res = peak_magnitude(lambda w: np.abs(response(w)), grid)
    # the other resonances shift the peak by under 1e-8 of it: compare with the sum there
    peak = float(np.abs(response(np.array([w0 * math.sqrt(1 - 2 * zeta**2)])))[0])
    assert peak == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=1e-4)
    assert res.peak == pytest.approx(peak, rel=1e-9)  # PEAK_RTOL is 1e-6
    assert res.omega == pytest.approx(w0, rel=1e-8)
