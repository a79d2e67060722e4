# BAE Systems RAD750 at 133 MHz: a radiation-hardened PowerPC 750. The seed's
# reference processor for the 2009 Smart Lander mission.
name: rad750-133
description: BAE RAD750, 133 MHz (rad-hard PowerPC 750)
clock-mhz: 133
rad-hard: true
calibration: derived from the RAD6000 fit
derive:
  from: rad6000-20
  speedup: 10
  source: >-
    Seed §6 (Goldberg, Maimone, Matthies): the 133 MHz rad-hard PPC 750 "will
    be an order of magnitude faster than the MER flight processor" (RAD6000).
# Estimate: ~5 cycles per byte for XXH3 on a 32-bit PowerPC at 133 MHz.
digest-ns-per-byte: 37.6
