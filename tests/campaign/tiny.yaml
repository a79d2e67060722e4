# A campaign small enough for tests: three architectures, 4-cycle traverses.
campaign:
  name: tiny
  seed: 3
  environment: mars-surface
  acceleration: 3000
  architectures: [master-only-rad750-133, simplex-g4, dmr-temporal-g4]
  job-trials: 6
  traverse-trials: 1
  jobs: 2
throughput:
  scenario: configs/scenarios/pathfinder_17m.yaml
  cycles: 4
  baseline: master-only-rad750-133
  architectures:
    - {name: master-only-rad750-133, policy: master-only, master: rad750-133}
    - {name: simplex-g4, policy: simplex, master: rad750-133, coprocessors: [g4-7400-500]}
    - {name: dmr-temporal-g4, policy: dmr-temporal, master: rad750-133, coprocessors: [g4-7400-500]}
supervision:
  heartbeat-interval: 50
  heartbeat-misses: 10
  min-deadline: 2000
