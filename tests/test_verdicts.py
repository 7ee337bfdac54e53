"""The cases of issue 7, each against an independent answer (closed forms, python-control, quad).

Wrong "unstable" verdicts on well-posed loops in odd units, strongly unstable
delayed loops, stiff L1 norms, marginal plants, and requests too large to
attempt.
"""

from __future__ import annotations

import itertools
import math
import time

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.optimize

from aodi.analysis import (
    closed_loop_stability,
    l1_norm,
    small_gain,
    stability_margins,
    tracking_error_bound,
)
from aodi.controller import AODIDesign, Controller, lowpass
from aodi.errors import ModelError, ResourceLimitError
from aodi.limits import current_limits, override
from aodi.loop import ClosedLoop, Loop
from aodi.models import TransferFunction
from aodi.report.serialize import to_json
from aodi.signals import time_grid
from aodi.simulation import simulate
from aodi.statespace import StateSpace


def _scaled(G: TransferFunction, k: float = 1.0, a: float = 1.0) -> TransferFunction:
    """``k G(s / a)``: gain times k, time a times shorter (poles times a, delay / a)."""
    z, p = G.zeros() * a, G.poles() * a
    return TransferFunction.from_zpk(z, p, k * G.num[0] * a ** (p.size - z.size), G.delay / a)


def _verdict(G, Gp, eps, N=None):
    return closed_loop_stability(ClosedLoop(AODIDesign.from_eps(Gp, eps, N), G))


def test_plant_in_other_units_is_stable():
    # issue 7: G = 1e10/(s+1), Gp = 2/(s+4), eps = 0.1. C = 20 (s+4)/(2 s), so the closed
    # loop is s^2 + (1 + 5e10) s + 2e11 (roots about -5e10 and -4), and Gp's pole -4.
    G, Gp = TransferFunction([1e10], [1.0, 1.0]), TransferFunction([2.0], [1.0, 4.0])
    v = _verdict(G, Gp, 0.1)
    b, c = 1 + 5e10, 2e11
    slow = -2 * c / (b + np.sqrt(b * b - 4 * c))  # the small root, without cancellation
    assert v.stable and not v.marginal and v.unstable_poles == 0
    assert np.sort(v.poles.real) == pytest.approx(sorted([-b - slow, -4.0, slow]), rel=1e-9)
    assert v.max_real_part == pytest.approx(slow, rel=1e-9)
    assert v.max_real_part_error < 1e-3


def test_static_primary_model_has_no_spurious_pole_at_zero():
    # issue 7: G = 2/(s+4), Gp = 0.5 (static), eps = 0.1: C = 20/s, s^2 + 4 s + 40 = 0
    v = _verdict(TransferFunction([2.0], [1.0, 4.0]), TransferFunction([0.5], [1.0]), 0.1)
    assert v.stable
    assert sorted(v.poles.imag) == pytest.approx([-6.0, 6.0], rel=1e-12)
    assert v.poles.real == pytest.approx([-2.0, -2.0], rel=1e-12)
    assert TransferFunction([0.5], [1.0]).to_ss().n_states == 0


ISSUE_G = TransferFunction.from_zpk(
    [-1.402968, -0.471632], [-12.959833, -1.815013, -0.173712], 3.176384
)
ISSUE_GP = TransferFunction.from_zpk(
    [],
    [-0.131743 + 0.555651j, -0.131743 - 0.555651j, -0.577467 + 1.157922j, -0.577467 - 1.157922j],
    0.682652,
)


def test_fast_pole_does_not_make_slow_stable_poles_marginal():
    # issue 7: a closed-loop pole near -1.4e8 beside poles near -0.13 and -0.19
    design = AODIDesign.from_eps(ISSUE_GP, 0.013411, 4)
    loop = ClosedLoop(design, ISSUE_G)
    v = closed_loop_stability(loop)
    assert v.stable and not v.marginal
    # python-control, from the transfer functions alone
    k = design.equivalent_controller
    cl = control.feedback(
        control.ss(control.tf(k.num, k.den)) * control.ss(control.tf(ISSUE_G.num, ISSUE_G.den)), 1
    )
    ref = np.concatenate([control.poles(cl), ISSUE_GP.poles()])
    assert np.max(ref.real) == pytest.approx(v.max_real_part, rel=1e-6)
    # a simulation decays at the rate of the slowest mode that r excites (-0.19)
    res = simulate(loop, time_grid(80.0, 1e-3), 1.0)
    e = np.abs(res.e)
    rate = np.log(np.max(e[-10_000:]) / np.max(e[-40_000:-30_000])) / 30.0
    assert not res.diverged and rate == pytest.approx(-0.1928, abs=0.01)


@pytest.mark.parametrize("k", [1e-6, 1e6])
@pytest.mark.parametrize("a", [1e-3, 1.0, 1e3])
def test_issue_cases_invariant_under_units(k, a):
    cases = [
        (TransferFunction([1e10], [1.0, 1.0]), TransferFunction([2.0], [1.0, 4.0]), 0.1, None),
        (ISSUE_G, ISSUE_GP, 0.013411, 4),
        (
            TransferFunction([2.0], [1.0, 1.0], delay=0.1),
            TransferFunction([2.0], [1.0, 1.0]),
            0.1,
            None,
        ),
    ]
    for G, Gp, eps, N in cases:
        v0 = _verdict(G, Gp, eps, N)
        v1 = _verdict(_scaled(G, k, a), _scaled(Gp, k, a), eps / a, N)
        assert (v1.stable, v1.unstable_poles) == (v0.stable, v0.unstable_poles)
        # the rightmost pole moves with the time unit, within the stated rounding bounds
        slack = v1.max_real_part_error + a * v0.max_real_part_error
        assert abs(v1.max_real_part - a * v0.max_real_part) <= slack + 1e-9 * abs(
            a * v0.max_real_part
        )


def test_pole_on_the_axis_is_marginal_in_any_units():
    # G = s/(s+1), Gp = 1/(s+1), eps = 0.1: C = 10 (s+1)/s cancels G's zero at 0, so
    # den_C den_G + num_C num_G = 11 s (s + 1): a closed-loop pole exactly at s = 0
    G, Gp = TransferFunction([1.0, 0.0], [1.0, 1.0]), TransferFunction([1.0], [1.0, 1.0])
    for k, a in [(1.0, 1.0), (1e6, 1e-3), (1e-6, 1e3)]:
        v = _verdict(_scaled(G, k, a), _scaled(Gp, k, a), 0.1 / a)
        assert not v.stable and v.marginal, (k, a, v.reason)


def _residual(design: AODIDesign, G: TransferFunction, s: complex) -> float:
    """|den_C den_G + num_C num_G e^{-s tau}| relative to its terms (independent of aodi's chi)."""
    c = design.equivalent_controller
    t1 = np.polyval(c.den, s) * np.polyval(G.den, s)
    t2 = np.polyval(c.num, s) * np.polyval(G.num, s) * np.exp(-s * G.delay)
    return float(abs(t1 + t2) / (abs(t1) + abs(t2)))


@pytest.mark.parametrize(("gain", "tau", "eps"), [(2e5, 0.01, 0.01), (1e4, 0.05, 0.1)])
def test_strongly_unstable_delayed_loop_is_called_unstable(gain, tau, eps):
    # issue 7: poles at Re s = +95 ... +1900 used to end in "has not settled at the top"
    G = TransferFunction([gain], [1.0, 1.0], delay=tau)
    design = AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), eps)
    start = time.perf_counter()
    v = closed_loop_stability(ClosedLoop(design, G))
    assert time.perf_counter() - start < 30  # an answer, not a hang (generous: not a timing test)
    assert not v.stable and v.unstable_poles >= 1
    assert v.rightmost is not None and v.rightmost.real > 10.0
    assert _residual(design, G, v.rightmost) < 1e-9  # a true zero of the exact quasi-polynomial
    assert "right half-plane" in v.reason


def test_moderately_unstable_delayed_loop_count_is_exact():
    # G = 5/(s+1) e^{-0.1 s}, Gp = 1/(s+1), eps = 0.001: the argument principle still counts
    G = TransferFunction([5.0], [1.0, 1.0], delay=0.1)
    design = AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), 0.001)
    v = closed_loop_stability(ClosedLoop(design, G))
    assert not v.stable and v.count_exact and v.unstable_poles > 10
    assert _residual(design, G, v.rightmost) < 1e-9
    assert v.unstable_poles % 2 == 0  # a real quasi-polynomial with no real RHP root here


@pytest.mark.parametrize("fast", [1e5, 1e8])
def test_stiff_l1_norm_closed_form(fast):
    # h(t) = e^{-t} - 3 fast e^{-fast t}: one sign change at t0, e^{-t0} = 3 fast e^{-fast t0};
    # with F(t) = -e^{-t} + 3 e^{-fast t}, ||h||_L1 = |F(t0) - F(0)| + |F(inf) - F(t0)|
    sys = StateSpace(np.diag([-1.0, -fast]), [[1.0], [1.0]], [[1.0, -3.0 * fast]], [[0.0]])
    res = l1_norm(sys)
    t0 = scipy.optimize.brentq(
        lambda t: np.exp(-t) - 3 * fast * np.exp(-fast * t), 0.0, 50.0 / fast, xtol=1e-300
    )

    def F(t):
        return -np.exp(-t) + 3.0 * np.exp(-fast * t)

    exact = abs(F(t0) - F(0.0)) + abs(0.0 - F(t0))
    assert res.value == pytest.approx(exact, rel=1e-9)
    assert res.tail_bound <= 1e-9 * res.value


def test_stiff_oscillatory_l1_norm_against_quad():
    # modes -2e5, -0.2 +- 3j and -0.05: quad on the analytic impulse response, split where the
    # fast mode has died out (scipy.integrate.quad with its own error estimate, a different
    # algorithm from aodi's exact stepping)
    A = np.array([[-2e5, 0, 0, 0], [0, -0.2, 3.0, 0], [0, -3.0, -0.2, 0], [0, 0, 0, -0.05]])
    B = np.array([[1.0], [1.0], [0.5], [1.0]])
    C = np.array([[-4e5, 1.0, -2.0, 0.3]])
    res = l1_norm(StateSpace(A, B, C, [[0.5]]))

    def h(t):
        e = np.exp(-0.2 * t)
        osc = e * (np.cos(3 * t) + 0.5 * np.sin(3 * t)) * 1.0 - 2.0 * e * (
            -np.sin(3 * t) + 0.5 * np.cos(3 * t)
        )
        return -4e5 * np.exp(-2e5 * t) + osc + 0.3 * np.exp(-0.05 * t)

    # integrate |h| between its sign changes (located by brentq on a fine grid), where it is
    # smooth, so that quad converges to rounding level. The oscillation and the slow mode make
    # shallow dips through zero near t = 13 s, two sign changes within one step of aodi's grid
    grid = np.concatenate([np.linspace(0.0, 2e-4, 2001)[:-1], np.linspace(2e-4, 400.0, 400_001)])
    vals = h(grid)
    roots = [
        scipy.optimize.brentq(h, grid[i], grid[i + 1], xtol=1e-16)
        for i in np.flatnonzero(np.sign(vals[1:]) != np.sign(vals[:-1]))
    ]
    # extra breakpoints where the fast mode dies out, so that quad sees it
    edges = np.unique(np.concatenate([[0.0, 400.0], roots, np.geomspace(1e-7, 1.0, 80)]))
    pieces = [
        abs(scipy.integrate.quad(h, lo, hi, limit=200, epsabs=1e-15, epsrel=1e-13)[0])
        for lo, hi in itertools.pairwise(edges)
    ]
    tail = 0.3 / 0.05 * np.exp(-0.05 * 400.0) * 1.01  # |h| ~ 0.3 e^{-0.05 t} beyond 400 s
    reference = 0.5 + float(np.sum(pieces))
    assert res.value == pytest.approx(reference, abs=tail + 1e-8)


def test_l1_bound_for_the_stiff_issue_loop():
    # issue 7: used to fail after 4e6 steps of 1.6e-5 s. ||P||_L1 >= sup |P(j w)| (any
    # frequency: the L1 norm bounds the peak gain) and >= |P(0)| + ... ; the bound must exist
    loop = ClosedLoop(AODIDesign.from_eps(ISSUE_GP, 0.013411, 4), ISSUE_G)
    start = time.perf_counter()
    b = tracking_error_bound(loop)
    assert time.perf_counter() - start < 30
    w = np.logspace(-3, 9, 4001)
    assert b.P_L1 >= float(np.max(np.abs(loop.sensitivity(w)))) * (1 - 1e-9)
    assert b.tail_bound <= 1e-9 * b.P_L1 and b.constant_error_vanishes


@pytest.mark.parametrize(
    ("den", "omega"), [([1.0, 0.0], 0.0), ([1.0, 0.0, 1.0], 1.0), ([1.0, 0.0, 0.0], 0.0)]
)
def test_small_gain_with_poles_on_the_axis(den, omega):
    # integrator, undamped mode, double integrator: |(1 - G/Gp) Q| is unbounded at the pole
    G = TransferFunction([1.0], den)
    Gp = TransferFunction([1.0], np.poly([-1.0] * (len(den) - 1)))
    res = small_gain(ClosedLoop(AODIDesign.from_eps(Gp, 0.1), G))
    assert res.peak == np.inf and res.omega == omega
    assert not res.holds and not res.applicable and not res.bounded
    assert "imaginary axis" in res.reason
    js = to_json(res)
    assert js["peak"] is None and js["bounded"] is False


def test_integrator_plant_gets_a_verdict_and_finite_maps():
    # G = 1/s, Gp = 1/(s+1), eps = 0.1: C = 10 (s+1)/s, s^2 + 10 s + 10 = 0, and Gp's pole -1
    loop = ClosedLoop(
        AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), 0.1),
        TransferFunction([1.0], [1.0, 0.0]),
    )
    v = closed_loop_stability(loop)
    assert v.stable
    assert np.sort(v.poles.real) == pytest.approx(
        sorted([-5 - np.sqrt(15), -5 + np.sqrt(15), -1.0]), rel=1e-12
    )
    w = np.array([0.0, 1.0])
    maps = {(o, i): loop.frequency_response(w, o, i) for o in loop.outputs for i in loop.inputs}
    assert all(np.all(np.isfinite(x)) for x in maps.values())
    assert abs(maps["e", "r"][0]) == 0.0 and maps["u", "r"][0] == 0.0  # u = 0 at DC: G(0) = inf
    assert tracking_error_bound(loop).constant_error_vanishes


# -- work that cannot fit is refused up front --------------------------------------------


def _quick(fn):
    start = time.perf_counter()
    with pytest.raises(ResourceLimitError) as info:
        fn()
    assert time.perf_counter() - start < 5
    return str(info.value)


def test_huge_time_grid_is_refused_before_allocating():
    msg = _quick(lambda: time_grid(1e9, 1e-12))
    assert "max_samples" in msg and "override" in msg


def test_huge_filter_order_and_polynomial_are_refused():
    assert "max_filter_order" in _quick(lambda: lowpass(0.1, 10**18))
    gp = TransferFunction([1.0], [1.0, 1.0])
    assert "max_filter_order" in _quick(lambda: AODIDesign.from_eps(gp, 0.1, 10**18))
    den = np.ones(700_000)
    assert "max_model_order" in _quick(lambda: TransferFunction([1.0], den))


def test_long_delay_analysis_is_refused_with_the_knob():
    # a 1000 s delay: listing the phase crossovers of |L| >= 1e-3 needs a point every 2e-4
    # rad/s up to 1e4 rad/s
    gp = TransferFunction([1.0], [1.0, 1.0])
    G = gp.with_delay(1000.0)
    msg = _quick(lambda: stability_margins(ClosedLoop(AODIDesign.from_eps(gp, 0.1), G)))
    assert "max_frequency_points" in msg


def test_long_delay_small_gain_resolves_the_delay_only_where_it_can_matter():
    # the same 1000 s delay: sup |(1 - e^{-j w T}) Q| is answered under the default limits,
    # since (|G/Gp| + 1)|Q| = 2 |Q| < the sampled peak above a few rad/s. Closed form: the
    # supremum lies at the first w with e^{-j w T} = -1 (w = pi/T, to first order),
    # 2 / |0.1 j pi/T + 1| = 1.99999990130...
    gp = TransferFunction([1.0], [1.0, 1.0])
    res = small_gain(ClosedLoop(AODIDesign.from_eps(gp, 0.1), gp.with_delay(1000.0)))
    expected = 2.0 / abs(0.1j * np.pi / 1000.0 + 1.0)
    assert res.peak == pytest.approx(expected, abs=1e-9) and not res.holds
    assert res.omega == pytest.approx(np.pi / 1000.0, rel=1e-6)


def test_simulation_memory_is_checked_and_limits_are_configurable():
    gp = TransferFunction([1.0], [1.0, 1.0])
    loop = ClosedLoop(AODIDesign.from_eps(gp, 0.1), gp)
    t = time_grid(10.0, 1e-3)
    with override(max_samples=1000):
        assert current_limits().max_samples == 1000
        with pytest.raises(ResourceLimitError, match="max_samples"):
            simulate(loop, t, 1.0)
    assert current_limits().max_samples == 20_000_000
    assert not simulate(loop, t, 1.0).diverged
    with pytest.raises(ModelError, match="unknown limit"):
        with override(max_widgets=3):
            pass


def test_bad_numbers_name_the_real_cause():
    with pytest.raises(ModelError, match="eps"):
        lowpass(1e-320, 2)
    with pytest.raises(ModelError, match="overflows"):
        TransferFunction([1e10], [1e-300, 1.0])
    with pytest.raises(Exception, match="dt must be finite and > 0"):
        time_grid(20.0, 0.0)
    with pytest.raises(Exception, match="finite"):
        time_grid(np.inf)


def test_margins_without_a_crossover_are_inf_and_none_not_nan():
    # G = 1/s, Gp = 1/(s+1), eps = 0.1: L = 10 (s+1)/s^2 has phase above -180 deg at every
    # frequency (-180 + atan(w)), so there is no phase crossover: GM = inf, no frequency
    from aodi.analysis import stability_margins

    loop = ClosedLoop(
        AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), 0.1),
        TransferFunction([1.0], [1.0, 0.0]),
    )
    m = stability_margins(loop)
    assert m.gain_margin == np.inf and m.phase_crossover is None
    # gain crossover: |L| = 1 <=> w^4 = 100 (w^2 + 1); PM = atan(w_c) (closed form)
    wc = np.sqrt(50 + np.sqrt(2500 + 100))
    assert m.gain_crossover == pytest.approx(wc, rel=1e-9)
    assert m.phase_margin == pytest.approx(np.degrees(np.arctan(wc)), rel=1e-9)
    values = [v for v in vars(m).values() if isinstance(v, float)]
    assert not any(np.isnan(v) for v in values)


@pytest.mark.parametrize("exponent", range(-300, 301, 25))
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_plant_gains_across_the_float_range(exponent, sign):
    # Gp = 2/(s + 4), Q = 1/(0.1 s + 1): C = (s + 4)/(0.2 s); with G = k/(s + 1) the modes
    # besides Gp's are the roots of 0.2 s^2 + (0.2 + k) s + 4 k, stable iff k > 0 (Routh:
    # a quadratic is Hurwitz iff its coefficients share a sign), one right-half-plane root
    # for k < 0. k = 1e300 has roots near -5e300 and -4 (issue 19).
    k = sign * 10.0**exponent
    d = AODIDesign.from_eps(TransferFunction([2.0], [1.0, 4.0]), 0.1)
    v = closed_loop_stability(ClosedLoop(d, TransferFunction([k], [1.0, 1.0])))
    assert v.stable == (k > 0), (k, v.reason)
    assert v.unstable_poles == (0 if k > 0 else 1), (k, v.reason)


# -- neutral delay loops with |c| < 1 (issue 28): the chain's asymptote decides the high end ----


def _neutral_family(k: float, scale: float = 1.0) -> Loop:
    """u = k (r - y) around G = (scale s + 2)/(scale s + 1) e^(-scale s): a delayed signal
    feeds through to itself with gain k, chi ~ (p + 1) + k (p + 2) e^(-p), p = scale s (time
    in units of 1/scale)."""
    G = TransferFunction([scale, 2.0], [scale, 1.0], delay=scale)
    return Loop(Controller.error_feedback(TransferFunction([k], [1.0])), G)


def _neutral_crossings(k_max: float) -> list[tuple[float, float]]:
    """The gains k in (0.5, k_max) where a root of (s + 1) + k (s + 2) e^(-s) crosses the
    axis, and Re ds/dk there (closed form: |k (j w + 2)| = |j w + 1| gives
    w^2 = (4 k^2 - 1)/(1 - k^2), so no crossing at all for k <= 1/2; the phase condition
    e^(-j w) = -(j w + 1)/(k (j w + 2)) located by brentq on k)."""

    def w_of(k: float) -> float:
        return math.sqrt((4 * k * k - 1) / (1 - k * k))

    def g(k: float) -> float:
        w = w_of(k)
        return float(np.angle(-(1j * w + 1) / (k * (1j * w + 2)) * np.exp(1j * w)))

    ks = np.linspace(0.5 + 1e-7, k_max, 20001)
    gv = np.array([g(k) for k in ks])
    out = []
    for i in np.flatnonzero((np.sign(gv[:-1]) != np.sign(gv[1:])) & (np.abs(np.diff(gv)) < 3)):
        k = scipy.optimize.brentq(g, ks[i], ks[i + 1], xtol=1e-14)
        s, e = 1j * w_of(k), np.exp(-1j * w_of(k))
        out.append((k, float((-(s + 2) * e / (1 + k * e - k * (s + 2) * e)).real)))
    return out


def test_a_neutral_loop_with_gain_below_one_is_counted_exactly():
    # the issue's refusal: resolving the 1 s delay to 2e6 rad/s needed 1e7 points. Counts
    # against the closed-form crossings: none for k <= 1/2, one pair entering the
    # right half-plane at k = 0.8687 (Re ds/dk > 0), none other below 0.95
    crossings = _neutral_crossings(0.95)
    assert len(crossings) == 1 and crossings[0][0] == pytest.approx(0.8687, abs=1e-4)
    assert crossings[0][1] > 0  # into the right half-plane
    for k in (0.3, 0.5, 0.8, 0.9, 0.95):
        loop = _neutral_family(k)
        assert loop.is_neutral and loop.system.neutral_radius == pytest.approx(k)
        v = closed_loop_stability(loop)
        expected = 2 * sum(1 for kc, _ in crossings if kc < k)
        assert v.unstable_poles == expected and v.count_exact, (k, v.reason)
        assert v.stable == (expected == 0)
        if v.stable:  # the rightmost mode is right of the chain's asymptote ln(k)
            assert v.rightmost_certified and v.max_real_part > math.log(k)


@pytest.mark.parametrize("scale", [1e-3, 1e3])
def test_a_neutral_verdict_does_not_change_with_the_time_unit(scale):
    for k in (0.5, 0.9):
        base, scaled = _neutral_family(k), _neutral_family(k, scale)
        a, b = closed_loop_stability(base), closed_loop_stability(scaled)
        assert (a.stable, a.unstable_poles) == (b.stable, b.unstable_poles)
        assert b.max_real_part * scale == pytest.approx(a.max_real_part, rel=1e-6)


def test_a_decoupled_neutral_factor_leaves_the_rational_count():
    # chi = (s - 1)(s + 2)(1 - 0.6 e^(-s)): the factor's roots ln(0.6) + 2 pi j k lie left of
    # the axis, so exactly one zero (s = 1) is in the right half-plane
    from aodi.analysis._argument import count_rhp_zeros
    from aodi.delay import DelayedSystem

    H = StateSpace(np.diag([1.0, -2.0]), np.zeros((2, 2)), np.zeros((2, 2)),
                   [[0.0, 0.0], [0.0, 0.6]])  # fmt: skip
    assert count_rhp_zeros(DelayedSystem(H, (1.0,)))[0] == 1


def test_a_neutral_count_does_not_depend_on_the_realisations_scaling():
    # H_zz = 0.5 + 0.5/((s + 1)(s + 2)) twice: through A = [[-1, 1e6], [0, -2]],
    # C = [5e-7, 0] (||A|| = 1e6: the norm bound alone would resolve the delay to 1e6 rad/s,
    # 5e6 points) and through the balanced A = [[-1, 1], [0, -2]], C = [0.5, 0]: one count
    from aodi.analysis._argument import count_rhp_zeros, neutral_frequency
    from aodi.delay import DelayedSystem

    counts = []
    for top, c in ((1e6, 5e-7), (1.0, 0.5)):
        A = np.array([[-1.0, top], [0.0, -2.0]])
        H = StateSpace(A, np.array([[0.0, 0.0], [0.0, 1.0]]), np.array([[0.0, 0.0], [c, 0.0]]),
                       [[0.0, 0.0], [0.0, 0.5]])  # fmt: skip
        sys = DelayedSystem(H, (1.0,))
        assert neutral_frequency(sys) <= 10.0 + 1e-9  # 2 + 2 (|r_1| + |r_2| = 1) / 0.25
        counts.append(count_rhp_zeros(sys)[0])
    assert counts[0] == counts[1]
