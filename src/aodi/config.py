"""The TOML file read by ``aodi analyze``, validated with pydantic.

Format (every table and key is listed; unknown keys are errors)::

    [plant]              # the true, or assumed, plant G
    num = [458.0]        # numerator, descending powers of s
    den = [1.0, 31.0, 259.0, 229.0]
    delay = 0.0          # input delay in seconds, exact (optional, default 0)

    [primary]            # the primary model Gp (minimum phase, stable, no delay)
    num = [1.76]
    den = [1.0, 0.8761]

    [filter]             # Q = 1/(eps s + 1)^N
    eps = 0.1
    N = 1                # optional; default the relative degree of Gp

    [simulation]         # optional: the responses reported
    t_final = 20.0       # seconds
    dt = 0.001           # step; must divide the plant delay
    reference_start = 1.0

Instead of ``num``/``den`` a model may be given as ``zeros``, ``poles`` and
``gain`` (``gain * prod(s - z) / prod(s - p)``; complex roots as
``[re, im]`` pairs).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .controller import AODIDesign
from .errors import AodiError, ConfigError
from .models import TransferFunction
from .signals import DEFAULT_DT

__all__ = ["AnalysisConfig", "load_config"]

Root = float | Annotated[list[float], Field(min_length=2, max_length=2)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class ModelSpec(_Strict):
    """A transfer function, by coefficients or by zeros, poles and gain."""

    num: list[float] | None = None
    den: list[float] | None = None
    zeros: list[Root] | None = None
    poles: list[Root] | None = None
    gain: float | None = None

    @model_validator(mode="after")
    def _one_form(self) -> ModelSpec:
        coeff = self.num is not None or self.den is not None
        zpk = self.zeros is not None or self.poles is not None or self.gain is not None
        if coeff and zpk:
            raise ValueError("give either num/den or zeros/poles/gain, not both")
        if coeff and (self.num is None or self.den is None):
            raise ValueError("give both num and den")
        if zpk and (self.poles is None or self.gain is None):
            raise ValueError("give poles and gain (zeros default to none)")
        if not coeff and not zpk:
            raise ValueError("give num and den (or zeros, poles and gain)")
        return self

    def build(self, delay: float = 0.0) -> TransferFunction:
        if self.num is not None and self.den is not None:
            return TransferFunction(self.num, self.den, delay)
        assert self.poles is not None and self.gain is not None
        return TransferFunction.from_zpk(
            [_root(z) for z in self.zeros or []], [_root(p) for p in self.poles], self.gain, delay
        )


def _root(value: float | list[float]) -> complex:
    return complex(value) if isinstance(value, float | int) else complex(value[0], value[1])


class PlantSpec(ModelSpec):
    """The true (or assumed) plant, with an optional exact input delay."""

    delay: float = 0.0


class FilterSpec(_Strict):
    """``Q = 1/(eps s + 1)^N``."""

    eps: float = Field(gt=0.0, allow_inf_nan=False)
    N: int | None = Field(default=None, ge=1)


class SimulationSpec(_Strict):
    """The time responses reported by ``aodi analyze``."""

    t_final: float = Field(default=20.0, gt=0.0, allow_inf_nan=False)
    dt: float = Field(default=DEFAULT_DT, gt=0.0, allow_inf_nan=False)
    reference_start: float = Field(default=1.0, ge=0.0, allow_inf_nan=False)


class AnalysisConfig(_Strict):
    """The whole file."""

    plant: PlantSpec
    primary: ModelSpec
    filter: FilterSpec
    simulation: SimulationSpec = SimulationSpec()

    def plant_model(self) -> TransferFunction:
        return self.plant.build(self.plant.delay)

    def design(self) -> AODIDesign:
        return AODIDesign.from_eps(self.primary.build(), self.filter.eps, self.filter.N)


def _flatten(exc: ValidationError) -> str:
    err = exc.errors()[0]
    where = ".".join(str(p) for p in err["loc"]) or "file"
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        msg = "unknown key (see 'aodi analyze --help' for the format)"
    more = f" (and {len(exc.errors()) - 1} more problems)" if len(exc.errors()) > 1 else ""
    return f"{where}: {msg}{more}"


def parse_config(data: dict[str, Any], source: str = "config") -> AnalysisConfig:
    """Validate a parsed TOML document; raise ConfigError with one line on failure."""
    try:
        cfg = AnalysisConfig.model_validate(data)
        cfg.plant_model()
        cfg.design()
    except ValidationError as exc:
        raise ConfigError(f"{source}: {_flatten(exc)}") from None
    except AodiError as exc:
        raise ConfigError(f"{source}: {exc}") from exc
    return cfg


def load_config(path: str | Path) -> AnalysisConfig:
    """Read and validate an analysis file (see the module docstring for the format)."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: no such file; give the path of a TOML analysis file")
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: malformed TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{p}: not a text file") from None
    return parse_config(data, str(p))
