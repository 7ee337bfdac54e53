"""Running a campaign: chunks of samples on a local or remote Dask cluster, one Parquet part each.

The folder holds ``manifest.json`` (the specification's hash, the sample
count), ``nominal.arrow`` (the nominal plant's row, computed first, in the
table's schema but as an Arrow IPC file, so that a reader of every
``**/*.parquet`` under the folder gets samples only) and
``parts/part-START-STOP.parquet``, each written to a temporary name and
renamed when complete. Every table names its version in its metadata
(:data:`~aodi.campaign.evaluate.TABLE_SCHEMA`). A rerun reads which samples the parts
already hold and computes only the rest, so a campaign killed at any moment
(client or worker) ends, when rerun, with exactly the table an uninterrupted
run gives. A folder made from a different specification is refused unless
``force``.

Small campaigns (one worker, or at most two chunks) run in this process; the
others on a ``dask.distributed`` cluster: a local one with *workers*
processes, or the one at *scheduler* (``tcp://HOST:PORT``), unchanged.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.feather as feather
import pyarrow.parquet as pq
from tqdm import tqdm

from ..errors import ConfigError, DocumentError
from .evaluate import TABLE_SCHEMA, SampleRow, evaluate_chunk, evaluate_nominal, row_schema
from .spec import CampaignSpec

__all__ = [
    "RunInfo",
    "dask_client",
    "read_nominal",
    "read_table",
    "rows_of",
    "run_campaign",
    "table_schema",
]

_PART = re.compile(r"^part-(\d+)-(\d+)\.parquet$")
MANIFEST = "manifest.json"
NOMINAL = "nominal.arrow"
#: Where aodi 0.2.0 kept the nominal row (a Parquet file beside the parts; moved when found).
LEGACY_NOMINAL = "nominal.parquet"


def table_schema(spec: CampaignSpec) -> pa.Schema:
    """The Parquet schema of the campaign's rows (:func:`~aodi.campaign.evaluate.row_schema`).

    Parameters
    ----------
    spec : CampaignSpec
        The campaign (its uncertain parameters name the columns).

    Returns
    -------
    pyarrow.Schema
        The schema.
    """
    return row_schema(list(spec.uncertain))


@dataclass(frozen=True, kw_only=True)
class RunInfo:
    """How a run went.

    Attributes
    ----------
    n_samples : int
        Samples of the campaign.
    n_done : int
        Samples in the folder at the end.
    n_computed : int
        Samples computed by this run (the rest were there already).
    seconds : float
        Wall time of this run's computation.
    workers : int
        Worker processes used (1: in this process).
    scheduler : str or None
        The remote scheduler, if one was used.
    """

    n_samples: int
    n_done: int
    n_computed: int
    seconds: float
    workers: int
    scheduler: str | None


def _prepare(spec: CampaignSpec, out: Path, force: bool) -> Path:
    parts = out / "parts"
    manifest = {"digest": spec.digest(), "samples": spec.options.samples, "source": spec.source}
    path = out / MANIFEST
    if path.exists():
        old = json.loads(path.read_text())
        if old.get("digest") != manifest["digest"]:
            if not force:
                raise ConfigError(
                    f"{out} holds a campaign made from a different specification; use another "
                    "folder, or --force to start this one there afresh"
                )
            shutil.rmtree(parts, ignore_errors=True)
            (out / NOMINAL).unlink(missing_ok=True)
            (out / LEGACY_NOMINAL).unlink(missing_ok=True)
    elif out.exists() and any(out.iterdir()) and not force:
        raise ConfigError(f"{out} exists and is not a campaign folder; use an empty or new folder")
    parts.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(manifest, indent=2) + "\n")
    os.replace(tmp, path)
    return parts


def _done(parts: Path) -> set[int]:
    done: set[int] = set()
    for f in parts.iterdir():
        m = _PART.match(f.name)
        if m:
            done.update(range(int(m.group(1)), int(m.group(2))))
    return done


def _chunks(missing: list[int], size: int) -> Iterator[list[int]]:
    """Runs of consecutive missing samples, cut into chunks of at most *size*."""
    run: list[int] = []
    for i in missing:
        if run and (i != run[-1] + 1 or len(run) == size):
            yield run
            run = []
        run.append(i)
    if run:
        yield run


def _write_rows(path: Path, spec: CampaignSpec, rows: Sequence[SampleRow]) -> None:
    """The rows as one Parquet file, written under a temporary name and renamed."""
    table = pa.Table.from_pylist([r.record() for r in rows], schema=table_schema(spec))
    tmp = path.parent / f".{path.name}.tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def _write_part(parts: Path, spec: CampaignSpec, rows: Sequence[SampleRow]) -> None:
    lo, hi = rows[0].sample, rows[-1].sample + 1
    _write_rows(parts / f"part-{lo:09d}-{hi:09d}.parquet", spec, rows)


def _run_local(spec: CampaignSpec, chunks: list[list[int]], parts: Path, bar: tqdm) -> None:
    for chunk in chunks:
        _write_part(parts, spec, evaluate_chunk(spec, chunk))
        bar.update(len(chunk))


def _one_thread() -> None:
    """In a worker: numba's parallel loops and BLAS on one thread (see :func:`_run_dask`)."""
    import numba
    from threadpoolctl import threadpool_limits

    numba.set_num_threads(1)
    threadpool_limits(1)


@contextmanager
def dask_client(workers: int, scheduler: str | None) -> Iterator[Any]:
    """A ``dask.distributed`` client: a local cluster of *workers* processes, or *scheduler*.

    Each worker computes on one thread (numba and BLAS too: the tasks are the parallel
    unit); the local cluster's statistical profiler is off. Closed, with its cluster, when
    the block ends.

    Parameters
    ----------
    workers : int
        Local worker processes (ignored with *scheduler*).
    scheduler : str or None
        ``tcp://HOST:PORT`` of a running scheduler.

    Yields
    ------
    dask.distributed.Client
        The client.
    """
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler is None:
        import dask

        # the workers' statistical profiler samples every stack each 10 ms, under the GIL
        # of the thread that computes: off for the local cluster (a few per cent a sample)
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=40)  # fmt: skip
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout=30)
    try:
        client.run(_one_thread)
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_dask(spec: CampaignSpec, chunks: list[list[int]], parts: Path, bar: tqdm,
              workers: int, scheduler: str | None) -> None:  # fmt: skip
    from dask.distributed import as_completed

    with dask_client(workers, scheduler) as client:
        # one copy of the specification a worker, kept for all its chunks (with the
        # design's realisations cached on it) instead of one unpickled per task
        shared = client.scatter(spec, broadcast=True)
        futures = [client.submit(evaluate_chunk, shared, chunk, pure=False) for chunk in chunks]
        for fut in as_completed(futures):
            rows = fut.result()
            _write_part(parts, spec, rows)
            bar.update(len(rows))


def run_campaign(
    spec: CampaignSpec,
    out: Path,
    *,
    workers: int = 2,
    scheduler: str | None = None,
    force: bool = False,
    progress: bool = False,
) -> RunInfo:
    """Compute every sample not yet in *out* (see the module docstring).

    Parameters
    ----------
    spec : CampaignSpec
        The campaign (its options give samples, seed and chunk size).
    out : Path
        The campaign folder.
    workers : int, optional
        Worker processes of the local cluster.
    scheduler : str, optional
        Address of an existing Dask scheduler (then *workers* is ignored).
    force : bool, optional
        Reuse a folder made from another specification.
    progress : bool, optional
        A progress bar on stderr.

    Returns
    -------
    RunInfo
        What was done.

    Raises
    ------
    ConfigError
        For a folder that belongs to another campaign (without *force*).
    """
    out = Path(out)
    parts = _prepare(spec, out, force)
    missing = sorted(set(range(spec.options.samples)) - _done(parts))
    chunks = list(_chunks(missing, spec.options.chunk))
    t0 = time.perf_counter()
    _move_legacy_nominal(out)
    if not (out / NOMINAL).exists():
        table = pa.Table.from_pylist([evaluate_nominal(spec).record()], schema=table_schema(spec))
        tmp = out / f".{NOMINAL}.tmp"
        feather.write_feather(table, tmp)
        os.replace(tmp, out / NOMINAL)
    local = scheduler is None and (workers <= 1 or len(chunks) <= 2)
    with tqdm(total=len(missing), desc="campaign", unit="sample", disable=not progress,
              file=sys.stderr) as bar:  # fmt: skip
        if chunks and local:
            _run_local(spec, chunks, parts, bar)
        elif chunks:
            _run_dask(spec, chunks, parts, bar, workers, scheduler)
    used = 1 if local else workers
    return RunInfo(n_samples=spec.options.samples, n_done=len(_done(parts)),
                   n_computed=len(missing), seconds=time.perf_counter() - t0, workers=used,
                   scheduler=scheduler)  # fmt: skip


def _move_legacy_nominal(out: Path) -> None:
    """A 0.2 folder's ``nominal.parquet`` rewritten as ``nominal.arrow`` (the same row)."""
    old = out / LEGACY_NOMINAL
    if old.exists():
        tmp = out / f".{NOMINAL}.tmp"
        feather.write_feather(pq.read_table(old), tmp)
        os.replace(tmp, out / NOMINAL)
        old.unlink()


def _major(version: str) -> tuple[str, str]:
    """``("aodi.campaign-table", "1")`` of ``aodi.campaign-table/1.0``."""
    name, _, number = version.partition("/")
    return name, number.split(".")[0]


def _checked(table: pa.Table, path: Path) -> pa.Table:
    """*table* if its version is one this aodi reads (0.2's tables carry none: 1.0)."""
    version = (table.schema.metadata or {}).get(b"aodi.schema", TABLE_SCHEMA.encode()).decode()
    if _major(version) != _major(TABLE_SCHEMA):
        raise DocumentError(f"{path} is a table of {version}; this aodi reads {TABLE_SCHEMA} "
                            "(see CHANGELOG.md)")  # fmt: skip
    return table


def read_nominal(out: Path, spec: CampaignSpec) -> SampleRow | None:
    """The nominal plant's row of the campaign folder *out* (None if it was not computed).

    Parameters
    ----------
    out : Path
        The campaign folder.
    spec : CampaignSpec
        The campaign.

    Returns
    -------
    SampleRow or None
        The nominal row.
    """
    out = Path(out)
    path = out / NOMINAL
    if not path.exists():
        legacy = out / LEGACY_NOMINAL
        if not legacy.exists():
            return None
        return rows_of(_checked(pq.read_table(legacy), legacy), spec)[0]
    return rows_of(_checked(feather.read_table(path), path), spec)[0]


def rows_of(table: pa.Table, spec: CampaignSpec) -> list[SampleRow]:
    """The rows of a campaign table as :class:`~aodi.campaign.evaluate.SampleRow`.

    Parameters
    ----------
    table : pyarrow.Table
        Rows of :func:`table_schema`.
    spec : CampaignSpec
        The campaign (its parameter names).

    Returns
    -------
    list of SampleRow
        The rows, in the table's order.
    """
    names = list(spec.uncertain)
    out = []
    for rec in table.to_pylist():
        params = {n: rec.pop(n) for n in names}
        for key in ("trace_t", "trace_e"):
            rec[key] = None if rec[key] is None else tuple(rec[key])
        out.append(SampleRow(parameters={} if rec["sample"] < 0 else params, **rec))
    return out


def read_table(out: Path) -> pa.Table:
    """Every part of the campaign folder *out*, one table sorted by ``sample``.

    Parameters
    ----------
    out : Path
        The campaign folder.

    Returns
    -------
    pyarrow.Table
        The rows.
    """
    files = sorted(f for f in (Path(out) / "parts").iterdir() if _PART.match(f.name))
    if not files:
        raise ConfigError(f"{out} holds no results yet")
    table = pa.concat_tables([_checked(pq.read_table(f), f) for f in files])
    return table.sort_by("sample")
