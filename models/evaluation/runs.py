"""One scenario run of a study: its key, its episode config, its SARG reference and its records.

A study (the evaluation, a sweep over sites and seeds) is a set of independent runs; each is
named by a :class:`RunKey` (scenario, seed, start, days, warm-up, herd entry, price scenario and,
when set, uncertainty and grid events) and computes the same KPI row as the evaluation table, so
the runs can be executed anywhere and aggregated later.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass

import pandas as pd

from models.control.prices import SCENARIO_NAMES, canonical_name
from models.engine.grid import grid_from_key, grid_key, parse_grid
from models.engine.uncertainty import SENSOR_BIAS_MAX
from models.episode import EpisodeConfig, reference_growth
from models.episode.config import (
    UNCERTAINTY_PRESETS,
    UNCERTAINTY_SOURCES,
    parse_uncertainty,
    uncertainty_fields,
)
from models.episode.loop import growth_args
from models.evaluation.scenarios import SCENARIOS, relative_cost, run_one, scenario_configs
from models.evaluation.table import event_row, scenario_row
from models.evaluation.windows import window_base_config
from models.guidance.sarg import sarg_reference

#: herd entries of a run: the configured entry (calves) or mid-fattening (the window runs)
HERDS = ("entry", "mid")
_KEY = re.compile(r"^(?P<scenario>[A-Za-z0-9_-]+)\.s(?P<seed>\d+)\.(?P<start>\d{4}-\d{2}-\d{2})\."
                  r"(?P<days>\d+)d\.w(?P<warmup>\d+)\.(?P<herd>[a-z]+)(?:\.(?P<prices>[a-z0-9-]+))?"
                  r"(?:\.u-(?P<uncertainty>[a-z_]+))?(?:\.g-(?P<grid>[A-Za-z0-9_.-]+))?$")


@dataclass(frozen=True, order=True)
class RunKey:
    """A scenario run: ``scenario`` (models.evaluation.scenarios.SCENARIOS), ``seed``, the first
    run day ``start`` (local date), ``days`` run (warm-up included), ``warmup`` days run but not
    scored, ``herd`` entry ('entry' or 'mid'), ``prices`` (a price scenario of config/prices.yaml),
    ``uncertainty`` (models.episode.config.parse_uncertainty: 'uncertain', 'none', 'forecast+sensor';
    '' = the base config's fields) and ``grid`` (models.engine.grid text form; '' = the base
    config's). The key carries uncertainty and grid only when they are set, so older keys keep
    their meaning."""

    scenario: str
    seed: int
    start: str
    days: int
    warmup: int = 0
    herd: str = "entry"
    prices: str = "eu"
    uncertainty: str = ""
    grid: str = ""

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise ValueError(f"run: unknown scenario {self.scenario!r}; known: {', '.join(SCENARIOS)}")
        if self.herd not in HERDS:
            raise ValueError(f"run: herd must be one of {HERDS}, got {self.herd!r}")
        object.__setattr__(self, "prices", canonical_name(self.prices))
        if self.prices not in SCENARIO_NAMES:
            raise ValueError(f"run: unknown price scenario {self.prices!r}; known: {', '.join(SCENARIO_NAMES)}")
        if not 0 <= self.warmup < self.days:
            raise ValueError(f"run: need 0 <= warmup ({self.warmup}) < days ({self.days})")
        pd.Timestamp(self.start)
        if self.uncertainty:
            object.__setattr__(self, "uncertainty", parse_uncertainty(self.uncertainty))
        if self.grid and self.grid != "none":
            ev = parse_grid(self.grid)
            object.__setattr__(self, "grid", "none" if ev is None else ev.text())

    @property
    def key(self) -> str:
        """The partition key, e.g. ``B3.s0.2016-03-01.1000d.w0.entry.eu`` or
        ``B3.s1.2018-07-01.21d.w7.mid.eu.u-uncertain.g-shed12-16`` (uncertainty sources joined by
        '_': ``u-forecast_sensor``)."""
        k = f"{self.scenario}.s{self.seed}.{self.start}.{self.days}d.w{self.warmup}.{self.herd}.{self.prices}"
        if self.uncertainty:
            k += f".u-{self.uncertainty.replace('+', '_')}"
        if self.grid:
            k += f".g-{grid_key(self.grid) or 'none'}"
        return k

    @property
    def cost(self) -> float:
        """Expected wall time in B3 days (days run x the scenario's relative cost): the longest
        runs start first, so that the last one does not run alone at the end of a study."""
        return self.days * relative_cost(self.scenario)

    @classmethod
    def parse(cls, key: str) -> RunKey:
        m = _KEY.match(key)
        if m is None:
            raise ValueError(f"run key {key!r} is not SCENARIO.sSEED.YYYY-MM-DD.NNNd.wNN.HERD[.PRICES]"
                             "[.u-UNCERTAINTY][.g-GRID]")
        g = m.groupdict()
        grid = g["grid"] or ""
        return cls(g["scenario"], int(g["seed"]), g["start"], int(g["days"]), int(g["warmup"]), g["herd"],
                   g["prices"] or "eu", g["uncertainty"] or "",
                   grid if grid in ("", "none") else grid_from_key(grid))

    def config(self, base: EpisodeConfig) -> EpisodeConfig:
        """The run's EpisodeConfig: the base with the scenario's fields, seed, start and days (and
        the mid-fattening herd for 'mid'; the uncertainty and grid of the key where set)."""
        b = window_base_config(base) if self.herd == "mid" else base
        upd = {"seed": self.seed, "start_date": self.start, "n_days": self.days, "prices": self.prices,
               **(uncertainty_fields(self.uncertainty) if self.uncertainty else {})}
        if self.grid:
            upd["grid"] = None if self.grid == "none" else self.grid
        b = b.model_copy(update=upd)
        return scenario_configs(EpisodeConfig(**b.model_dump()), [self.scenario])[self.scenario]


def reference_key(cfg: EpisodeConfig) -> str:
    """The key of a run's SARG reference (sha256, 16 hex): the growth model's arguments
    (models.episode.loop.growth_args) and the days; runs of a study that differ only in their
    controller, prices, uncertainty or grid events share it."""
    g, n_head, seed = growth_args(cfg)
    text = json.dumps({"growth": g, "n_head": n_head, "seed": seed, "days": cfg.n_days}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


#: SARG references built in this process, by reference_key (a worker of a study keeps them)
_REFERENCES: dict[str, pd.DataFrame] = {}
_REFERENCES_MAX = 8


def reference_for(cfg: EpisodeConfig) -> pd.DataFrame:
    """The SARG reference of a run's herd over its days (thermoneutral growth of the same model),
    built once per reference_key in this process (a copy is returned)."""
    key = reference_key(cfg)
    ref = _REFERENCES.get(key)
    if ref is None:
        ref = sarg_reference(reference_growth(cfg), cfg.n_days)
        if len(_REFERENCES) >= _REFERENCES_MAX:
            _REFERENCES.pop(next(iter(_REFERENCES)))
        _REFERENCES[key] = ref
    return ref.copy()


@dataclass
class RunRecords:
    """What one run leaves: the KPI row (models.evaluation.table.scenario_row), the scored day
    records and the scored step records (scenarios.STEP_COLUMNS)."""

    row: dict
    days: pd.DataFrame
    steps: pd.DataFrame


def uncertainty_columns(cfg: EpisodeConfig, record: dict) -> dict:
    """The uncertainty of a run for its row: its name (models.episode.config.parse_uncertainty),
    forecast, mismatch magnitude, the drawn plant/predictor factors (``plant_f_*``, 1 where off)
    and sensor biases (``sensor_bias_*``, 0 where off)."""
    on = [n for n, f in UNCERTAINTY_SOURCES.items() if all(getattr(cfg, k) == v for k, v in f.items())]
    partial = [n for n, f in UNCERTAINTY_SOURCES.items()
               if n not in on and any(getattr(cfg, k) != UNCERTAINTY_PRESETS["none"][k] for k in f)]
    name = parse_uncertainty(",".join(on)) if on and not partial else ("none" if not partial else "custom")
    out = {"uncertainty": name, "forecast": cfg.forecast, "plant_mismatch": cfg.plant_mismatch}
    out |= {f"plant_f_{k}": float(v) for k, v in (record.get("plant_factors") or {}).items()}
    bias = record.get("sensor_bias") or {}
    out |= {f"sensor_bias_{k}": float(bias.get(k, 0.0)) for k in SENSOR_BIAS_MAX}
    return out


def run_scenario(weather_5min: pd.DataFrame, ccll_daily: pd.DataFrame | None, run: RunKey,
                 base: EpisodeConfig, sarg_ref: pd.DataFrame | None = None, spec=None) -> RunRecords:
    """Run one scenario on the site's 5-minute weather and contexts in the barn ``spec`` (a
    BarnSpec; default the default barn); its KPI row and records."""
    cfg = run.config(base)
    ref = sarg_ref if sarg_ref is not None else reference_for(cfg)
    _, steps, days, meta = run_one(run.scenario, weather_5min, ccll_daily, ref, cfg, run.warmup, spec)
    days.attrs.update(meta)
    row = scenario_row(run.scenario, steps, days, ref, cfg.n_head, spec, prices=cfg.prices, grid=cfg.grid,
                       start_date=cfg.start_date)
    row.update(uncertainty_columns(cfg, meta.get("uncertainty") or {}))
    row.update(event_row(steps, cfg.grid, cfg.start_date, cfg.dt_s))
    return RunRecords(row, days, steps)
