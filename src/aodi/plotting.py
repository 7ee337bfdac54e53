"""Figures. The only module that imports matplotlib.

Every function takes computed results (never recomputes them) and returns a
:class:`matplotlib.figure.Figure`, so that a caller decides where it goes.
Figures are built without pyplot (no global state, no display needed); save
them with ``fig.savefig(path)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

if TYPE_CHECKING:
    from .simulation import SimulationResult

__all__ = ["plot_magnitudes", "plot_response", "plot_tracking"]


def plot_magnitudes(
    omega: NDArray[np.float64],
    curves: Mapping[str, NDArray[np.float64]],
    *,
    title: str = "",
    marker: tuple[float, float] | None = None,
    marker_label: str = "peak",
    unity_line: bool = True,
) -> Figure:
    """Log-log magnitude curves over *omega* (rad/s), optionally marking one point."""
    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    ax = fig.subplots()
    for label, mag in curves.items():
        ax.loglog(omega, mag, label=label, linewidth=1.6)
    if unity_line:
        ax.axhline(1.0, color="0.5", linestyle=":", linewidth=1.0, label="1")
    if marker is not None:
        ax.plot([marker[0]], [marker[1]], "ko", markersize=5)
        ax.annotate(
            f"{marker_label}: {marker[1]:.4f} at {marker[0]:.3g} rad/s",
            xy=marker,
            xytext=(12, -16),
            textcoords="offset points",
            fontsize=9,
            va="top",
            bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9},
        )
    ax.set_xlabel("frequency  $\\omega$  (rad/s)")
    ax.set_ylabel("magnitude")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=9)
    return fig


def plot_tracking(
    panels: Sequence[tuple[str, SimulationResult]],
    *,
    title: str = "",
) -> Figure:
    """One column per response: ``r`` and ``y`` on top, the error ``e`` below."""
    ncol = len(panels)
    fig = Figure(figsize=(5.0 * ncol, 6.0), layout="constrained")
    axes = fig.subplots(2, ncol, sharex="col", squeeze=False)
    for j, (name, res) in enumerate(panels):
        top, bottom = axes[0, j], axes[1, j]
        top.plot(res.t, res.r, "k--", linewidth=1.2, label="r")
        top.plot(res.t, res.y, color="tab:blue", linewidth=1.4, label="y")
        top.set_title(name + ("  (diverged)" if res.diverged else ""))
        top.set_ylabel("r, y")
        top.legend(loc="best", fontsize=9)
        top.grid(True, alpha=0.3)
        bottom.plot(res.t, res.e, color="tab:red", linewidth=1.2)
        bottom.axhline(0.0, color="0.5", linewidth=0.8)
        bottom.set_ylabel("e = r - y")
        bottom.set_xlabel("t (s)")
        bottom.grid(True, alpha=0.3)
        if res.diverged:
            # keep the reference readable; the growth is stated, not drawn to scale
            span = 3.0 * max(1e-12, float(np.max(np.abs(res.r))))
            top.set_ylim(-span, span)
            bottom.set_ylim(-span, span)
            for ax in (top, bottom):
                ax.axvline(res.t[-1], color="tab:red", linestyle=":", linewidth=1.0)
            bottom.annotate(
                f"diverged at t = {res.t[-1]:.2f} s",
                xy=(0.03, 0.92),
                xycoords="axes fraction",
                fontsize=9,
                color="tab:red",
                va="top",
            )
    if title:
        fig.suptitle(title)
    return fig


def plot_response(res: SimulationResult, *, title: str = "", **_: Any) -> Figure:
    """r and y, u, and e of one simulation, stacked."""
    fig = Figure(figsize=(7.0, 7.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    axes[0].plot(res.t, res.r, "k--", label="r")
    axes[0].plot(res.t, res.y, label="y")
    axes[0].legend(loc="best")
    axes[0].set_ylabel("r, y")
    axes[1].plot(res.t, res.u, color="tab:green")
    axes[1].set_ylabel("u")
    axes[2].plot(res.t, res.e, color="tab:red")
    axes[2].set_ylabel("e")
    axes[2].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title + ("  (diverged)" if res.diverged else ""))
    return fig
