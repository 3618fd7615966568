"""The barn in force (``--barn FILE`` on run, simulate, evaluate and sweep; the config field
``barn``) reaches every run, is fingerprinted in the run key and the lineage, and is refused in
one line when it cannot be read.

The physical expectations are signs of the energy balance of a ventilated barn: with half the
fan capacity the same heat leaves with half the air, so the barn runs warmer on a hot day and its
CO2 excess over outdoors is higher; with three times the envelope UA a barn of calves loses more
heat on a cold day and its thermostat heats more.
"""

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from assets.barn import BARN_RANGES, barn_figures, out_of_range
from assets.settings import (
    ConfigError,
    barn_path,
    barn_spec,
    episode_config,
    episode_run_id,
    load_settings,
    run_config_hash,
    stage_fingerprints,
)
from models.barn_ifc import load_barn
from models.climate.spec import default_barn, default_barn_path, load_barn_spec
from warehouse.kstore import KStore

REPO = Path(__file__).resolve().parents[2]
EXE = Path(sys.executable).with_name("barntwin")


def _barn(folder: Path, name: str, edit=None) -> Path:
    """A copy of the default barn YAML (byte for byte, or with ``edit(doc['barn'])`` applied)."""
    path = folder / f"{name}.yaml"
    if edit is None:
        path.write_bytes(default_barn_path().read_bytes())
        return path
    doc = yaml.safe_load(default_barn_path().read_text())
    edit(doc["barn"])
    path.write_text(yaml.safe_dump(doc))
    return path


def _half_fans(b: dict) -> None:
    b["fans"]["capacity_m3h"] /= 2.0


def _triple_ua(b: dict) -> None:
    for part in b["envelope"]:
        part["u_w_m2k"] *= 3.0


def _settings(tmp_path: Path, barn: Path | None = None):
    over = {"storage": {"kstore_path": str(tmp_path / "k.duckdb"), "artefact_dir": str(tmp_path / "a")}}
    return load_settings(None, over | ({"barn": str(barn)} if barn else {}))


# ---- the barn in force and the run key ---------------------------------------------------------

def test_load_barn_reads_yaml_and_hands_ifc_to_the_importer(tmp_path, monkeypatch):
    assert load_barn(default_barn_path()) == load_barn_spec(default_barn_path())
    import models.barn_ifc

    seen = []
    monkeypatch.setattr(models.barn_ifc, "barn_spec_from_ifc", lambda p: seen.append(p) or default_barn())
    ifc = tmp_path / "Barn.IFC"
    assert load_barn(ifc) == default_barn() and seen == [ifc]


def test_the_default_barn_and_the_config_field(tmp_path):
    s = _settings(tmp_path)
    assert s.barn is None and barn_path(s) == default_barn_path() and barn_spec(s) == default_barn()
    # a relative config path is relative to the project root, like every configured path
    rel = load_settings(None, {"barn": "config/barn_default.yaml"})
    assert barn_path(rel) == REPO / "config" / "barn_default.yaml"
    cfg = tmp_path / "c.yaml"
    half = _barn(tmp_path, "half", _half_fans)
    cfg.write_text(yaml.safe_dump({"barn": str(half)}))
    assert barn_spec(load_settings(cfg)).fans.capacity_m3h == default_barn().fans.capacity_m3h / 2


def test_the_run_key_hashes_the_content_of_the_barn_in_force(tmp_path):
    default, copy = _settings(tmp_path), _settings(tmp_path, _barn(tmp_path, "copy"))
    half = _settings(tmp_path, _barn(tmp_path, "half", _half_fans))
    cfg = episode_config(default)
    frames = {"weather_5min": pd.DataFrame({"temp_c": [1.0, 2.0]})}
    # the same bytes elsewhere are the same barn: the cached run is the same run
    assert run_config_hash(copy, cfg) == run_config_hash(default, cfg)
    assert episode_run_id(cfg, copy, frames) == episode_run_id(cfg, default, frames)
    # another barn never reuses a run of this one, and the retraining reruns the episode stage
    assert run_config_hash(half, cfg) != run_config_hash(default, cfg)
    assert episode_run_id(cfg, half, frames) != episode_run_id(cfg, default, frames)
    fp_half, fp_default = stage_fingerprints(half), stage_fingerprints(default)
    assert fp_half["weather"] == fp_default["weather"] and fp_half["episode"] != fp_default["episode"]
    # with a barn set, its path is part of the settings' fingerprint too
    assert half.config_hash() != default.config_hash()


@pytest.mark.parametrize("case", ["missing", "not_yaml", "bad_field"])
def test_a_barn_file_that_cannot_be_used_is_refused_in_one_line_naming_it(tmp_path, case):
    path = {"missing": tmp_path / "nope.yaml",
            "not_yaml": tmp_path / "junk.yaml",
            "bad_field": _barn(tmp_path, "bad", lambda b: b["fans"].update(capacity_m3h=-5.0,
                                                                             shutoff_pa="x"))}[case]
    if case == "not_yaml":
        path.write_text("barn: [unclosed\n")
    with pytest.raises(ConfigError) as e:
        barn_spec(_settings(tmp_path, path))
    msg = str(e.value)
    assert "\n" not in msg and str(path) in msg
    if case == "bad_field":
        assert "fans." in msg and "(and 1 more)" in msg


def test_the_physical_ranges_of_the_barn_check():
    figs = barn_figures(default_barn())
    # config/barn_default.yaml by hand: roof 880 x 0.40 + walls 540 x 0.50 + doors 50 x 3.0 + slab
    # edge 148 x 0.5 = 846 W/K over 1618 m2; 4620 m3 over 840 m2; 84,000 m3/h over 4620 m3
    assert figs["ua_w_k"] == pytest.approx(846.0)
    assert figs["mean_u_w_m2k"] == pytest.approx(846.0 / 1618.0)
    assert figs["mean_height_m"] == pytest.approx(5.5)
    assert figs["fan_air_changes_per_h"] == pytest.approx(84000.0 / 4620.0)
    assert figs["fan_capacity_m3_s"] == pytest.approx(84000.0 / 3600.0)
    assert out_of_range(figs) == {}
    # the fan capacity typed in m3/s where m3/h is asked; the volume in litres
    slip = default_barn().model_copy(update={"fans": default_barn().fans.model_copy(update={"capacity_m3h": 23.3})})
    assert set(out_of_range(barn_figures(slip))) == {"fan_air_changes_per_h"}
    g = default_barn().geometry.model_copy(update={"volume_m3": 4.62e6})
    litres = default_barn().model_copy(update={"geometry": g})
    assert {"mean_height_m", "fan_air_changes_per_h"} <= set(out_of_range(barn_figures(litres)))
    assert set(BARN_RANGES) <= set(figs)


# ---- the commands --------------------------------------------------------------------------------

def _cli(*args, home: Path, check=True) -> subprocess.CompletedProcess:
    env = {**os.environ, "DAGSTER_HOME": str(home), "COLUMNS": "200", "BARNTWIN_PROGRESS": "0"}
    out = subprocess.run([str(EXE), *map(str, args)], capture_output=True, text=True, cwd=REPO, env=env,
                         timeout=600, check=False)
    if check and out.returncode != 0:
        raise AssertionError(f"barntwin {' '.join(map(str, args))} -> {out.returncode}\n{out.stdout}\n{out.stderr}")
    return out


def _simulate(tmp_path: Path, name: str, barn: Path | None, *args) -> pd.DataFrame:
    out = tmp_path / f"{name}.csv"
    _cli("simulate", "--days", "1", "--out", out, *args, *(["--barn", barn] if barn else []), home=tmp_path)
    return pd.read_csv(out)


@pytest.mark.slow
def test_simulate_in_another_barn_moves_the_climate_the_physical_way(tmp_path):
    hot = ("--start", "2018-07-12", "--controller", "constant:vent=1,damper=1")
    d = _simulate(tmp_path, "hot_default", None, *hot)
    h = _simulate(tmp_path, "hot_half", _barn(tmp_path, "half", _half_fans), *hot)
    assert (h["t_in_c"] - h["t_out_c"]).mean() > (d["t_in_c"] - d["t_out_c"]).mean() + 0.3
    assert (h["co2_ppm"] - 420).mean() > 1.3 * (d["co2_ppm"] - 420).mean()
    assert h["vent_m3h"].mean() < d["vent_m3h"].mean()
    cold = ("--start", "2018-01-10", "--controller", "thermostat", "--herd-kg", "150")
    d = _simulate(tmp_path, "cold_default", None, *cold)
    u = _simulate(tmp_path, "cold_ua", _barn(tmp_path, "ua3", _triple_ua), *cold)
    assert u["e_heat_kwh"].sum() > d["e_heat_kwh"].sum() + 10.0
    # the default barn named explicitly is the default barn, to the bit
    e = _simulate(tmp_path, "hot_explicit", default_barn_path(), *hot)
    pd.testing.assert_frame_equal(e, pd.read_csv(tmp_path / "hot_default.csv"))


@pytest.mark.slow
@pytest.mark.parametrize("command", ["simulate", "run", "evaluate", "sweep"])
def test_every_command_refuses_a_missing_or_invalid_barn_in_one_line(tmp_path, command):
    bad = _barn(tmp_path, "bad", lambda b: b["geometry"].update(volume_m3=0.0))
    for barn in (tmp_path / "nope.yaml", bad):
        out = _cli(command, "--barn", barn, home=tmp_path, check=False)
        lines = [ln for ln in out.stderr.splitlines() if ln.strip() and "--debug" not in ln]
        assert out.returncode == 2 and len(lines) == 1 and barn.name in lines[0], out.stderr
        if barn == bad:
            assert "geometry.volume_m3" in lines[0]


def _lineage(kstore: Path, asset: str) -> list[dict]:
    """The lineage details of ``asset`` in the KStore's published snapshot, oldest first (read
    here, not through `barntwin sql`: what is tested is what the runs recorded)."""
    df = KStore(kstore).read_df("SELECT details_json FROM lineage WHERE asset = ? ORDER BY materialized_at",
                                [asset])
    return [json.loads(r) for r in df["details_json"]]


@pytest.mark.slow
def test_run_records_the_barn_reuses_its_episode_and_recomputes_for_another(tmp_path, short_config):
    home = tmp_path / "home"
    kstore = tmp_path / "kstore.duckdb"
    half = _barn(tmp_path, "half", _half_fans)
    sha = hashlib.sha256(half.read_bytes()).hexdigest()
    # the climate computer (its ventilation curve and pad rules do not plan around a smaller fan
    # bank, as the MPC does with its pads), so that the barns' temperatures tell the fans apart
    cfg = yaml.safe_load(short_config.read_text())
    cfg["episode"]["run"]["scenario"] = "B0"
    short_config.write_text(yaml.safe_dump(cfg))
    run = ("run", "--config", short_config, "--days", "1", "--select", "*single_episode")
    _cli(*run, "--barn", half, home=home)
    [barn_row] = _lineage(kstore, "barn_spec")
    assert barn_row["barn_sha256"] == sha and barn_row["ua_w_k"] == pytest.approx(846.0)
    assert barn_row["fan_capacity_m3_s"] == pytest.approx(42000.0 / 3600.0)
    [ep] = _lineage(kstore, "single_episode")
    assert ep["barn_sha256"] == sha and ep["resumed_after_day"] == 0
    _cli(*run, "--barn", half, home=home)                       # the same barn: the stored day
    _cli(*run, home=home)                                       # the default barn: computed
    eps = _lineage(kstore, "single_episode")
    assert eps[1]["episode_run_id"] == ep["episode_run_id"] and eps[1]["resumed_after_day"] == 1
    assert eps[2]["episode_run_id"] != ep["episode_run_id"] and eps[2]["resumed_after_day"] == 0
    assert eps[2]["barn_sha256"] == hashlib.sha256(default_barn_path().read_bytes()).hexdigest()
    t = KStore(kstore).read_df("SELECT run_id, avg(t_in_c) AS t FROM ss_step GROUP BY run_id")
    mean_t = t.set_index("run_id")["t"]
    # 2019-07-10 is a hot day at Qazvin: half the fan capacity holds the barn warmer
    assert mean_t[ep["episode_run_id"]] > mean_t[eps[2]["episode_run_id"]]


@pytest.mark.slow
def test_a_one_day_evaluation_in_a_leakier_barn_heats_more_and_reuses_its_runs(tmp_path, short_config):
    cfg = yaml.safe_load(short_config.read_text())
    cfg["episode"]["run"]["start_date"] = "2019-01-15"          # a cold day; the herd enters as calves
    winter = tmp_path / "winter.yaml"
    winter.write_text(yaml.safe_dump(cfg))
    ua3 = _barn(tmp_path, "ua3", _triple_ua)
    args = ("evaluate", "--config", winter, "--days", "1", "--scenarios", "B0", "--prices", "eu", "--seeds", "0",
            "--grid", "none", "--uncertainty", "none", "--executor", "in_process")
    home = tmp_path / "home"

    def evaluate(barn: Path | None, out: str) -> tuple[str, pd.Series]:
        res = _cli(*args, "--out", tmp_path / out, *(["--barn", barn] if barn else []), home=home)
        return res.stdout, pd.read_csv(tmp_path / out / "evaluation.csv").iloc[0]

    log, default = evaluate(None, "ev_default")
    assert "run B0." in log
    log, leaky = evaluate(ua3, "ev_ua3")
    assert "run B0." in log                                        # another barn: computed again
    assert leaky["heating_pct"] > default["heating_pct"]
    assert leaky["energy_kwh_head_day"] > default["energy_kwh_head_day"]
    log, again = evaluate(ua3, "ev_ua3_again")
    assert "run B0." not in log                                    # the same barn: reused
    assert again["energy_kwh_head_day"] == leaky["energy_kwh_head_day"]
    rows = pd.concat([pd.read_parquet(p) for p in (tmp_path / "artefacts").rglob("row.parquet")])
    assert list(rows["barn_sha256"]) == [hashlib.sha256(ua3.read_bytes()).hexdigest()]


def test_a_qlpv_predictor_identified_for_another_barn_is_named(tmp_path):
    from assets.settings import qlpv_barn_warning
    from models.episode import EpisodeConfig

    qlpv_cfg = EpisodeConfig(qlpv_predictor=True)
    # the shipped coefficients were identified for the shipped barn file (its bytes' sha256)
    assert qlpv_barn_warning(_settings(tmp_path), qlpv_cfg) is None
    half = _barn(tmp_path, "half", _half_fans)
    why = qlpv_barn_warning(_settings(tmp_path, half), qlpv_cfg)
    assert why is not None and str(half) in why
    assert hashlib.sha256(default_barn_path().read_bytes()).hexdigest() in why
    assert qlpv_barn_warning(_settings(tmp_path, half), EpisodeConfig()) is None   # no QLPV, no mismatch
