# BAE RAD750 at 200 MHz: the same core at its higher rated clock.
name: rad750-200
description: BAE RAD750, 200 MHz (rad-hard PowerPC 750)
clock-mhz: 200
rad-hard: true
calibration: derived from rad750-133 by clock
derive:
  from: rad750-133
  speedup: 1.5037593984962405  # 200 / 133
  source: >-
    Same PowerPC 750 core at 200 MHz instead of 133 MHz (BAE offers the RAD750
    at both clocks); time scales with the clock for this compute-bound code.
digest-ns-per-byte: 25.0  # ~5 cycles per byte at 200 MHz
