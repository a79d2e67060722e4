ftsim_test(test_nav
  SOURCES
    test_gestalt_params.cpp
    test_map.cpp
    test_traversability.cpp
    test_arcs.cpp
    test_gestalt.cpp
  DEPS ftsim::nav)
