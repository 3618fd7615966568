"""Episode assets: the SARG reference paths and the 1000-day single episode streamed to SS-KStore."""

import os
import sys
import time

import dagster as dg
import pandas as pd

from assets._common import KSTORE_POOL, gate, log_lineage, md_table
from models.episode import default_growth, run_episode
from models.episode.checks import ALL_CHECKS as COUPLING_CHECKS
from models.guidance.sarg import sarg_reference as build_sarg_reference
from pipelines.resources import TwinResource
from pipelines.settings import episode_config, episode_run_id, stage_fingerprints
from warehouse.episode_records import episode_frames
from warehouse.stream import EpisodeStream

GROUP_EPISODE = "episode"


class _Progress:
    """Episode progress: a Dagster log line at most every ``every_s`` seconds (and on the last
    day), and a progress bar on the terminal when one is attached (``barntwin run``)."""

    def __init__(self, log, every_s: float = 15.0):
        self.log, self.every_s, self.t_last = log, every_s, 0.0
        self.bar = None
        if sys.stderr.isatty() and os.environ.get("BARNTWIN_PROGRESS", "1") != "0":
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeRemainingColumn,
            )

            self.bar = Progress(TextColumn("episode"), BarColumn(), MofNCompleteColumn(), TextColumn("days"),
                                TimeRemainingColumn(), TextColumn("{task.fields[info]}"), transient=False)
            self.task = None

    def __call__(self, day: int, n_days: int, steps_per_s: float, comfort_pct: float) -> None:
        now = time.monotonic()
        if self.bar is not None:
            if self.task is None:
                self.bar.start()
                self.task = self.bar.add_task("episode", total=n_days, info="")
            self.bar.update(self.task, completed=day,
                            info=f"{steps_per_s:,.0f} steps/s, comfort {comfort_pct:.1f} %")
            if day == n_days:
                self.bar.stop()
        if day == n_days or now - self.t_last >= self.every_s:
            self.t_last = now
            self.log.info(f"episode day {day} of {n_days}: {steps_per_s:,.0f} steps/s, "
                          f"comfort so far {comfort_pct:.1f} %")


@dg.asset(group_name=GROUP_EPISODE, pool=KSTORE_POOL, kinds={"pandas"})
def sarg_reference(context: dg.AssetExecutionContext, twin: TwinResource) -> dg.Output[pd.DataFrame]:
    """Reference growth-diet paths under a thermoneutral indoor climate, split into phases P1..P5."""
    s = twin.settings()
    cfg = episode_config(s)
    ref = build_sarg_reference(default_growth(cfg), cfg.n_days)
    log_lineage(context, twin, {"herd_config": str(s.episode.herd_config)}, len(ref),
                details={"n_days": cfg.n_days})
    phases = ref.groupby("phase")["day"].agg(["min", "max"]).reset_index()
    return dg.Output(
        ref,
        metadata={
            "days": len(ref),
            "bw_ref_final_kg": float(ref["bw_ref_kg"].iloc[-1]),
            "adg_ref_max_kg": float(ref["adg_ref_kg"].max()),
            "phases": md_table(phases),
        },
    )


@dg.asset(group_name=GROUP_EPISODE, pool=KSTORE_POOL, kinds={"duckdb"})
def single_episode(
    context: dg.AssetExecutionContext,
    twin: TwinResource,
    weather_5min: pd.DataFrame,
    ccll_daily: pd.DataFrame,
    sarg_reference: pd.DataFrame,
) -> dg.Output[dict]:
    """The coupled run (MPC every 5 min, growth + guidance daily) streamed into ss_step / ss_day.

    Restarted after a crash with the same config, it resumes from the last daily checkpoint.
    """
    s = twin.settings()
    cfg = episode_config(s)
    run_id = episode_run_id(cfg)
    stream = EpisodeStream(twin.kstore(), run_id, scenario=cfg.scenario, config_hash=cfg.config_hash(),
                           seed=cfg.seed, n_days=cfg.n_days, flush_days=s.episode.flush_days,
                           meta={"dagster_run_id": context.run.run_id})
    resume = stream.open()
    if resume.days_done:
        context.log.info(f"resuming episode {run_id} after day {resume.days_done}")
    if resume.days_done < cfg.n_days:
        try:
            out = run_episode(weather_5min, ccll_daily, sarg_reference, cfg, on_day=stream.add_day,
                              resume=resume.state if resume.days_done else None,
                              progress=_Progress(context.log))
        except Exception:
            stream.mark_failed()
            raise
        wall_s, sps = out.wall_s, out.steps_per_s
    else:
        wall_s, sps = 0.0, float("nan")
    log_lineage(context, twin, {"weather_5min_slots": len(weather_5min), "ccll_days": len(ccll_daily),
                                "sarg_days": len(sarg_reference)}, stream.days_done * cfg.steps_per_day,
                details={"episode_run_id": run_id, "resumed_after_day": resume.days_done,
                         "stage_fingerprint": stage_fingerprints(s)["episode"]})
    summary = {"episode_run_id": run_id, "scenario": cfg.scenario, "n_days": cfg.n_days,
               "days_done": stream.days_done, "resumed_after_day": resume.days_done,
               "config_hash": cfg.config_hash(), "wall_s": wall_s, "steps_per_s": sps}
    return dg.Output(summary, metadata={k: v for k, v in summary.items() if not pd.isna(v)})


def _check_spec(name: str) -> dg.AssetCheckSpec:
    doc = " ".join((COUPLING_CHECKS[name].__doc__ or name).split())
    return dg.AssetCheckSpec(name=f"coupling_{name}", asset="single_episode", blocking=True, description=doc)


@dg.multi_asset_check(specs=[_check_spec(n) for n in COUPLING_CHECKS], ins={"single_episode": dg.AssetIn("single_episode")})
def coupling_checks(context: dg.AssetCheckExecutionContext, twin: TwinResource, single_episode: dict):
    """The episode's coupling checks (models.episode.checks) on one read of its records."""
    steps, days = episode_frames(twin.kstore(), single_episode["episode_run_id"])
    for name, fn in COUPLING_CHECKS.items():
        passed, details = fn(steps, days)
        yield gate(context, twin, dg.AssetCheckResult(
            asset_key=dg.AssetKey("single_episode"), check_name=f"coupling_{name}", passed=bool(passed),
            metadata={"details": dg.MetadataValue.json(details)}))


EPISODE_CHECKS = [coupling_checks]
