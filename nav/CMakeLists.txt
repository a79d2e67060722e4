# ftsim::nav — GESTALT navigation (moment grid, plane fits, hazards, arcs,
# votes, selection) as a pure function of (map state, points, pose, goal).
# Knows nothing of processes, sockets, faults or YAML.
ftsim_library(nav
  SOURCES
    src/gestalt_params.cpp
    src/map_state.cpp
    src/point_binning.cpp
    src/traversability.cpp
    src/arcs.cpp
    src/gestalt.cpp
  PUBLIC_DEPS ftsim::base ftsim::vision Eigen3::Eigen)
# The binning kernels agree bit for bit only without fused multiply-adds.
set_source_files_properties(src/point_binning.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
