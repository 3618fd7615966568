"""Build any controller by name (for the CLI `simulate --controller` and the episode).

Names: b0 | b1 | mpc | qp | constant:vent=..,heat=..,cool=..,damper=..,light=..
predictor_kind: 'mechanistic' (the simulator) or 'qlpv' (the surrogate) for the MPCs.
"""

from __future__ import annotations

from models.control.command import Command
from models.control.safety import SafetyFilter, SafetyParams

CONTROLLER_NAMES = ("b0", "b1", "mpc", "qp", "constant")


def parse_constant(spec_str: str) -> Command:
    """'constant:vent=1,heat=0,cool=0,damper=1' -> Command (missing fields 0)."""
    body = spec_str.split(":", 1)[1] if ":" in spec_str else ""
    vals = {"vent": 0.0, "heat": 0.0, "cool": 0.0, "damper": 0.0, "light": 0.0}
    for part in filter(None, (p.strip() for p in body.split(","))):
        if "=" not in part:
            raise ValueError(f"constant controller: expected key=value, got {part!r}")
        k, v = part.split("=", 1)
        k = k.strip().removeprefix("u_")
        if k not in vals:
            raise ValueError(f"constant controller: unknown actuator {k!r} (vent, heat, cool, damper, light)")
        vals[k] = float(v)
    return Command(vals["vent"], vals["heat"], vals["cool"], vals["damper"], vals["light"], reason="constant")


def make_controller(name: str, spec, predictor_kind: str = "mechanistic", mpc_params=None,
                    safety_params: SafetyParams | None = None, **kw):
    """A ready controller with the right predictor and a safety filter that knows the barn's
    ventilation need."""
    from models.control.baselines import ConstantController, Thermostat, b1_params
    from models.control.mpc_candidate import CandidateMPC, MPCParams
    from models.control.predictor import ClimatePredictor

    base = name.split(":", 1)[0].strip().lower()
    pred = ClimatePredictor(spec, kind=predictor_kind) if base in ("b1", "mpc", "qp") else None
    need = pred.vent_need if pred is not None else ClimatePredictor(spec).vent_need
    safety = SafetyFilter(safety_params or SafetyParams(), vent_need=need)
    if base == "b0":
        return Thermostat(kw.get("thermostat_params"), safety=safety)
    if base == "b1":
        return CandidateMPC(pred, b1_params(mpc_params), safety=safety, name="b1")
    if base == "mpc":
        return CandidateMPC(pred, mpc_params or MPCParams(), safety=safety, name="mpc")
    if base == "qp":
        from models.control.mpc_casadi import CasadiMPC, CasadiParams

        return CasadiMPC(pred, kw.get("casadi_params") or CasadiParams(), safety=safety)
    if base == "constant":
        return ConstantController(parse_constant(name), safety=safety)
    raise ValueError(f"unknown controller {name!r}: use one of {CONTROLLER_NAMES}")
