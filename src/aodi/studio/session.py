"""What the studio computes for one design: the library's results, as the page's JSON.

A *document* is an analysis file as data (the tables of ``aodi analyze``'s
TOML: ``plant``, ``primary``, ``filter``, ``simulation``, ``limits``) plus the
studio's own ``digital`` table (``ts``, ``method``) for the sampled-data
verdicts. :class:`StudioSession` validates a document exactly as
``aodi analyze`` validates a file (the same schema, the same one-line
messages), runs :func:`aodi.summary.summarize` once and returns every
verdict and curve of the page in JSON types: nothing on the page is
computed in the browser, and nothing here is computed twice.

A plant factory (``plant.factory = 'module:function'``) imports code, so a
session accepts only the factory of the file it was started with: a
document from the page that names another one is refused.
"""

from __future__ import annotations

import base64
import io
import json
import math
import tempfile
import threading
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import tomli_w
from numpy.typing import NDArray

from ..config import Analysis, parse_config
from ..delay import DelayedSystem
from ..errors import AodiError, ConfigError
from ..summary import LoopSummary, summarize

if TYPE_CHECKING:
    from ..campaign.spec import CampaignSpec

__all__ = ["DIGITAL_METHODS", "MAX_RESPONSE_POINTS", "StudioSession", "document_toml"]

#: The discretisations offered for the digital controller (those of ``aodi export``).
DIGITAL_METHODS = ("imc", "tustin", "zoh")
#: Time responses are sent decimated to at most this many points a signal.
MAX_RESPONSE_POINTS = 1000
#: The tables of an analysis file (what "save" writes).
ANALYSIS_TABLES = ("plant", "primary", "filter", "simulation", "limits")
#: Uploaded data files are kept up to this size (bytes).
MAX_UPLOAD_BYTES = 20_000_000
#: The design a studio opens without a file: Rohrs' plant with the paper's primary model
#: and filter (Quan & Cai 2012, Sec. IV.A; the tables of ``examples/rohrs.toml``).
ROHRS: dict[str, Any] = {
    "plant": {"poles": [-1.0, [-15.0, 2.0], [-15.0, -2.0]], "gain": 458.0, "delay": 0.0},
    "primary": {"num": [1.76], "den": [1.0, 0.8761]},
    "filter": {"eps": 0.1},
    "simulation": {"t_final": 20.0, "dt": 0.001, "reference_start": 1.0},
    "digital": {"ts": 0.01, "method": "imc"},
}


def _num(x: float | np.floating[Any] | None) -> float | None:
    """A finite float, or None (JSON has no infinity; NaN never gets here)."""
    if x is None:
        return None
    v = float(x)
    if math.isnan(v):
        raise AodiError("a computation returned NaN; please report this design")
    return v if math.isfinite(v) else None


def _series(x: NDArray[np.float64], *, breaks: bool = False) -> str:
    """Samples for a plot: float64, little-endian, base64 (the page reads a Float64Array;
    about 20 times cheaper to write and read than a JSON list). Curves and responses are
    finite by construction (non-finite samples are dropped, a diverged response is not
    sent), so a NaN or an infinity here is an error, never a gap; except, with *breaks*,
    the NaN that a wrapped phase has at each wrap (Plotly leaves a gap there).

    Examples
    --------
    >>> import base64
    >>> base64.b64decode(_series(np.array([1.0, -2.5]))) == np.array([1.0, -2.5]).tobytes()
    True
    """
    a = np.ascontiguousarray(x, dtype="<f8")
    bad = ~np.isfinite(a) & ~(np.isnan(a) if breaks else False)
    if np.any(bad):
        raise AodiError("a plotted curve has a NaN or infinite sample; please report this design")
    return base64.b64encode(a.tobytes()).decode("ascii")


def _decimated(n: int) -> slice:
    return slice(None, None, max(1, math.ceil(n / MAX_RESPONSE_POINTS)))


def document_toml(document: Mapping[str, Any]) -> str:
    """The analysis file of *document*: its analysis tables as TOML (``digital`` dropped).

    Parameters
    ----------
    document : mapping
        A studio document (the page's editors as JSON) that the studio accepted.

    Returns
    -------
    str
        TOML text that ``aodi analyze`` reads to the same design.

    Examples
    --------
    >>> print(document_toml({"plant": {"num": [1.0], "den": [1.0, 1.0]},
    ...                      "primary": {"num": [2.0], "den": [1.0, 2.0]},
    ...                      "filter": {"eps": 0.1}, "digital": {"ts": 0.01}}))
    # written by aodi studio; run: aodi analyze FILE.toml
    <BLANKLINE>
    [plant]
    num = [
        1.0,
    ]
    den = [
        1.0,
        1.0,
    ]
    <BLANKLINE>
    [primary]
    num = [
        2.0,
    ]
    den = [
        1.0,
        2.0,
    ]
    <BLANKLINE>
    [filter]
    eps = 0.1
    <BLANKLINE>
    """
    tables = {k: document[k] for k in ANALYSIS_TABLES if document.get(k)}
    head = "# written by aodi studio; run: aodi analyze FILE.toml\n\n"
    return head + tomli_w.dumps(_floats(tables))


def _floats(obj: Any) -> Any:
    """Numbers from JSON as TOML floats where the schema wants floats (ints stay ints only
    for the integer fields), so that the file reads back to the same values."""
    integer_keys = {"N", "order", "max_samples", "max_memory_bytes", "max_model_order",
                    "max_filter_order", "max_frequency_points", "max_l1_steps"}  # fmt: skip

    def walk(value: Any, key: str) -> Any:
        if isinstance(value, dict):
            return {k: walk(v, k) for k, v in value.items()}
        if isinstance(value, list):
            return [walk(v, key) for v in value]
        if isinstance(value, int) and not isinstance(value, bool) and key not in integer_keys:
            return float(value)
        return value

    return walk(obj, "")


@dataclass(frozen=True, kw_only=True)
class Evaluation:
    """One design evaluated: the resolved file, its summary and the page's JSON.

    Attributes
    ----------
    analysis : Analysis
        The document resolved (plant, design, options).
    summary : LoopSummary
        Every verdict, curve and response, computed once.
    payload : dict
        What the page draws (JSON types only).
    """

    analysis: Analysis
    summary: LoopSummary
    payload: dict[str, Any] = field(repr=False)


class StudioSession:
    """The state of one ``aodi studio``: the starting document and where uploads go.

    Parameters
    ----------
    document : mapping, optional
        The starting document (an analysis file's tables); Rohrs' example by default.
    source : str, optional
        Where it came from (for messages: the file's name).
    base : Path, optional
        The folder relative data paths are read from (the file's folder).

    Examples
    --------
    >>> gp = {"num": [1.0], "den": [1.0, 1.0]}
    >>> s = StudioSession({"plant": gp, "primary": gp, "filter": {"eps": 0.1}})
    >>> m = s.evaluate(s.document).payload["verdicts"]["margins"]
    >>> # G = Gp: L = 1/(eps s), crossover 1/eps = 10 rad/s, phase margin 90 deg
    >>> round(m["gain_crossover"], 9), round(m["phase_margin"], 9)
    (10.0, 90.0)
    >>> s.close()
    """

    def __init__(
        self,
        document: Mapping[str, Any] | None = None,
        *,
        source: str = "studio",
        base: Path | None = None,
    ) -> None:
        if document is None:
            document = ROHRS
        self.document: dict[str, Any] = json.loads(json.dumps(dict(document)))
        self.source = source
        self.base = Path(".") if base is None else Path(base)
        plant = self.document.get("plant", {})
        self.factory: str | None = plant.get("factory") if isinstance(plant, dict) else None
        self._uploads = tempfile.TemporaryDirectory(prefix="aodi-studio-")
        primary = self.document.get("primary", {})
        ident = primary.get("identify") if isinstance(primary, dict) else None
        self._own_data = ident.get("data") if isinstance(ident, dict) else None
        #: The ``[uncertain.NAME]`` tables of a campaign file (the page's uncertainty box).
        self.uncertain: dict[str, Any] | None = None
        self._generation = 0  # a quick campaign stops when a newer one starts
        self._lock = threading.Lock()

    @classmethod
    def from_file(cls, path: str | Path) -> StudioSession:
        """A session started from an analysis file (the only one that may name a factory).

        Parameters
        ----------
        path : str or Path
            The analysis or campaign file to start from (TOML).

        Returns
        -------
        StudioSession
            The session.

        Raises
        ------
        ConfigError
            If the file cannot be read or does not fit the schema.
        """
        p = Path(path)
        document = _read(p)
        uncertain = document.pop("uncertain", None)  # a campaign file: its box, for the page
        document.pop("campaign", None)
        session = cls(document, source=str(p), base=p.resolve().parent)
        if isinstance(uncertain, dict):
            session.uncertain = {str(k): v for k, v in uncertain.items()}
        session.evaluate(session.document)  # a file that does not analyse is refused at once
        return session

    def close(self) -> None:
        """Remove the uploaded data files."""
        self._uploads.cleanup()

    # -- validation -------------------------------------------------------------------------

    def _checked(self, document: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
        """The analysis tables and the digital table of *document*, with the factory rule."""
        if not isinstance(document, Mapping):
            raise ConfigError("the design must be a table of the analysis file's tables")
        data = {k: v for k, v in document.items() if k != "digital"}
        plant = data.get("plant")
        named = plant.get("factory") if isinstance(plant, Mapping) else None
        if named is not None and named != self.factory:
            raise ConfigError(
                "plant.factory: a plant factory imports code, so the studio runs only the one "
                "of the file it was started with; start 'aodi studio FILE.toml' with a file "
                "that names it"
            )
        primary = data.get("primary")
        ident = primary.get("identify") if isinstance(primary, Mapping) else None
        if isinstance(ident, Mapping) and isinstance(ident.get("data"), str):
            if ident["data"].startswith("upload:"):
                name = ident["data"].removeprefix("upload:")
                if Path(name).name != name or not (Path(self._uploads.name) / name).is_file():
                    raise ConfigError("primary.identify.data: no such uploaded file; upload it")
            elif ident["data"] != self._own_data:  # the page reads no other file of the disk
                raise ConfigError(
                    "primary.identify.data: the studio reads only an uploaded CSV or the data "
                    "file of the file it was started with; upload the CSV"
                )
        digital = document.get("digital") or {}
        if not isinstance(digital, Mapping):
            raise ConfigError("digital: give ts (s) and method")
        unknown = set(digital) - {"ts", "method"}
        if unknown:
            raise ConfigError(f"digital.{sorted(unknown)[0]}: unknown key (give ts and method)")
        ts = digital.get("ts")
        if ts is not None and not (
            isinstance(ts, int | float)
            and not isinstance(ts, bool)
            and math.isfinite(ts)
            and ts > 0
        ):
            raise ConfigError("digital.ts: the sample time must be a finite number > 0 (s)")
        method = digital.get("method", "imc")
        if method not in DIGITAL_METHODS:
            raise ConfigError(f"digital.method: give one of {', '.join(DIGITAL_METHODS)}")
        return data, {"ts": None if ts is None else float(ts), "method": method}

    def _data_base(self, data: dict[str, Any]) -> tuple[dict[str, Any], Path]:
        """Uploaded files are read from the session's folder, the rest from the file's."""
        ident = (data.get("primary") or {}).get("identify") or {}
        name = ident.get("data") if isinstance(ident, dict) else None
        if isinstance(name, str) and name.startswith("upload:"):
            data = json.loads(json.dumps(data))
            data["primary"]["identify"]["data"] = name.removeprefix("upload:")
            return data, Path(self._uploads.name)
        return data, self.base

    # -- the work ---------------------------------------------------------------------------

    def resolve(self, document: Mapping[str, Any]) -> tuple[Analysis, dict[str, Any]]:
        """The document validated and resolved as ``aodi analyze`` does, and its digital table.

        Parameters
        ----------
        document : mapping
            The page's editors as JSON: the analysis tables and ``digital``.

        Returns
        -------
        (Analysis, dict)
            The resolved file and ``{"ts": float or None, "method": str}``.

        Raises
        ------
        ConfigError
            With the same one-line message as ``aodi analyze`` for the same file.
        """
        data, digital = self._checked(document)
        data, base = self._data_base(data)
        return parse_config(data, self.source, str(base)), digital

    def evaluate(self, document: Mapping[str, Any]) -> Evaluation:
        """Every verdict and curve of the page for *document*.

        Parameters
        ----------
        document : mapping
            The design on the page (refused as ``aodi analyze`` refuses its file).

        Returns
        -------
        Evaluation
            The resolved file, the summary and the page's JSON.

        Raises
        ------
        AodiError
            With the message ``aodi analyze`` gives for the same file.
        """
        with self._lock:  # a new design on the page stops a quick campaign of the old one
            self._generation += 1
        analysis, digital = self.resolve(document)
        sim = analysis.simulation
        # a delayed loop's L1 norm (Theorem 3) takes longer than all the rest: it is left to
        # slow_verdicts, which the page asks for after drawing this answer
        deferred = any(DelayedSystem.of(analysis.G).delays) or bool(analysis.design.delay)
        with analysis.limits.applied():
            s = summarize(analysis.design, analysis.G, t_final=sim.t_final, dt=sim.dt,
                          reference_start=sim.reference_start, bound=not deferred)  # fmt: skip
            sampled = _digital(analysis, digital)
        payload = _payload(s, sampled)
        payload["verdicts"]["bound_deferred"] = deferred and s.stability.stable
        return Evaluation(analysis=analysis, summary=s, payload=payload)

    def slow_verdicts(self, document: Mapping[str, Any]) -> dict[str, Any]:
        """The verdicts the page asks for after drawing an edit: the largest stable sample time
        (about 60 discretisations) and, for a delayed loop, Theorem 3's bound (its L1 norm).

        Parameters
        ----------
        document : mapping
            A studio document (``digital.method`` is used, ``digital.ts`` is not).

        Returns
        -------
        dict
            ``max_stable_ts`` (s, None if none in the range), the range searched
            ``ts_range``, ``note`` (why there is no Ts answer, or None) and ``bound``
            (``{P_L1, tail_bound}``, None for an unstable loop).
        """
        from ..analysis import closed_loop_stability, tracking_error_bound
        from ..deploy.export import ts_search_range
        from ..deploy.sampled import max_stable_ts
        from ..loop import ClosedLoop

        analysis, digital = self.resolve(document)
        G, design = analysis.G, analysis.design
        lo, hi = ts_search_range(G, design.delay)
        out: dict[str, Any] = {"max_stable_ts": None, "ts_range": [lo, hi], "note": None,
                               "bound": None}  # fmt: skip
        with analysis.limits.applied():
            loop = ClosedLoop(design, G)
            if closed_loop_stability(loop).stable:
                b = tracking_error_bound(loop)
                out["bound"] = {"P_L1": _num(b.P_L1), "tail_bound": _num(b.tail_bound)}
            try:
                out["max_stable_ts"] = _num(max_stable_ts(design, G, (lo, hi),
                                                          method=digital["method"]))  # fmt: skip
            except AodiError as exc:
                out["note"] = " ".join(str(exc).split())
        return out

    def quick_campaign(
        self, document: Mapping[str, Any], uncertain: Mapping[str, Any], samples: int = 200
    ) -> dict[str, Any]:
        """P(stable) of the design over an uncertainty box, from the exact Theorem 1 verdict.

        The box is a campaign file's ``[uncertain.NAME]`` tables (see
        :mod:`aodi.campaign.spec`); sample ``i`` is the campaign's sample ``i`` with
        seed 0, so ``aodi campaign`` on the same tables gives the same verdicts. A
        newer call (a new design on the page) stops this one, which then returns
        ``{"cancelled": True}``.

        Parameters
        ----------
        document : mapping
            The design whose plant is sampled.
        uncertain : mapping
            ``{NAME: {"target": ..., "uniform": [lo, hi]}, ...}``.
        samples : int, optional
            How many samples (1 to 2000).

        Returns
        -------
        dict
            ``samples``, ``stable`` (the count), ``failed`` (samples without a verdict,
            with the first ``error``), ``p_stable`` and its Wilson 95 % interval ``ci95``.

        Raises
        ------
        ConfigError
            For a box that does not fit the campaign schema or the plant.
        """
        from ..analysis import closed_loop_stability
        from ..campaign.summary import wilson
        from ..loop import ClosedLoop

        if not (
            isinstance(samples, int) and not isinstance(samples, bool) and 1 <= samples <= 2000
        ):
            raise ConfigError("uncertain: give 1 to 2000 samples")
        with self._lock:
            self._generation += 1
            generation = self._generation
        spec = self._box_spec(document, uncertain, samples)
        design = spec.analysis.design
        stable = failed = 0
        error = None
        with spec.analysis.limits.applied():
            for i in range(samples):
                if self._generation != generation:
                    return {"cancelled": True}
                try:
                    loop = ClosedLoop(design, spec.plant(spec.parameters(i)))
                    stable += bool(closed_loop_stability(loop).stable)
                except AodiError as exc:
                    failed += 1
                    error = error or " ".join(str(exc).split())
        judged = samples - failed
        return {"cancelled": False, "samples": samples, "stable": stable, "failed": failed,
                "error": error, "p_stable": stable / judged if judged else None,
                "ci95": list(wilson(stable, judged)) if judged else None}  # fmt: skip

    def _box_spec(self, document: Mapping[str, Any], uncertain: Mapping[str, Any],
                  samples: int) -> CampaignSpec:  # fmt: skip
        """The campaign of the document's design over the box (seed 0)."""
        from ..campaign.spec import parse_campaign

        data, _ = self._checked(document)
        data, base = self._data_base(data)
        return parse_campaign({**data, "uncertain": dict(uncertain),
                               "campaign": {"samples": samples, "seed": 0}},
                              self.source, str(base))  # fmt: skip

    def certify_box(
        self, document: Mapping[str, Any], uncertain: Mapping[str, Any], rtol: float = 1e-2
    ) -> dict[str, Any]:
        """The certified robust stability margin of the design over the box (:mod:`aodi.robust`).

        The box is the page's ``target lo hi`` lines, as for :meth:`quick_campaign`; the
        document's plant is the nominal point (each value must lie in its range).

        Parameters
        ----------
        document : mapping
            The design: its controller is fixed, its plant the box's nominal.
        uncertain : mapping
            ``{NAME: {"target": ..., "uniform": [lo, hi]}, ...}``.
        rtol : float, optional
            The relative width of the bracket.

        Returns
        -------
        dict
            ``lower``, ``upper`` (None: no unstable plant found), ``omega``, ``worst``,
            ``certified``, ``robustly_stable``, ``reason`` and ``seconds``.

        Raises
        ------
        ConfigError
            For a box that does not fit the plant, a plant aodi.robust cannot bound (a
            factory without a plain-arithmetic form), or a nominal value outside its range.
        """
        import time

        from ..robust import Family, stability_margin

        t0 = time.perf_counter()
        spec = self._box_spec(document, uncertain, 1)
        with spec.analysis.limits.applied():
            m = stability_margin(Family.from_campaign(spec), rtol=rtol)
        worst = None if m.worst is None else {k: _num(v) for k, v in m.worst.items()}
        return {"lower": _num(m.lower), "upper": _num(m.upper),
                "omega": None if m.omega is None else _num(m.omega), "worst": worst,
                "certified": bool(m.certified), "robustly_stable": bool(m.robustly_stable),
                "reason": m.reason, "seconds": time.perf_counter() - t0}  # fmt: skip

    def save_upload(self, name: str, content: bytes) -> str:
        """Keep an uploaded CSV (columns t, u, y) for ``primary.identify``; its reference.

        Parameters
        ----------
        name : str
            The file's name on the user's machine (for the reference only).
        content : bytes
            Its content.

        Returns
        -------
        str
            ``"upload:NAME"``, for ``primary.identify.data``.

        Raises
        ------
        ConfigError
            For a file too large or not a CSV name.
        """
        stem = "".join(c for c in Path(name).name if c.isalnum() or c in "._-") or "data.csv"
        if not stem.lower().endswith(".csv"):
            raise ConfigError("upload: give a CSV file with columns t, u, y")
        if len(content) > MAX_UPLOAD_BYTES:
            raise ConfigError(f"upload: the file is over {MAX_UPLOAD_BYTES // 1_000_000} MB")
        (Path(self._uploads.name) / stem).write_bytes(content)
        return f"upload:{stem}"

    def report_html(self, document: Mapping[str, Any]) -> bytes:
        """The ``report.html`` that ``aodi analyze --out`` writes for this design.

        Parameters
        ----------
        document : mapping
            The design whose report is written.

        Returns
        -------
        bytes
            The self-contained HTML page.
        """
        from ..report.loop import write_loop_report
        from ..report.schema import AnalysisDocument

        ev = self.evaluate(document)
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "report"
            write_loop_report(AnalysisDocument(config=self.source, summary=ev.summary), out,
                              title=f"AOD-DI analysis of {Path(self.source).name}")  # fmt: skip
            return (out / "report.html").read_bytes()

    def export_zip(self, document: Mapping[str, Any]) -> bytes:
        """A zip of what ``aodi export`` writes for this design at the document's ``digital.ts``.

        Parameters
        ----------
        document : mapping
            A studio document with ``digital.ts``.

        Returns
        -------
        bytes
            The zip file (the C header and source).

        Raises
        ------
        ConfigError
            Without a sample time.
        """
        from ..deploy.export import export

        analysis, digital = self.resolve(document)
        if digital["ts"] is None:
            raise ConfigError("digital.ts: give the sample time to export the controller")
        with analysis.limits.applied():
            res = export(analysis.design, analysis.G, digital["ts"], method=digital["method"])
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for name, text in sorted(res.sources.items()):
                z.writestr(name, text)
        return buf.getvalue()


def _read(path: Path) -> dict[str, Any]:
    from ..config import _read_toml

    return _read_toml(path)


def _digital(analysis: Analysis, digital: dict[str, Any]) -> dict[str, Any]:
    """The sampled-data verdict at ``digital.ts`` (the exact ZOH loop; see
    :func:`aodi.deploy.sampled.sampled_verdict`), or why there is none."""
    from ..deploy.discrete import discretize
    from ..deploy.sampled import sampled_verdict

    out: dict[str, Any] = {"ts": digital["ts"], "method": digital["method"], "note": None,
                           "stable": None, "spectral_radius": None}  # fmt: skip
    if digital["ts"] is None:
        return out
    try:
        ctrl = discretize(analysis.design, digital["ts"], method=digital["method"])
        v = sampled_verdict(ctrl, analysis.G)
        out["stable"], out["spectral_radius"] = v.stable, _num(v.spectral_radius)
    except AodiError as exc:
        out["note"] = " ".join(str(exc).split())
    return out


def _curves(s: LoopSummary) -> dict[str, Any]:
    """The plots' samples: the reports' views of the curves (:mod:`aodi.report.frequency`:
    the same bands, envelopes and wrapped phase as the figures of ``aodi analyze``)."""
    from ..report.frequency import bode_view, nyquist_view, theorem2_view

    bode = bode_view(s.curves, s.margins)
    ny = nyquist_view(s.curves, s.margins)
    t2 = theorem2_view(s.curves, s.small_gain)
    out: dict[str, Any] = {}
    for name, (w, db) in bode.magnitudes.items():
        out[f"{name}_w"], out[f"{name}_db"] = _series(w), _series(db)
    out |= {
        "omega": _series(bode.omega), "L_phase": _series(bode.phase, breaks=True),
        "phase_wrapped": bode.wrapped, "L_re": _series(ny.L.real), "L_im": _series(ny.L.imag),
        "t2_w": _series(t2.omega), "t2_uncertainty": _series(t2.curves["|1 - G/Gp|"]),
        "t2_Q": _series(t2.curves["|Q|"]), "theorem2": _series(t2.curves["|(1 - G/Gp) Q|"]),
        "delay": _num(s.curves.delay),
    }  # fmt: skip
    return out


def _payload(s: LoopSummary, sampled: dict[str, Any]) -> dict[str, Any]:
    """The page's JSON: verdicts, curves and responses of one summary."""
    m, st, sg = s.margins, s.stability, s.small_gain
    gp = s.design.Gp
    rightmost = None if st.rightmost is None else [_num(st.rightmost.real),
                                                    _num(st.rightmost.imag)]  # fmt: skip
    verdicts = {
        "stable": bool(st.stable), "method": st.method, "unstable_poles": st.unstable_poles,
        "rightmost_pole": rightmost, "max_real_part": _num(st.max_real_part),
        "max_real_part_error": _num(st.max_real_part_error), "stability_reason": st.reason,
        "small_gain": {"peak": _num(sg.peak), "omega": _num(sg.omega), "holds": bool(sg.holds),
                       "applicable": bool(sg.applicable), "reason": sg.reason},
        "bound": None if s.bound is None else {
            "P_L1": _num(s.bound.P_L1), "tail_bound": _num(s.bound.tail_bound),
            "holds": s.bound_holds},
        "margins": {
            "gain_margin_db": _num(m.gain_margin_db), "phase_crossover": _num(m.phase_crossover),
            "phase_margin": _num(m.phase_margin), "gain_crossover": _num(m.gain_crossover),
            "delay_margin": _num(s.delay_margin), "modulus_margin": _num(m.modulus_margin),
            "modulus_frequency": _num(m.modulus_frequency)},
        "digital": sampled,
    }  # fmt: skip
    responses = {}
    for name, res in (("step", s.step), ("sine", s.sine)):
        k = _decimated(res.t.size)
        responses[name] = {
            "diverged": bool(res.diverged), "t": _series(res.t[k]), "r": _series(res.r[k]),
            "y": None if res.diverged else _series(res.y[k]),
            "u": None if res.diverged else _series(res.u[k]),
            "max_abs_error": None if res.diverged else _num(res.max_abs()),
        }  # fmt: skip
    return {
        "verdicts": verdicts,
        "curves": _curves(s),
        "responses": responses,
        "primary": {
            "text": str(gp),
            "poles": [[_num(p.real), _num(p.imag)] for p in gp.poles()],
            "zeros": [[_num(z.real), _num(z.imag)] for z in gp.zeros()],
            "relative_degree": int(gp.relative_degree),
        },
        "plant_text": str(s.G),
    }
