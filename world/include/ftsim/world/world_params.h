// The `world` section of the ftsim configuration: the simulated rover (body,
// slip, cameras) and how its images are rendered. What varies per experiment
// (site, seed, start, goal, sun) is in a scenario file instead (scenario.h).
#pragma once

#include "ftsim/base/params.h"
#include "ftsim/world/camera_rig.h"
#include "ftsim/world/render.h"
#include "ftsim/world/rover.h"

namespace ftsim::world {

struct WorldParams {
  RoverParams rover;
  SlipParams slip;
  RenderParams render;
  CameraRigsParams cameras;

  template <class V>
  void visit(V& v) {
    v.section("rover", rover, "rover body and kinematics (seed Table 1 rover parameters)");
    v.section("slip", slip, "wheel slip and heading drift of blind motions");
    v.section("render", render, "image synthesis: shading, shadows, noise");
    v.section("cameras", cameras, "stereo pairs on the rover");
  }
  ParamCheck validate() const {
    if (auto e = rover.validate()) return e->within("rover");
    if (auto e = slip.validate()) return e->within("slip");
    if (auto e = render.validate()) return e->within("render");
    if (auto e = cameras.validate()) return e->within("cameras");
    return std::nullopt;
  }
};

}  // namespace ftsim::world
