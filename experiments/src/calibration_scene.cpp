#include "ftsim/experiments/calibration_scene.h"

#include "ftsim/coproc/job_kinds.h"
#include "ftsim/coproc/nav_jobs.h"
#include "ftsim/world/render.h"
#include "ftsim/world/scenario.h"
#include "ftsim/world/scene.h"

namespace ftsim::experiments {

using namespace timing;  // NOLINT: modelled time

vision::StereoParams calibrationStereo() {
  vision::StereoParams p;
  p.levels = 2;
  p.depth_range = {0.3, 3.0};
  return p;
}

std::vector<ReferenceWork> referenceWork(const world::WorldParams& world,
                                         const nav::GestaltParams& gestalt) {
  const world::ScenarioParams scenario;
  const world::Scene scene = world::makeScene(scenario);
  const world::StereoRenderer renderer(scene, world.rover, world.render, scenario.sun);
  const world::StereoRig rig("front-haz", world.cameras.front_haz, world.rover);
  const vision::Pose pose = world::settle(scene.terrain(), world.rover, scenario.start[0],
                                          scenario.start[1], scenario.startYaw());
  const world::StereoFrame frame = renderer.render(rig, pose, 0);
  const vision::StereoParams sp = calibrationStereo();
  const coproc::StereoJobResult stereo = coproc::decodeStereoResult(coproc::runStereoJob(
      coproc::encode(coproc::StereoJob{sp, frame.left.image, frame.right.image, rig.models()})));
  std::vector<ReferenceWork> out;
  for (const int cm : {50, 20, 10}) {
    nav::GestaltParams g = gestalt;
    g.x0 = 0;
    g.y0 = 0;
    g.xN = 9;  // Table 3: "a 9 meter x 9 meter Grid"
    g.yN = 9;
    g.xstep = g.ystep = cm / 100.0;
    // The seed's GESTALT, as timed in Table 3: the configuration-space patch
    // spans the rover width. (The traverse default, the footprint patch,
    // does more work per cell; the fitted per-unit costs charge it.)
    g.patch_extent = nav::PatchExtent::kWidth;
    const nav::GestaltOutput step =
        nav::gestaltStep(g, nav::initMap(g, pose), stereo.points, pose, scenario.goalPoint());
    timing::WorkVector w = coproc::workOf(stereo.work);
    w += coproc::workOf(step.work);
    out.push_back({cm, w});
  }
  return out;
}

}  // namespace ftsim::experiments
