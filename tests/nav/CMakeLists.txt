ftsim_test(test_nav
  SOURCES
    test_gestalt_params.cpp
    test_map.cpp
    test_point_binning.cpp
    test_traversability.cpp
    test_arcs.cpp
    test_gestalt.cpp
    test_gestalt_probes.cpp
  DEPS ftsim::nav)
# The binning kernels are internal to nav (nav/src/internal.h).
target_include_directories(test_nav PRIVATE ${PROJECT_SOURCE_DIR}/nav/src)
