"""What a campaign found: P(stable) with its interval, metric quantiles, the worst sample.

The worst sample is, if any sample is unstable, the unstable one with the
largest small-gain peak; otherwise the stable one with the largest sine
error amplitude. It is written as an analysis file (:func:`worst_analysis_file`)
that ``aodi analyze`` reproduces. Everything is read from the campaign's own
rows (the spaghetti plot's responses too): nothing is simulated again.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pyarrow as pa
import tomli_w

from ..response import TimeResponse
from .evaluate import METRICS, SampleRow
from .run import RunInfo, rows_of
from .spec import CampaignSpec

__all__ = [
    "CampaignSummary",
    "analysis_file",
    "influence",
    "summarize_campaign",
    "wilson",
    "worst_analysis_file",
]

#: Two-sided 95 % normal quantile.
Z95 = 1.959963984540054
QUANTILES = (0.0, 0.05, 0.5, 0.95, 1.0)
#: The spaghetti plot draws the sine errors of at most this many stable samples.
SPAGHETTI = 30


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval for a proportion ``k / n`` (Wilson 1927).

    Parameters
    ----------
    k, n : int
        Successes and trials.
    z : float, optional
        The normal quantile (95 % by default).

    Returns
    -------
    (float, float)
        The interval.

    Examples
    --------
    >>> lo, hi = wilson(50, 100)
    >>> round(lo, 4), round(hi, 4)
    (0.4038, 0.5962)
    """
    if n == 0:
        return 0.0, 1.0
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def influence(table: pa.Table, names: list[str]) -> list[tuple[str, float]]:
    """Parameters ranked by ``|corr(parameter, stable)|`` (point-biserial), largest first.

    Parameters
    ----------
    table : pyarrow.Table
        The campaign's rows.
    names : list of str
        The parameter columns.

    Returns
    -------
    list of (str, float)
        Name and absolute correlation (0 where a column or the verdict is constant).
    """
    stable = np.array([s is True for s in table.column("stable").to_pylist()], dtype=float)
    out = []
    for name in names:
        x = np.asarray(table.column(name).to_numpy(zero_copy_only=False), dtype=float)
        ok = np.std(x) > 0 and np.std(stable) > 0
        out.append((name, float(abs(np.corrcoef(x, stable)[0, 1])) if ok else 0.0))
    return sorted(out, key=lambda item: -item[1])


@dataclass(frozen=True, kw_only=True)
class CampaignSummary:
    """The findings of a campaign, and how its last run went.

    Attributes
    ----------
    source : str
        The campaign file.
    seed : int
        Its root seed.
    n_samples, n_done, n_stable, n_without_verdict : int
        Samples asked, in the table, stable, and without a verdict.
    p_stable : float or None
        ``n_stable / n_judged`` (None when no sample was judged).
    p_stable_ci95 : (float, float)
        Its Wilson 95 % interval.
    quantiles : dict
        Per metric, the 0, 5, 50, 95 and 100 % quantiles over the samples that have it.
    worst : SampleRow
        The worst sample.
    influence : list of (str, float)
        Parameters ranked by their correlation with the verdict.
    run : RunInfo
        How the last run went.
    plant_steps_per_second : float or None
        Simulated plant steps a second of that run (its stable samples' responses).
    nominal_sine : TimeResponse or None
        The nominal plant's sine error (for the spaghetti plot; not in the JSON).
    sine_runs : list of (int, TimeResponse)
        The sine errors of up to :data:`SPAGHETTI` stable samples, from the campaign's
        own evaluation (not in the JSON).
    """

    source: str
    seed: int
    n_samples: int
    n_done: int
    n_stable: int
    n_without_verdict: int
    p_stable: float | None
    p_stable_ci95: tuple[float, float]
    quantiles: dict[str, dict[str, float] | None]
    worst: SampleRow
    influence: list[tuple[str, float]]
    run: RunInfo
    plant_steps_per_second: float | None
    nominal_sine: TimeResponse | None = field(default=None, metadata={"json": False})
    sine_runs: list[tuple[int, TimeResponse]] = field(
        default_factory=list, metadata={"json": False}
    )


def _quantiles(table: pa.Table) -> dict[str, dict[str, float] | None]:
    out: dict[str, dict[str, float] | None] = {}
    for m in METRICS:
        vals = np.array([v for v in table.column(m).to_pylist() if v is not None], dtype=float)
        out[m] = None if vals.size == 0 else {
            f"q{round(100 * q):02d}": float(np.quantile(vals, q)) for q in QUANTILES}  # fmt: skip
    return out


def _worst(rows: list[SampleRow]) -> SampleRow:
    unstable = [r for r in rows if r.stable is False]
    if unstable:
        return max(unstable, key=lambda r: r.small_gain_peak or 0.0)
    stable = [r for r in rows if r.stable and r.sine_error_amplitude is not None]
    return max(stable, key=lambda r: r.sine_error_amplitude or 0.0) if stable else rows[0]


def _rate(spec: CampaignSpec, n_stable: int, n_done: int, info: RunInfo) -> float | None:
    """Plant steps simulated a second by the last run: its stable samples, each simulated
    ``2`` (step, sine) or ``3`` (noise) times over the file's horizon."""
    sim = spec.analysis.simulation
    steps = round(sim.t_final / sim.dt) + 1
    runs = 2 + (1 if spec.options.noise else 0)
    computed_stable = n_stable * info.n_computed / max(n_done, 1)
    return computed_stable * runs * steps / info.seconds if info.seconds > 0 else None


def summarize_campaign(
    spec: CampaignSpec, table: pa.Table, info: RunInfo, nominal: SampleRow | None
) -> CampaignSummary:
    """The findings (see the module docstring), read from the table: nothing is simulated.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    table : pyarrow.Table
        Its rows (:func:`aodi.campaign.run.read_table`).
    info : RunInfo
        How the last run went.
    nominal : SampleRow or None
        The nominal plant's row (:func:`aodi.campaign.run.read_nominal`).

    Returns
    -------
    CampaignSummary
        The findings.
    """
    rows = rows_of(table, spec)
    judged = [r for r in rows if r.stable is not None]
    k = sum(1 for r in judged if r.stable)
    runs = [(r.sample, tr) for r in rows if r.stable and (tr := r.trace()) is not None]
    return CampaignSummary(
        source=spec.source, seed=spec.options.seed, n_samples=spec.options.samples,
        n_done=len(rows), n_stable=k, n_without_verdict=len(rows) - len(judged),
        p_stable=k / len(judged) if judged else None, p_stable_ci95=wilson(k, len(judged)),
        quantiles=_quantiles(table), worst=_worst(rows),
        influence=influence(table, list(spec.uncertain)), run=info,
        plant_steps_per_second=_rate(spec, k, len(rows), info),
        nominal_sine=None if nominal is None else nominal.trace(), sine_runs=runs[:SPAGHETTI],
    )  # fmt: skip


def worst_analysis_file(spec: CampaignSpec, worst: SampleRow) -> str:
    """The worst sample as an analysis file (TOML) that ``aodi analyze`` reproduces.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    worst : SampleRow
        The worst sample.

    Returns
    -------
    str
        The TOML text.
    """
    values = ", ".join(f"{n} = {v!r}" for n, v in worst.parameters.items())
    return analysis_file(spec, worst.parameters, [
        f"The worst sample ({worst.sample}) of the campaign {spec.source}:",
        f"  {values}",
        f"  stable = {worst.stable}, small-gain peak = {worst.small_gain_peak}",
    ])  # fmt: skip


def analysis_file(spec: CampaignSpec, parameters: Mapping[str, float], header: list[str]) -> str:
    """The campaign's analysis with the plant at *parameters*, a TOML file for ``aodi analyze``.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    parameters : mapping of str to float
        A value for each uncertain parameter.
    header : list of str
        Comment lines put first (without the ``#``).

    Returns
    -------
    str
        The TOML text.
    """
    plant = spec.plant_spec(parameters)
    config = spec.config.model_copy(update={"plant": plant})
    doc = config.model_dump(exclude_none=True, exclude_defaults=False)
    return "".join(f"# {line}\n" for line in header) + "\n" + tomli_w.dumps(doc)
