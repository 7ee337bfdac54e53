"""The controller as an FMU (FMI 2.0 and 3.0 co-simulation), checked with FMPy.

Expected values come from the Python runtime controller (the same arithmetic, to the bit)
and from the continuous loop (closed-loop tracking within 5 %, as for the C code); the FMU
is driven both by FMPy's ``simulate_fmu`` (inside ``verify_fmu``) and, independently, step
by step through FMPy's low-level slave classes here.
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

from aodi.cli import main
from aodi.controller import AODIDesign, lowpass
from aodi.deploy import RuntimeController, discretize, sampled_plant
from aodi.deploy.cexport import compiler, golden_sequence
from aodi.deploy.fmu import build_fmu, export_fmu, fmu_sources, verify_fmu
from aodi.errors import ModelError
from aodi.examples import rohrs
from aodi.examples.two_cart import primary_model
from aodi.examples.two_cart.model import NOMINAL, rational_plant
from aodi.loop import ClosedLoop
from aodi.models import TransferFunction
from aodi.signals import filtered_sine, time_grid
from aodi.simulation import simulate

fmpy = pytest.importorskip("fmpy", reason="FMPy is not installed")
needs_cc = pytest.mark.skipif(compiler() is None, reason="no C compiler (cc, gcc or clang)")
pytestmark = needs_cc

ROOT = Path(__file__).resolve().parents[1]
ROHRS = (AODIDesign.from_eps(rohrs.primary_model(), 0.1), rohrs.plant())
CARTS = (AODIDesign(primary_model(), lowpass(0.02, 4)), rational_plant(NOMINAL))
# a primary model with a dead time: the controller keeps a delay line of whole samples
FOPDT = AODIDesign.from_eps(TransferFunction([1.0], [10.0, 1.0], 2.0037), 1.0)


class Slave:
    """An FMU stepped by hand through FMPy's FMU2Slave / FMU3Slave."""

    def __init__(self, path: Path, tmp: Path):
        from fmpy import extract, read_model_description

        md = read_model_description(str(path))
        self.version = int(md.fmiVersion[0])
        folder = extract(str(path), unzipdir=str(tmp / f"x{self.version}"))
        kwargs = dict(
            guid=md.guid,
            unzipDirectory=folder,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="c",
        )
        if self.version == 2:
            from fmpy.fmi2 import FMU2Slave

            self.fmu = FMU2Slave(**kwargs)
            self.fmu.instantiate()
            self.fmu.setupExperiment(startTime=0.0)
        else:
            from fmpy.fmi3 import FMU3Slave

            self.fmu = FMU3Slave(**kwargs)
            self.fmu.instantiate()
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def step(self, t: float, h: float, r: float, y: float) -> float:
        if self.version == 2:
            self.fmu.setReal([0, 1], [r, y])
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            return float(self.fmu.getReal([2])[0])
        self.fmu.setFloat64([0, 1], [r, y])
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return float(self.fmu.getFloat64([2])[0])

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def _fmu(design, version, tmp_path, u_min=-math.inf, u_max=math.inf, ts=1e-3):
    ctrl = discretize(design, ts)
    files = fmu_sources(ctrl, version=version, u_min=u_min, u_max=u_max)
    return ctrl, build_fmu(files, tmp_path / f"c{version}.fmu", version=version)


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name, design", [("rohrs", ROHRS[0]), ("fopdt", FOPDT)])
def test_fmpy_validates_and_simulates_it_to_the_bit(name, design, version, tmp_path):
    lim = (-1.2, 1.2) if name == "rohrs" else (-math.inf, math.inf)
    ctrl, path = _fmu(design, version, tmp_path, *lim)
    for ratio in (1.0, 2.5):  # a communication step of Ts, and a non-integer multiple of it
        v = verify_fmu(path, ctrl, u_min=lim[0], u_max=lim[1], steps=4000, ratio=ratio)
        assert v.problems == ()  # FMPy's validate_fmu
        assert v.max_abs_diff == 0.0 and v.held > 10
        assert (v.saturated > 100) == (name == "rohrs")
    # independently: step by step through FMPy's slave class, against the runtime controller
    r, y = golden_sequence(ctrl, 3000)[:2]
    rt = RuntimeController(ctrl, u_min=lim[0], u_max=lim[1], nan_policy="hold")
    slave = Slave(path, tmp_path)
    ours = [slave.step(k * ctrl.ts, ctrl.ts, float(r[k]), float(y[k])) for k in range(r.size)]
    slave.close()
    ref = [rt.step(float(a), float(b)) for a, b in zip(r, y, strict=True)]
    assert np.array_equal(np.array(ours), np.array(ref))


@pytest.mark.parametrize("version", [2, 3])
def test_it_declares_its_interface(version, tmp_path):
    from fmpy import read_model_description

    _, path = _fmu(ROHRS[0], version, tmp_path, -5.0, 5.0, ts=2e-3)
    md = read_model_description(str(path))
    v = {sv.name: sv for sv in md.modelVariables}
    assert (v["r"].causality, v["y"].causality, v["u"].causality) == ("input", "input", "output")
    assert float(v["u_min"].start) == -5.0 and float(v["u_max"].start) == 5.0
    assert float(v["Ts"].start) == 2e-3 and int(v["nan_policy"].start) == 1
    assert float(md.defaultExperiment.stepSize) == 2e-3
    names = zipfile.ZipFile(path).namelist()
    platform = "linux64" if version == 2 else "x86_64-linux"
    assert f"binaries/{platform}/aodi_ctrl.so" in names
    assert "sources/aodi_ctrl.c" in names and "sources/aodi_ctrl.h" in names
    if version == 3:
        assert float(md.coSimulation.fixedInternalStepSize) == 2e-3
        assert "sources/buildDescription.xml" in names


@pytest.mark.parametrize("version", [2, 3])
def test_a_communication_point_that_goes_backwards_is_refused(version, tmp_path):
    from fmpy.fmi1 import FMICallException

    _, path = _fmu(ROHRS[0], version, tmp_path)
    slave = Slave(path, tmp_path)
    slave.step(0.0, 0.01, 1.0, 0.0)
    with pytest.raises(FMICallException):
        slave.step(0.005, 0.01, 1.0, 0.0)  # the last step ended at 0.01
    slave.fmu.freeInstance()


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("design, G", [ROHRS, CARTS], ids=["rohrs", "carts"])
def test_in_closed_loop_with_the_sampled_plant_it_tracks_like_the_continuous_loop(
    design, G, version, tmp_path
):
    ts = 1e-3
    _, path = _fmu(design, version, tmp_path)
    t = time_grid(30.0, ts)
    r = filtered_sine(start=1.0)(t)
    cont = simulate(ClosedLoop(design, G), t, r)
    model = sampled_plant(G, ts)
    x = np.zeros(model.n_states)
    y = np.zeros(t.size)
    slave = Slave(path, tmp_path)
    for k, rk in enumerate(r):
        y[k] = float((model.C @ x)[0])
        u = slave.step(k * ts, ts, float(rk), y[k])
        x = model.A @ x + model.B[:, 0] * u
    slave.close()
    last = int(2 * math.pi / ts) * 2  # two periods of sin t
    amplitude = lambda e: (e[-last:].max() - e[-last:].min()) / 2  # noqa: E731
    assert amplitude(r - y) == pytest.approx(amplitude(cont.e), rel=0.05)


def test_aodi_export_fmu_writes_a_verified_fmu(tmp_path, capsys):
    out = tmp_path / "fmu"
    assert (
        main(
            [
                "export",
                str(ROOT / "examples" / "rohrs.toml"),
                "--ts",
                "0.001",
                "--fmu",
                "--fmi",
                "3",
                "--out",
                str(out),
                "--u-min",
                "-5",
                "--u-max",
                "5",
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "equal to RuntimeController to the bit" in text and "2.5 Ts" in text
    assert (out / "aodi_ctrl.fmu").stat().st_size > 5000


def test_bad_requests_get_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    cfg = str(ROOT / "examples" / "rohrs.toml")
    with pytest.raises(SystemExit) as info:
        main(["export", cfg, "--ts", "0.001", "--fmu", "--fmi", "4", "--out", str(tmp_path)])
    assert info.value.code == 2 and capsys.readouterr().err.count("\n") == 1
    assert main(["export", cfg, "--ts", "0.001", "--fmu", "--float", "--out", str(tmp_path)]) == 2
    assert "--float" in capsys.readouterr().err
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    assert main(["export", cfg, "--ts", "0.001", "--fmu", "--out", str(blocked / "x")]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    import aodi.deploy.fmu as fmu

    monkeypatch.setattr(fmu, "compiler", lambda: None)
    assert main(["export", cfg, "--ts", "0.001", "--fmu", "--out", str(tmp_path / "y")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "C compiler" in err
    with pytest.raises(ModelError, match="FMI version"):
        export_fmu(ROHRS[0], ROHRS[1], 0.001, tmp_path, version=1)  # type: ignore[arg-type]
