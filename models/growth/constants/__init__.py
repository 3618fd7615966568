"""Constants of the growth model: physics and energetics (``physics``) and breed libraries (``breeds``)."""
