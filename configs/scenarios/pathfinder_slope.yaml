# Scenario "pathfinder_slope": Pathfinder rocks on a 10 deg regional slope, driving 15 m uphill (slip grows with pitch).
# Loaded with rh_proc::loadParams<world::ScenarioParams>; `ftsim world map|render|drive
# --scenario configs/scenarios/pathfinder_slope.yaml`. Absent keys keep their defaults.
name: pathfinder_slope
description: "Pathfinder rocks on a 10 deg regional slope, driving 15 m uphill (slip grows with pitch)"
site: pathfinder           # pathfinder, gusev, insight or phoenix (configs/sites/)
rock-abundance: 0.0            # free Golombek k; 0 = the site's
slope-deg: 10.0                # [deg] regional slope
slope-azimuth-deg: 0.0         # [deg] uphill direction, counter-clockwise from east
seed: 13                       # every random choice of the world
start: [2.5, 10.0, 0.0]        # x [m], y [m], yaw [deg, counter-clockwise from east]
goal: [17.5, 10.0]             # x, y [m]
goal-tolerance: 0.5            # [m]
keep-out-radius: 1.0           # [m] rock-free disc around the start and the goal
sun:
  elevation-deg: 45.0          # [deg]
  azimuth-deg: 135.0           # [deg] counter-clockwise from east
