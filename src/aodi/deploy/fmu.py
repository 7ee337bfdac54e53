"""The digital controller as a Functional Mock-up Unit: FMI 2.0 and 3.0 co-simulation.

:func:`fmu_sources` writes, beside the C of :func:`~aodi.deploy.cexport.c_source`, a
wrapper that implements the FMI functions around it, ``modelDescription.xml`` and, for
FMI 3, ``sources/buildDescription.xml``; :func:`build_fmu` compiles them with the
system's C compiler into ``binaries/<platform>/NAME.so`` and zips the FMU;
:func:`verify_fmu` checks it with FMPy (its validator, then a simulation driven by a
recorded ``(r, y)`` sequence against :class:`~aodi.deploy.runtime.RuntimeController`).

The FMU's interface:

* inputs ``r`` and ``y``, output ``u`` (Real / Float64, ``u`` discrete, held between
  samples); constants ``u_min``, ``u_max``, ``Ts`` and ``nan_policy`` (1 = hold: a
  non-finite ``r`` or ``y`` returns the last ``u``, as compiled into the C);
* ``DefaultExperiment`` with ``stepSize = Ts``; FMI 3 declares
  ``fixedInternalStepSize = Ts`` (its co-simulation interface's statement of a fixed
  internal step);
* ``doStep(t, h)`` runs the controller at every sample instant ``t0 + k Ts`` with
  ``t <= t0 + k Ts < t + h`` (an integer sample counter ``k``; a tolerance of
  ``1e-6 Ts`` on time), with the inputs set for that communication interval, and
  leaves the last sample's ``u`` at the output until the next one: a communication
  step equal to ``Ts`` runs one sample, a step of ``2.5 Ts`` runs two or three. A
  communication point that does not continue from the last one (backwards, or a
  gap) is refused with ``Error`` and a logged message.

Function stubs for what the FMU does not support (model exchange, FMU states,
derivatives, clocks) are generated from the standard's own headers (``fmi2FunctionTypes.h``,
``fmi3FunctionTypes.h``, shipped with FMPy and copied into ``sources/``), so every
function the standard declares is exported and returns ``Error``.
"""

from __future__ import annotations

import hashlib
import io
import math
import re
import subprocess
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from .._version import __version__
from ..controller import AODIDesign, Controller
from ..errors import CompilerError, ModelError
from ..system import System
from .cexport import CFLAGS, c_source, compiler, golden_sequence
from .discrete import DigitalController, Method
from .export import ExportResult, export
from .runtime import RuntimeController

__all__ = [
    "FMI_VERSIONS",
    "FMUExport",
    "FMUVerification",
    "build_fmu",
    "export_fmu",
    "fmu_sources",
    "verify_fmu",
]

FMIVersion = Literal[2, 3]
#: The FMI versions an FMU can be written for.
FMI_VERSIONS: tuple[int, ...] = (2, 3)
#: Value references (one numbering for every variable; FMI 2 numbers by type anyway).
VR_R, VR_Y, VR_U, VR_UMIN, VR_UMAX, VR_TS, VR_NAN, VR_TIME = 0, 1, 2, 3, 4, 5, 6, 7
#: Where FMI 2 and FMI 3 put a Linux x86-64 binary.
PLATFORM = {2: "linux64", 3: "x86_64-linux"}


def _headers(version: int) -> dict[str, str]:
    """The standard's headers for *version*, from the installed FMPy package."""
    try:
        import fmpy
    except ImportError:  # pragma: no cover - a declared dependency
        raise ModelError(
            "the FMU export needs FMPy's copies of the FMI headers: pip install fmpy"
        ) from None
    folder = Path(fmpy.__file__).parent / "c-code"
    platform = "fmi2TypesPlatform.h" if version == 2 else "fmi3PlatformTypes.h"
    names = (f"fmi{version}Functions.h", f"fmi{version}FunctionTypes.h", platform)
    return {name: (folder / name).read_text() for name in names}


_TYPE_NAME = re.compile(r"^fmi[23][A-Z]\w*$")
_BRACKETS = re.compile(r"\[\s*\]$")
_TYPEDEF = re.compile(r"typedef\s+([\w\s\*]+?)\s*\b(fmi[23]\w+)TYPE\s*\((.*?)\)\s*;", re.S)


def _stubs(types_header: str, implemented: set[str], version: int) -> str:
    """A definition returning Error for every function the header declares and the FMU does
    not implement (parameters read once, so that no compiler warns)."""
    out = []
    for ret, name, args in _TYPEDEF.findall(types_header):
        if name in implemented:
            continue
        params = [p.strip() for p in " ".join(args.split()).split(",") if p.strip()]
        for i, p in enumerate(params):  # a parameter the header leaves unnamed gets a name
            last = re.sub(r"\[\s*\]$", "", p).split()[-1].lstrip("*")
            if p != "void" and (_TYPE_NAME.match(last) or last in ("size_t", "int", "char")):
                bare = _BRACKETS.sub("", p)
                params[i] = f"{bare} a{i}[]" if bare != p else f"{p} a{i}"
        names = [re.sub(r"\[\s*\]$", "", p).split()[-1].lstrip("*") for p in params]
        body = " ".join(f"(void){n};" for n in names if n != "void")
        ret = " ".join(ret.split())
        value = {"void": "", f"fmi{version}Status": f" fmi{version}Error"}.get(ret, " NULL")
        out.append(
            f"FMI{version}_Export {ret} {name}({', '.join(params)}) {{ {body} return{value}; }}"
        )
    return "\n".join(out) + "\n"


def _num(x: float) -> str:
    if math.isinf(x):
        return "INF" if x > 0 else "-INF"
    return repr(float(x))


def _c_num(x: float) -> str:
    if math.isinf(x):
        return "HUGE_VAL" if x > 0 else "(-HUGE_VAL)"
    return f"{float(x)!r}"


_COMMON_C = r"""
#define TOL (1e-6 * TS)

static void say(Instance *m, int error, const char *message, double a, double b)
{
    char text[256];
    snprintf(text, sizeof text, message, a, b);
    LOG(m, error, text);
}

/* the samples t0 + k Ts in [t, t + h): each from the inputs of this interval */
static int advance(Instance *m, double t, double h)
{
    double end;
    if (!(h >= 0.0) || !isfinite(t) || !isfinite(h)) {
        say(m, 1, "doStep: the communication point %g and step %g must be finite, the step >= 0", t, h);
        return 0;
    }
    if (fabs(t - m->time) > TOL) {
        say(m, 1, "doStep: the communication point %.17g does not continue from the last one, "
                  "%.17g (it may neither go backwards nor skip)", t, m->time);
        return 0;
    }
    end = t + h;
    while (m->t0 + (double)m->next * TS < end - TOL) {
        PREFIX_step(&m->s, m->r, m->y);
        m->next += 1;
    }
    m->time = end;
    return 1;
}

static double constant_of(Instance *m, unsigned int vr, int *ok)
{
    *ok = 1;
    switch (vr) {
    case VR_R: return m->r;
    case VR_Y: return m->y;
    case VR_U: return m->s.u;
    case VR_UMIN: return U_MIN;
    case VR_UMAX: return U_MAX;
    case VR_TS: return TS;
    case VR_TIME: return m->time;
    default: *ok = 0; return 0.0;
    }
}

static void start(Instance *m, double t0)
{
    PREFIX_reset(&m->s);
    m->r = 0.0;
    m->y = 0.0;
    m->next = 0;
    m->t0 = t0;
    m->time = t0;
}
"""

_FMI2_C = (
    r"""
typedef struct {
    PREFIX_state s;
    double r, y, t0, time;
    long long next;
    fmi2CallbackFunctions cb;
    char name[128];
} Instance;

#define LOG(m, error, text) do { if ((m)->cb.logger) (m)->cb.logger((m)->cb.componentEnvironment, \
    (m)->name, (error) ? fmi2Error : fmi2OK, (error) ? "logStatusError" : "logAll", "%s", (text)); } while (0)
"""
    + _COMMON_C
    + r"""
FMI2_Export const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char* fmi2GetVersion(void) { return fmi2Version; }
FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[])
{ (void)c; (void)on; (void)n; (void)cats; return fmi2OK; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
    fmi2String resources, const fmi2CallbackFunctions* functions, fmi2Boolean visible, fmi2Boolean logging)
{
    Instance *m;
    (void)resources; (void)visible; (void)logging;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (type != fmi2CoSimulation) {
        if (functions->logger) functions->logger(functions->componentEnvironment, name, fmi2Error,
            "logStatusError", "PREFIX is a co-simulation FMU only");
        return NULL;
    }
    if (!guid || strcmp(guid, GUID) != 0) {
        if (functions->logger) functions->logger(functions->componentEnvironment, name, fmi2Error,
            "logStatusError", "the GUID %s is not this FMU's %s", guid ? guid : "(none)", GUID);
        return NULL;
    }
    m = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!m) return NULL;
    m->cb = *functions;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "PREFIX");
    start(m, 0.0);
    return m;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c)
{ Instance *m = (Instance *)c; if (m) m->cb.freeMemory(m); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol,
    fmi2Real t0, fmi2Boolean stopDefined, fmi2Real stop)
{ (void)tolDefined; (void)tol; (void)stopDefined; (void)stop; start((Instance *)c, t0); return fmi2OK; }
FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2Reset(fmi2Component c)
{ Instance *m = (Instance *)c; start(m, m->t0); return fmi2OK; }

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[])
{
    Instance *m = (Instance *)c;
    size_t i;
    int ok;
    for (i = 0; i < n; i++) {
        v[i] = constant_of(m, vr[i], &ok);
        if (!ok) { say(m, 1, "getReal: no Real variable with value reference %g%.0s", (double)vr[i], 0.0); return fmi2Error; }
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[])
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_NAN) { say((Instance *)c, 1, "getInteger: no Integer variable with value reference %g%.0s", (double)vr[i], 0.0); return fmi2Error; }
        v[i] = 1; /* hold */
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[])
{
    Instance *m = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] == VR_R) m->r = v[i];
        else if (vr[i] == VR_Y) m->y = v[i];
        else { say(m, 1, "setReal: value reference %g is not an input (r = 0, y = 1)%.0s", (double)vr[i], 0.0); return fmi2Error; }
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior)
{ (void)noSetPrior; return advance((Instance *)c, t, h) ? fmi2OK : fmi2Error; }

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status* value)
{ (void)c; (void)s; *value = fmi2OK; return fmi2OK; }
FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value)
{ Instance *m = (Instance *)c; (void)s; *value = m->time; return fmi2OK; }
"""
)

_FMI2_IMPLEMENTED = {"fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging",
                     "fmi2Instantiate", "fmi2FreeInstance", "fmi2SetupExperiment",
                     "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
                     "fmi2Reset", "fmi2GetReal", "fmi2GetInteger", "fmi2SetReal", "fmi2DoStep",
                     "fmi2GetStatus", "fmi2GetRealStatus"}  # fmt: skip

_FMI3_C = (
    r"""
typedef struct {
    PREFIX_state s;
    double r, y, t0, time;
    long long next;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    char name[128];
} Instance;

#define LOG(m, error, text) do { if ((m)->log) (m)->log((m)->env, (error) ? fmi3Error : fmi3OK, \
    (error) ? "logStatusError" : "logAll", (text)); } while (0)
"""
    + _COMMON_C
    + r"""
FMI3_Export const char* fmi3GetVersion(void) { return fmi3Version; }
FMI3_Export fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[])
{ (void)c; (void)on; (void)n; (void)cats; return fmi3OK; }

FMI3_Export fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token,
    fmi3String resources, fmi3Boolean visible, fmi3Boolean logging, fmi3Boolean eventMode,
    fmi3Boolean earlyReturn, const fmi3ValueReference required[], size_t nRequired,
    fmi3InstanceEnvironment env, fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update)
{
    Instance *m;
    (void)resources; (void)visible; (void)logging; (void)earlyReturn; (void)required; (void)nRequired; (void)update;
    if (!token || strcmp(token, GUID) != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "the instantiation token is not this FMU's");
        return NULL;
    }
    if (eventMode) {
        if (log) log(env, fmi3Error, "logStatusError", "PREFIX has no event mode (a fixed internal step)");
        return NULL;
    }
    m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    m->env = env;
    m->log = log;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "PREFIX");
    start(m, 0.0);
    return m;
}

FMI3_Export void fmi3FreeInstance(fmi3Instance c) { free(c); }

FMI3_Export fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined,
    fmi3Float64 tol, fmi3Float64 t0, fmi3Boolean stopDefined, fmi3Float64 stop)
{ (void)tolDefined; (void)tol; (void)stopDefined; (void)stop; start((Instance *)c, t0); return fmi3OK; }
FMI3_Export fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { (void)c; return fmi3OK; }
FMI3_Export fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }
FMI3_Export fmi3Status fmi3Reset(fmi3Instance c) { Instance *m = (Instance *)c; start(m, m->t0); return fmi3OK; }

FMI3_Export fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
    fmi3Float64 v[], size_t nValues)
{
    Instance *m = (Instance *)c;
    size_t i;
    int ok;
    if (nValues != n) return fmi3Error;
    for (i = 0; i < n; i++) {
        v[i] = constant_of(m, vr[i], &ok);
        if (!ok) { say(m, 1, "getFloat64: no Float64 variable with value reference %g%.0s", (double)vr[i], 0.0); return fmi3Error; }
    }
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
    fmi3Int32 v[], size_t nValues)
{
    size_t i;
    if (nValues != n) return fmi3Error;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_NAN) { say((Instance *)c, 1, "getInt32: no Int32 variable with value reference %g%.0s", (double)vr[i], 0.0); return fmi3Error; }
        v[i] = 1; /* hold */
    }
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
    const fmi3Float64 v[], size_t nValues)
{
    Instance *m = (Instance *)c;
    size_t i;
    if (nValues != n) return fmi3Error;
    for (i = 0; i < n; i++) {
        if (vr[i] == VR_R) m->r = v[i];
        else if (vr[i] == VR_Y) m->y = v[i];
        else { say(m, 1, "setFloat64: value reference %g is not an input (r = 0, y = 1)%.0s", (double)vr[i], 0.0); return fmi3Error; }
    }
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
    fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn,
    fmi3Float64* lastSuccessfulTime)
{
    Instance *m = (Instance *)c;
    int ok;
    (void)noSetPrior;
    ok = advance(m, t, h);
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = m->time;
    return ok ? fmi3OK : fmi3Error;
}
"""
)

_FMI3_IMPLEMENTED = {"fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateCoSimulation",
                     "fmi3FreeInstance", "fmi3EnterInitializationMode", "fmi3ExitInitializationMode",
                     "fmi3Terminate", "fmi3Reset", "fmi3GetFloat64", "fmi3GetInt32",
                     "fmi3SetFloat64", "fmi3DoStep"}  # fmt: skip


def _wrapper(prefix: str, version: int, guid: str, ts: float, limits: tuple[float, float],
             headers: dict[str, str]) -> str:  # fmt: skip
    head = (f"/* FMI {version}.0 co-simulation wrapper of {prefix}, generated by aodi {__version__}. */\n"
            "#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>\n"
            f'#include "fmi{version}Functions.h"\n#include "{prefix}.h"\n\n'
            f'#define GUID "{guid}"\n#define TS {ts!r}\n#define U_MIN {_c_num(limits[0])}\n'
            f"#define U_MAX {_c_num(limits[1])}\n"
            f"#define VR_R {VR_R}\n#define VR_Y {VR_Y}\n#define VR_U {VR_U}\n#define VR_UMIN {VR_UMIN}\n"
            f"#define VR_UMAX {VR_UMAX}\n#define VR_TS {VR_TS}\n#define VR_NAN {VR_NAN}\n"
            f"#define VR_TIME {VR_TIME}\n")  # fmt: skip
    body = _FMI2_C if version == 2 else _FMI3_C
    implemented = _FMI2_IMPLEMENTED if version == 2 else _FMI3_IMPLEMENTED
    types = headers[f"fmi{version}FunctionTypes.h"]
    stubs = "\n/* not supported: every other function of the standard returns Error */\n"
    stubs += _stubs(types, implemented, version)
    return head + body.replace("PREFIX", prefix) + stubs


def _model_description(prefix: str, version: int, guid: str, ts: float,
                       limits: tuple[float, float], description: str) -> str:  # fmt: skip
    lo, hi = _num(limits[0]), _num(limits[1])
    nan_doc = "1: hold (a non-finite r or y returns the last u and leaves the states unchanged)"
    if version == 2:
        return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{prefix}" guid="{guid}"
  description="{description}" generationTool="aodi {__version__}" variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{prefix}" canHandleVariableCommunicationStepSize="true"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="false" canSerializeFMUstate="false"/>
  <DefaultExperiment startTime="0.0" stepSize="{ts!r}"/>
  <ModelVariables>
    <ScalarVariable name="r" valueReference="{VR_R}" causality="input" variability="discrete" description="reference r[k]"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="{VR_Y}" causality="input" variability="discrete" description="measurement y[k]"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="{VR_U}" causality="output" variability="discrete" initial="exact" description="control u[k], held until the next sample"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="u_min" valueReference="{VR_UMIN}" causality="local" variability="constant" initial="exact" description="lower output limit (compiled in)"><Real start="{lo}"/></ScalarVariable>
    <ScalarVariable name="u_max" valueReference="{VR_UMAX}" causality="local" variability="constant" initial="exact" description="upper output limit (compiled in)"><Real start="{hi}"/></ScalarVariable>
    <ScalarVariable name="Ts" valueReference="{VR_TS}" causality="local" variability="constant" initial="exact" description="sample time (s)"><Real start="{ts!r}"/></ScalarVariable>
    <ScalarVariable name="nan_policy" valueReference="{VR_NAN}" causality="local" variability="constant" initial="exact" description="{nan_doc}"><Integer start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
"""
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="{prefix}" instantiationToken="{guid}"
  description="{description}" generationTool="aodi {__version__}" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="{prefix}" canHandleVariableCommunicationStepSize="true"
    fixedInternalStepSize="{ts!r}" canGetAndSetFMUState="false" canSerializeFMUState="false"
    hasEventMode="false" providesIntermediateUpdate="false"/>
  <DefaultExperiment startTime="0.0" stepSize="{ts!r}"/>
  <ModelVariables>
    <Float64 name="time" valueReference="{VR_TIME}" causality="independent" variability="continuous" description="simulation time (s)"/>
    <Float64 name="r" valueReference="{VR_R}" causality="input" variability="discrete" start="0.0" description="reference r[k]"/>
    <Float64 name="y" valueReference="{VR_Y}" causality="input" variability="discrete" start="0.0" description="measurement y[k]"/>
    <Float64 name="u" valueReference="{VR_U}" causality="output" variability="discrete" initial="exact" start="0.0" description="control u[k], held until the next sample"/>
    <Float64 name="u_min" valueReference="{VR_UMIN}" causality="local" variability="constant" start="{lo}" description="lower output limit (compiled in)"/>
    <Float64 name="u_max" valueReference="{VR_UMAX}" causality="local" variability="constant" start="{hi}" description="upper output limit (compiled in)"/>
    <Float64 name="Ts" valueReference="{VR_TS}" causality="local" variability="constant" start="{ts!r}" description="sample time (s)"/>
    <Int32 name="nan_policy" valueReference="{VR_NAN}" causality="local" variability="constant" start="1" description="{nan_doc}"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="{VR_U}" dependencies="{VR_R} {VR_Y}"/>
  </ModelStructure>
</fmiModelDescription>
"""


def _build_description(prefix: str, sources: list[str]) -> str:
    files = "\n".join(f'      <SourceFile name="{s}"/>' for s in sources)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="{prefix}" description="C99; compile with -std=c99 (no contraction into fused multiply-adds)">
    <SourceFileSet language="C99">
{files}
    </SourceFileSet>
    <Library name="m"/>
  </BuildConfiguration>
</fmiBuildDescription>
"""


def fmu_sources(
    ctrl: DigitalController,
    *,
    prefix: str = "aodi_ctrl",
    version: FMIVersion = 2,
    u_min: float = -math.inf,
    u_max: float = math.inf,
    description: str = "AOD-DI digital controller",
) -> dict[str, str]:
    """Every text file of the FMU, keyed by its path inside the archive.

    Parameters
    ----------
    ctrl : DigitalController
        The controller the FMU steps (its C is that of :func:`aodi.deploy.cexport.c_source`).
    prefix : str, optional
        The C prefix, the FMU's model identifier and file name.
    version : {2, 3}, optional
        The FMI version.
    u_min, u_max : float, optional
        Output limits (compiled in; declared as constants).
    description : str, optional
        The model description's one-line description.

    Returns
    -------
    dict of str to str
        ``modelDescription.xml`` and ``sources/...`` (the controller's C, the wrapper, the
        standard's headers; for FMI 3 ``sources/buildDescription.xml``).

    Raises
    ------
    ModelError
        For an FMI version other than 2 or 3, or what :func:`c_source` refuses.
    """
    if version not in FMI_VERSIONS:
        raise ModelError(f"FMI version {version!r} is not supported: give 2 or 3")
    c = c_source(ctrl, prefix=prefix, u_min=u_min, u_max=u_max,
                 verified="by aodi export --fmu against RuntimeController (FMPy)")  # fmt: skip
    headers = _headers(version)
    digest = hashlib.sha256("".join(c.values()).encode() + f"fmi{version}".encode()).hexdigest()
    guid = (
        "{" + f"{digest[:8]}-{digest[8:12]}-{digest[12:16]}-{digest[16:20]}-{digest[20:32]}" + "}"
    )
    limits = (float(u_min), float(u_max))
    files = {"modelDescription.xml": _model_description(prefix, version, guid, ctrl.ts, limits,
                                                        description)}  # fmt: skip
    wrapper = _wrapper(prefix, version, guid, ctrl.ts, limits, headers)
    sources = {**c, f"{prefix}_fmi{version}.c": wrapper, **headers}
    files.update({f"sources/{name}": text for name, text in sources.items()})
    if version == 3:
        files["sources/buildDescription.xml"] = _build_description(
            prefix, [f"{prefix}.c", f"{prefix}_fmi{version}.c"]
        )
    return files


def build_fmu(files: dict[str, str], out: Path, *, prefix: str = "aodi_ctrl",
              version: FMIVersion = 2) -> Path:  # fmt: skip
    """Compile the FMU's sources with the system's C compiler and write ``out`` (a zip).

    Parameters
    ----------
    files : dict of str to str
        From :func:`fmu_sources`.
    out : Path
        The ``.fmu`` file to write.
    prefix : str, optional
        The model identifier.
    version : {2, 3}, optional
        The FMI version the files were made for.

    Returns
    -------
    Path
        *out*.

    Raises
    ------
    CompilerError
        Without a C compiler, or if it refuses the code.
    """
    cc = compiler()
    if cc is None:
        raise CompilerError(
            "the FMU's binary needs a C compiler: install gcc (or set CC) and retry"
        )
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp)
        for name, text in files.items():
            if name.startswith("sources/"):
                (src / Path(name).name).write_text(text)
        lib = src / f"{prefix}.so"
        cmd = [cc, *CFLAGS[:1], "-O2", "-fPIC", "-shared", "-fvisibility=default", "-o", str(lib),
               str(src / f"{prefix}.c"), str(src / f"{prefix}_fmi{version}.c"), "-lm"]  # fmt: skip
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            raise CompilerError(f"{cc} refused the FMU's sources: {res.stderr.strip()[:400]}")
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for name, text in sorted(files.items()):
                z.writestr(name, text)
            z.write(lib, f"binaries/{PLATFORM[version]}/{prefix}.so")
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(buf.getvalue())
    return out


@dataclass(frozen=True, kw_only=True)
class FMUVerification:
    """What FMPy found in an FMU.

    Attributes
    ----------
    problems : tuple of str
        FMPy's ``validate_fmu`` findings (none for a valid FMU).
    steps : int
        Communication steps simulated.
    max_abs_diff : float
        Largest ``|u_FMU - u_runtime|`` over them (0 means equal to the bit).
    saturated, held : int
        Samples at an output limit, and samples whose input was not finite (the NaN policy).
    """

    problems: tuple[str, ...]
    steps: int
    max_abs_diff: float
    saturated: int
    held: int
    ok: bool = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "ok", not self.problems and self.max_abs_diff == 0.0)


def verify_fmu(
    path: Path,
    ctrl: DigitalController,
    *,
    u_min: float = -math.inf,
    u_max: float = math.inf,
    steps: int = 5_000,
    ratio: float = 1.0,
) -> FMUVerification:
    """Validate the FMU with FMPy and simulate it against :class:`RuntimeController`.

    The inputs are the golden sequence of the C verification (references and
    measurements that saturate the output, with bursts of NaN); with a communication
    step of ``ratio * Ts`` the inputs are held over each communication interval,
    and the runtime controller gets, at each sample, the inputs of the interval that
    contains it.

    Parameters
    ----------
    path : Path
        The ``.fmu`` file.
    ctrl : DigitalController
        The controller it was made from.
    u_min, u_max : float, optional
        Its output limits.
    steps : int, optional
        Samples of the golden sequence used.
    ratio : float, optional
        Communication step over ``Ts`` (1, or a non-integer multiple such as 2.5).

    Returns
    -------
    FMUVerification
        FMPy's problems and the largest difference.
    """
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    problems = tuple(validate_fmu(str(path)))
    r, y = golden_sequence(ctrl, steps)[:2]
    ts = ctrl.ts
    h = ratio * ts
    n_comm = math.floor((steps - 1) * ts / h)
    t_comm = np.arange(n_comm) * h
    k_of = np.floor(t_comm / ts + 1e-6).astype(int)  # the sample at or before each point
    rc, yc = r[k_of], y[k_of]  # inputs held over each communication interval
    inputs = np.zeros(n_comm, dtype=[("time", np.float64), ("r", np.float64), ("y", np.float64)])
    inputs["time"], inputs["r"], inputs["y"] = t_comm, rc, yc
    res = simulate_fmu(str(path), start_time=0.0, stop_time=float(t_comm[-1] + h),
                       output_interval=h, step_size=h, input=inputs, output=["u"],
                       fmi_type="CoSimulation", apply_default_start_values=False)  # fmt: skip
    # the runtime controller at every sample, from the inputs of its communication interval
    rt = RuntimeController(ctrl, u_min=u_min, u_max=u_max, nan_policy="hold")
    n_samples = math.ceil((t_comm[-1] + h) / ts - 1e-6)
    j_of = np.minimum(np.floor(np.arange(n_samples) * ts / h + 1e-6).astype(int), n_comm - 1)
    u_rt = np.array([rt.step(float(rc[j]), float(yc[j])) for j in j_of])
    # FMPy records u after each step at t + h: the last sample before it
    t_out = np.asarray(res["time"])[1:]
    last = np.ceil(t_out / ts - 1e-6).astype(int) - 1
    u_fmu = np.asarray(res["u"])[1:]
    keep = (last >= 0) & (last < n_samples)
    diff = float(np.max(np.abs(u_fmu[keep] - u_rt[last[keep]]))) if np.any(keep) else math.inf
    saturated = int(np.sum((u_rt <= u_min) | (u_rt >= u_max)))
    held = int(np.sum(~np.isfinite(rc) | ~np.isfinite(yc)))
    return FMUVerification(problems=problems, steps=int(keep.sum()), max_abs_diff=diff,
                           saturated=saturated, held=held)  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class FMUExport:
    """What ``aodi export --fmu`` produced.

    Attributes
    ----------
    path : Path
        The ``.fmu`` file.
    version : int
        The FMI version (2 or 3).
    export : ExportResult
        The controller, the sampled-data verdict and the C (as ``aodi export``).
    at_ts, at_non_integer : FMUVerification
        FMPy's validation and the simulation against the runtime controller with a
        communication step of ``Ts`` and of ``2.5 Ts``.
    """

    path: Path
    version: int
    export: ExportResult
    at_ts: FMUVerification
    at_non_integer: FMUVerification


#: The non-integer communication step (in samples) of the built-in verification.
NON_INTEGER_RATIO = 2.5


def export_fmu(
    design: AODIDesign | Controller | System,
    G: System,
    ts: float,
    folder: Path,
    *,
    version: FMIVersion = 2,
    prefix: str = "aodi_ctrl",
    u_min: float = -math.inf,
    u_max: float = math.inf,
    method: Method | None = None,
    computation_delay: bool = False,
) -> FMUExport:
    """Discretise, judge and generate as :func:`~aodi.deploy.export.export`, then build
    ``folder/PREFIX.fmu`` and verify it with FMPy.

    Parameters
    ----------
    design : AODIDesign, Controller or System
        The continuous design, or any rational controller ``u = K [r; y]``.
    G : System
        The true plant (for the sampled-data verdict).
    ts : float
        The sample time (s).
    folder : Path
        Where the FMU is written.
    version : {2, 3}, optional
        The FMI version.
    prefix : str, optional
        The model identifier (a C identifier).
    u_min, u_max : float, optional
        Output limits.
    method : {"imc", "tustin", "zoh"}, optional
        The discretisation.
    computation_delay : bool, optional
        One sample of computation delay.

    Returns
    -------
    FMUExport
        The file, the export's verdicts and FMPy's verification.

    Raises
    ------
    ModelError
        For an FMI version other than 2 or 3, a bad Ts, limits or prefix.
    CompilerError
        Without a C compiler.
    """
    if version not in FMI_VERSIONS:
        raise ModelError(f"FMI version {version!r} is not supported: give 2 or 3")
    if compiler() is None:
        raise CompilerError(
            "the FMU's binary needs a C compiler: install gcc (or set CC) and retry"
        )
    res = export(design, G, ts, prefix=prefix, u_min=u_min, u_max=u_max, method=method,
                 computation_delay=computation_delay)  # fmt: skip
    files = fmu_sources(res.controller, prefix=prefix, version=version, u_min=u_min, u_max=u_max)
    with tempfile.TemporaryDirectory() as tmp:  # written whole, then moved into place
        built = build_fmu(files, Path(tmp) / f"{prefix}.fmu", prefix=prefix, version=version)
        checks = [verify_fmu(built, res.controller, u_min=u_min, u_max=u_max, ratio=ratio)
                  for ratio in (1.0, NON_INTEGER_RATIO)]  # fmt: skip
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{prefix}.fmu"
        path.write_bytes(built.read_bytes())
    return FMUExport(path=path, version=version, export=res, at_ts=checks[0],
                     at_non_integer=checks[1])  # fmt: skip
