# Motorola PowerPC 7400 (G4) at 500 MHz with AltiVec: the seed's commercial
# development co-processor.
name: g4-7400-500
description: Motorola PowerPC 7400 G4, 500 MHz, AltiVec (commercial)
clock-mhz: 500
rad-hard: false
calibration: derived from rad750-133
derive:
  from: rad750-133
  speedup: 10
  source: >-
    Seed §6: "Considering both clock rate and architectural advantages (i.e.,
    the AltiVec unit), we expect that using a commercial grade PPC G4 as a
    co-processor will provide an order of magnitude speedup over a rad hard
    PPC 750".
digest-ns-per-byte: 6.0
