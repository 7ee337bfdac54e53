"""One chunk of a campaign: each sample's verdicts and responses, as rows of one frozen type.

Per sample (the same functions a user calls for one plant): Theorem 1
(:func:`~aodi.analysis.closed_loop_stability`), the small-gain peak and its
frequency, the delay margin, and from simulation (the compiled kernel, one
batch per group of loops of one structure) the step response's max ``|e|``,
the sine reference's steady-state error amplitude and, if asked, the RMS
error for coloured output noise. An unstable sample, or one whose verdict
could not be reached, gets null metrics (``error`` says why for the latter):
never NaN or inf. The first :data:`TRACE_POOL` samples keep their sine error
(decimated), from which the report draws its spaghetti plot: no report
simulates again.

The file's ``[limits]`` hold for every sample, in every worker.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TypedDict

import numpy as np
import pyarrow as pa

from ..analysis import closed_loop_stability, delay_margin, small_gain
from ..errors import AodiError
from ..loop import ClosedLoop
from ..noise import first_order_noise
from ..response import STEADY_WINDOW, TimeResponse
from ..signals import filtered_sine, filtered_step, time_grid
from ..simulation import simulate_batch
from .spec import CampaignSpec

__all__ = [
    "METRICS",
    "TABLE_SCHEMA",
    "TRACE_POINTS",
    "TRACE_POOL",
    "SampleRow",
    "evaluate_chunk",
    "evaluate_nominal",
    "evaluate_sample",
    "row_schema",
    "sample_grid",
]

#: The metric columns of the table, after ``sample``, the parameters and ``stable``.
METRICS = (
    "small_gain_peak",
    "small_gain_omega",
    "delay_margin",
    "step_max_error",
    "sine_error_amplitude",
    "noise_rms",
)
#: The coloured output noise of ``noise = true``: ``NOISE_GAIN / (s + NOISE_POLE)`` white.
NOISE_GAIN, NOISE_POLE = 0.1, 0.1
#: Samples with an index below this keep their (decimated) sine error for the report.
TRACE_POOL = 100
#: At most this many points of a kept trace.
TRACE_POINTS = 2000


@dataclass(frozen=True, kw_only=True)
class SampleRow:
    """One sample of a campaign: its parameters, its verdicts and its metrics.

    The Parquet schema is :func:`row_schema`: ``sample``, one column per parameter,
    ``stable``, :data:`METRICS`, ``error``, and the kept trace.

    Attributes
    ----------
    sample : int
        The index (``-1`` for the nominal plant).
    parameters : mapping of str to float
        The uncertain parameters' values (empty for the nominal plant).
    stable : bool or None
        Theorem 1's verdict (None if it could not be reached).
    small_gain_peak, small_gain_omega, delay_margin : float or None
        Theorem 2's peak and where it is; the delay margin (stable samples).
    step_max_error, sine_error_amplitude, noise_rms : float or None
        From the simulations (stable samples; None where a response diverged).
    error : str or None
        Why the sample has no verdict, or no responses (a stable sample whose
        simulation the file's ``[limits]`` refuse, for instance).
    trace_t, trace_e : tuple of float or None
        The sine response's error, decimated (samples below :data:`TRACE_POOL`).
    """

    sample: int
    parameters: Mapping[str, float]
    stable: bool | None = None
    small_gain_peak: float | None = None
    small_gain_omega: float | None = None
    delay_margin: float | None = None
    step_max_error: float | None = None
    sine_error_amplitude: float | None = None
    noise_rms: float | None = None
    error: str | None = None
    trace_t: tuple[float, ...] | None = field(default=None, repr=False, metadata={"json": False})
    trace_e: tuple[float, ...] | None = field(default=None, repr=False, metadata={"json": False})

    def record(self) -> dict[str, object]:
        """The row as one flat record of :func:`row_schema` (parameters as columns)."""
        out: dict[str, object] = {"sample": self.sample, **self.parameters}
        for f in dataclasses.fields(self):
            if f.name not in ("sample", "parameters"):
                out[f.name] = getattr(self, f.name)
        return out

    def trace(self) -> TimeResponse | None:
        """The kept sine error as a response (None if the sample kept none)."""
        if self.trace_t is None or self.trace_e is None:
            return None
        return TimeResponse(t=np.asarray(self.trace_t), signals={"e": np.asarray(self.trace_e)})


#: The version of the campaign table, in every Parquet file's metadata under the key
#: ``aodi.schema`` (the same rules as the JSON documents: a renamed, removed or retyped
#: column bumps the major version, an added one the minor; ``CHANGELOG.md`` lists them).
#: Version 1.0 is the table aodi 0.2.0 wrote (without this metadata).
TABLE_SCHEMA = "aodi.campaign-table/1.0"


def row_schema(names: Sequence[str]) -> pa.Schema:
    """The Parquet schema of :class:`SampleRow` with the parameter columns *names*.

    Its metadata names the table's version: ``{b"aodi.schema": TABLE_SCHEMA}``.

    Parameters
    ----------
    names : sequence of str
        The uncertain parameters, in file order.

    Returns
    -------
    pyarrow.Schema
        The schema.
    """
    fields = [pa.field("sample", pa.int64())]
    fields += [pa.field(name, pa.float64()) for name in names]
    fields.append(pa.field("stable", pa.bool_()))
    fields += [pa.field(m, pa.float64()) for m in METRICS]
    fields.append(pa.field("error", pa.string()))
    fields += [pa.field(t, pa.list_(pa.float64())) for t in ("trace_t", "trace_e")]
    return pa.schema(fields, metadata={b"aodi.schema": TABLE_SCHEMA.encode()})


def sample_grid(spec: CampaignSpec) -> np.ndarray:
    """The time grid of every sample: the file's horizon and step (delays of any length are
    simulated exactly, so no sample needs a step of its own).

    Parameters
    ----------
    spec : CampaignSpec
        The campaign (its ``[simulation]`` horizon and step).

    Returns
    -------
    ndarray
        The grid.
    """
    sim = spec.analysis.simulation
    return time_grid(sim.t_final, sim.dt)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _verdicts(
    spec: CampaignSpec, i: int, values: dict[str, float]
) -> tuple[SampleRow, ClosedLoop | None]:
    """Sample *i*'s row with its frequency-domain verdicts, and its loop if it is stable."""
    try:
        loop = ClosedLoop(spec.analysis.design, spec.plant(values))
        stable = closed_loop_stability(loop).stable
        sg = small_gain(loop)
        margin = delay_margin(loop) if stable else None
    except (AodiError, ValueError) as exc:
        return SampleRow(sample=i, parameters=values, error=" ".join(str(exc).split())[:300]), None
    row = SampleRow(
        sample=i, parameters=values, stable=bool(stable), small_gain_peak=_finite(sg.peak),
        small_gain_omega=_finite(sg.omega),
        delay_margin=None if margin is None else _finite(margin),
    )  # fmt: skip
    return row, loop if stable else None


def _evaluate(
    spec: CampaignSpec, samples: Sequence[int], values: Sequence[dict[str, float]]
) -> list[SampleRow]:
    rows, stable = [], []
    for i, v in zip(samples, values, strict=True):
        row, loop = _verdicts(spec, i, v)
        rows.append(row)
        if loop is not None:
            stable.append((len(rows) - 1, loop))
    groups: dict[tuple[object, ...], list[tuple[int, ClosedLoop]]] = {}
    for k, loop in stable:  # loops of one structure and one grid share a compiled batch
        shape = (loop.system.n_states, loop.system.H.n_inputs, loop.delays)
        groups.setdefault(shape, []).append((k, loop))
    for members in groups.values():
        try:
            metrics = _responses(spec, [m[1] for m in members],
                                 [rows[k].sample for k, _ in members])  # fmt: skip
        except AodiError as exc:  # e.g. the file's [limits]: every member says why
            metrics = [_Metrics(error=" ".join(str(exc).split())[:300])] * len(members)
        for (k, _), changes in zip(members, metrics, strict=True):
            rows[k] = dataclasses.replace(rows[k], **changes)
    return rows


def _decimated(res: TimeResponse) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The error's trace for the spaghetti plot: at most TRACE_POINTS samples of ``t``, ``e``."""
    step = max(1, math.ceil(res.t.size / TRACE_POINTS))
    return tuple(res.t[::step].tolist()), tuple(res.e[::step].tolist())


class _Metrics(TypedDict, total=False):
    """The fields of a :class:`SampleRow` that the batch simulation fills in (or its error)."""

    step_max_error: float | None
    sine_error_amplitude: float | None
    noise_rms: float | None
    trace_t: tuple[float, ...] | None
    trace_e: tuple[float, ...] | None
    error: str | None


def _responses(spec: CampaignSpec, loops: list[ClosedLoop], samples: list[int]) -> list[_Metrics]:
    """Step, sine (and noise) metrics of loops of one structure, by batch simulation."""
    start = spec.analysis.simulation.reference_start
    t = sample_grid(spec)
    steps = simulate_batch(loops, t, filtered_step(start))
    sines = simulate_batch(loops, t, filtered_sine(start))
    noises: list[TimeResponse | None] = [None] * len(loops)
    if spec.options.noise:
        d = first_order_noise(t, gain=NOISE_GAIN, pole=NOISE_POLE, seed=0)
        noises = list(simulate_batch(loops, t, 0.0, d))
    out = []
    for i, step, sine, run in zip(samples, steps, sines, noises, strict=True):
        m: _Metrics = {
            "step_max_error": None if step.diverged else step.max_abs(),
            "sine_error_amplitude": None if sine.diverged else sine.amplitude(last=STEADY_WINDOW),
        }
        if run is not None:
            m["noise_rms"] = None if run.diverged else run.rms("e", since=0.1 * float(t[-1]))
        if i < TRACE_POOL and not sine.diverged:
            m["trace_t"], m["trace_e"] = _decimated(sine)
        out.append(m)
    return out


def evaluate_sample(spec: CampaignSpec, i: int) -> SampleRow:
    """The row of sample *i* (:func:`evaluate_chunk` for one sample).

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    i : int
        The sample's index.

    Returns
    -------
    SampleRow
        The sample's verdicts and metrics.
    """
    return evaluate_chunk(spec, [i])[0]


def evaluate_nominal(spec: CampaignSpec) -> SampleRow:
    """The nominal plant's row (``sample = -1``, no parameter changed; its trace kept).

    Parameters
    ----------
    spec : CampaignSpec
        The campaign (its file's plant is the nominal).

    Returns
    -------
    SampleRow
        The nominal plant's verdicts, metrics and sine error.
    """
    with spec.analysis.limits.applied():
        return _evaluate(spec, [-1], [{}])[0]


def evaluate_chunk(spec: CampaignSpec, samples: Sequence[int]) -> list[SampleRow]:
    """The rows of *samples* (the unit of work of a campaign task), under the file's limits.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign (validated and resolved once, by :func:`~aodi.campaign.load_campaign`).
    samples : sequence of int
        Sample indices.

    Returns
    -------
    list of SampleRow
        One row per sample, in order.
    """
    with spec.analysis.limits.applied():
        return _evaluate(spec, samples, [spec.parameters(i) for i in samples])
