"""Safety filter interlocks as properties over random commands and observations."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from models.control.command import Command, Guidance, Observation
from models.control.safety import SafetyFilter, SafetyParams

anyf = st.one_of(st.floats(-0.5, 1.5), st.just(float("nan")), st.just(float("inf")))
unit = st.floats(0.0, 1.0)


def obs(t_in=15.0, co2=1500.0, t_out=5.0, rh_out=50.0, w_in=0.006):
    x = np.array([t_in, t_in, w_in, co2])
    w = np.array([t_out, rh_out, 2.0, 0.0, 868.6])
    return Observation(time_s=0.0, x=x, w=w, W=np.tile(w, (12, 1)), u_prev=Command(),
                       t_in_c=t_in, co2_ppm=co2)


@settings(max_examples=300, deadline=None)
@given(st.lists(anyf, min_size=5, max_size=5), st.floats(-45, 65), st.floats(300, 6000),
       st.floats(-30, 45), st.floats(0.1, 1.0), st.booleans())
def test_filter_output_is_always_safe(u, t_in, co2, t_out, need, nan_sensor):
    p = SafetyParams()
    f = SafetyFilter(p, vent_need=lambda o: need)
    o = obs(t_in=float("nan") if nan_sensor else t_in, co2=co2, t_out=t_out)
    if nan_sensor:
        o = Observation(**{**o.__dict__, "x": np.array([np.nan, t_in, 0.006, co2])})
    out = f.apply(Command(*u), o, Guidance())
    a = out.as_array()
    assert np.all(np.isfinite(a)) and np.all(a >= 0) and np.all(a <= 1)
    assert not (out.u_heat > 0 and out.u_cool > 0)                    # never heat + cool
    assert out.u_vent >= p.u_vent_min - 1e-12                          # minimum ventilation
    if t_out < p.pad_min_outdoor_c:
        assert out.u_cool == 0.0                                       # pad frost lockout
    if out.u_heat > 0:                                                 # no heating above need
        assert out.u_vent <= (1 + p.conflict_delta) * max(need, p.u_vent_min) + 1e-9
    if nan_sensor:                                                     # failsafe ventilation
        assert out.u_vent >= p.failsafe_vent and out.u_heat == 0 and out.u_cool == 0
        assert any("failsafe" in s for s in out.interventions)
    changed = not np.allclose(np.nan_to_num(np.array(u, float), nan=-9), a)
    if changed:
        assert len(out.interventions) > 0                              # every change logged


def test_heat_and_cool_keeps_the_one_temperature_calls_for():
    f = SafetyFilter()
    hot = f.apply(Command(0.5, 0.5, 0.5, 0.5, 0), obs(t_in=24.0, t_out=20.0), Guidance())
    cold = f.apply(Command(0.1, 0.5, 0.5, 0.2, 0), obs(t_in=8.0, t_out=12.0), Guidance())
    assert hot.u_heat == 0 and hot.u_cool == 0.5
    assert cold.u_cool == 0 and cold.u_heat == 0.5


def test_pad_locked_out_in_frost_and_optionally_in_a_cool_barn():
    f = SafetyFilter()
    strict = SafetyFilter(SafetyParams(pad_min_outdoor_c=10.0, pad_band_k=2.0))
    for flt, t_in, t_out in ((f, 22.0, 1.0), (strict, 15.0, 20.0), (strict, 22.0, 8.0)):
        out = flt.apply(Command(0.3, 0.0, 0.6, 0.4, 0), obs(t_in=t_in, t_out=t_out), Guidance())
        assert out.u_cool == 0.0 and any("pad lockout" in s for s in out.interventions)
    assert f.apply(Command(0.3, 0.0, 0.6, 0.4, 0), obs(t_in=15.0, t_out=20.0), Guidance()).u_cool == 0.6
    ok = f.apply(Command(0.3, 0.0, 0.6, 0.4, 0), obs(t_in=24.0, t_out=30.0), Guidance())
    assert ok.u_cool == 0.6


def test_valid_safe_command_passes_unchanged():
    f = SafetyFilter(vent_need=lambda o: 0.2)
    c = Command(0.2, 0.3, 0.0, 0.3, 1.0, reason="x")
    assert f.apply(c, obs(t_in=8.0), Guidance()) is c


def test_co2_alarm_forces_ventilation_and_blocks_heating_cap():
    f = SafetyFilter(vent_need=lambda o: 0.15)
    out = f.apply(Command(0.1, 1.0, 0, 0.2, 0), obs(t_in=8.0, co2=3500.0), Guidance())
    assert out.u_vent >= 0.5 and out.u_heat == 0.0
    assert any("co2" in s for s in out.interventions)


def test_failsafe_on_invalid_outdoor_input():
    o = obs()
    o = Observation(**{**o.__dict__, "w": np.array([math.nan, 50, 2, 0, 868.6])})
    out = SafetyFilter().apply(Command(0.1, 0.8, 0.0, 0.2, 1.0), o, Guidance())
    assert out.u_vent == SafetyParams().failsafe_vent and out.u_heat == 0.0


_VALS = st.one_of(st.floats(-0.2, 1.2), st.sampled_from([0.0, 1.0, 0.1, 0.099999, 0.5, float("nan"), float("inf")]))


@settings(max_examples=400, deadline=None)
@given(st.lists(_VALS, min_size=5, max_size=5), st.floats(-45, 65), st.floats(150, 6000), st.floats(-30, 45),
       st.floats(0.0, 100.0), st.floats(0.05, 1.0), st.sampled_from(["none", "nan_t", "nan_x", "bad_rh", "bad_w"]),
       st.integers(0, 3), st.booleans())
def test_float_path_equals_the_array_path(u, t_in, co2, t_out, rh_out, need, case, pad_on, pad_rules):
    """SafetyFilter._checked (plain floats) against _checked_array (the numpy reference) on random
    commands, states, outdoor air, faults and pad run states: the same command values (bit for
    bit), the same intervention texts and the same pad counters."""
    from models.control.safety import PAD_RULES

    params = PAD_RULES if pad_rules else SafetyParams()
    o = obs(t_in=t_in, co2=co2, t_out=t_out, rh_out=rh_out)
    if case == "nan_t":
        o = Observation(**{**o.__dict__, "t_in_c": float("nan")})
    elif case == "nan_x":
        o = Observation(**{**o.__dict__, "x": np.array([np.nan, t_in, 0.006, co2])})
    elif case == "bad_rh":
        o = Observation(**{**o.__dict__, "rh_in_pct": 130.0})
    elif case == "bad_w":
        o = Observation(**{**o.__dict__, "w": np.array([t_out, rh_out, 2.0, 0.0, 200.0])})
    cmds = []
    for name in ("_checked", "_checked_array"):
        f = SafetyFilter(params, vent_need=lambda _o: need)
        f.pad_on_steps_, f.pad_off_steps_ = pad_on, 3 - pad_on
        out = getattr(f, name)(Command(*u, reason="r", interventions=("before",)), o, Guidance())
        cmds.append((np.asarray(out.as_array()).view(np.uint64).tolist(), out.interventions, out.reason))
    assert cmds[0] == cmds[1]


def test_observe_builds_the_dataclass_it_names():
    """observe() fills the Observation's fields directly: the same fields, values and behaviour
    (equality, replace, field order) as the dataclass's own constructor."""
    import dataclasses

    from models.engine.observe import observe

    x, w = np.array([15.0, 14.0, 0.006, 1500.0]), np.array([5.0, 50.0, 2.0, 0.0, 868.6])
    o = observe(300.0, x, w, np.tile(w, (3, 1)), Command(0.2), None, 7.5, extra={"a": 1})
    ref = Observation(**{f.name: getattr(o, f.name) for f in dataclasses.fields(Observation)})
    assert type(o) is Observation and list(vars(o)) == list(vars(ref))
    assert all(getattr(o, k) is getattr(ref, k) for k in vars(ref))
    assert dataclasses.replace(o, hour_local=8.0).hour_local == 8.0 and o.hour_local == 7.5
    assert math.isfinite(o.thi_in) and o.rh_in_pct == ref.rh_in_pct
