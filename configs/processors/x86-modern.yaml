# One core of a modern x86 server CPU (~3 GHz), running the same scalar code.
name: x86-modern
description: modern x86-64 core, ~3 GHz (commercial)
clock-mhz: 3000
rad-hard: false
calibration: derived from pentium3-500 (engineering estimate)
derive:
  from: pentium3-500
  speedup: 25
  source: >-
    Engineering estimate, not a measurement: x6 clock (3 GHz vs 500 MHz) and
    about x4 instructions per clock for scalar integer code between a Pentium
    III and a current core. Replace with a measured ratio for your part.
digest-ns-per-byte: 0.1
