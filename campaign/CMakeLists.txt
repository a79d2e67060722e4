# ftsim::campaign — fault campaigns: the statistics that size them and report
# their rates (Leveugle sample sizes, Wilson and exact zero-event bounds), one
# trial's result in its wire form, the SQLite store a campaign writes one
# transaction per trial (so a killed campaign resumes without losing or
# double-counting a trial), job-level trials (one fault in one replay of a
# golden job), the campaign runner (forked runners on one machine, ranks
# under mpirun) and the summary extrapolated to natural upset rates.
ftsim_library(campaign
  SOURCES
    src/stats.cpp
    src/trial_result.cpp
    src/store.cpp
    src/job_trials.cpp
    src/campaign.cpp
    src/runner_link.cpp
    src/mpi_link.cpp
    src/summary.cpp
  PUBLIC_DEPS ftsim::experiments ftsim::base
  PRIVATE_DEPS SQLite::SQLite3 MPI::MPI_CXX opencv_core)

# The build's version, stored with every campaign it runs (informational: a
# campaign is recognised by its configuration): the project version and the
# commit the build was configured at.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short HEAD
                OUTPUT_VARIABLE FTSIM_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(FTSIM_GIT_COMMIT)
  set(FTSIM_GIT_COMMIT " (${FTSIM_GIT_COMMIT})")
endif()
target_compile_definitions(ftsim_campaign PRIVATE
  FTSIM_VERSION="${PROJECT_VERSION}${FTSIM_GIT_COMMIT}")
