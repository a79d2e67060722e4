# Scenario "gusev_plains": Spirit's plains at Gusev: a 20 m diagonal with moderate rocks.
# Loaded with rh_proc::loadParams<world::ScenarioParams>; `ftsim world map|render|drive
# --scenario configs/scenarios/gusev_plains.yaml`. Absent keys keep their defaults.
name: gusev_plains
description: "Spirit's plains at Gusev: a 20 m diagonal with moderate rocks"
site: gusev                # pathfinder, gusev, insight or phoenix (configs/sites/)
rock-abundance: 0.0            # free Golombek k; 0 = the site's
slope-deg: 0.0                 # [deg] regional slope
slope-azimuth-deg: 0.0         # [deg] uphill direction, counter-clockwise from east
seed: 11                       # every random choice of the world
start: [2.0, 2.0, 45.0]        # x [m], y [m], yaw [deg, counter-clockwise from east]
goal: [16.0, 16.0]             # x, y [m]
goal-tolerance: 0.5            # [m]
keep-out-radius: 1.0           # [m] rock-free disc around the start and the goal
sun:
  elevation-deg: 35.0          # [deg]
  azimuth-deg: 210.0           # [deg] counter-clockwise from east
