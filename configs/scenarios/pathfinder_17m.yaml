# Scenario "pathfinder_17m": A ~17 m traverse through a Pathfinder-like rock field, after the seed's Figure 4 run (17.5 m through VL-2 terrain).
# Loaded with rh_proc::loadParams<world::ScenarioParams>; `ftsim world map|render|drive
# --scenario configs/scenarios/pathfinder_17m.yaml`. Absent keys keep their defaults.
name: pathfinder_17m
description: "A ~17 m traverse through a Pathfinder-like rock field, after the seed's Figure 4 run (17.5 m through VL-2 terrain)"
site: pathfinder           # pathfinder, gusev, insight or phoenix (configs/sites/)
rock-abundance: 0.0            # free Golombek k; 0 = the site's
slope-deg: 0.0                 # [deg] regional slope
slope-azimuth-deg: 0.0         # [deg] uphill direction, counter-clockwise from east
seed: 7                        # every random choice of the world
start: [2.0, 3.0, 28.0]        # x [m], y [m], yaw [deg, counter-clockwise from east]
goal: [17.0, 11.0]             # x, y [m]
goal-tolerance: 0.5            # [m]
keep-out-radius: 1.0           # [m] rock-free disc around the start and the goal
sun:
  elevation-deg: 45.0          # [deg]
  azimuth-deg: 135.0           # [deg] counter-clockwise from east
