# Scenario "dense_k030": A dense free-k rock field (k = 0.30, beyond Pathfinder): a hard 15 m traverse.
# Loaded with rh_proc::loadParams<world::ScenarioParams>; `ftsim world map|render|drive
# --scenario configs/scenarios/dense_k030.yaml`. Absent keys keep their defaults.
name: dense_k030
description: "A dense free-k rock field (k = 0.30, beyond Pathfinder): a hard 15 m traverse"
site: pathfinder           # pathfinder, gusev, insight or phoenix (configs/sites/)
rock-abundance: 0.3            # free Golombek k; 0 = the site's
slope-deg: 0.0                 # [deg] regional slope
slope-azimuth-deg: 0.0         # [deg] uphill direction, counter-clockwise from east
seed: 21                       # every random choice of the world
start: [2.5, 2.5, 45.0]        # x [m], y [m], yaw [deg, counter-clockwise from east]
goal: [13.0, 13.0]             # x, y [m]
goal-tolerance: 0.5            # [m]
keep-out-radius: 1.0           # [m] rock-free disc around the start and the goal
sun:
  elevation-deg: 40.0          # [deg]
  azimuth-deg: 135.0           # [deg] counter-clockwise from east
