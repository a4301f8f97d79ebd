"""Physical constants shared by every model (SPEC §1: SI units, g = 9.81 m/s²)."""

GRAVITY = 9.81  # m/s², standard gravity as in the thesis
