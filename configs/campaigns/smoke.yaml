# A quick campaign (under a minute on 2 cores): what CI and quick checks run.
#   ftsim campaign --config configs/campaigns/smoke.yaml --db smoke.sqlite
campaign:
  name: smoke
  seed: 7
  environment: mars-surface
  acceleration: 400
  architectures: [master-only-rad750-133, simplex-g4, dmr-temporal-g4]
  targets: natural
  job-trials: 40
  traverse-trials: 1
  jobs: 0
throughput:
  scenario: configs/scenarios/pathfinder_17m.yaml
  cycles: 8
  baseline: master-only-rad750-133
  architectures:
    - {name: master-only-rad750-133, policy: master-only, master: rad750-133}
    - {name: simplex-g4, policy: simplex, master: rad750-133, coprocessors: [g4-7400-500]}
    - {name: dmr-temporal-g4, policy: dmr-temporal, master: rad750-133, coprocessors: [g4-7400-500]}
supervision:
  heartbeat-interval: 50
  heartbeat-misses: 10
  min-deadline: 2000
