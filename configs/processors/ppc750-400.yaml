# A commercial (not rad-hard) PowerPC 750 at 400 MHz: the RAD750's core.
name: ppc750-400
description: IBM/Motorola PowerPC 750, 400 MHz (commercial)
clock-mhz: 400
rad-hard: false
calibration: derived from rad750-133 by clock
derive:
  from: rad750-133
  speedup: 3.0075187969924810  # 400 / 133
  source: >-
    The RAD750 is a radiation-hardened PowerPC 750; the commercial part runs
    the same core at 400 MHz. Time scaled by the clock ratio 400/133.
digest-ns-per-byte: 12.5
