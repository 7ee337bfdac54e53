"""Statistics of the coloured noise xi = 0.1/(s + 0.1) eps (paper Sec. IV.B)."""

import numpy as np
import pytest
import scipy.signal

from aodi.errors import SignalError
from aodi.noise import first_order_noise, stationary_variance
from aodi.signals import time_grid

# Ornstein-Uhlenbeck facts used below (closed forms): variance g^2/(2a) = 0.05,
# correlation time 1/a = 10 s, autocorrelation exp(-a |lag|), two-sided spectrum
# g^2 / (w^2 + a^2). The sample variance of a record of length T has relative standard
# deviation about sqrt(2 / (a T)); tolerances are four of those.


def test_stationary_variance_closed_form():
    assert stationary_variance(0.1, 0.1) == pytest.approx(0.05, rel=1e-15)


@pytest.mark.parametrize(("dt", "T"), [(0.01, 20_000.0), (1.0, 200_000.0)])
def test_variance_is_right_at_any_step(dt, T):
    xi = first_order_noise(time_grid(T, dt), seed=11)
    tol = 4 * np.sqrt(2 / (0.1 * T))
    assert abs(xi.var() / 0.05 - 1) < tol


def test_autocorrelation_at_one_step_is_exact_for_coarse_steps():
    dt = 2.0
    xi = first_order_noise(time_grid(400_000.0, dt), seed=4)
    rho = np.corrcoef(xi[:-1], xi[1:])[0, 1]
    assert rho == pytest.approx(np.exp(-0.1 * dt), abs=0.01)


def test_spectrum_has_first_order_shape():
    fs = 20.0
    xi = first_order_noise(time_grid(20_000.0, 1 / fs), seed=5)
    f, pxx = scipy.signal.welch(xi, fs=fs, nperseg=2**15)
    # one-sided per-Hz density of a process with two-sided S(w): 2 S(2 pi f)
    theory = 2 * 0.01 / ((2 * np.pi * f) ** 2 + 0.01)
    for lo, hi in [(0.002, 0.01), (0.01, 0.05), (0.05, 0.5)]:
        band = (f >= lo) & (f < hi)
        assert np.mean(pxx[band] / theory[band]) == pytest.approx(1.0, abs=0.15)


def test_seeded_and_reproducible():
    t = time_grid(10.0, 0.01)
    a = first_order_noise(t, seed=7)
    np.testing.assert_array_equal(a, first_order_noise(t, seed=7))
    assert not np.array_equal(a, first_order_noise(t, seed=8))
    assert first_order_noise(t, seed=7, stationary=False)[0] == 0.0


def test_bad_arguments():
    with pytest.raises(SignalError):
        first_order_noise(np.array([0.0, 0.1, 0.3]))
    with pytest.raises(SignalError):
        first_order_noise(time_grid(1.0), pole=-1.0)
