"""Monte Carlo accuracy of SRIVC on the Rao-Garnier test system, beside discrete ARX.

Run:  python benchmarks/bench_srivc_montecarlo.py [runs]

System (Rao and Garnier's benchmark for continuous-time identification):

    G(s) = (-6400 s + 1600) / (s^4 + 5 s^3 + 408 s^2 + 416 s + 1600)

Input: a maximum-length PRBS (scipy.signal.max_len_seq, 12 bits, amplitude 1,
clock 2 samples), sampling 0.01 s (8190 samples); output from scipy's exact
ZOH discretisation; white output noise at 10 dB SNR (noise variance a tenth
of the noise-free output's). For each run: SRIVC (n = 4, m = 1) and a
discrete-time ARX(4, 4) least-squares fit converted to continuous time
through the ZOH inverse (matrix logarithm). Printed: true value, mean, bias
and standard deviation of each parameter for both methods, and the mean of
SRIVC's reported standard deviation.

The ARX route recovers G exactly from noise-free data (checked), but its
equation-error bias at this sampling rate is so large that at 10 dB SNR every
run puts a discrete pole on the negative real axis, which has no real
continuous-time equivalent; the table then shows NaN for ARX and the count of
such runs. That is the known weakness of ARX with output noise, and the case
for SRIVC.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np
import scipy.linalg
import scipy.signal
from tqdm import tqdm

from aodi.identification import SRIVC, ConvergenceWarning

NUM = [-6400.0, 1600.0]
DEN = [1.0, 5.0, 408.0, 416.0, 1600.0]
TRUE = np.array([5.0, 408.0, 416.0, 1600.0, -6400.0, 1600.0])  # [a1..a4, b0, b1]
NAMES = ["a1", "a2", "a3", "a4", "b0", "b1"]
DT = 0.01


def arx_to_continuous(y: np.ndarray, u: np.ndarray) -> np.ndarray | None:
    """ARX(4,4) with a one-sample delay, then the ZOH inverse (d2c).

    None when a discrete pole lies on the negative real axis: such a model has
    no real continuous-time ZOH equivalent.
    """
    n = 4
    rows = [np.concatenate([-y[k - n : k][::-1], u[k - n : k][::-1]]) for k in range(n, y.size)]
    phi = np.asarray(rows)
    th = np.linalg.lstsq(phi, y[n:], rcond=None)[0]
    a_d = np.concatenate([[1.0], th[:n]])
    b_d = np.concatenate([[0.0], th[n:]])
    A, B, C, D = scipy.signal.tf2ss(b_d, a_d)
    z = np.linalg.eigvals(A)
    if np.any((np.abs(z.imag) < 1e-9) & (z.real <= 0)):
        return None
    Ac = np.real(scipy.linalg.logm(A)) / DT
    Bc = np.linalg.solve(A - np.eye(n), Ac @ B)
    num, den = scipy.signal.ss2tf(Ac, Bc, C, D)
    num = num[0][-2:]  # G has a first-order numerator
    return np.concatenate([den[1:], num])


def main(runs: int = 100) -> None:
    rng = np.random.default_rng(2007)
    seq = scipy.signal.max_len_seq(12)[0].astype(float) * 2 - 1
    u = np.repeat(seq, 2)
    t = DT * np.arange(u.size)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        y0 = scipy.signal.dlsim(scipy.signal.cont2discrete((NUM, DEN), DT, method="zoh"), u)[1][
            :, 0
        ]
    sigma = np.sqrt(np.var(y0) / 10.0)  # 10 dB SNR
    sr, ar, stds = [], [], []
    started = time.perf_counter()
    for _ in tqdm(range(runs), desc="Monte Carlo", unit="run"):
        y = y0 + sigma * rng.standard_normal(y0.size)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            est = SRIVC(4, 1, lam=20.0).fit(t, u, y)
        sr.append(est.theta_)
        stds.append(est.std_)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            arx = arx_to_continuous(y, u)
        if arx is not None:
            ar.append(arx)
    elapsed = time.perf_counter() - started
    sr, stds = np.array(sr), np.array(stds)
    ar = np.array(ar) if ar else np.full((1, TRUE.size), np.nan)
    print(f"{runs} runs, {u.size} samples each, 10 dB SNR, {elapsed:.1f} s in all")
    print(
        f"ARX: {runs - len(ar) if not np.isnan(ar).all() else runs} run(s) with a discrete "
        "pole on the negative real axis (no continuous equivalent) left out"
    )
    print(
        f"{'':4} {'true':>10} | {'SRIVC mean':>11} {'bias':>9} {'std':>9} {'rep. std':>9} | "
        f"{'ARX mean':>11} {'bias':>10} {'std':>10}"
    )
    for i, name in enumerate(NAMES):
        print(
            f"{name:4} {TRUE[i]:10.2f} | {sr[:, i].mean():11.3f} {sr[:, i].mean() - TRUE[i]:9.3f} "
            f"{sr[:, i].std(ddof=1):9.3f} {stds[:, i].mean():9.3f} | {ar[:, i].mean():11.3f} "
            f"{ar[:, i].mean() - TRUE[i]:10.3f} {ar[:, i].std(ddof=1):10.3f}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100)
