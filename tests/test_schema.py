"""Versioned documents (issue 28): schema ids, golden JSON Schemas, load() and its refusals.

The round trip (load a document, write it again: the same text) is checked here for the
documents that are quick to make, and where the slow ones are made (test_cli's reproduction,
test_baselines' comparison).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import scipy.signal

from aodi.campaign.evaluate import TABLE_SCHEMA, row_schema
from aodi.cli import main
from aodi.errors import DocumentError
from aodi.report import schema
from aodi.report.serialize import document_json, dumps, load
from documents import assert_round_trip

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = Path(__file__).with_name("schemas")
DATA = Path(__file__).with_name("data")
REGENERATE = "python -m aodi.report.schema tests/schemas src/aodi/report/schemas"


@pytest.mark.parametrize("name", list(schema.KINDS))
def test_each_kind_matches_its_golden_schema(name):
    # the golden copy is written on purpose (REGENERATE); a field renamed, removed or retyped
    # without a version change fails here
    kind = schema.KINDS[name]
    golden = GOLDEN / schema.schema_file(kind).name
    assert golden.exists(), (
        f"{kind.id} has no golden schema: if its version changed on purpose, run {REGENERATE} "
        "and write the CHANGELOG line"
    )
    assert schema.schema_text(name) == golden.read_text(), (
        f"the fields of {kind.id} changed but its version did not: bump it in "
        f"aodi.report.schema.KINDS (major for a renamed/removed/retyped field, minor for an added "
        f"one), run {REGENERATE}, and write the CHANGELOG line"
    )


def test_the_package_ships_the_current_schemas():
    shipped = {p.name for p in schema.schema_file(schema.KINDS["analysis"]).parent.iterdir()}
    assert shipped == {schema.schema_file(k).name for k in schema.KINDS.values()}
    for kind in schema.KINDS.values():
        assert schema.schema_file(kind).read_text() == schema.schema_text(kind.name)


def test_the_campaign_table_matches_its_golden_columns():
    columns = [[f.name, str(f.type)] for f in row_schema(["p"])]
    golden = json.loads((GOLDEN / "aodi.campaign-table-1.0.columns.json").read_text())
    assert TABLE_SCHEMA == "aodi.campaign-table/1.0" and columns == golden, (
        "the campaign table's columns changed: bump TABLE_SCHEMA and the CHANGELOG"
    )


def test_schema_ids_parse_and_refuse():
    assert schema.parse_id("aodi.robust/2.13") == ("robust", 2, 13)
    for bad in ("aodi.analysis", "analysis/1.0", "aodi.analysis/1", 3):
        with pytest.raises(DocumentError, match=r"aodi.<kind>/<major>.<minor>"):
            schema.parse_id(bad)


def _csv(path: Path) -> Path:
    """t, u, y of 2/(s + 0.5) under a random binary input (as test_cli_identify)."""
    rng = np.random.default_rng(0)
    t = np.arange(0, 50, 0.01)
    u = np.repeat(rng.choice([-1.0, 1.0], size=501), 10)[: t.size]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sysd = scipy.signal.cont2discrete(([2.0], [1.0, 0.5]), 0.01, method="zoh")
    y = scipy.signal.dlsim(sysd, u)[1][:, 0]
    np.savetxt(path, np.column_stack([t, u, y]), delimiter=",", header="t,u,y", comments="")
    return path


def _stdout(argv: list[str]) -> str:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(argv) == 0, argv
    return buf.getvalue()


@pytest.fixture(scope="module")
def documents(tmp_path_factory) -> dict[str, str]:
    """One document of each quick kind, as aodi's command line writes it."""
    d = tmp_path_factory.mktemp("documents")
    ex = ROOT / "examples"
    docs = {}
    _stdout(["analyze", str(ex / "fopdt_dead_time.toml"), "-o", str(d / "a.json")])
    docs["analysis"] = (d / "a.json").read_text()
    _stdout(["tune", str(ex / "two_cart_tune.toml"), "-o", str(d / "t.json")])
    docs["tune"] = (d / "t.json").read_text()
    docs["export"] = _stdout(["export", str(ex / "rohrs.toml"), "--ts", "0.001", "--out",
                              str(d / "c"), "--json"])  # fmt: skip
    docs["fmu"] = _stdout(["export", str(ex / "rohrs.toml"), "--ts", "0.001", "--out",
                           str(d / "f"), "--fmu", "--json"])  # fmt: skip
    _stdout(["campaign", str(ex / "rohrs_campaign.toml"), "--out", str(d / "camp"),
             "--samples", "6", "--workers", "1"])  # fmt: skip
    docs["campaign"] = (d / "camp" / "summary.json").read_text()
    _stdout(["compare", "batch", "--family", "P1", "--out", str(d / "b")])
    docs["batch"] = (d / "b" / "comparison.json").read_text()
    docs["identify"] = _stdout(["identify", str(_csv(d / "data.csv")), "--order", "1,0",
                                "--json"])  # fmt: skip
    return docs


QUICK = ["analysis", "tune", "export", "fmu", "campaign", "batch", "identify"]


@pytest.mark.parametrize("kind", QUICK)
def test_a_document_reads_back_into_the_result_that_wrote_it(documents, kind):
    obj = assert_round_trip(documents[kind], kind)
    assert document_json(obj)["schema"] == schema.KINDS[kind].id


def test_loaded_results_are_typed(documents):
    a = load(json.loads(documents["analysis"]))
    s = a.summary
    assert s.stability.stable is True and s.loop.design.Gp.delay > 0  # the dead time in Gp
    assert isinstance(s.stability.rightmost, complex) and s.stability.fixed_modes.dtype.kind == "c"
    assert s.step.max_abs_error > 0 and s.curves is None  # metrics kept; curves are not written
    ident = load(json.loads(documents["identify"]))
    assert ident.model.den[-1] == pytest.approx(0.5, rel=1e-3)  # 2/(s + 0.5), noise-free data
    t = load(json.loads(documents["tune"]))
    assert t.result.checks and all(c.stable for c in t.result.checks)
    assert isinstance(load(json.loads(documents["fmu"])).fmu.path, Path)


def test_infinity_reads_back_as_infinity():
    from aodi.tuning import PlantCheck, TuneResult

    doc = schema.TuneDocument(config="x.toml", plants=("p",), result=TuneResult(
        eps=0.1, N=1, bandwidth=10.0, margin_kind="delay", required_margin=0.0,
        checks=(PlantCheck(stable=True, margin=math.inf),)))  # fmt: skip
    back = load(json.loads(dumps(doc)))
    assert back.result.checks[0].margin == math.inf and back.result.worst_margin == math.inf


@pytest.mark.parametrize("kind", QUICK)
def test_a_document_of_aodi_0_2_reads_as_version_1_0(documents, kind):
    # aodi 0.2.0 wrote the same fields without "schema"
    data = json.loads(documents[kind])
    del data["schema"]
    obj = load(data)
    assert type(obj) is schema.KINDS[kind].root
    assert dumps(obj) == documents[kind].strip()  # and writing it gives the versioned document


def test_a_document_of_aodi_0_1_is_refused_by_name():
    # tests/data/aodi-0.1-rohrs.analysis.json is the file aodi 0.1.0 shipped in examples/
    with pytest.raises(DocumentError, match=r"aodi 0\.1 \(it has closed_loop.*CHANGELOG"):
        load(DATA / "aodi-0.1-rohrs.analysis.json")


def test_other_versions_and_kinds_are_refused_by_name(documents):
    data = json.loads(documents["tune"])
    with pytest.raises(DocumentError, match=r"older major version.*CHANGELOG"):
        load({**data, "schema": "aodi.tune/0.9"})
    with pytest.raises(DocumentError, match=r"newer aodi.*upgrade"):
        load({**data, "schema": "aodi.tune/1.1"})
    with pytest.raises(DocumentError, match="newer aodi"):
        load({**data, "schema": "aodi.tune/2.0"})
    with pytest.raises(DocumentError, match=r"no such kind.*analysis"):
        load({**data, "schema": "aodi.recipe/1.0"})


def test_a_document_off_its_schema_names_the_field(documents, tmp_path):
    data = json.loads(documents["analysis"])
    data["summary"]["stability"]["stable"] = "yes"
    with pytest.raises(DocumentError, match="at summary/stability/stable: 'yes' is not of type"):
        load(data)
    del data["summary"]["stability"]
    with pytest.raises(DocumentError, match="'stability' is a required property"):
        load(data)
    (tmp_path / "x.json").write_text("{not json")
    with pytest.raises(DocumentError, match="is not JSON"):
        load(tmp_path / "x.json")
    (tmp_path / "y.json").write_text("[1, 2]")
    with pytest.raises(DocumentError, match="not a document"):
        load(tmp_path / "y.json")
    with pytest.raises(DocumentError, match=r"no 'schema' field.*fits no kind"):
        load({"hello": 1})


def test_write_json_refuses_what_is_not_a_document(tmp_path):
    from aodi.report.serialize import write_json

    with pytest.raises(TypeError, match="not a document"):
        write_json(tmp_path / "x.json", {"a": 1})


def test_campaign_parquet_holds_samples_only_and_names_its_version(tmp_path):
    out = tmp_path / "camp"
    _stdout(["campaign", str(ROOT / "examples" / "rohrs_campaign.toml"), "--out", str(out),
             "--samples", "4", "--workers", "1"])  # fmt: skip
    files = sorted(out.rglob("*.parquet"))
    assert files
    for f in files:  # what a reader of every **/*.parquet under the folder gets
        t = pq.read_table(f)
        assert min(t.column("sample").to_pylist()) >= 0
        assert t.schema.metadata[b"aodi.schema"] == TABLE_SCHEMA.encode()
    assert (out / "nominal.arrow").exists()


def test_a_0_2_campaign_folder_keeps_its_nominal_row(tmp_path):
    # aodi 0.2 kept the nominal row in nominal.parquet: a rerun moves it out of the table's way
    from aodi.campaign import load_campaign, read_nominal

    out = tmp_path / "camp"
    argv = ["campaign", str(ROOT / "examples" / "rohrs_campaign.toml"), "--out", str(out),
            "--samples", "4", "--workers", "1"]  # fmt: skip
    _stdout(argv)
    spec = load_campaign(ROOT / "examples" / "rohrs_campaign.toml")
    row = read_nominal(out, spec)
    import pyarrow.feather as feather

    pq.write_table(feather.read_table(out / "nominal.arrow"), out / "nominal.parquet")
    (out / "nominal.arrow").unlink()
    assert read_nominal(out, spec) == row  # read where 0.2 left it
    _stdout(argv)  # resumed: nothing to compute, the row moved
    assert not (out / "nominal.parquet").exists() and read_nominal(out, spec) == row


@pytest.mark.parametrize("seed", range(20))
def test_random_systems_read_back_as_the_same_system(seed):
    # seeded: transfer functions, state-space models (static ones too) and delayed systems
    # written and read back answer the same frequency response and write the same JSON
    from aodi.delay import DelayedSystem
    from aodi.models import TransferFunction
    from aodi.report.serialize import to_json
    from aodi.statespace import StateSpace
    from aodi.system import System

    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 4))
    tf = TransferFunction(rng.normal(size=n + 1), np.poly(-rng.uniform(0.1, 10, size=n + 1)),
                          delay=float(rng.uniform(0, 1)))  # fmt: skip
    ss = StateSpace(rng.normal(size=(n, n)) - 3 * np.eye(n), rng.normal(size=(n, 1)),
                    rng.normal(size=(1, n)), rng.normal(size=(1, 1)))  # fmt: skip
    ds = DelayedSystem(StateSpace(rng.normal(size=(n, n)) - 3 * np.eye(n),
                                  rng.normal(size=(n, 2)), rng.normal(size=(2, n)),
                                  rng.normal(size=(2, 2)) * [[1, 1], [1, 0]]),
                       (float(rng.uniform(0.1, 1)),))  # fmt: skip
    w = np.logspace(-2, 2, 7)
    for sys in (tf, ss, ds):
        back = schema.decode(System, to_json(sys))
        assert type(back) is type(sys) and to_json(back) == to_json(sys)
        assert np.array_equal(back.freqresp(w), sys.freqresp(w))
