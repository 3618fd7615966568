"""Grid events: peak-hour load shedding and scheduled outages, with an optional back-up generator.

During an event the barn has no grid power for its fans, pad pumps and lights; a generator, if
there is one, supplies them up to its capacity (each electric actuator capped at the same
fraction of its full power), burning diesel. The gas heater keeps running (its blower's power is
not modelled). Iranian farms have been asked off the grid from 12:00 to 16:00 in summer (a
request made to farms running pumps; applying it to barns is a scenario).

Text form (``barntwin simulate --grid``, ``EpisodeConfig.grid``): comma-separated items
``shed=12-16`` (local hours, every day of ``months``), ``months=6-9`` (default June-September),
``outage=2018-07-12T13:00/3h`` (local start and hours; repeatable), ``generator_kw=30``.
Key form (a run's partition key, :func:`grid_key`): the same items without ``=``, ``:`` and
``/``, joined by ``_``: ``shed12-16_months6-9_outage2018-07-12T1300-3h_generatorkw30``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from models.climate.axes import U_NAMES
from models.engine.plant import Plant

#: diesel burnt per kWh of electricity by a small back-up set near full load, l/kWh (the
#: 0.25-0.35 l/kWh of manufacturers' fuel tables for 20-100 kVA diesel generating sets)
DIESEL_L_PER_KWH = 0.30
#: the actuators that need electricity (the heater burns gas)
ELECTRIC = ("u_vent", "u_cool", "u_light")
_OUTAGE = re.compile(r"^(?P<start>\d{4}-\d{2}-\d{2}T\d{2}:\d{2})/(?P<hours>\d+(\.\d+)?)h$")
_OUTAGE_KEY = re.compile(r"^(?P<d>\d{4}-\d{2}-\d{2})T(?P<hh>\d{2})(?P<mm>\d{2})-(?P<hours>\d+(\.\d+)?)h$")
_DEFAULT_MONTHS = (6, 9)


@dataclass(frozen=True)
class GridEvents:
    """Shedding window ``shed_h`` (local start, end hour) in ``months``, outages as (local
    start, hours), and the back-up generator's capacity, kW (0: none)."""

    shed_h: tuple[float, float] | None = None
    months: tuple[int, int] = _DEFAULT_MONTHS
    outages: tuple[tuple[pd.Timestamp, float], ...] = field(default_factory=tuple)
    generator_kw: float = 0.0

    def __post_init__(self) -> None:
        if self.shed_h is not None and not (0 <= self.shed_h[0] < 24 and 0 < self.shed_h[1] <= 24):
            raise ValueError(f"grid: shed hours {self.shed_h} outside 0-24")
        if not (1 <= self.months[0] <= 12 and 1 <= self.months[1] <= 12):
            raise ValueError(f"grid: months {self.months} outside 1-12")
        if self.generator_kw < 0:
            raise ValueError("grid: generator_kw must be >= 0")

    def off_grid(self, local_times: pd.DatetimeIndex) -> np.ndarray:
        """True where a step (its local start time, tz-naive) has no grid power."""
        t = pd.DatetimeIndex(local_times)
        off = np.zeros(len(t), bool)
        if self.shed_h is not None:
            h = t.hour + t.minute / 60.0
            m0, m1 = self.months
            in_months = (t.month >= m0) & (t.month <= m1) if m0 <= m1 else (t.month >= m0) | (t.month <= m1)
            off |= np.asarray(in_months & (h >= self.shed_h[0]) & (h < self.shed_h[1]))
        for start, hours in self.outages:
            off |= np.asarray((t >= start) & (t < start + pd.Timedelta(hours=hours)))
        return off

    def limits(self, local_times: pd.DatetimeIndex, spec) -> np.ndarray:
        """(K, 5) largest fraction of capacity per actuator (U_NAMES order): 1 on grid; on
        generator power fans, pads and lights at generator_kw over their full electric power."""
        off = self.off_grid(local_times)
        frac = min(1.0, self.generator_kw / electric_kw(spec)) if self.generator_kw > 0 else 0.0
        lim = np.ones((len(off), len(U_NAMES)))
        for name in ELECTRIC:
            lim[off, U_NAMES.index(name)] = frac
        return lim


    def text(self) -> str:
        """The canonical text form (parse_grid(e.text()) == e; default months left out)."""
        items = []
        if self.shed_h is not None:
            items.append(f"shed={self.shed_h[0]:g}-{self.shed_h[1]:g}")
            if self.months != _DEFAULT_MONTHS:
                items.append(f"months={self.months[0]}-{self.months[1]}")
        items += [f"outage={t:%Y-%m-%dT%H:%M}/{h:g}h" for t, h in self.outages]
        if self.generator_kw > 0:
            items.append(f"generator_kw={self.generator_kw:g}")
        return ",".join(items)


def grid_plant(spec, dt_s: float, events: GridEvents | None,
               local_times: pd.DatetimeIndex) -> tuple[Plant, np.ndarray]:
    """The plant of ``spec`` under the events' power limits, step k at ``local_times[k]`` (local,
    tz-naive), and the off-grid flag of each step; events None: no limit, no step off grid."""
    if events is None:
        return Plant(spec, dt_s), np.zeros(len(local_times), bool)
    lim = events.limits(local_times, spec)
    return Plant(spec, dt_s, power_limit=lambda k, _h: lim[k]), events.off_grid(local_times)


def grid_key(text: str | None) -> str:
    """The key form (module docstring) of a grid text; '' for none."""
    ev = parse_grid(text)
    if ev is None:
        return ""
    return "_".join(i.replace("=", "").replace("generator_kw", "generatorkw").replace(":", "").replace("/", "-")
                    for i in ev.text().split(","))


def grid_from_key(key: str) -> str:
    """The canonical grid text of a key form (grid_key); ValueError naming a bad item."""
    items = []
    for it in (p for p in key.split("_") if p):
        m = re.match(r"^(shed|months|outage|generatorkw)(.+)$", it)
        if m is None:
            raise ValueError(f"grid key item {it!r}: use shedA-B, monthsA-B, outageYYYY-MM-DDTHHMM-Nh, generatorkwN")
        name, val = m.groups()
        if name == "outage":
            o = _OUTAGE_KEY.match(val)
            if o is None:
                raise ValueError(f"grid key item {it!r}: use outageYYYY-MM-DDTHHMM-Nh")
            val = f"{o['d']}T{o['hh']}:{o['mm']}/{o['hours']}h"
        items.append(f"{'generator_kw' if name == 'generatorkw' else name}={val}")
    return parse_grid(",".join(items)).text()


def electric_kw(spec) -> float:
    """Full electric power of fans, pad pumps and lights, kW (fans at their specific fan power)."""
    fans = spec.fans.capacity_m3h / 1000.0 * spec.fans.sfp_w_per_1000m3h / 1000.0
    return fans + spec.cooler.pump_kw + spec.lights.power_w / 1000.0


def parse_grid(text: str | None) -> GridEvents | None:
    """The text form (module docstring) -> GridEvents; None, '' or 'none' -> None. ValueError
    naming the item for a bad one."""
    if not text or not text.strip() or text.strip() == "none":
        return None
    kw: dict = {"outages": []}
    for item in (p.strip() for p in text.split(",") if p.strip()):
        key, sep, val = item.partition("=")
        try:
            if not sep:
                raise ValueError("not key=value")
            if key == "shed":
                a, b = val.split("-")
                kw["shed_h"] = (float(a), float(b))
            elif key == "months":
                a, b = val.split("-")
                kw["months"] = (int(a), int(b))
            elif key == "outage":
                m = _OUTAGE.match(val)
                if m is None:
                    raise ValueError("use YYYY-MM-DDTHH:MM/Nh (local time)")
                kw["outages"].append((pd.Timestamp(m["start"]), float(m["hours"])))
            elif key == "generator_kw":
                kw["generator_kw"] = float(val)
            else:
                raise ValueError("unknown key; use shed, months, outage, generator_kw")
        except ValueError as e:
            raise ValueError(f"grid item {item!r}: {e}") from None
    kw["outages"] = tuple(kw["outages"])
    return GridEvents(**kw)
