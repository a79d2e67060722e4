# Motorola PowerPC 7455 (G4) at 1 GHz: the same AltiVec G4 family at twice
# the clock of the 7400 at 500 MHz.
name: g4-7455-1000
description: Motorola PowerPC 7455 G4, 1 GHz, AltiVec (commercial)
clock-mhz: 1000
rad-hard: false
calibration: derived from g4-7400-500 by clock
derive:
  from: g4-7400-500
  speedup: 2
  source: >-
    Clock ratio 1000/500 MHz within the G4 family (MPC7455 vs MPC7400); the
    7455's deeper pipeline and L3 are not credited (conservative).
digest-ns-per-byte: 3.0
