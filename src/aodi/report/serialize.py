"""JSON from results: one converter, driven by the results' own fields.

Every JSON document aodi writes is :func:`to_json` of a result (a frozen
dataclass) or of a small mapping of results. The rules:

* a dataclass becomes an object of its fields, in order; a field whose
  metadata says ``json=False`` (the samples of a curve, a heavy object kept for
  the figures) is left out;
* an object with a ``__json__()`` method becomes what that method returns: a
  system its coefficients or matrices and delays, a loop its controller and
  plant, a time response its :class:`~aodi.response.ResponseMetrics`, not its
  samples;
* mappings become objects (keys as strings); sequences and arrays become
  lists; a complex number ``[re, im]``; a path its string;
* a float that is infinite becomes ``null``: JSON has no infinity, and every
  result in which a number can be infinite carries a field that says so
  (``SmallGainResult.bounded``, a crossover frequency of ``null`` beside an
  infinite margin); a NaN raises :class:`ValueError` and never reaches a file.

A document (a result whose type is one of :data:`aodi.report.schema.KINDS`)
gets its ``"schema": "aodi.<kind>/<major>.<minor>"`` first; :func:`load`
reads any document back into the typed result, refusing one of another major
version by name.

>>> import math
>>> dumps({"x": math.inf, "y": [1, 2.5]})
'{\\n  "x": null,\\n  "y": [\\n    1,\\n    2.5\\n  ]\\n}'
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DocumentError
from .schema import KINDS, MIGRATION, DocumentKind, decode, json_schema, kind_of, parse_id

__all__ = ["document_json", "dumps", "finite_or_none", "load", "to_json", "write_json"]


def finite_or_none(x: float | np.floating[Any]) -> float | None:
    """``x`` as a float, or None where it is infinite (JSON has no infinity).

    Parameters
    ----------
    x : float
        A number.

    Returns
    -------
    float or None
        *x*, or None where it is infinite.

    Raises
    ------
    ValueError
        For a NaN.
    """
    v = float(x)
    if math.isnan(v):
        raise ValueError("refusing to write NaN to JSON; a computation went wrong upstream")
    return v if math.isfinite(v) else None


def to_json(obj: Any) -> Any:
    """*obj* in JSON types, by the rules of the module docstring.

    Parameters
    ----------
    obj : object
        A result, a mapping or sequence of them, numbers, strings.

    Returns
    -------
    object
        Dicts, lists, strings, numbers, booleans and None.

    Raises
    ------
    ValueError
        If *obj* holds a NaN.
    TypeError
        For an object none of the rules covers.
    """
    if obj is None or isinstance(obj, str | bool):
        return obj
    if hasattr(obj, "__json__"):
        return to_json(obj.__json__())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_json(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if f.metadata.get("json", True)}  # fmt: skip
    if isinstance(obj, Mapping):
        return {str(k): to_json(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return [to_json(v) for v in obj.tolist()]
    if isinstance(obj, list | tuple):
        return [to_json(v) for v in obj]
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        return finite_or_none(float(obj))
    if isinstance(obj, complex | np.complexfloating):
        z = complex(obj)
        return [finite_or_none(z.real), finite_or_none(z.imag)]
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"no JSON form for {type(obj).__name__}; give it fields or __json__()")


def document_json(obj: Any) -> dict[str, Any]:
    """The document *obj* in JSON types, its ``schema`` field first.

    Parameters
    ----------
    obj : object
        A document: a result of one of :data:`aodi.report.schema.KINDS`.

    Returns
    -------
    dict
        ``{"schema": "aodi.<kind>/<major>.<minor>", ...the fields of obj}``.

    Raises
    ------
    TypeError
        If *obj* is not a document.
    """
    kind = kind_of(obj)
    if kind is None:
        raise TypeError(f"{type(obj).__name__} is not a document; see aodi.report.schema.KINDS")
    return {"schema": kind.id, **to_json(obj)}


def dumps(obj: Any) -> str:
    """*obj* as indented, strict JSON text (a document with its ``schema`` first).

    Parameters
    ----------
    obj : object
        Anything :func:`to_json` takes.

    Returns
    -------
    str
        Indented, strict JSON.
    """
    data = document_json(obj) if kind_of(obj) is not None else to_json(obj)
    return json.dumps(data, indent=2, allow_nan=False)


def write_json(path: Path, obj: Any) -> None:
    """Write the document *obj* as indented, strict JSON, its ``schema`` first.

    Parameters
    ----------
    path : Path
        The file.
    obj : object
        A document (:func:`document_json`).

    Returns
    -------
    None
        The file is written.
    """
    text = json.dumps(document_json(obj), indent=2, allow_nan=False)
    Path(path).write_text(text + "\n")


#: Fields of aodi 0.1's documents that 0.2 renamed or moved, as paths from the top (a
#: document with one is refused by name): the analysis, identification, tuning, export,
#: comparison and campaign documents of 0.1.
LEGACY_FIELDS = ("closed_loop", "error_bound", "responses", "residual_white", "stable_all",
                 "sampled_data", "controllers", "run/computed")  # fmt: skip


def load(source: str | Path | Mapping[str, Any]) -> Any:
    """Read a document back into the typed result that was written.

    The document is checked against its kind's JSON Schema
    (:func:`aodi.report.schema.json_schema`) and rebuilt by
    :func:`aodi.report.schema.decode`: writing the result again gives the same
    document. A document without a ``schema`` field is one aodi 0.2.0 wrote
    (version 1.0 of its kind, recognised by its fields); one of aodi 0.1.0, of an
    older or newer major version, or of a newer minor version is refused by name.

    Parameters
    ----------
    source : str, Path or mapping
        A JSON file, or the document already parsed.

    Returns
    -------
    object
        The document's root: a :class:`~aodi.report.schema.AnalysisDocument`, a
        :class:`~aodi.campaign.CampaignSummary`, ... (:data:`aodi.report.schema.KINDS`).

    Raises
    ------
    DocumentError
        For a file that is not JSON, a document of another version or kind, or one
        that does not follow its schema (the message names the field).

    Examples
    --------
    >>> from aodi.report.schema import TuneDocument
    >>> from aodi.tuning import PlantCheck, TuneResult
    >>> doc = TuneDocument(config="t.toml", plants=("a",), result=TuneResult(
    ...     eps=0.1, N=1, bandwidth=10.0, margin_kind="delay", required_margin=0.0,
    ...     checks=(PlantCheck(stable=True, margin=0.2),)))
    >>> back = load(json.loads(dumps(doc)))
    >>> back.result.checks[0].margin, dumps(back) == dumps(doc)
    (0.2, True)
    """
    doc = _read(source)
    kind = _kind_of_document(doc)
    body = {k: v for k, v in doc.items() if k != "schema"}
    _validate(kind, {"schema": kind.id, **body})
    return decode(kind.root, body)


def _read(source: str | Path | Mapping[str, Any]) -> Mapping[str, Any]:
    if isinstance(source, Mapping):
        return source
    try:
        doc = json.loads(Path(source).read_text())
    except json.JSONDecodeError as exc:
        raise DocumentError(f"{source} is not JSON ({exc}); aodi's documents are") from None
    if not isinstance(doc, Mapping):
        raise DocumentError(f"{source} holds a JSON {type(doc).__name__}, not a document "
                            "(an object)")  # fmt: skip
    return doc


def _kind_of_document(doc: Mapping[str, Any]) -> DocumentKind:
    if "schema" not in doc:
        return _unversioned(doc)
    name, major, minor = parse_id(doc["schema"])
    kind = KINDS.get(name)
    if kind is None:
        raise DocumentError(f"schema {doc['schema']!r}: no such kind of document; aodi writes "
                            f"{', '.join(KINDS)}")  # fmt: skip
    if major < kind.major:
        raise DocumentError(f"{doc['schema']} is an older major version than this aodi reads "
                            f"({kind.id}): its fields changed; see {MIGRATION}")  # fmt: skip
    if major > kind.major or minor > kind.minor:
        raise DocumentError(f"{doc['schema']} was written by a newer aodi (this one reads up to "
                            f"{kind.id}); upgrade aodi to read it")  # fmt: skip
    return kind


def _unversioned(doc: Mapping[str, Any]) -> DocumentKind:
    """The kind of a document without a ``schema`` field: aodi 0.2's (version 1.0), or a refusal."""
    import jsonschema

    old = [path for path in LEGACY_FIELDS if _has(doc, path.split("/"))]
    if old:
        raise DocumentError(f"this document was written by aodi 0.1 (it has {', '.join(old)}): "
                            f"0.2 renamed its fields and this aodi does not read it; write it "
                            f"again with this aodi, or see {MIGRATION}")  # fmt: skip
    matches = [k for k in KINDS.values() if k.major == 1
               and jsonschema.Draft202012Validator(json_schema(k.name))
               .is_valid({"schema": k.id, **doc})]  # fmt: skip
    if len(matches) != 1:
        fits = f"it fits {', '.join(k.name for k in matches)}" if matches else "it fits no kind"
        raise DocumentError(f"the document has no 'schema' field and is not one that aodi 0.2 "
                            f"wrote ({fits}); aodi's documents name their kind and version in "
                            "'schema'")  # fmt: skip
    return matches[0]


def _has(doc: Any, path: list[str]) -> bool:
    """Whether *doc* has the field at *path* (keys from the top)."""
    for key in path:
        if not (isinstance(doc, Mapping) and key in doc):
            return False
        doc = doc[key]
    return True


def _validate(kind: DocumentKind, doc: Mapping[str, Any]) -> None:
    import jsonschema

    validator = jsonschema.Draft202012Validator(json_schema(kind.name))
    error = jsonschema.exceptions.best_match(validator.iter_errors(doc))
    if error is not None:
        where = "/".join(str(p) for p in error.absolute_path) or "(the top level)"
        raise DocumentError(f"{kind.id} document: at {where}: {error.message[:300]}")
