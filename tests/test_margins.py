"""Margins of any loop against published cases, closed forms and python-control.

The table is python-control's own margin test (``control/tests/margin_test.py``:
``tsys`` and ``tsys_zmore``, the latter from Bavafi-Toosi, "A note on the gain and
phase margin concepts", J. Control Syst. Eng. 3(1), 2015), whose values agree
with MATLAB's ``margin``/``allmargin`` to the printed digits; the tolerance is
the one python-control uses for them (1.5e-3 absolute, 1e-2 where it uses it).
Where a closed form exists (written beside it) it is the reference instead, to
1e-9. Each case is the loop gain ``L`` closed by ``Loop(K = 1, G = L)``.
"""

from __future__ import annotations

import math

import control
import pytest

from aodi.analysis import closed_loop_stability, small_gain, stability_margins
from aodi.controller import AODIDesign, Controller
from aodi.convert import from_control
from aodi.loop import ClosedLoop, Loop
from aodi.models import TransferFunction

s = control.tf("s")
inf = math.inf

#: name, L, (gain margin, phase crossover, phase margin (deg), gain crossover), tolerance
PUBLISHED = [
    # s/(s+1), K = 2: MATLAB's margin (python-control: -120.0007 deg at 0.5774 rad/s)
    ("typem1", 2 * s / (s + 1), (inf, None, -120.0007, 0.5774), 1.5e-3),
    ("type0_K0.8", 0.8 / (s + 1) ** 3, (10.0014, 1.7322, inf, None), 1.5e-3),
    ("type1", (s + 0.1) / s / (s + 1), (inf, None, 144.9032, 0.3162), 1e-4),
    ("type2", (s + 0.1) / s**2 / (s + 1), (inf, None, 44.4594, 0.7907), 1e-3),
    ("cubic", control.tf([1], [1, 2, 3, 4]), (2.0, 1.7321, inf, None), 1.5e-3),
    ("resonant", (8.75 * (4 * s**2 + 0.4 * s + 1)) / ((100 * s + 1) * (s**2 + 0.22 * s + 1))
     / (s**2 / 10.0**2 + 2 * 0.04 * s / 10.0 + 1), (2.2716, 10.0053, 97.5941, 0.0850), 1.5e-3),
    ("nmp", 0.01 * (10 - s) / (2 + s) / (1 + s), (300.0, 5.6569, inf, None), 1.5e-3),
]  # fmt: skip
#: the modulus margins printed there: name, (min |1 + L|, where)
PUBLISHED_MODULUS = {"cubic": (0.4170, 1.6620), "resonant": (0.5591, 9.9918),
                     "nmp": (0.9917, 2.3171)}  # fmt: skip


def _unit_loop(L: control.TransferFunction) -> Loop:
    G = from_control(control.tf(L.num[0][0], L.den[0][0]))
    return Loop(Controller.error_feedback(TransferFunction([1.0], [1.0])), G)


def _close(value: float | None, ref: float | None, tol: float) -> bool:
    if ref is None or value is None:
        return value is ref
    if math.isinf(ref):
        return math.isinf(value)
    return abs(value - ref) <= tol


@pytest.mark.parametrize(("name", "L", "ref", "tol"), PUBLISHED, ids=[p[0] for p in PUBLISHED])
def test_margins_of_published_cases(name, L, ref, tol):
    m = stability_margins(_unit_loop(L))
    got = (m.gain_margin, m.phase_crossover, m.phase_margin, m.gain_crossover)
    assert all(_close(g, r, tol) for g, r in zip(got, ref, strict=True)), (name, got)
    if name in PUBLISHED_MODULUS:
        sm, ws = PUBLISHED_MODULUS[name]
        assert m.modulus_margin == pytest.approx(sm, abs=1.5e-3)
        assert m.modulus_frequency == pytest.approx(ws, abs=1.5e-3)


def test_margins_against_closed_forms():
    # 2/(s+1)^3: |L| = 1 at w^2 = 2^(2/3) - 1, PM = 180 - 3 atan(w); the phase crosses -180
    # at w = sqrt(3), where |L| = 2/8: GM = 4 (python-control prints 67.6058 deg at
    # atol 1e-2; the closed form is 67.598 deg)
    m = stability_margins(_unit_loop(2 / (s + 1) ** 3))
    wc = math.sqrt(2 ** (2 / 3) - 1)
    assert m.gain_crossover == pytest.approx(wc, rel=1e-9)
    assert m.phase_margin == pytest.approx(180 - 3 * math.degrees(math.atan(wc)), rel=1e-9)
    assert m.gain_margin == pytest.approx(4.0, rel=1e-9)
    assert m.phase_crossover == pytest.approx(math.sqrt(3), rel=1e-9)
    # (s + 0.1)^2/(s^3 (s + 1)): arg L = -180 where 2 atan(10 w) - atan(w) = 90 deg, i.e.
    # w^2 = 0.0125; there |L| = (w^2 + 0.01)/(w^3 sqrt(1 + w^2)) = 16: GM = 1/16 (python-
    # control prints 0.0626 at atol 1.5e-3)
    m = stability_margins(_unit_loop((s + 0.1) * (s + 0.1) / s**3 / (s + 1)))
    assert m.phase_crossover == pytest.approx(math.sqrt(0.0125), rel=1e-9)
    w = math.sqrt(0.0125)
    assert m.gain_margin == pytest.approx(w**3 * math.sqrt(1 + w**2) / (w**2 + 0.01), rel=1e-9)


ZERO_AT_ORIGIN = TransferFunction([1.0, 0.0], [1.0, 2.0, 1.0])  # G = s/(s+1)^2


def test_a_plant_zero_at_the_origin_is_marginal_and_its_margins_exist():
    # C = 10 (s+1)/s on G = s/(s+1)^2: the integrator and the zero cancel, L = 10/(s+1);
    # the loop keeps a pole at s = 0 (not asymptotically stable), and L's margins are those
    # of python-control's minimal realisation of C G
    d = AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), 0.1)
    loop = ClosedLoop(d, ZERO_AT_ORIGIN)
    v = closed_loop_stability(loop)
    assert not v.stable and v.marginal and "zero at s = 0" in v.reason
    C = d.equivalent_controller
    L = control.minreal(control.tf(C.num, C.den) * control.tf([1.0, 0.0], [1.0, 2.0, 1.0]),
                        verbose=False)  # fmt: skip
    gm, pm, _, _, wg, _ = control.stability_margins(L)
    m = stability_margins(loop)
    assert m.gain_margin == gm == inf and m.phase_crossover is None
    assert m.phase_margin == pytest.approx(pm, rel=1e-9)
    assert m.gain_crossover == pytest.approx(wg, rel=1e-9) == pytest.approx(math.sqrt(99))
    assert small_gain(loop).peak == pytest.approx(1.0)  # |1 - G/Gp| = 1 at w = 0


def test_a_zero_plant_is_analysed():
    # G = 0: nothing closes the loop; the controller's integrator stays at s = 0, L = 0 has
    # no crossing (infinite margins) and |1 + L| = 1
    d = AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), 0.1)
    loop = ClosedLoop(d, TransferFunction([0.0], [1.0, 2.0, 1.0]))
    v = closed_loop_stability(loop)
    assert not v.stable and v.marginal and "identically zero" in v.reason
    m = stability_margins(loop)
    assert m.gain_margin == m.phase_margin == m.delay_margin == inf
    assert m.modulus_margin == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("tau", [0.0, 0.05, 0.3])
def test_delay_margin_alone_is_the_margins_own(tau):
    # the same number as stability_margins' (the same crossings); the value itself against
    # a closed form where there is one: G = Gp makes L = Q/(1 - Q) = 1/(eps s), whose
    # crossover w_c = 1/eps has PM = pi/2, so DM = eps pi/2
    import numpy as np

    from aodi.analysis import delay_margin

    Gp = TransferFunction([1.0], [1.0, 1.0])
    G = TransferFunction([1.0], [1.0, 1.0], delay=tau)
    loop = ClosedLoop(AODIDesign.from_eps(Gp, 0.5), G)
    assert delay_margin(loop) == stability_margins(loop).delay_margin
    if tau == 0.0:
        assert delay_margin(loop) == pytest.approx(0.5 * np.pi / 2, rel=1e-10)
