"""A campaign file: an analysis file plus ``[uncertain.NAME]`` tables and a ``[campaign]`` table.

Format (beside the analysis file's tables, see ``aodi analyze --help``)::

    [campaign]                 # optional; the command line overrides these
    samples = 1000
    seed = 0
    chunk = 50                 # samples per task and per Parquet part
    noise = false              # also the RMS of e for the coloured output noise 0.1/(s+0.1)

    [uncertain.gain]           # one table per parameter; its name is the table's column
    uniform = [229.0, 687.0]   # or normal = {mean = 1.0, std = 0.1}, loguniform = [lo, hi],
                               # or values = [a, b, c] (each equally likely)
    [uncertain.pole_re]
    target = "poles[1].re"     # what it changes (default: the name itself)
    uniform = [-20.0, -10.0]

Targets for a plant given by coefficients or roots: ``gain``, ``delay``,
``num[i]``, ``den[i]``, ``zeros[i]``/``poles[i]`` (a real root), and
``poles[i].re``/``poles[i].im`` (a complex root given as ``[re, im]``; its
conjugate entry follows). For a plant factory (``factory = "module:function"``)
the targets are the function's parameters and ``delay``.

Sample ``i`` draws its parameters, in file order, from the generator seeded
by ``numpy.random.SeedSequence(seed).spawn(samples)[i]`` (that is
``SeedSequence(seed, spawn_key=(i,))``): the table does not depend on the
chunk size, the number of workers, or the order in which chunks finish.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..config import Analysis, AnalysisConfig, PlantSpec, _flatten, _read_toml, parse_config
from ..errors import AodiError, ConfigError
from ..plants import factory_parameters
from ..signals import time_grid
from ..system import System

__all__ = ["CampaignOptions", "CampaignSpec", "Uncertain", "load_campaign", "parse_campaign"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


class _Normal(_Strict):
    mean: float
    std: Annotated[float, Field(gt=0)]


class Uncertain(_Strict):
    """One uncertain parameter: its target and one distribution.

    Attributes
    ----------
    target : str or None
        What it changes (default: the table's name).
    uniform, loguniform : [float, float] or None
        ``[lo, hi]``.
    normal : {mean, std} or None
        A normal distribution.
    values : list of float or None
        Equally likely values.
    """

    target: str | None = None
    uniform: Annotated[list[float], Field(min_length=2, max_length=2)] | None = None
    loguniform: Annotated[list[float], Field(min_length=2, max_length=2)] | None = None
    normal: _Normal | None = None
    values: Annotated[list[float], Field(min_length=1)] | None = None

    @model_validator(mode="after")
    def _one(self) -> Uncertain:
        given = [k for k in ("uniform", "loguniform", "normal", "values") if getattr(self, k)]
        if len(given) != 1:
            raise ValueError("give exactly one distribution: uniform, loguniform, normal or values")
        for key in ("uniform", "loguniform"):
            pair = getattr(self, key)
            if pair is not None and not (math.isfinite(pair[0]) and math.isfinite(pair[1])):
                raise ValueError(f"{key} bounds must be finite")
            if pair is not None and pair[0] > pair[1]:
                raise ValueError(f"{key} = [lo, hi] needs lo <= hi, got {pair}")
        if self.loguniform is not None and self.loguniform[0] <= 0:
            raise ValueError("loguniform bounds must be > 0")
        return self

    def draw(self, rng: np.random.Generator) -> float:
        """One value.

        Parameters
        ----------
        rng : numpy.random.Generator
            The sample's generator.

        Returns
        -------
        float
            The value.
        """
        if self.uniform is not None:
            return float(rng.uniform(self.uniform[0], self.uniform[1]))
        if self.loguniform is not None:
            lo, hi = (math.log(v) for v in self.loguniform)
            return float(math.exp(rng.uniform(lo, hi)))
        if self.normal is not None:
            return float(rng.normal(self.normal.mean, self.normal.std))
        assert self.values is not None
        return float(self.values[int(rng.integers(len(self.values)))])


class CampaignOptions(_Strict):
    """The ``[campaign]`` table.

    Attributes
    ----------
    samples : int
        Number of samples.
    seed : int
        The root seed.
    chunk : int
        Samples per task and per Parquet part.
    noise : bool
        Also the RMS error for the coloured output noise.
    """

    samples: Annotated[int, Field(ge=1)] = 1000
    seed: Annotated[int, Field(ge=0)] = 0
    chunk: Annotated[int, Field(ge=1)] = 50
    noise: bool = False


_TARGET = re.compile(r"^(num|den|zeros|poles)\[(\d+)\](?:\.(re|im))?$")


@dataclass(frozen=True, kw_only=True)
class CampaignSpec:
    """A campaign file validated and resolved once: the analysis, the uncertain parameters, the
    options.

    Every worker receives this object; nothing is validated or resolved again per chunk
    or per sample.

    Attributes
    ----------
    source : str
        The file.
    analysis : Analysis
        The analysis file's tables (without ``uncertain`` and ``campaign``), validated
        and resolved: the nominal plant, the design (Gp given, identified or fitted
        once), the simulation settings and the limits, which every worker applies.
    uncertain : mapping of str to Uncertain
        The parameters, in file order.
    options : CampaignOptions
        Samples, seed, chunk size, noise.
    """

    source: str
    analysis: Analysis
    uncertain: Mapping[str, Uncertain]
    options: CampaignOptions

    @property
    def config(self) -> AnalysisConfig:
        """The analysis file's tables, validated."""
        return self.analysis.config

    def with_options(self, **changes: Any) -> CampaignSpec:
        """A copy with some options replaced (None values are ignored).

        Parameters
        ----------
        **changes
            ``samples``, ``seed``, ``chunk``, ``noise``.

        Returns
        -------
        CampaignSpec
            The copy.

        Raises
        ------
        ConfigError
            For a value that does not fit the ``[campaign]`` schema.
        """
        data = {**self.options.model_dump(), **{k: v for k, v in changes.items() if v is not None}}
        try:
            options = CampaignOptions.model_validate(data)
        except ValidationError as exc:
            raise ConfigError(f"{self.source}: campaign.{_flatten(exc)}") from None
        return replace(self, options=options)

    def digest(self) -> str:
        """A hash of everything that decides the table (not the chunk size).

        Returns
        -------
        str
            Hex SHA-256.
        """
        text = json.dumps(
            {"analysis": self.analysis.config.model_dump(mode="json"),
             "uncertain": {k: v.model_dump() for k, v in self.uncertain.items()},
             "samples": self.options.samples, "seed": self.options.seed,
             "noise": self.options.noise}, sort_keys=True, default=str)  # fmt: skip
        return hashlib.sha256(text.encode()).hexdigest()

    def parameters(self, i: int) -> dict[str, float]:
        """Sample *i*'s parameters (see the module docstring for the seeding).

        Parameters
        ----------
        i : int
            The sample's index.

        Returns
        -------
        dict of str to float
            One value per uncertain parameter, in file order.
        """
        rng = np.random.default_rng(np.random.SeedSequence(self.options.seed, spawn_key=(i,)))
        return {name: u.draw(rng) for name, u in self.uncertain.items()}

    def plant_spec(self, values: Mapping[str, float]) -> PlantSpec:
        """The ``[plant]`` table with *values* applied, as a typed specification.

        Parameters
        ----------
        values : mapping of str to float
            Parameter values.

        Returns
        -------
        PlantSpec
            The plant's specification.
        """
        spec = self.analysis.config.plant
        for name, value in values.items():
            spec = _apply(spec, self.uncertain[name].target or name, value)
        return spec

    def plant(self, values: Mapping[str, float]) -> System:
        """The plant for *values*.

        Parameters
        ----------
        values : mapping of str to float
            A value for each uncertain parameter (a sample's, or the nominal).

        Returns
        -------
        System
            The plant, built as ``aodi analyze`` builds the ``[plant]`` table.
        """
        return self.plant_spec(values).build_plant()


def _apply(spec: PlantSpec, target: str, value: float) -> PlantSpec:
    """*spec* with *target* set to *value* (see the module docstring)."""
    if target in ("delay", "gain"):
        return spec.model_copy(update={target: value})
    if spec.factory is not None:
        return spec.model_copy(update={"parameters": {**(spec.parameters or {}), target: value}})
    m = _TARGET.match(target)
    if m is None:
        raise ConfigError(
            f"unknown uncertain target {target!r}: use gain, delay, num[i], den[i], "
            "zeros[i], poles[i], poles[i].re or poles[i].im"
        )
    key, idx, part = m.group(1), int(m.group(2)), m.group(3)
    items = getattr(spec, key)
    if not isinstance(items, list) or idx >= len(items):
        raise ConfigError(f"uncertain target {target!r}: the plant has no {key}[{idx}]")
    items = list(items)
    old = items[idx]
    if part is None:
        items[idx] = value
        return spec.model_copy(update={key: items})
    if not isinstance(old, list):
        raise ConfigError(f"uncertain target {target!r}: {key}[{idx}] is real; use {key}[{idx}]")
    new = [value, old[1]] if part == "re" else [old[0], value]
    conj = [old[0], -old[1]]
    for j, other in enumerate(items):  # the conjugate entry follows
        if j != idx and other == conj:
            items[j] = [new[0], -new[1]]
            break
    items[idx] = new
    return spec.model_copy(update={key: items})


def _check_targets(spec: CampaignSpec) -> None:
    plant = spec.analysis.config.plant
    if plant.factory is not None:
        names = set(factory_parameters(plant.factory))
        for name, u in spec.uncertain.items():
            if (u.target or name) not in names:
                raise ConfigError(
                    f"{spec.source}: uncertain.{name}: the plant factory has no parameter "
                    f"{u.target or name!r}; it takes {', '.join(sorted(names))}"
                )
    nominal = {n: u.draw(np.random.default_rng(0)) for n, u in spec.uncertain.items()}
    spec.plant_spec(nominal)  # raises ConfigError for a target that does not exist


def load_campaign(path: str | Path) -> CampaignSpec:
    """Read and validate a campaign file; the analysis part is validated as ``aodi analyze`` does.

    Parameters
    ----------
    path : str or Path
        The campaign file (TOML: the analysis tables, ``[campaign]``,
        ``[uncertain.NAME]``).

    Returns
    -------
    CampaignSpec
        The specification, with relative data paths resolved from the file's folder.

    Raises
    ------
    ConfigError
        For a file that cannot be read or parsed, or anything that does not fit: one
        line naming the key.
    """
    return parse_campaign(_read_toml(path), str(path), str(Path(path).resolve().parent))


def parse_campaign(
    data: Mapping[str, Any], source: str = "campaign", base: str = "."
) -> CampaignSpec:
    """Validate and resolve a parsed campaign document (relative data paths from *base*).

    Parameters
    ----------
    data : mapping
        The file's tables (the analysis tables, ``uncertain`` and ``campaign``).
    source : str, optional
        Where it came from (for messages).
    base : str, optional
        The folder relative data paths are read from.

    Returns
    -------
    CampaignSpec
        The specification.

    Raises
    ------
    ConfigError
        For anything that does not fit: one line naming the key.
    """
    data = dict(data)
    raw_uncertain = data.pop("uncertain", None)
    raw_options = data.pop("campaign", {})
    if not isinstance(raw_uncertain, dict) or not raw_uncertain:
        raise ConfigError(f"{source}: a campaign needs [uncertain.NAME] tables (at least one)")
    analysis = parse_config(data, source, base)
    try:
        with analysis.limits.applied():  # the file's limits hold for every sample, here too
            time_grid(analysis.simulation.t_final, analysis.simulation.dt)  # refused up front
    except AodiError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    uncertain = {}
    for name, table in raw_uncertain.items():
        try:
            uncertain[str(name)] = Uncertain.model_validate(table)
        except ValidationError as exc:
            msg = _flatten(exc)
            where = f"uncertain.{name}: " if msg.startswith("file: ") else f"uncertain.{name}."
            raise ConfigError(f"{source}: {where}{msg.removeprefix('file: ')}") from None
    try:
        options = CampaignOptions.model_validate(raw_options)
    except ValidationError as exc:
        raise ConfigError(f"{source}: campaign.{_flatten(exc)}") from None
    spec = CampaignSpec(source=source, analysis=analysis, uncertain=uncertain, options=options)
    try:
        _check_targets(spec)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    except Exception as exc:  # a factory that fails to import or to build
        raise ConfigError(f"{source}: {' '.join(str(exc).split())}") from None
    return spec
