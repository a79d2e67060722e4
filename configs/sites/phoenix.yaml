# Site preset "phoenix" (world::sitePreset): Phoenix, Vastitas Borealis: very few rocks, low polygonal relief (k = 0.02).
# A yard file: `ftsim world map --site configs/sites/phoenix.yaml` reads it; a
# test keeps it equal to the compiled-in preset that `--site phoenix` and
# scenario files use.
terrain:
  width: 20.0                  # [m] extent along x (east)
  length: 20.0                 # [m] extent along y (north)
  cell: 0.01                   # [m/cell] heightfield spacing
  undulation-amplitude: 0.04     # [m] longest relief octave
  undulation-wavelength: 3.0     # [m]
  undulation-octaves: 8        # each half the wavelength
  undulation-persistence: 0.5  # amplitude ratio of successive octaves
  slope-deg: 0.0               # [deg] regional slope (scenarios set their own)
  slope-azimuth-deg: 0.0       # [deg] uphill, counter-clockwise from east
  edge-taper: 0.5              # [m] relief fades into the plane at the edge
albedo:
  sand: 0.26                   # mean soil albedo
  contrast: 0.30               # relative amplitude of the soil texture
  wavelength: 2.0              # [m] longest texture octave
  octaves: 7
  persistence: 0.75
  detail-contrast: 0.25        # sub-centimetre grain, seen close up
  detail-scale: 0.004          # [m] grain size
rocks:                         # Golombek & Rapp: F(D) = k exp(-q(k) D), q = 1.79 + 0.152/k
  abundance: 0.02              # k
  min-diameter: 0.1            # [m]
  max-diameter: 2.0            # [m]
  bin-width: 0.01              # [m]
  height-ratio: 0.5            # height / diameter
  height-ratio-spread: 0.1
  axis-ratio-min: 0.6          # footprint minor/major axis ratio
  albedo: 0.16                 # rocks are darker than the soil
  albedo-spread: 0.03
