# ftsim default configuration. Every key is optional: an absent key keeps the
# default documented in `ftsim config show`, which this file restates.
camera-check:
  model: ../shared/data/mars/NRB_701383954RAS_F0933408NCAM00200M1.cahvor
  grid-step: 4            # [px] spacing of the round-trip pixel grid
  max-roundtrip: 1.0e-6   # [px] largest allowed project(unproject(x)) - x
  max-jacobian-rel: 1.0e-5  # largest relative error of the analytic Jacobian
  probe-ahead: 3.0        # [m] a ground point this far ahead must image
