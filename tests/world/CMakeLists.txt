ftsim_test(test_world
  SOURCES
    test_golombek.cpp
    test_terrain.cpp
    test_render.cpp
    test_rover.cpp
    test_stereo_render.cpp
    test_text_io.cpp
  DEPS ftsim::world)

# Scenario and site files through the config loader, and the `ftsim world`
# commands end to end (in-process).
ftsim_test(test_world_cli
  SOURCES
    test_scenarios.cpp
    test_cmd_world.cpp
  DEPS ftsim::app ftsim::world)
