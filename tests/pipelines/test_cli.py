"""The barntwin command as a user runs it: run a selection through Dagster, then query in SQL."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
EXE = Path(sys.executable).with_name("barntwin")

pytestmark = pytest.mark.slow


def _cli(*args, home: Path, check=True) -> subprocess.CompletedProcess:
    env = {**os.environ, "DAGSTER_HOME": str(home), "COLUMNS": "200"}
    out = subprocess.run([str(EXE), *args], capture_output=True, text=True, cwd=REPO, env=env, timeout=600,
                         check=False)
    if check and out.returncode != 0:
        raise AssertionError(f"barntwin {' '.join(args)} -> {out.returncode}\n{out.stdout}\n{out.stderr}")
    return out


def test_run_selection_then_sql(tmp_path, short_config):
    home = tmp_path / "home"
    home.mkdir()
    (home / "dagster.yaml").write_text((REPO / ".dagster_home" / "dagster.yaml").read_text())
    out = _cli("run", "--config", str(short_config), "--select", "*weather_daily", home=home)
    assert "weather_daily" in out.stdout and "ccll_daily" not in out.stdout
    # the run was recorded in DAGSTER_HOME (shared by CLI and UI)
    assert any((home / "storage").rglob("*.db")) or (home / "history").exists()

    kstore = tmp_path / "kstore.duckdb"
    csv = _cli("sql", "--kstore", str(kstore), "--csv", "SELECT count(*) AS n FROM weather_daily", home=home)
    assert csv.stdout.strip().splitlines() == ["n", "365"]

    refused = _cli("sql", "--kstore", str(kstore), "DELETE FROM weather_daily", home=home, check=False)
    assert refused.returncode == 3 and "refused" in refused.stderr
    again = _cli("sql", "--kstore", str(kstore), "--csv", "SELECT count(*) AS n FROM weather_daily", home=home)
    assert again.stdout.strip().splitlines()[-1] == "365"


def test_run_rejects_bad_config_naming_the_key(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("ccll:\n  n_context: 12\n")
    out = _cli("run", "--config", str(cfg), home=tmp_path, check=False)
    assert out.returncode == 2 and "ccll.n_context" in out.stderr


def test_run_with_user_weather_file_missing(tmp_path):
    out = _cli("run", "--weather", str(tmp_path / "nope.csv"), home=tmp_path, check=False)
    assert out.returncode == 2 and "nope.csv" in out.stderr


def test_run_rejects_bad_episode_key_before_running(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("episode:\n  run:\n    n_dayz: 3\n")
    out = _cli("run", "--config", str(cfg), home=tmp_path, check=False)
    assert out.returncode == 2 and "n_dayz" in out.stderr


def test_preset_paper_sets_the_horizon_of_a_named_job_run(tmp_path, short_config):
    import dagster as dg
    import yaml

    cfg = yaml.safe_load(short_config.read_text())
    del cfg["episode"]["run"]["n_days"]   # the preset fills what the file leaves unset
    path = tmp_path / "no_horizon.yaml"
    path.write_text(yaml.safe_dump(cfg))
    home = tmp_path / "home"
    out = _cli("run", "--config", str(path), "--preset", "paper", "--select", "sarg_reference", home=home)
    # the SARG reference has one row per day of the paper's 1000-day horizon
    assert "preset paper, 1000 days" in out.stdout and "row_count=1000," in out.stdout, out.stdout
    with dg.DagsterInstance.from_config(str(home)) as inst:
        assert [r.job_name for r in inst.get_runs()] == ["main_job"]   # not __ephemeral_asset_job__
    bad = _cli("run", "--preset", "papr", home=home, check=False)
    assert bad.returncode == 2 and "unknown preset 'papr'; use one of demo, paper" in bad.stderr


def test_simulate_from_the_console_exits_0_and_prices_the_mpc(tmp_path):
    """The console entry point of a command that returns a table (simulate): rc 0, the trace
    written; an unknown price scenario is refused with rc 2 naming the known ones."""
    out = tmp_path / "trace.csv"
    res = _cli("simulate", "--start", "2018-07-10", "--days", "1", "--controller", "b0", "--prices", "subsidised",
               "--out", str(out), home=tmp_path)
    assert out.exists() and "simulated 1 d" in res.stdout
    bad = _cli("simulate", "--days", "1", "--prices", "cheap", home=tmp_path, check=False)
    assert bad.returncode == 2 and all(n in bad.stderr for n in ("eu", "cost", "subsidised"))


def test_simulate_learns_the_barn_and_finds_a_fan_fault(tmp_path):
    """`simulate --uncertainty seed=0 --fault fan=0.5@...`: the trace carries the estimates with
    their sd beside the plant's true factors (the fan factor halved from the fault on), and the
    fault alarm names the fans within 2 hours of it; a malformed fault is refused with rc 2
    naming the option (the other options' refusals: tests/pipelines/test_simulate_twin.py)."""
    import pandas as pd

    out = tmp_path / "trace.csv"
    _cli("simulate", "--start", "2018-07-10", "--days", "2", "--controller", "mpc", "--uncertainty", "seed=0",
         "--fault", "fan=0.5@2018-07-11T08:00", "--out", str(out), home=tmp_path)
    d = pd.read_csv(out, parse_dates=["time_utc"])
    for c in ("est_f_fan_capacity", "est_sd_f_fan_capacity", "est_f_herd", "plant_f_fan_capacity", "plant_f_herd",
              "fault_alarm", "fault_reason"):
        assert c in d.columns, c
    t_fault = pd.Timestamp("2018-07-11T08:00", tz="UTC")
    before, after = d[d.time_utc < t_fault], d[d.time_utc >= t_fault]
    assert before.fault_alarm.sum() == 0
    assert after.plant_f_fan_capacity.iloc[0] == pytest.approx(0.5 * before.plant_f_fan_capacity.iloc[-1], rel=1e-5)
    first = after[after.fault_alarm == 1].time_utc.min()
    assert first - t_fault <= pd.Timedelta(hours=2) and "fans" in after[after.fault_alarm == 1].fault_reason.iloc[0]
    res = _cli("simulate", "--days", "1", "--fault", "fan=2@2018-07-11T08:00", home=tmp_path, check=False)
    assert res.returncode == 2 and "--fault" in res.stderr and "fraction" in res.stderr, res.stderr
