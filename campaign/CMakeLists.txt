# ftsim::campaign — fault campaigns: the statistics that size them and report
# their rates (Leveugle sample sizes, Wilson and exact zero-event bounds), one
# trial's result in its wire form, and the SQLite store a campaign writes one
# transaction per trial, so a killed campaign resumes without losing or
# double-counting a trial.
ftsim_library(campaign
  SOURCES
    src/stats.cpp
    src/trial_result.cpp
    src/store.cpp
  PUBLIC_DEPS ftsim::experiments ftsim::base
  PRIVATE_DEPS SQLite::SQLite3)
