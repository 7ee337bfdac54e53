"""Baselines: MRAC in Rohrs' setting against its closed form, and the comparison."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from aodi.baselines import MRAC, frozen_gain_limit, simulate_mrac
from aodi.cli import main
from aodi.errors import ModelError
from aodi.examples import rohrs
from aodi.loop import Loop
from aodi.models import TransferFunction
from aodi.signals import constant, sinusoid
from documents import assert_round_trip

#: Rohrs' excitation r = 0.3 + 1.85 sin(16.1 t)
ROHRS_R = sinusoid(1.85, 16.1, 0.3)


def test_frozen_gain_boundary_closed_form():
    # s^3 + 31 s^2 + 259 s + 229 (1 - 2 k_y): Routh gives k_y = (229 - 31 * 259) / 458
    limit = frozen_gain_limit(rohrs.plant())
    assert limit == pytest.approx((229 - 31 * 259) / 458, rel=1e-12) == pytest.approx(-17.03, 1e-3)
    poles = np.roots([1.0, 31.0, 259.0, 229.0 * (1 - 2 * limit)])
    axis = poles[np.argmin(np.abs(poles.real))]
    assert abs(axis.real) < 1e-9 and abs(axis.imag) == pytest.approx(math.sqrt(259), rel=1e-9)
    assert math.sqrt(259) == pytest.approx(16.09, abs=5e-3)
    with pytest.raises(ModelError):
        frozen_gain_limit(TransferFunction([1.0], [1.0, 1.0]))


def test_rohrs_excitation_drives_k_y_through_the_boundary():
    t = np.arange(0.0, 60.0, 1e-3)
    run = simulate_mrac(MRAC(), rohrs.plant(), t, ROHRS_R)
    assert run.diverged and run.t[-1] < 60.0
    crossed = np.flatnonzero(run["k_y"] < frozen_gain_limit(rohrs.plant()))
    assert crossed.size and run.t[crossed[0]] < run.t[-1]  # through the boundary, then out


def test_constant_reference_stays_bounded():
    t = np.arange(0.0, 60.0, 1e-3)
    run = simulate_mrac(MRAC(), rohrs.plant(), t, constant(2.0))
    assert not run.diverged
    assert abs(run.y[-1] - 2.0) < 1e-2  # the model output 3/(s+3) r reaches 2: tracking


def test_compare_rohrs_cli(tmp_path, capsys):
    assert main(["compare", "rohrs", "--out", str(tmp_path / "c"), "--json"]) == 0
    text = capsys.readouterr().out
    data = json.loads(text)
    c = assert_round_trip(text, "comparison")
    assert c.runs["mrac"]["rohrs_sine"].diverged  # read back as the runs' metrics
    assert (tmp_path / "c" / "comparison.json").read_text().strip() == text.strip()
    assert set(data["runs"]) == {"aodi", "mrac", "l1", "pid", "dob", "adrc"}
    assert set(data["delay_margins"]) == set(data["runs"]) and data["threshold"] == 1e3
    aodi, mrac = data["runs"]["aodi"], data["runs"]["mrac"]
    assert not any(m["diverged"] for m in aodi.values())
    assert mrac["rohrs_sine"]["diverged"]
    assert mrac["rohrs_sine"]["diverged_at"] > 0
    assert mrac["rohrs_sine"]["rms_error"] is None  # no number for a blow-up
    names = {p.name for p in (tmp_path / "c").iterdir()}
    assert {"report.md", "report.html", "comparison.json", "rohrs_sine.png"} <= names


def test_adrc_poles_on_an_integrator_chain_are_the_design():
    # ADRC's separation is exact for b/s^n: the loop's poles are -omega_c (n times) and
    # -omega_o (n + 1 times) (Gao 2003, bandwidth parameterisation)
    from aodi.baselines.linear import adrc

    for n, wc in ((1, 4.0), (2, 3.0)):
        G = TransferFunction([2.0], [1.0] + [0.0] * n)
        c = adrc(G, wc, ratio=5.0)
        poles = np.sort_complex(Loop(c, G).poles())
        expected = np.sort_complex(np.array([-wc] * n + [-5.0 * wc] * (n + 1), dtype=complex))
        np.testing.assert_allclose(poles, expected, atol=1e-3 * 5 * wc)  # repeated roots


def test_dob_gives_q_on_the_nominal_plant():
    # with G = Gp the DOB with AOD-DI's outer controller gives y = Q r (closed form)
    from aodi.baselines.linear import dob
    from aodi.controller import AODIDesign

    Gp = TransferFunction([2.0], [1.0, 1.0])
    d = AODIDesign.from_eps(Gp, 0.1)
    w = np.array([0.3, 3.0, 30.0])
    loop = Loop(dob(d), Gp)
    np.testing.assert_allclose(loop.frequency_response(w, "y", "r"), d.Q(1j * w), rtol=1e-10)
    # output disturbance -> y: (1 - Q) / (1 + Gp C) = (1 - Q)^2, against AOD-DI's (1 - Q)
    np.testing.assert_allclose(
        loop.frequency_response(w, "y", "d"), (1 - d.Q(1j * w)) ** 2, rtol=1e-9
    )


def test_every_linear_baseline_tracks_a_step_on_the_nominal_plant():
    from aodi.baselines.linear import adrc, dob
    from aodi.baselines.simc import simc
    from aodi.controller import AODIDesign
    from aodi.signals import time_grid
    from aodi.simulation import simulate

    d = AODIDesign.from_eps(rohrs.primary_model(), 0.1)
    t = time_grid(10.0, 1e-3)
    for c in (simc(d.Gp, 0.1), dob(d), adrc(d.Gp, 10.0)):
        y = simulate(Loop(c, d.Gp), t, 1.0).y
        assert abs(y[-1] - 1.0) < 1e-3, c.name
        rise = t[np.argmax(y >= 0.9)]
        assert rise < 1.0, (c.name, rise)  # bandwidth of about 10 rad/s: rise well under 1 s


def test_compare_two_cart_cli(tmp_path, capsys):
    assert main(["compare", "two-cart", "--out", str(tmp_path / "c"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["runs"]) == {"aodi", "pid", "l1", "dob", "adrc"}
    assert data["left_out"]["mrac"]["applicable"] is False
    assert "relative degree" in data["left_out"]["mrac"]["reason"]
    assert data["parameters"]["pid"]["rule"].startswith("IMC-PID")  # Gp's complex pair
    aodi = data["runs"]["aodi"]
    assert not aodi["step_nominal"]["diverged"] and not aodi["sine_nominal"]["diverged"]
    assert aodi["step_perturbed"]["diverged"]  # claim B8: the perturbed carts are lost
    for runs in data["runs"].values():
        for m in runs.values():
            assert not m["diverged"] or (m["diverged_at"] > 0 and m["rms_error"] is None)


def _pi_margin_closed_form(kc, ti, k, T, tau):
    """The delay margin of C = kc (1 + 1/(ti s)) on k e^{-tau s}/(T s + 1), in closed form.

    |L|^2 = 1 is a quadratic in x = w^2: T^2 ti^2 x^2 + ti^2 (1 - (kc k)^2) x - (kc k)^2 = 0;
    the phase margin is pi - atan(1/(ti w)) - atan(T w) - w tau, the delay margin PM / w.
    """
    a, b, c = (T * ti) ** 2, ti**2 * (1 - (kc * k) ** 2), -((kc * k) ** 2)
    wc = math.sqrt((-b + math.sqrt(b * b - 4 * a * c)) / (2 * a))
    pm = math.pi - math.atan(1 / (ti * wc)) - math.atan(T * wc) - wc * tau
    return pm / wc


@pytest.mark.parametrize(("kc", "ti"), [(1.5, 2.0), (0.8, 0.7), (3.0, 5.0)])
def test_pi_delay_margin_like_for_like_and_closed_form(kc, ti):
    # a PI controller from python-control, the same as aodi's own error feedback and as a
    # raw K = [C, -C]: the same loop, the same margin, equal to the closed form
    import control

    from aodi.baselines.compare import delay_margin
    from aodi.controller import Controller
    from aodi.convert import from_control

    k, T, tau = 2.0, 2.0, 0.3
    G = TransferFunction([k], [T, 1.0], delay=tau)
    pi = from_control(control.tf([kc * ti, kc], [ti, 0.0]))
    ref = _pi_margin_closed_form(kc, ti, k, T, tau)
    bundled = delay_margin(Loop(Controller.error_feedback(pi), G))
    raw = delay_margin(Loop(Controller.error_feedback(pi).K, G))
    assert bundled == pytest.approx(ref, rel=1e-9)
    assert raw == pytest.approx(ref, rel=1e-9)


@pytest.mark.parametrize("case", ["rohrs", "carts_delay"])
def test_each_baselines_margin_equals_its_raw_loop(case):
    # the comparison's margin of every linear baseline is that of its K given to Loop as a
    # bare system: no path of its own (the like-for-like check)
    from aodi.baselines.compare import delay_margin, linear_baselines
    from aodi.controller import AODIDesign, lowpass
    from aodi.examples.two_cart import primary_model
    from aodi.examples.two_cart.model import NOMINAL, plant

    if case == "rohrs":
        d, G = AODIDesign.from_eps(rohrs.primary_model(), 0.1), rohrs.plant()
    else:
        d, G = AODIDesign(primary_model(), lowpass(0.02, 4)), plant(NOMINAL, tau=0.05)
    for ctrl in linear_baselines(d):
        assert delay_margin(Loop(ctrl, G)) == delay_margin(Loop(ctrl.K, G)), ctrl.name


def test_compare_a_users_file(tmp_path, capsys):
    from pathlib import Path

    cfg = Path(__file__).resolve().parents[1] / "examples" / "delayed_first_order.toml"
    assert main(["compare", str(cfg), "--out", str(tmp_path / "c"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"aodi", "dob", "adrc"} <= set(data["runs"])
    assert set(data["runs"]["aodi"]) == {"step", "sine"}
    assert not data["runs"]["aodi"]["step"]["diverged"]
    assert main(["compare", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "d")]) == 2


def test_l1_reaches_its_reference_system():
    # with the plant equal to M = 3/(s+3), sigma = 0 and fast adaptation give y = M C r
    # exactly: a step through 3/(s+3) * 10/(s+10) (scipy.signal.lsim as the reference)
    import scipy.signal

    from aodi.baselines import L1Adaptive, simulate_l1

    t = np.arange(0.0, 10.0, 1e-3)
    run = simulate_l1(L1Adaptive(), TransferFunction([3.0], [1.0, 3.0]), t, constant(1.0))
    _, ref, _ = scipy.signal.lsim(([30.0], [1.0, 13.0, 30.0]), np.ones_like(t), t)
    assert not run.diverged
    np.testing.assert_allclose(run.y, ref, atol=1e-6)
    bounded = simulate_l1(L1Adaptive(), rohrs.plant(), np.arange(0.0, 60.0, 1e-3),
                          ROHRS_R)  # fmt: skip
    assert not bounded.diverged  # Rohrs' excitation does not destabilise it


def test_mit_rule_variant_diverges_later():
    # the MIT rule (model-filtered regressors) survives Rohrs' 60 s but not 300 s
    t = np.arange(0.0, 300.0, 1e-2)
    run = simulate_mrac(MRAC(rule="mit"), rohrs.plant(), t, ROHRS_R)
    assert run.diverged and 60.0 < run.t[-1] < 300.0
    with pytest.raises(ModelError):
        MRAC(rule="other")


def test_method_of_steps_matches_the_exact_delayed_linear_loop():
    # MRAC with gamma = 0 is the static law u = k_r r + k_y y: around a delayed plant it is a
    # linear loop, simulated exactly (kernel, delay line) as the reference
    from aodi.simulation import simulate
    from aodi.statespace import StateSpace

    law = MRAC(gamma=0.0)
    G = rohrs.plant().with_delay(0.03)
    t = np.arange(0.0, 5.0 + 1e-9, 1e-3)
    run = simulate_mrac(law, G, t, constant(1.0))
    K = StateSpace(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[law.k_r0, law.k_y0]])
    ref = simulate(Loop(K, G), t, 1.0).y
    np.testing.assert_allclose(run.y, ref, atol=1e-6)


def test_delay_tolerance_bisection():
    from aodi.baselines.compare import delay_tolerance

    assert delay_tolerance(lambda tau: tau < 0.123, tol=1e-4) == pytest.approx(0.123, abs=1e-4)
    assert delay_tolerance(lambda tau: False) == 0.0
    assert delay_tolerance(lambda tau: True, hi=0.5) == 0.5


def test_l1_around_a_delay_inside_a_state_feedback_matches_the_exact_linear_plant():
    # gamma = 0 freezes sigma_h at 0: u = omega/(s + omega) r drives the carts open loop, so
    # the L1 integrator (solve_ivp, method of steps, delay inside the state feedback) must
    # give the exact delayed system's response to that u (aodi's kernel, FOH between samples)
    from aodi.baselines import L1Adaptive, simulate_l1
    from aodi.examples.two_cart.model import NOMINAL, TAU, plant
    from aodi.signals import filtered_step
    from aodi.simulation import simulate_system

    G = plant(NOMINAL, tau=TAU)
    t = np.arange(0.0, 15.0, 1e-3)
    run = simulate_l1(L1Adaptive(m=1.0, omega=2.0, gamma=0.0), G, t, filtered_step(1.0))
    y = simulate_system(G, t, run["u"])[:, 0]
    assert np.max(np.abs(run.y - y)) < 1e-6 * np.max(np.abs(y))


def test_l1_fast_adaptation_limit_is_the_pi_of_its_condition():
    # with fast adaptation L1 tends to u = (omega/s) r - (omega/m)(s + m)/s y; on a
    # stable first-order plant 1/(s + 1) the limit loop is linear and simulated exactly
    from aodi.baselines import L1Adaptive, simulate_l1
    from aodi.controller import Controller
    from aodi.delay import connect, stack
    from aodi.simulation import simulate

    m, omega = 2.0, 4.0
    G = TransferFunction([1.0], [1.0, 1.0])
    t = np.arange(0.0, 10.0, 1e-3)
    run = simulate_l1(L1Adaptive(m=m, omega=omega, gamma=1e6), G, t, constant(1.0))
    # the limit as a two-degree-of-freedom K = [K_r, K_y] on [r; y]
    pair = stack(TransferFunction([omega], [1.0, 0.0]),
                 TransferFunction([-omega / m, -omega], [1.0, 0.0]))  # fmt: skip
    K = Controller(K=connect(pair, M=np.zeros((2, 2)), N=np.eye(2), outputs=[[1.0, 1.0]]).H)
    ref = simulate(Loop(K, G), t, 1.0).y
    assert np.max(np.abs(run.y - ref)) < 1e-2


def test_imc_pid_cancels_the_fitted_model():
    # IMC-PID on an exactly fitted second-order model gives L = C G = 1/(tau_c s) up to
    # the derivative filter: with alpha -> 0 the crossover is 1/tau_c and PM -> 90 deg
    from aodi.analysis import stability_margins
    from aodi.baselines.simc import imc_pid

    for den in ([1.0, 1.0, 1.0], [2.0, 3.0, 1.0]):  # complex (ideal form), real (series)
        g = TransferFunction([2.0], den)
        c = imc_pid(g, 0.5, band=20.0, alpha=1e-6)
        m = stability_margins(Loop(c, g))
        assert m.gain_crossover == pytest.approx(2.0, rel=1e-4)
        assert m.phase_margin == pytest.approx(90.0, abs=0.01)


def test_compare_a_dead_time_in_gp_leaves_out_what_cannot_invert_it(tmp_path, capsys):
    # examples/fopdt_dead_time.toml: Gp = e^-2s/(5 s + 1). SIMC takes it (a PI with
    # tau_I = 5, Kc = 5/(1.5 + 2)); DOB and ADRC would invert Gp, and are left out by name
    from pathlib import Path

    cfg = Path(__file__).resolve().parents[1] / "examples" / "fopdt_dead_time.toml"
    assert main(["compare", str(cfg), "--out", str(tmp_path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["runs"]) == {"aodi", "pid"}
    assert data["parameters"]["pid"]["Kc"] == pytest.approx(5.0 / 3.5, rel=1e-12)
    for name in ("dob", "adrc", "mrac", "l1"):
        assert data["left_out"][name]["applicable"] is False
    assert "dead time" in data["left_out"]["dob"]["reason"]
