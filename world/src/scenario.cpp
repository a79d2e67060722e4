#include "ftsim/world/scenario.h"

#include <cmath>
#include <numbers>

namespace ftsim::world {

ParamCheck ScenarioParams::validate() const {
  if (auto e = firstError({
          checkThat(rock_abundance == 0 || (rock_abundance >= 0.01 && rock_abundance <= 0.5),
                    "rock-abundance", rock_abundance, "0 (the site's) or a value in [0.01, 0.5]"),
          checkRange("slope-deg", slope_deg, 0.0, 45.0),
          checkRange("slope-azimuth-deg", slope_azimuth_deg, -360.0, 360.0),
          checkRange("start[2]", start[2], -360.0, 360.0),
          checkRange("goal-tolerance", goal_tolerance, 0.0, 100.0),
          checkRange("keep-out-radius", keep_out_radius, 0.0, 100.0),
      }))
    return e;
  if (auto e = sun.validate()) return e->within("sun");
  const YardParams yard = sitePreset(site);
  const double w = yard.terrain.width, l = yard.terrain.length;
  const std::string inside = "a point inside the " + paramText(w) + " m x " + paramText(l) +
                             " m yard of site " + std::string(toString(site));
  return firstError({
      checkThat(start[0] >= 0 && start[0] <= w, "start[0]", start[0], inside),
      checkThat(start[1] >= 0 && start[1] <= l, "start[1]", start[1], inside),
      checkThat(goal[0] >= 0 && goal[0] <= w, "goal[0]", goal[0], inside),
      checkThat(goal[1] >= 0 && goal[1] <= l, "goal[1]", goal[1], inside),
  });
}

double ScenarioParams::startYaw() const { return start[2] * std::numbers::pi / 180; }

YardParams yardFor(const ScenarioParams& s) {
  YardParams y = sitePreset(s.site);
  if (s.rock_abundance > 0) y.rocks.abundance = s.rock_abundance;
  y.terrain.slope_deg = s.slope_deg;
  y.terrain.slope_azimuth_deg = s.slope_azimuth_deg;
  return y;
}

std::vector<KeepOut> keepOutsFor(const ScenarioParams& s) {
  if (s.keep_out_radius <= 0) return {};
  return {{s.start[0], s.start[1], s.keep_out_radius}, {s.goal[0], s.goal[1], s.keep_out_radius}};
}

Scene makeScene(const ScenarioParams& s) {
  return Scene::generate(yardFor(s), s.seed, keepOutsFor(s));
}

std::uint64_t slipSeed(const ScenarioParams& s) {
  // A fixed pattern: for the same scenario seed the slip engine starts from
  // another seed than the terrain and rock engines.
  return s.seed ^ 0x5e1f5e1f5e1f5e1fULL;
}

}  // namespace ftsim::world
