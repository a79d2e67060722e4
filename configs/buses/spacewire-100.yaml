# SpaceWire at 100 Mb/s (ECSS-E-ST-50-12C): 10 bits per data character
# (8 data, parity, flag) leave 80 Mb/s = 10 MB/s of payload.
name: spacewire-100
latency-us: 10
bandwidth-mb-s: 10
source: ECSS-E-ST-50-12C data characters are 10 bits; 100 Mb/s link rate
