"""`barntwin evaluate`: baselines B0-B3 and the B3 ablations on identical weather -> table,
report and figures.

Runs the weather chain of the assets on the embedded default record (models/weather/pipeline.py;
no Dagster, no KStore), then every scenario over the full horizon and/or the named 14-day
windows (and the 120-day summer run) at each seed and grid scenario, and writes
``DIR/evaluation.csv`` (one row per scenario, seed and grid scenario), ``DIR/evaluation_summary.csv``
(mean and standard deviation over seeds, the ablation verdicts), ``DIR/report.md`` and
``DIR/figures/*.png``; prints the comparison beside the source paper's figures.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import pandas as pd
import typer

REPO = Path(__file__).resolve().parents[2]
#: the files the evaluation writes in its --out folder (figures/ and per-window tables beside them)
REPORT_FILES = ["evaluation.csv", "evaluation_prices.csv", "evaluation_summary.csv", "windows.csv", "report.md"]
DEFAULT_WEATHER = REPO / "data" / "weather" / "qazvin_40731_synop_3h_2015-2024.csv.gz"
#: printed columns and their short headers (the CSV keeps the full names)
MAIN_COLUMNS = {"scenario": "scenario", "seed": "seed", "grid": "grid", "comfort_pct": "comfort %", "outdoor_comfort_pct": "outdoor %",
                "violation_kh": "viol K h", "growth_accuracy_pct": "growth %", "bw_rmse_kg": "RMSE kg",
                "energy_kwh_head_day": "kWh/head-d", "energy_saving_vs_base_pct": "vs B0 %",
                "feed_performance_pct": "feed %", "n_changes": "changes", "n_sudden": "sudden",
                "n_reversals": "reversals", "reversals_per_day": "rev/d", "n_reversals_in_dwell": "rev in dwell",
                "wear_eur": "wear EUR", "conflict_pct": "conflict %", "safety_pct": "safety %"}


def prepare_inputs(weather_path: Path = DEFAULT_WEATHER, settings=None) -> dict:
    """The weather chain of the assets (models/weather/pipeline.py) on one file: weather_5min,
    weather_daily, ccll_daily (contexts fitted on every day of the record) and the settings."""
    from assets.settings import chain_params, load_settings
    from models.weather import pipeline as wp

    s = settings or load_settings()
    out = wp.chain([weather_path], chain_params(s), s.ccll.n_contexts, s.ccll.features, s.ccll.seed)
    return {"weather_5min": out["weather_5min"], "weather_daily": out["weather_daily"],
            "ccll_daily": out["ccll_daily"], "settings": s}


def base_config(settings, days: int | None):
    """The episode config of the settings (the single_episode asset's), with ``days`` as the
    horizon when given."""
    from assets.settings import episode_config

    cfg = episode_config(settings)
    return cfg if days is None else cfg.model_copy(update={"n_days": int(days)})


def _parse_window(window: str | None) -> tuple[bool, list[str]]:
    """None -> (full run, no windows); 'all' -> the five windows; 'full,peak_heat' -> both."""
    from models.evaluation.windows import SUMMER_NAME, WINDOW_NAMES

    if window is None:
        return True, []
    full, names = False, []
    for p in (x.strip() for x in window.split(",") if x.strip()):
        if p == "full":
            full = True
        elif p == "all":
            names += [*WINDOW_NAMES, SUMMER_NAME]
        elif p in WINDOW_NAMES or p == SUMMER_NAME:
            names.append(p)
        else:
            raise typer.BadParameter(f"--window: unknown {p!r}; use full, all, {', '.join(WINDOW_NAMES)} "
                                     f"or {SUMMER_NAME}")
    return full, list(dict.fromkeys(names))


def print_evaluation(table: pd.DataFrame, focus: str = "B3") -> None:
    """The evaluation table and the comparison with the source paper's figures, on the terminal."""
    from rich.console import Console
    from rich.table import Table

    from models.evaluation.paper import compare_with_paper
    from models.evaluation.report import _fmt

    con = Console(width=max(Console().width, 150))
    t = Table(title="Evaluation (fixed band 10-20 degC, THI <= 74, RH 40-80 %)")
    cols = [c for c in MAIN_COLUMNS if c in table.columns]
    for c in cols:
        t.add_column(MAIN_COLUMNS[c], justify="left" if c in ("scenario", "grid") else "right")
    for _, r in table.iterrows():
        t.add_row(*[_fmt(r[c]) for c in cols])
    con.print(t)
    if focus in set(table["scenario"]):
        cmp_ = compare_with_paper(table, focus)
        p = Table(title=f"Beside the source paper's figures ({focus})")
        for c in ("metric", "paper", f"ours_{focus}", "definition_match"):
            p.add_column(c)
        for _, r in cmp_.iterrows():
            p.add_row(str(r["metric"]), _fmt(r["paper"]), _fmt(r[f"ours_{focus}"]), str(r["definition_match"]))
        con.print(p)
        con.print("Why each definition matches or not: report.md, docs/metrics.md")


def _progress(what: str):
    def cb(run, done, total):
        typer.echo(f"  {what} {run.partition}: {'ok' if run.success else 'FAILED'} [{done}/{total}]")
    return cb


def _parse_plan(s, seeds: str | None, grid: str | None, uncertainty: str | None) -> dict:
    """The seeds (window and full runs), grid scenarios and uncertainty of an evaluation: the
    flags where given (--seeds sets both seed lists), else the settings' evaluation section."""
    from models.episode.config import parse_uncertainty
    from models.evaluation.study import parse_grids, parse_seeds

    ev = s.evaluation
    try:
        w_seeds = parse_seeds(seeds if seeds is not None else ev.seeds)
        f_seeds = parse_seeds(seeds if seeds is not None else ev.full_seeds)
        grids = parse_grids(grid if grid is not None else ev.grid)
        unc = parse_uncertainty(uncertainty if uncertainty is not None else ev.uncertainty)
    except ValueError as e:
        raise typer.BadParameter(str(e)) from None
    return {"seeds": w_seeds, "full_seeds": f_seeds, "grids": grids, "uncertainty": unc}


def _period_runs(cfg, names: list[str], prices: list[str], plan: dict, full: bool, wins: dict) -> dict:
    """{period: its runs}: 'full' (the full-horizon seeds) and each window (window seeds)."""
    from models.evaluation.study import evaluation_runs, window_runs

    kw = {"uncertainty": plan["uncertainty"], "grids": plan["grids"]}
    out = {"full": evaluation_runs(cfg, names, prices, plan["full_seeds"], **kw)} if full else {}
    for wn, w in wins.items():
        out[wn] = window_runs(cfg, w, names, prices, plan["seeds"], **kw)
    return out


def _period_tables(study, periods: dict) -> pd.DataFrame:
    """Every run's row (every price scenario) with its ``period``, from the runs' segments."""
    from models.evaluation.study import study_table
    from models.evaluation.table import TABLE_COLUMNS
    from warehouse import segments

    parts = []
    for name, runs in periods.items():
        t = study_table(segments.read_rows(study.root / "runs", sites=["default"], runs=[r.key for r in runs]), runs)
        t.insert(min(len(TABLE_COLUMNS), t.shape[1]), "period", name)
        parts.append(t)
    return pd.concat(parts, ignore_index=True)


def _estimate_figures(study, periods: dict, prices: str, focus: str, out: Path) -> dict:
    """{name: path} of the focus scenario's parameter errors per seed in each period with an
    estimator (no grid events, the main price scenario)."""
    from models.evaluation.figures import estimate_errors
    from warehouse import segments

    figs = {}
    for name, runs in periods.items():
        mine = [r for r in runs if r.scenario == focus and r.prices == prices and r.grid in ("", "none")]
        days = {r.seed: segments.read_part(study.root / "runs", "default", r.key, "days") for r in mine}
        days = {s: d for s, d in days.items() if "est_f_fan_capacity" in d and d["est_f_fan_capacity"].notna().any()}
        if days:
            figs[f"estimate_errors_{name}"] = estimate_errors(days, out / f"estimate_errors_{name}.png",
                                                             f"({focus}, {name})")
    return figs


def _reference_rows(allrows: pd.DataFrame, period: str, prices: str | None, seed: int) -> pd.DataFrame:
    """One row per scenario of a period (first seed, no grid events; one price scenario or all)."""
    sel = (allrows["period"] == period) & (allrows["seed"] == seed) & (allrows["grid"].fillna("none") == "none")
    if prices is not None:
        sel &= allrows["price_scenario"] == prices
    return allrows[sel].drop(columns="period").reset_index(drop=True)


def evaluate_command(
    days: Annotated[int | None, typer.Option(help="horizon of the full run in days (default: config episode.run.n_days, 1000)")] = None,
    out: Annotated[Path, typer.Option(help="output folder for evaluation.csv, report.md and figures/")] = Path("var/evaluation"),
    window: Annotated[str | None, typer.Option(help="named windows instead of the full run: all (the five 14-day windows and the 120-day summer run), or peak_heat, typical_heat, peak_cold, typical_cold, shoulder, summer (comma list; add 'full' to run the full horizon too)")] = None,
    scenarios: Annotated[str | None, typer.Option(help="comma list of B0, B1, B2, B3, B3-no_ccll, ... or 'baselines' / 'ablations' (default: all)")] = None,
    workers: Annotated[int, typer.Option(min=1, max=16, help="scenario runs side by side (processes)")] = 2,
    executor: Annotated[str, typer.Option(help="in_process, pool, multiprocess or celery (docs/scale.md)")] = "pool",
    kstore: Annotated[Path | None, typer.Option(help="KStore DuckDB file (site registry; default from config)")] = None,
    config: Annotated[Path | None, typer.Option(help="YAML config (default config/default.yaml)")] = None,
    prices: Annotated[str | None, typer.Option(help="price scenarios of config/prices.yaml the baselines run at, comma list of eu, iran, iran-subsidised, iran-2022-shock (cost, subsidised: former names; default: config evaluation.prices); the ablations run at the first")] = None,
    seeds: Annotated[str | None, typer.Option(help="seeds of every run, comma list, e.g. 0,1,2 (default: config evaluation.seeds for the windows, evaluation.full_seeds for the full run)")] = None,
    grid: Annotated[str | None, typer.Option(help="grid scenarios: 'none' and grid events, e.g. none,shed=12-16 (';' between several; default: config evaluation.grid); each runs only where it takes grid power away")] = None,
    uncertainty: Annotated[str | None, typer.Option(help="uncertain, none or a comma list of forecast, mismatch, sensor (default: config evaluation.uncertainty)")] = None,
    barn: Annotated[Path | None, typer.Option(help="barn file (barn YAML or IFC) of every run (default: config barn, else config/barn_default.yaml)")] = None,
) -> pd.DataFrame:
    """Run the baselines and ablations on the same weather and herd at each seed as scenario_run
    partitions (an interrupted evaluation resumes); write the table (one row per scenario, seed
    and grid scenario), the summary over seeds, the Markdown report and the figures; print the
    table beside the source paper's figures."""
    import json

    import dagster as dg

    from assets.outputs import (
        check_folder_output,
        check_run_paths,
        refuse_as_parameter,
        run_inputs,
        write_csv,
    )
    from assets.settings import ConfigError, barn_spec, load_settings
    from models.control.prices import parse_prices
    from models.evaluation.figures import make_figures
    from models.evaluation.report import write_report
    from models.evaluation.runs import reference_for
    from models.evaluation.scenarios import parse_scenarios
    from models.evaluation.study import seed_summary
    from models.evaluation.windows import (
        SUMMER_NAME,
        pick_windows,
        summer_window,
        window_herd_note,
        windows_table,
    )
    from pipelines.commands.dates import check_covered
    from pipelines.runner import cli_tags, ensure_dagster_home
    from pipelines.studies import EXECUTORS, Study, default_site

    if days is not None and days < 1:
        raise typer.BadParameter("--days must be at least 1")
    if executor not in EXECUTORS:
        raise typer.BadParameter(f"--executor must be one of {', '.join(EXECUTORS)}")
    try:
        names = parse_scenarios(scenarios)
        price_names = parse_prices(prices) if prices is not None else None
    except ValueError as e:
        raise typer.BadParameter(str(e)) from None
    full, wnames = _parse_window(window)
    out = Path(out) if Path(out).is_absolute() else Path.cwd() / out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    overrides = {"storage": {"kstore_path": str(kstore.resolve())}} if kstore else {}
    if barn is not None:
        overrides["barn"] = str(barn.resolve())
    s = load_settings(config, overrides)
    refuse_as_parameter(check_run_paths, s, config, {"--kstore": kstore})
    refuse_as_parameter(check_folder_output, "--out", out, REPORT_FILES, run_inputs(s, config))
    try:
        barn_spec(s)
    except ConfigError as e:
        raise typer.BadParameter(str(e)) from None
    plan = _parse_plan(s, seeds, grid, uncertainty)
    config_path = str(config.resolve()) if config else ""
    cfg = base_config(s, days)
    price_names = price_names or parse_prices(s.evaluation.prices)
    if prices is not None:
        cfg = cfg.model_copy(update={"prices": price_names[0]})
    ensure_dagster_home()
    study = Study(s, dg.DagsterInstance.get(), config_path, json.dumps(overrides), executor, workers, cli_tags())
    study.prepare_sites([default_site(s)], _progress("site"))
    wd, ccll = study.site_frame("default", "weather_daily"), study.site_frame("default", "ccll_daily")
    if full:
        check_covered(wd["date"], cfg.start_date, cfg.n_days, "episode.run.start_date")
    typer.echo(f"inputs: {len(wd)} days, {ccll['context_id'].nunique()} CCLL contexts [{time.perf_counter() - t0:.1f} s]")
    picked = pick_windows(wd) if set(wnames) - {SUMMER_NAME} else {}
    wins = {wn: (summer_window(wd) if wn == SUMMER_NAME else picked[wn]) for wn in wnames}
    periods = _period_runs(cfg, names, price_names, plan, full, wins)
    runs = [r for rs in periods.values() for r in rs]
    typer.echo(f"{len(runs)} scenario runs ({'full ' + str(cfg.n_days) + ' d, ' if full else ''}"
               f"{len(wnames)} windows; seeds {plan['seeds'] if wnames else plan['full_seeds']}, uncertainty "
               f"{plan['uncertainty']}, grid {' | '.join(plan['grids'])}); fresh segments are reused")
    res = study.run("default", runs, cfg, _progress("run"))
    if not all(r.success for r in res):
        raise typer.Exit(1)
    focus = "B3" if "B3" in names else names[-1]
    first_period = next(iter(periods))
    seed0 = periods[first_period][0].seed
    notes = [(f"{'horizon ' + str(cfg.n_days) + ' d from ' + cfg.start_date if full else 'named windows only'}, "
              f"{cfg.n_head} head, seeds {', '.join(map(str, plan['full_seeds'] if full else plan['seeds']))}, "
              f"uncertainty {plan['uncertainty']} (docs/episode.md \"Uncertainty\"); weather: {DEFAULT_WEATHER.name} "
              "(embedded Qazvin WMO 40731 record)"),
             ("growth reference: the SARG thermoneutral reference path of the same growth model "
              "(not independent: growth accuracy measures the climate's cost to growth)"),
             "energy: HVAC final energy (fan + heater fuel + pad pump); lights (fixed schedule) apart",
             (f"tables and figures of single runs: seed {seed0}, no grid events; the spread over seeds and the "
             "grid scenario in their own sections (evaluation_summary.csv)")]
    allrows = _period_tables(study, periods)
    wtab = windows_table(wins) if wnames else None
    wtables = {wn: _reference_rows(allrows, wn, cfg.prices, seed0).assign(window=wn) for wn in wnames}
    if wnames:
        write_csv(wtab, out / "windows.csv")
        for wn in wnames:
            write_csv(allrows[(allrows["period"] == wn) & (allrows["price_scenario"] == cfg.prices)],
                      out / f"evaluation_{wn}.csv")
        notes.append(window_herd_note(cfg))
    at_base = allrows["price_scenario"] == cfg.prices
    main = allrows[at_base & ((allrows["period"] == "full") if full else True)].reset_index(drop=True)
    write_csv(main, out / "evaluation.csv")
    first_money = _reference_rows(allrows, first_period, None, seed0)
    write_csv(first_money, out / "evaluation_prices.csv")
    summary = seed_summary(allrows)
    write_csv(summary, out / "evaluation_summary.csv")
    first = periods[first_period]
    base_runs = [r for r in first if r.prices == cfg.prices and r.seed == seed0 and r.grid in ("", "none")]
    results = study.results("default", base_runs, {focus, "B0"})
    ref = reference_for(first[0].config(cfg))
    shown = first_money[first_money["price_scenario"] == cfg.prices].reset_index(drop=True)
    figures = make_figures(results, shown, ref, out / "figures", wd, ccll, focus=focus, n_head=cfg.n_head,
                           money=first_money)
    figures.update(_estimate_figures(study, periods, cfg.prices, focus, out / "figures"))
    notes.append(f"prices: the main table at '{cfg.prices}' (config/prices.yaml); the baselines also at "
                 f"{', '.join(p for p in price_names if p != cfg.prices) or 'no other scenario'}")
    report = write_report(shown, figures, out, notes=notes, windows=wtab, window_tables=wtables, focus=focus,
                          main_heading="Scenarios (full run)" if full else f"Scenarios (window {wnames[0]})",
                          money=first_money, summary=summary)
    print_evaluation(shown, focus)
    typer.echo(f"wrote {out / 'evaluation.csv'} ({len(main)} rows: scenario x seed x grid, prices {cfg.prices}), "
               f"{out / 'evaluation_summary.csv'} (mean and sd over seeds), {out / 'evaluation_prices.csv'} (every "
               f"price scenario), {report} and {len(figures)} figures [{time.perf_counter() - t0:.1f} s]")
    return main
