# ftsim throughput --config configs/throughput.yaml --out-dir out/throughput
#
# One traverse of the scenario under each architecture; every job is really
# run (master in-process, co-processors as worker processes) and charged in
# modelled time by the calibrated processor models in configs/processors/.
# Everything not given here keeps the defaults of `ftsim config show`.
throughput:
  scenario: configs/scenarios/pathfinder_17m.yaml
  cycles: 40                  # nav cycles per architecture
  baseline: master-only-rad750-133
  acquisition-s: 8.974        # [s] per stereo pair (seed Table 2)
  drive-s: 15                 # [s] per step (seed Table 2)
  master-costs:
    dispatch-ms: 2            # [ms] per replica dispatched
    vote-ms: 0.5              # [ms] per vote
    watchdog-margin: 3
  architectures:
    - {name: master-only-rad6000-20, policy: master-only, master: rad6000-20}
    - {name: master-only-rad750-133, policy: master-only, master: rad750-133}
    - {name: master-only-rad750-200, policy: master-only, master: rad750-200}
    - {name: simplex-g4, policy: simplex, master: rad750-133, coprocessors: [g4-7400-500]}
    - {name: dmr-temporal-g4, policy: dmr-temporal, master: rad750-133, coprocessors: [g4-7400-500]}
    - {name: dmr-spatial-2xg4, policy: dmr-spatial, master: rad750-133, coprocessors: [g4-7400-500, g4-7400-500]}
    - {name: tmr-3xg4, policy: tmr, master: rad750-133, coprocessors: [g4-7400-500, g4-7400-500, g4-7400-500]}
    - {name: dmr-spatial-2xpentium3, policy: dmr-spatial, master: rad750-133, coprocessors: [pentium3-500, pentium3-500]}
    - {name: dmr-spatial-2xg4-7455-spacewire, policy: dmr-spatial, master: rad750-133,
       coprocessors: [g4-7455-1000, g4-7455-1000], bus: spacewire-100}
    # A co-processor on another host (`ftsim-coproc --listen tcp://0.0.0.0:7400
    # --token-file hil.token --processor g4-7400-500` there) takes a slot:
    # - {name: dmr-spatial-hil, policy: dmr-spatial, master: rad750-133,
    #    coprocessors: [g4-7400-500, g4-7400-500],
    #    workers: [local, tcp://coproc-host:7400], token-file: hil.token}
