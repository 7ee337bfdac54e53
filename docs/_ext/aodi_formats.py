"""The file formats page, generated from the schemas (nothing typed by hand).

* The input files (analysis, tune, campaign) from their pydantic models: every key
  with its type, default and constraints, table by table.
* The JSON documents the commands write, kind by kind (:data:`aodi.report.schema.KINDS`),
  with their versions and JSON Schema files, then the result dataclasses they serialise
  (:func:`aodi.report.serialize.to_json`): every field with its type and the
  description of the class's numpydoc ``Attributes`` section, nested types after.
"""

from __future__ import annotations

import dataclasses
import inspect
import re
import typing
from pathlib import Path
from typing import Any

from numpydoc.docscrape import NumpyDocString
from pydantic import BaseModel

from aodi.report.schema import field_types

INPUTS = [
    (
        "Analysis file (`aodi analyze`, `aodi design`, `aodi export`, `aodi studio`)",
        "aodi.config:AnalysisConfig",
    ),
    ("Tune file (`aodi tune`)", "aodi.config:TuneConfig"),
    ("Campaign file (`aodi campaign`): the analysis tables and these", None),
]
CAMPAIGN = [
    ("[campaign]", "aodi.campaign.spec:CampaignOptions"),
    ("[uncertain.NAME] (one table a parameter)", "aodi.campaign.spec:Uncertain"),
]


def _load(path: str) -> Any:
    import importlib

    mod, name = path.split(":")
    return getattr(importlib.import_module(mod), name)


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _annotation(tp: Any) -> str:
    text = getattr(tp, "__name__", None) if not typing.get_args(tp) else None
    text = text or str(tp).replace("typing.", "").replace("collections.abc.", "")
    text = re.sub(r"Annotated\[list\[float\], FieldInfo\(.*?\)\]\]", "[re, im]", text)
    text = re.sub(r"Union\[float, \[re, im\]", "float or [re, im]", text)
    text = re.sub(
        r"numpy\.ndarray\[tuple\[\w+, \.\.\.\], numpy\.dtype\[numpy\.(\w+)\]\]",
        r"array of \1",
        text,
    )
    return text.replace("NoneType", "None").replace("aodi.", "")


def _constraint(m: Any) -> str:
    text = str(m)
    for pattern, repl in ((r"Gt\(gt=(.*)\)", r"> \1"), (r"Ge\(ge=(.*)\)", r">= \1"),
                          (r"MinLen\(min_length=(.*)\)", r"length >= \1"),
                          (r"MaxLen\(max_length=(.*)\)", r"length <= \1"),
                          (r"allow_inf_nan=False", "finite")):  # fmt: skip
        text = re.sub(pattern, repl, text)
    return text


def _model_rows(model: type[BaseModel], prefix: str, rows: list[list[str]]) -> None:
    for name, f in model.model_fields.items():
        key = f"{prefix}{name}"
        ann = f.annotation
        nested = [a for a in (typing.get_args(ann) or (ann,))
                  if inspect.isclass(a) and issubclass(a, BaseModel)]  # fmt: skip
        default = "required" if f.is_required() else repr(f.default)
        if nested and isinstance(f.default, BaseModel):
            default = "(its defaults)"
        constraints = ", ".join(_constraint(m) for m in f.metadata)
        if nested:
            rows.append([f"`[{key}]`", "table", default, constraints])
            _model_rows(nested[0], f"{key}.", rows)
        else:
            rows.append([f"`{key}`", _cell(_annotation(ann)), _cell(default), _cell(constraints)])


def _model_table(model: type[BaseModel], prefix: str = "") -> list[str]:
    rows: list[list[str]] = []
    _model_rows(model, prefix, rows)
    out = ["| key | type | default | constraints |", "| --- | --- | --- | --- |"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def _attributes(cls: type) -> dict[str, str]:
    doc = NumpyDocString(inspect.getdoc(cls) or "")
    out = {}
    for p in doc["Attributes"]:
        for name in p.name.split(","):
            out[name.strip()] = " ".join(p.desc)
    return out


def _dataclass_tables(root: type) -> list[str]:
    seen: list[type] = []
    todo = [root]
    out: list[str] = []
    while todo:
        cls = todo.pop(0)
        if cls in seen:
            continue
        seen.append(cls)
        hints = field_types(cls)
        desc = _attributes(cls)
        out += ["", f"**{cls.__name__}** (`{cls.__module__}.{cls.__qualname__}`)", "",
                "| field | type | meaning |", "| --- | --- | --- |"]  # fmt: skip
        for f in dataclasses.fields(cls):
            if not f.metadata.get("json", True):
                continue
            tp = hints.get(f.name, f.type)
            out.append(f"| `{f.name}` | {_cell(_annotation(tp))} | {_cell(desc.get(f.name, ''))} |")
            for arg in [tp, *typing.get_args(tp)]:
                for inner in [arg, *typing.get_args(arg)]:
                    if dataclasses.is_dataclass(inner) and inspect.isclass(inner):
                        todo.append(inner)
    return out


def _documents() -> list[str]:
    from aodi.campaign.evaluate import TABLE_SCHEMA
    from aodi.report.schema import KINDS, schema_file

    lines = ["## JSON documents", "",
             "Every document's first field names its kind and version, `\"schema\": "
             "\"aodi.<kind>/<major>.<minor>\"`. A renamed, removed or retyped field bumps the "
             "major version, an added field the minor; `CHANGELOG.md` lists every change and "
             "how to migrate. `aodi.report.serialize.load(path)` checks a document against "
             "its JSON Schema (draft 2020-12, generated from the result types and shipped in "
             "the package as `aodi/report/schemas/`) and returns the typed result that was "
             "written; a document of aodi 0.2.0 (no `schema` field) reads as version 1.0, and "
             "one of aodi 0.1.0 or of another major version is refused by name.", "",
             "| kind | version | written by | JSON Schema |",
             "| --- | --- | --- | --- |"]  # fmt: skip
    for k in KINDS.values():
        rel = Path("..", "..", "src", "aodi", "report", "schemas", schema_file(k).name)
        lines.append(f"| `{k.name}` | `{k.id}` | {_cell(k.written_by)} | "
                     f"{{download}}`{schema_file(k).name} <{rel.as_posix()}>` |")  # fmt: skip
    lines += ["", "A campaign's table (every `parts/*.parquet`) names its version, "
              f"`{TABLE_SCHEMA}`, in its Parquet metadata under the key `aodi.schema`; its "
              "columns are `sample`, one per uncertain parameter, and the fields of "
              "`SampleRow` below. The nominal plant's row is `nominal.arrow` (an Arrow IPC "
              "file of the same schema, read by `aodi.campaign.read_nominal`), so every "
              "Parquet file under a campaign folder holds samples only.", ""]  # fmt: skip
    for k in KINDS.values():
        lines += [f"### `{k.id}`: {_cell(k.written_by)}", *_dataclass_tables(k.root), ""]
    return lines


def page() -> str:
    """The Markdown of the formats page."""
    lines = ["# File formats", "",
             "Generated from the schemas when the documentation is built: the input files "
             "from their pydantic models (`aodi.config`, `aodi.campaign.spec`), the JSON "
             "documents from the result types the commands serialise "
             "(`aodi.report.serialize.to_json`: fields by name, `null` for an infinite "
             "number, never NaN; a time response as its metrics). `aodi analyze --help` "
             "prints the analysis format with comments.", "",
             "## Input files", ""]  # fmt: skip
    for title, path in INPUTS:
        lines += [f"### {title}", ""]
        if path is None:
            for sub, model in CAMPAIGN:
                lines += [f"`{sub}`", "", *_model_table(_load(model)), ""]
        else:
            lines += [*_model_table(_load(path)), ""]
    lines += _documents()
    return "\n".join(lines) + "\n"


def setup(app: Any) -> dict[str, Any]:
    """Sphinx extension: write ``reference/formats.md`` when the builder starts."""

    def generate(app: Any) -> None:
        path = Path(app.srcdir) / "reference" / "formats.md"
        text = page()
        if not path.exists() or path.read_text() != text:
            path.write_text(text)

    app.connect("builder-inited", generate)
    return {"parallel_read_safe": True, "version": "1"}
