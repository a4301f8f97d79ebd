"""``configs/optimize_pose.yaml`` -> a validated :class:`PoseOptConfig` (pydantic).

Every failure is a :class:`~zmpjax.config.ConfigError` with a one-line message
``<file>: <key path>: <problem>; <what is allowed>``, raised before anything is traced.
Numbers are finite (``.nan``/``.inf`` are refused); the keys that become parameters of
the exact verification (``verify.impulse_max.<controller>``, ``verify.resolution``,
``verify.sim_time``, ``com_heights``, ``correlation.com_height``) are checked against
the ranges :mod:`zmpjax.scenarios.four_link_max_impulse` declares for them, so a value
it would refuse 20 s into the run is refused at load, naming the key in the file.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from zmpjax.config import ConfigError, read_yaml
from zmpjax.optimize import constraints as cons

Controller = Literal["mfc", "atr"]
SurrogateName = Literal["linear", "rollout", "capture"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class JointLimits(_Strict):
    """Relative joint-angle limits [rad], ankle, knee, hip, shoulder."""

    lower: tuple[float, float, float, float] = tuple(cons.JOINT_LIMITS[0].tolist())
    upper: tuple[float, float, float, float] = tuple(cons.JOINT_LIMITS[1].tolist())

    @model_validator(mode="after")
    def _ordered(self):
        if not all(lo < hi for lo, hi in zip(self.lower, self.upper, strict=True)):
            raise ValueError("every lower limit must be below its upper limit")
        return self


class Verify(_Strict):
    """Exact bisection settings: upper end per controller [kg m/s], resolution [kg m/s], time [s]."""

    impulse_max: dict[Controller, float] = Field(
        default_factory=lambda: {"mfc": 40.0, "atr": 100.0}
    )
    resolution: float = Field(0.02, gt=0.0, le=1.0)
    sim_time: float = Field(2.0, ge=0.1, le=20.0)


class Correlation(_Strict):
    """Surrogate-vs-exact rank correlation study over random admissible poses."""

    n_poses: int = Field(24, ge=5, le=500)
    com_height: float = Field(0.7, ge=0.55, le=0.85)
    surrogates: list[SurrogateName] = Field(
        default_factory=lambda: ["linear", "rollout", "capture"]
    )


class PoseOptConfig(_Strict):
    """The whole pose-optimisation run (see configs/optimize_pose.yaml for the meaning of each key)."""

    controllers: list[Controller] = Field(default_factory=lambda: ["mfc", "atr"], min_length=1)
    com_heights: list[float] = Field(default_factory=lambda: [0.6, 0.7, 0.8], min_length=1)
    surrogate: dict[Controller, SurrogateName] = Field(
        default_factory=lambda: {"mfc": "linear", "atr": "capture"}
    )
    n_starts: int = Field(4, ge=1, le=64)
    seed: int = Field(0, ge=0)
    n_iter: int = Field(400, ge=1, le=20000)
    learning_rate: float = Field(0.03, gt=0.0, le=1.0)
    penalty_weight: float = Field(1000.0, gt=0.0)
    rollout_impulse: float = Field(5.0, gt=0.0, le=100.0)
    joint_limits: JointLimits = Field(default_factory=JointLimits)
    verify: Verify = Field(default_factory=Verify)
    correlation: Correlation | None = Field(default_factory=Correlation)

    @model_validator(mode="after")
    def _consistent(self):
        for h in self.com_heights:
            if not 0.55 <= h <= 0.85:
                raise ValueError(f"com_heights: {h} outside [0.55, 0.85] m")
        for c in self.controllers:
            if c not in self.verify.impulse_max:
                raise ValueError(f"verify.impulse_max has no entry for controller {c!r}")
            if c not in self.surrogate:
                raise ValueError(f"surrogate has no entry for controller {c!r}")
        return self

    @property
    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.joint_limits.lower), np.array(self.joint_limits.upper)


def _message(path: str, err: ValidationError) -> str:
    e = err.errors()[0]
    where = ".".join(str(k) for k in e["loc"]) or "(top level)"
    if e["type"] == "extra_forbidden":
        model = PoseOptConfig
        for k in e["loc"][:-1]:
            field = model.model_fields.get(str(k))
            ann = getattr(field, "annotation", None)
            model = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else model
        allowed = list(model.model_fields)
        close = difflib.get_close_matches(str(e["loc"][-1]), allowed, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return f"{path}: {where}: unknown key{hint}; allowed: {', '.join(allowed)}"
    if e["type"] == "value_error":  # a model validator's own message names its keys
        prefix = "" if not e["loc"] else f"{where}: "
        return f"{path}: {prefix}{e['ctx']['error']}"
    msg = e["msg"]
    got = "" if e["type"] == "missing" else f" (got {e.get('input')!r})"
    return f"{path}: {where}: {msg[0].lower() + msg[1:]}{got}"


def scenario_keys(cfg: PoseOptConfig) -> list[tuple[str, str, float]]:
    """(key path in the file, four_link_max_impulse column, value) of every setting that
    becomes a parameter of the exact verification."""
    keys = [
        (f"verify.impulse_max.{c}", "impulse_max", v) for c, v in cfg.verify.impulse_max.items()
    ]
    keys += [
        ("verify.resolution", "resolution", cfg.verify.resolution),
        ("verify.sim_time", "sim_time", cfg.verify.sim_time),
    ]
    keys += [(f"com_heights.{i}", "com_height", h) for i, h in enumerate(cfg.com_heights)]
    if cfg.correlation is not None:
        keys.append(("correlation.com_height", "com_height", cfg.correlation.com_height))
    return keys


def check_scenario_ranges(cfg: PoseOptConfig, path: str) -> None:
    """ConfigError naming the key in the file where a verification setting is outside the
    range :mod:`~zmpjax.scenarios.four_link_max_impulse` declares for its column."""
    from zmpjax.scenarios import four_link_max_impulse as mi

    declared = {p.name: p for p in mi.SCENARIO.params}
    for key, column, value in scenario_keys(cfg):
        try:
            declared[column].check_values(np.atleast_1d(value), key)
        except ValueError as err:
            raise ConfigError(f"{path}: {err}") from None
    for c, top in cfg.verify.impulse_max.items():
        if top <= cfg.verify.resolution:
            raise ConfigError(
                f"{path}: verify.impulse_max.{c} = {top:g} is out of range; allowed: above "
                f"verify.resolution = {cfg.verify.resolution:g} kg m/s (the bisection's step)"
            )


def load_pose_config(path: str | Path) -> PoseOptConfig:
    """Read and validate a pose-optimisation YAML file (empty file: all defaults)."""
    data = read_yaml(path) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    try:
        cfg = PoseOptConfig.model_validate(data)
    except ValidationError as err:
        raise ConfigError(_message(str(path), err)) from None
    check_scenario_ranges(cfg, str(path))
    return cfg
