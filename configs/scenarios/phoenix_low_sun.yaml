# Scenario "phoenix_low_sun": Phoenix plains late in the sol: long shadows from a 15 deg sun.
# Loaded with rh_proc::loadParams<world::ScenarioParams>; `ftsim world map|render|drive
# --scenario configs/scenarios/phoenix_low_sun.yaml`. Absent keys keep their defaults.
name: phoenix_low_sun
description: "Phoenix plains late in the sol: long shadows from a 15 deg sun"
site: phoenix              # pathfinder, gusev, insight or phoenix (configs/sites/)
rock-abundance: 0.0            # free Golombek k; 0 = the site's
slope-deg: 0.0                 # [deg] regional slope
slope-azimuth-deg: 0.0         # [deg] uphill direction, counter-clockwise from east
seed: 5                        # every random choice of the world
start: [2.0, 18.0, -45.0]      # x [m], y [m], yaw [deg, counter-clockwise from east]
goal: [16.0, 4.0]              # x, y [m]
goal-tolerance: 0.5            # [m]
keep-out-radius: 1.0           # [m] rock-free disc around the start and the goal
sun:
  elevation-deg: 15.0          # [deg]
  azimuth-deg: 200.0           # [deg] counter-clockwise from east
