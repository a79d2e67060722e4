# ftsim default configuration. Every key is optional: an absent key keeps the
# default documented in `ftsim config show`, which this file restates.
camera-check:
  model: data/mars/NRB_701383954RAS_F0933408NCAM00200M1.cahvor
  grid-step: 4            # [px] spacing of the round-trip pixel grid
  max-roundtrip: 1.0e-6   # [px] largest allowed project(unproject(x)) - x
  max-jacobian-rel: 1.0e-5  # largest relative error of the analytic Jacobian
  probe-ahead: 3.0        # [m] a ground point this far ahead must image
stereo:                   # the JPL stereo pipeline (seed section 2 steps 1-7; ftsim stereo)
  # Defaults: x-gradient + max-cost 14, which beat StereoBM on Tsukuba and
  # Cones (README); the seed's DoG is prefilter: dog, max-cost: 0.
  levels: 0               # pyramid levels, each a 2x2 box average halving the image
  ndisp: 64               # [px] disparities searched at the output level
  min-disparity: 0        # [px] smallest disparity searched
  depth-range: [0, 0]     # [m] near, far depth; both > 0 replace ndisp/min-disparity (needs models)
  window: 7               # [px] odd side of the square SAD window
  prefilter: x-gradient   # x-gradient (StereoBM's) or dog (the seed's Laplacian approximation)
  dog-inner: 1            # [px] box side of the narrow Gaussian of the DoG (1 = the pixel)
  dog-outer: 5            # [px] box side of the wide Gaussian of the DoG
  prefilter-cap: 31       # prefilter responses are clamped to +-cap
  peak-filter: true       # reject minima at the search-range ends and flat minima
  lr-check: true          # left/right line-of-sight check
  lr-tolerance: 1         # [px] largest accepted |dL - dR(x - dL)|
  uniqueness: 0           # [%] reject when a disparity >= 2 px away costs at most this much more; 0 = off
  max-cost: 14            # reject when the best SAD exceeds this x window area; 0 = off
  blob-min-pixels: 100    # [px] connected regions of similar disparity smaller than this vanish
  blob-min-percent: 0     # [%] the same as a share of the image; the larger applies
  blob-max-step: 1.0      # [px] 4-neighbours join a region when |dd| <= this
  cahvore-range: 1.0      # [m] distance at which CAHVORE rays are sampled for rectification
  simd: auto              # auto, scalar, sse2, avx2 or avx512 (results are identical)
gestalt:                  # GESTALT navigation: the seed's Table 1
  # Arcs
  max-curvature: 2.0      # [1/m] largest |curvature| (close to a point turn)
  num-forward-arcs: 23    # forward arcs spanning +-max-curvature
  num-backward-arcs: 23   # backward arcs spanning +-max-curvature
  point-turn-amount: 1.5707963267948966  # [rad] pi/2, rotation of a point turn
  # Waypoints
  tight-curve-fraction: 1.0  # broad (0) .. tight (1) waypoint curves
  vote-index-variance: 225.0  # [index^2] waypoint Gaussian variance
  waypoint-certainty: 192  # certainty of waypoint votes
  # Grid (xelts = (xN - x0)/xstep = 50, yelts = 50)
  x0: 0.0                 # [m] grid bounds (cell edges at x0 + k*xstep)
  y0: 0.0                 # [m]
  xN: 10.0                # [m]
  yN: 10.0                # [m]
  xstep: 0.2              # [m/cell] grid resolution
  ystep: 0.2              # [m/cell]
  plan-min-dist: 0.3      # [m] evaluate paths starting at this offset
  plan-max-dist: 3.0      # [m] limit path evaluation to this length
  max-idles: 2000         # [cycles] max cycles without new data before zeroing a cell
  grid-dist-timeout: 3.0  # [m] throw out map data this far from the rover
  # Traversability tests
  enabled-tests: [step, rough, border]  # any of step, rough, pitch, border
  outliers-per-cell: 0    # [cells] outliers rejected during each plane fit
  eigen-ratio: 2.0        # min eigenvalue ratio to validate a planar fit
  min-cell-coverage: 0.5  # min covered fraction of the patch in each of x and y
  roughness-fraction: 1.0  # the roughness fraction of the roughness hazard
  step-from-plane: true   # step = min(raw elevation range, range above the patch plane)
  patch-extent: footprint # configuration-space patch: width (the seed's half-width growth) or footprint (any heading)
  # Hazard (goodness, certainty) pairs, each 0..255
  unknown: [11, 0]        # unknown cell
  unknown-rovers: [0, 0]  # cell whose rover-sized patch leaves the grid
  border: [250, 128]      # known cell next to an unknown cell
  step-obst: [0, 255]     # step obstacle
  pitch-obst: [0, 255]    # pitch obstacle
  rough-obst: [0, 255]    # roughness obstacle
  min-allowed-goodness: 10  # all path cells must be at least this
  min-fwd-threshold: 180  # best forward vote below this: image rearward too
  min-vote-goodness: 26   # threshold for merging votes
  # Rover
  rover-length: 1.04      # [m]
  rover-width: 0.84       # [m]
  obst-height: 0.2        # [m] tallest traversable obstacle
  wheel-radius: 0.1       # [m]
  max-pitch: 0.4363323129985824  # [rad] 25 degrees
  step-length: 0.35       # [m] distance driven per step
world:                    # the simulated rover (ground truth; GESTALT's rover model is above)
  rover:                  # body and kinematics (seed Table 1 rover parameters)
    length: 1.04          # [m] rover-length
    width: 0.84           # [m] rover-width
    wheel-radius: 0.10    # [m] wheel-radius
    wheel-width: 0.12     # [m] tread width
    clearance: 0.20       # [m] belly height above the ground
    obst-height: 0.20     # [m] obst-height: taller rocks under the footprint are hazards
    max-pitch-deg: 25     # [deg] max-pitch: a larger tilt is a hazard
    body-height: 0.30     # [m] body box above the belly (shadows)
    suspension: rocker-bogie  # rocker-bogie (6 wheels) or four-corner (4 wheels)
    mast-x: 0.30          # [m] mast position along the body (shadows)
    mast-height: 1.25     # [m] top of the mast (shadows)
    mast-width: 0.06      # [m]
    step: 0.02            # [m] integration step of a drive
    turn-step-deg: 2      # [deg] integration step of a point turn
  slip:                   # blind motions: s_true = s_cmd (1 - slip)
    slip-base: 0.03       # s0 on level ground
    slip-per-pitch: 0.5   # [1/rad] s1 per radian of uphill pitch
    slip-sigma: 0.02      # per-motion slip noise
    slip-min: -0.05
    slip-max: 0.9
    yaw-drift-bias: 0.0   # [rad/m] mean heading drift per metre
    yaw-drift-sigma: 0.01  # [rad/m] per-motion heading drift
    turn-slip: 0.02       # fraction of a point turn not achieved
    turn-slip-sigma: 0.02
  render:                 # image synthesis
    shadows: true         # terrain casts shadows
    rover-shadow: true    # the rover's body and mast too
    ambient: 0.2          # diffuse skylight fraction
    exposure: 500         # [DN] albedo 1 in full sun at normal incidence
    noise-sigma: 1.5      # [DN] Gaussian sensor noise
    sky: 150              # [DN]
    body-albedo: 0.5
    max-range: 100        # [m] longer rays see the sky
    shadow-bias: 0.002    # [m]
  cameras:                # stereo pairs, rover frame
    front-haz:            # CAHVORE 120 deg, 10 cm baseline, 0.5 m high, 45 deg down
      model: cahvore
      width: 512          # [px]
      height: 512         # [px]
      hfov-deg: 120
      linearity: 0.6
      radial: [0, -0.02, 0.001]
      entrance: [0.004, 0.002, 0]
      x: 0.55             # [m]
      y: 0.0              # [m]
      z: 0.50             # [m]
      yaw-deg: 0
      tilt-deg: 45
      baseline: 0.10      # [m]
    front-nav:            # CAHVOR 45 deg, 20 cm baseline on a 1.3 m mast
      model: cahvor
      width: 512
      height: 512
      hfov-deg: 45
      linearity: 1.0      # (CAHVORE only)
      radial: [0, -0.05, 0]
      entrance: [0, 0, 0]
      x: 0.30
      y: 0.0
      z: 1.30
      yaw-deg: 0
      tilt-deg: 30
      baseline: 0.20
    rear-haz:             # the front hazard pair turned around
      model: cahvore
      width: 512
      height: 512
      hfov-deg: 120
      linearity: 0.6
      radial: [0, -0.02, 0.001]
      entrance: [0.004, 0.002, 0]
      x: -0.55
      y: 0.0
      z: 0.50
      yaw-deg: 180
      tilt-deg: 45
      baseline: 0.10
    body:                 # Rocky 7-like: CAHVOR 103 deg, 30 cm high, 45 deg down
      model: cahvor
      width: 256
      height: 256
      hfov-deg: 103
      linearity: 1.0      # (CAHVORE only)
      radial: [0, -0.04, 0.004]
      entrance: [0, 0, 0]
      x: 0.55
      y: 0.0
      z: 0.30
      yaw-deg: 0
      tilt-deg: 45
      baseline: 0.10
tolerance:                # tolerant agreement of replicas (architectures with tolerant: true)
  points-eps: 0.01        # [m] range points agree within this
  map-rel-eps: 0.0001     # map moment sums agree within this relative error
  max-bad-fraction: 0.01  # fraction of elements allowed beyond epsilon
inject:                   # traverses with faults (ftsim inject)
  edac: true              # the master's memory corrects single-bit upsets (EDAC); false: they persist
  coproc-fi: ""           # the worker with the fault agent; "" = ftsim-coproc-fi beside ftsim
campaign:                 # fault campaigns (ftsim campaign; configs/campaigns/)
  name: default           # campaign label, stored with its results
  seed: 1                 # seed every trial's own seed is drawn from
  environment: mars-surface  # radiation environment (configs/environments/NAME.yaml or a file)
  acceleration: 400       # traverse-level upset-rate multiplier (keep P(two upsets in a cycle) small)
  architectures: []       # names from throughput.architectures to compare; empty = all of them
  scenarios: []           # scenario files; empty = throughput.scenario
  targets: natural        # job-level upsets on co-processors: natural, or category=weight,... (register, data, code, persistent, link, interrupt)
  job-trials: 0           # job-level trials per architecture and scenario; 0 = sized by margin
  margin: 0.05            # wanted margin of error of job-level proportions (Leveugle 2009: 384 trials)
  confidence: 0.95        # confidence of margin and intervals
  traverse-trials: 4      # faulty traverses per architecture and scenario
  jobs: 0                 # runner processes on this machine; 0 = one per core
  drive-hours-per-sol: 4  # [h] driving per sol, for rates per sol
