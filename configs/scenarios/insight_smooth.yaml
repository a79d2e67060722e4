# Scenario "insight_smooth": InSight's smooth hollow: an easy 14 m drive east.
# Loaded with rh_proc::loadParams<world::ScenarioParams>; `ftsim world map|render|drive
# --scenario configs/scenarios/insight_smooth.yaml`. Absent keys keep their defaults.
name: insight_smooth
description: "InSight's smooth hollow: an easy 14 m drive east"
site: insight              # pathfinder, gusev, insight or phoenix (configs/sites/)
rock-abundance: 0.0            # free Golombek k; 0 = the site's
slope-deg: 0.0                 # [deg] regional slope
slope-azimuth-deg: 0.0         # [deg] uphill direction, counter-clockwise from east
seed: 3                        # every random choice of the world
start: [3.0, 10.0, 0.0]        # x [m], y [m], yaw [deg, counter-clockwise from east]
goal: [17.0, 10.0]             # x, y [m]
goal-tolerance: 0.5            # [m]
keep-out-radius: 1.0           # [m] rock-free disc around the start and the goal
sun:
  elevation-deg: 50.0          # [deg]
  azimuth-deg: 100.0           # [deg] counter-clockwise from east
