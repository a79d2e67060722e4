// Rendered pairs through the JPL stereo pipeline (vision::StereoPipeline):
// the triangulated points lie at the true range within the expected stereo
// error σz ≈ z²·σd/(f·b) for at least 90 % of the valid pixels, with σd =
// 0.3 px (SAD with parabolic subpixel on 8-bit images with 1.5 DN noise) and
// "within" meaning 3 σz, in depth along the rectified axis. The sun is ahead
// so the rover's own shadow stays out of view.
#include <gtest/gtest.h>

#include <cmath>

#include "ftsim/vision/camera_model.h"
#include "ftsim/vision/stereo.h"
#include "ftsim/world/camera_rig.h"
#include "ftsim/world/render.h"
#include "ftsim/world/scene.h"
#include "world_fixtures.h"

namespace ftsim::world {
namespace {

using vision::Pose;

struct StereoCase {
  const char* name;
  CameraMountParams mount;
  double near, far;  // [m] depth range searched
};

class RenderedStereo : public ::testing::TestWithParam<StereoCase> {};

TEST_P(RenderedStereo, TriangulatesToTheTrueRangeWithinTheStereoError) {
  const StereoCase& c = GetParam();
  const Scene s = Scene::generate(testing::rockyYard(6.0, 0.05), 17);
  const RoverParams rover;
  const StereoRig rig(c.name, c.mount, rover);
  const Pose pose = settle(s.terrain(), rover, 0.8, 3.0, 0.05);
  SunParams sun;
  sun.elevation_deg = 50;
  sun.azimuth_deg = 30;
  const StereoFrame f = StereoRenderer(s, rover, RenderParams{}, sun).render(rig, pose);

  vision::StereoParams sp;
  sp.depth_range = {c.near, c.far};
  const auto pipeline = vision::StereoPipeline::create(sp);
  const vision::StereoResult r = pipeline->run(f.left.image, f.right.image, rig.models());
  ASSERT_TRUE(r.rectified.has_value());
  const vision::CameraModel& rect = r.rectified->left;
  const double focal = vision::internals(rect).hs;
  const double baseline = (r.rectified->right.c - rect.c).norm();
  constexpr double kSigmaD = 0.3;  // [px] subpixel disparity error
  int valid = 0, within = 0;
  for (int y = 0; y < r.xyz.rows; ++y)
    for (int x = 0; x < r.xyz.cols; ++x) {
      const cv::Vec3f q = r.xyz.at<cv::Vec3f>(y, x);
      if (!std::isfinite(q[0])) continue;
      // The true surface along the ray from the left centre through the point.
      const Vec3 p(q[0], q[1], q[2]);
      const Vec3 o = pose.toWorld(rect.c);
      const Vec3 d = (pose.toWorld(p) - o).normalized();
      const RayHit hit = s.terrain().castRay(o, d, 50);
      if (!hit.hit()) continue;
      ++valid;
      const Vec3 dir_body = (p - rect.c).normalized();  // rover frame
      const double z = (p - rect.c).dot(rect.a);
      const double z_true = hit.t * dir_body.dot(rect.a);
      const double sigma_z = z_true * z_true * kSigmaD / (focal * baseline);
      within += std::abs(z - z_true) <= 3 * sigma_z ? 1 : 0;
    }
  ASSERT_GT(valid, static_cast<int>(r.xyz.total() / 4)) << "valid " << valid;
  EXPECT_GE(within, valid * 9 / 10) << within << " of " << valid << " within 3 sigma_z";
}

CameraMountParams sized(CameraMountParams m, int w, int h) {
  m.width = w;
  m.height = h;
  return m;
}

INSTANTIATE_TEST_SUITE_P(
    Pairs, RenderedStereo,
    ::testing::Values(StereoCase{"front_nav", sized(frontNavMount(), 256, 192), 1.0, 8.0},
                      StereoCase{"front_haz", sized(frontHazardMount(), 256, 192), 0.3, 3.0}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace ftsim::world
