// An experiment in the yard: which site, which seed, where the rover starts,
// where it must go, and where the sun is. Scenario files live in
// configs/scenarios/*.yaml and load through the validated YAML loader
// (`rh_proc::loadParams<world::ScenarioParams>(path)`); absent keys keep the
// defaults below.
//
// The yard of a scenario is its site's preset (`sitePreset`) with the
// scenario's rock abundance (when > 0: the free k) and regional slope; rock
// keep-out discs of `keep-out-radius` surround the start and the goal.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/vision/pose.h"
#include "ftsim/world/render.h"
#include "ftsim/world/scene.h"

namespace ftsim::world {

struct ScenarioParams {
  std::string name = "default";    ///< short name
  std::string description;         ///< one line for reports
  Site site = Site::kPathfinder;   ///< named site (rocks, relief, soil)
  double rock_abundance = 0.0;     ///< free Golombek k; 0 = the site's
  double slope_deg = 0.0;          ///< [deg] regional slope
  double slope_azimuth_deg = 0.0;  ///< [deg] uphill direction, counter-clockwise from east
  std::uint64_t seed = 1;          ///< every random choice of the world
  std::array<double, 3> start{2.0, 3.0, 28.0};  ///< x [m], y [m], yaw [deg]
  std::array<double, 2> goal{17.0, 11.0};       ///< x, y [m]
  double goal_tolerance = 0.5;                  ///< [m] the goal is reached within this distance
  double keep_out_radius = 1.0;                 ///< [m] rock-free disc at the start and the goal
  SunParams sun;

  template <class V>
  void visit(V& v) {
    v("name", name, "", "short name of the scenario");
    v("description", description, "", "one line for reports");
    v("site", site, "", "named site: pathfinder, gusev, insight or phoenix");
    v("rock-abundance", rock_abundance, "",
      "free Golombek rock abundance k in [0.01, 0.5]; 0 = the site's own");
    v("slope-deg", slope_deg, "deg", "regional slope of the yard");
    v("slope-azimuth-deg", slope_azimuth_deg, "deg",
      "uphill direction, counter-clockwise from east");
    v("seed", seed, "", "seed of every random choice of the world (terrain, rocks, slip, noise)");
    v("start", start, "m, m, deg", "start pose: x, y, yaw (counter-clockwise from east)");
    v("goal", goal, "m", "goal position: x, y");
    v("goal-tolerance", goal_tolerance, "m", "the goal is reached within this distance");
    v("keep-out-radius", keep_out_radius, "m", "rock-free disc around the start and the goal");
    v.section("sun", sun, "sun direction");
  }
  ParamCheck validate() const;

  double startYaw() const;  ///< [rad]
  Vec2 goalPoint() const { return {goal[0], goal[1]}; }
};

/// The scenario's yard: its site's preset with its k and slope.
YardParams yardFor(const ScenarioParams& s);
/// Keep-out discs at the start and the goal (none when the radius is 0).
std::vector<KeepOut> keepOutsFor(const ScenarioParams& s);
/// Generates the scenario's scene.
Scene makeScene(const ScenarioParams& s);
/// The seed of the scenario's slip noise (RoverSim): its own stream of the
/// scenario seed, so slip is not correlated with the terrain and rocks drawn
/// from the seed itself. Every driver of a scenario's rover (the traverse,
/// `ftsim world drive`) uses this, so the same commands slip the same way.
std::uint64_t slipSeed(const ScenarioParams& s);

}  // namespace ftsim::world
