"""Small builders shared by the climate tests."""

import numpy as np


def weather(t=20.0, rh=50.0, wind=2.0, ghi=0.0, p_hpa=868.6):
    return np.array([t, rh, wind, ghi, p_hpa], dtype=float)


def command(vent=1.0, heat=0.0, cool=0.0, damper=1.0, light=0.0):
    return np.array([vent, heat, cool, damper, light], dtype=float)
