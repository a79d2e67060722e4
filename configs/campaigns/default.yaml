# The main job: ftsim campaign --config configs/campaigns/default.yaml --db results.sqlite
#
# Mars surface upsets on the default scenario: the rad-hard master alone
# against a commercial PowerPC G4 co-processor under simplex, DMR (temporal,
# spatial) and TMR. Job-level trials (one upset in one replay of one job of
# the golden traverse, sized for a +-5 % margin at 95 %) give the outcome
# probabilities; accelerated faulty traverses give the navigation effects.
# Both are extrapolated to the natural rate (README: "Fault campaigns").
# Everything not given here keeps the defaults of `ftsim config show`.
campaign:
  name: default
  seed: 1
  environment: mars-surface
  acceleration: 400          # traverse-level: ~0.1 upsets per cycle on a G4
  architectures: [master-only-rad750-133, simplex-g4, dmr-temporal-g4, dmr-spatial-2xg4, tmr-3xg4]
  targets: natural
  job-trials: 0              # sized by margin
  margin: 0.05               # Leveugle et al. 2009: 384 trials per architecture
  confidence: 0.95
  traverse-trials: 6
  jobs: 0                    # one runner per core
  drive-hours-per-sol: 4
throughput:
  scenario: configs/scenarios/pathfinder_17m.yaml
  cycles: 40
  baseline: master-only-rad750-133
  architectures:
    - {name: master-only-rad750-133, policy: master-only, master: rad750-133}
    - {name: simplex-g4, policy: simplex, master: rad750-133, coprocessors: [g4-7400-500]}
    - {name: dmr-temporal-g4, policy: dmr-temporal, master: rad750-133, coprocessors: [g4-7400-500]}
    - {name: dmr-spatial-2xg4, policy: dmr-spatial, master: rad750-133, coprocessors: [g4-7400-500, g4-7400-500]}
    - {name: tmr-3xg4, policy: tmr, master: rad750-133, coprocessors: [g4-7400-500, g4-7400-500, g4-7400-500]}
supervision:
  # Host-side safety nets for a worker the fault agent really stopped or
  # spun (modelled hangs are decided by the mission clock's watchdog; these
  # only bound how long the host waits): 0.5 s without heartbeats, 2 s per job.
  heartbeat-interval: 50
  heartbeat-misses: 10
  min-deadline: 2000
