"""Observation.with_ is dataclasses.replace: the same fields and values, the original unchanged,
an unknown field refused."""

import dataclasses

import numpy as np
import pytest

from models.control.command import Command, Observation


def test_with_is_dataclasses_replace():
    o = Observation(1.0, np.array([20.0, 19.0, 0.008, 900.0]), np.zeros(5), np.zeros((3, 5)),
                    Command(0.1, 0.0, 0.0, 0.5, 0.0), t_in_c=20.0, extra={"a": 1})
    x = np.array([21.0, 19.0, 0.008, 950.0])
    got, ref = o.with_(x=x, t_in_c=21.0), dataclasses.replace(o, x=x, t_in_c=21.0)
    assert type(got) is Observation
    for f in dataclasses.fields(Observation):
        a, b = getattr(got, f.name), getattr(ref, f.name)
        assert a is b or (isinstance(a, float) and np.isnan(a) and np.isnan(b)) or a == b, f.name
    assert o.t_in_c == 20.0 and o.x[0] == 20.0
    with pytest.raises(TypeError, match="no field"):
        o.with_(t_inside=3.0)
