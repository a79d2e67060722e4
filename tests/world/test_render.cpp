// Stereo rendering: true range, shading, shadows, noise, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "ftsim/vision/pose.h"
#include "ftsim/world/camera_rig.h"
#include "ftsim/world/render.h"
#include "ftsim/world/scene.h"
#include "world_fixtures.h"

namespace ftsim::world {
namespace {

using testing::kDeg;
using vision::Pose;

RoverParams bodiless() {
  RoverParams r;
  r.body_height = 0;
  r.mast_width = 0;
  return r;
}

CameraMountParams smallMount(CameraMountParams m, int w, int h) {
  m.width = w;
  m.height = h;
  return m;
}

RenderParams quiet() {
  RenderParams p;
  p.noise_sigma = 0;
  return p;
}

bool equalImages(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

class FlatPlane : public ::testing::TestWithParam<LensModel> {};

// The true range of every pixel is the distance along its ray to the plane
// (inside the yard the heightfield, beyond it the plane outside), or +inf.
TEST_P(FlatPlane, RangeIsTheAnalyticRayPlaneDistance) {
  const Scene s = Scene::generate(testing::flatYard(8.0, 6, 50, true), 1);
  const GroundPlane& g = s.terrain().outside();
  CameraMountParams m = smallMount(GetParam() == LensModel::kCahvore  ? frontHazardMount()
                                   : GetParam() == LensModel::kCahvor ? frontNavMount()
                                                                      : bodyMount(),
                                   96, 72);
  m.model = GetParam();
  if (m.model == LensModel::kCahv) m.hfov_deg = 90;
  m.tilt_deg = 5;  // the horizon in view: near ground, far plane and sky
  const RoverParams rover = bodiless();
  const StereoRig rig("test", m, rover);
  RenderParams rp = quiet();
  rp.max_range = 40;
  const StereoRenderer r(s, rover, rp, SunParams{});
  const Pose pose{4.2, 3.7, g.at(4.2, 3.7) + 0.05, 0.04, -0.06, 0.7};
  const StereoFrame f = r.render(rig, pose);
  int surface = 0, sky = 0, outside = 0;
  for (const RenderedView* v : {&f.left, &f.right}) {
    const vision::CameraModel world_model = vision::inWorld(v->model, pose);
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        const vision::Ray ray = vision::unproject(world_model, Vec2(x, y));
        ASSERT_TRUE(ray.ok());
        const Vec3& o = ray.origin;
        const Vec3& d = ray.direction;
        const double den = d.z() - g.gx * d.x() - g.gy * d.y();
        const double t = (g.at(o.x(), o.y()) - o.z()) / den;
        const float range = v->range.at<float>(y, x);
        if (den < 0 && t > 0 && t < rp.max_range - 1e-3) {
          ASSERT_NEAR(range, t, 2e-5 * t + 1e-6) << x << " " << y;
          ++surface;
          const Vec3 p = o + t * d;
          outside += s.terrain().heights().contains(p.x(), p.y()) ? 0 : 1;
        } else if (den >= 0 || t < 0 || t > rp.max_range + 1e-3) {
          ASSERT_TRUE(std::isinf(range) && range > 0) << x << " " << y;
          ++sky;
        }
      }
  }
  EXPECT_GT(surface, 2000);
  EXPECT_GT(outside, 100);  // the plane beyond the yard is in view too
  EXPECT_GT(sky, 100);
}

INSTANTIATE_TEST_SUITE_P(Models, FlatPlane,
                         ::testing::Values(LensModel::kCahv, LensModel::kCahvor,
                                           LensModel::kCahvore));

TEST(Render, LambertianShadingOfAPlainFlatYard) {
  const Scene s = Scene::generate(testing::flatYard(6.0, 0, 0, true), 1);
  const RoverParams rover = bodiless();
  const StereoRig rig("nav", smallMount(frontNavMount(), 64, 48), rover);
  RenderParams rp = quiet();
  SunParams sun;
  sun.elevation_deg = 38;
  const StereoRenderer r(s, rover, rp, sun);
  const StereoFrame f = r.render(rig, Pose{2, 3, 0, 0, 0, 0.2});
  const double expected =
      rp.exposure * 0.28 * (rp.ambient + (1 - rp.ambient) * std::sin(38 * kDeg));
  int n = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      if (!std::isfinite(f.left.range.at<float>(y, x))) continue;
      EXPECT_NEAR(f.left.image.at<std::uint8_t>(y, x), expected, 0.51);
      ++n;
    }
  EXPECT_EQ(n, 64 * 48);
}

TEST(Render, SkyIsInfiniteRangeAtTheSkyValue) {
  const Scene s = Scene::generate(testing::flatYard(4.0), 1);
  const RoverParams rover = bodiless();
  CameraMountParams m = smallMount(frontNavMount(), 32, 32);
  m.tilt_deg = -40;  // looking up
  const StereoRig rig("up", m, rover);
  const RenderParams rp = quiet();
  const StereoFrame f =
      StereoRenderer(s, rover, rp, SunParams{}).render(rig, Pose{2, 2, 0, 0, 0, 0});
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      EXPECT_TRUE(std::isinf(f.left.range.at<float>(y, x)));
      EXPECT_EQ(f.left.image.at<std::uint8_t>(y, x), rp.sky);
    }
}

TEST(Render, SameSeedRendersIdenticallyAndTheFrameSelectsTheNoise) {
  const YardParams p = testing::rockyYard(3.0, 0.19);
  const Scene a = Scene::generate(p, 21), b = Scene::generate(p, 21);
  const RoverParams rover;
  const StereoRig rig("haz", smallMount(frontHazardMount(), 80, 64), rover);
  const Pose pose{0.8, 1.5, a.terrain().height(0.8, 1.5), 0, 0, 0.1};
  const StereoRenderer ra(a, rover, RenderParams{}, SunParams{});
  const StereoRenderer rb(b, rover, RenderParams{}, SunParams{});
  const StereoFrame f1 = ra.render(rig, pose, 3), f2 = rb.render(rig, pose, 3),
                    f3 = ra.render(rig, pose, 4);
  EXPECT_TRUE(equalImages(f1.left.image, f2.left.image));
  EXPECT_TRUE(equalImages(f1.right.image, f2.right.image));
  EXPECT_EQ(std::memcmp(f1.left.range.data, f2.left.range.data, f1.left.range.total() * 4), 0);
  EXPECT_FALSE(equalImages(f1.left.image, f3.left.image));  // other noise
  EXPECT_EQ(std::memcmp(f1.left.range.data, f3.left.range.data, f1.left.range.total() * 4), 0);
  EXPECT_FALSE(equalImages(f1.left.image, f1.right.image));
}

TEST(Render, GaussianNoiseHasTheConfiguredSigma) {
  const Scene s = Scene::generate(testing::rockyYard(3.0, 0.05), 2);
  const RoverParams rover;
  const StereoRig rig("nav", smallMount(frontNavMount(), 128, 96), rover);
  RenderParams noisy;
  noisy.noise_sigma = 3;
  const Pose pose{0.5, 1.5, s.terrain().height(0.5, 1.5), 0, 0, 0};
  const cv::Mat a = StereoRenderer(s, rover, noisy, SunParams{}).render(rig, pose).left.image;
  const cv::Mat b = StereoRenderer(s, rover, quiet(), SunParams{}).render(rig, pose).left.image;
  double sum = 0, sq = 0;
  int n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const int va = a.at<std::uint8_t>(y, x), vb = b.at<std::uint8_t>(y, x);
      if (vb < 15 || vb > 240) continue;
      sum += va - vb;
      sq += (va - vb) * (va - vb);
      ++n;
    }
  ASSERT_GT(n, 5000);
  EXPECT_NEAR(sum / n, 0, 0.1);
  EXPECT_NEAR(std::sqrt(sq / n), 3.0, 0.2);
}

// Both eyes see the same world-fixed surface: a point seen by both has the
// same intensity in each (Lambertian shading does not depend on the view).
TEST(Render, BothEyesSeeTheSameSurface) {
  const Scene s = Scene::generate(testing::rockyYard(4.0, 0.10), 5);
  const RoverParams rover;
  const StereoRig rig("nav", smallMount(frontNavMount(), 192, 160), rover);
  const Pose pose = Pose{0.4, 2.0, s.terrain().height(0.4, 2.0), 0, 0, 0.05};
  const StereoFrame f = StereoRenderer(s, rover, quiet(), SunParams{}).render(rig, pose);
  const vision::CameraModel lw = vision::inWorld(f.left.model, pose);
  const vision::CameraModel rw = vision::inWorld(f.right.model, pose);
  auto bilinear = [](const cv::Mat& img, double u, double v) {
    const int i = static_cast<int>(u), j = static_cast<int>(v);
    const double a = u - i, b = v - j;
    auto at = [&](int y, int x) { return static_cast<double>(img.at<std::uint8_t>(y, x)); };
    return (1 - b) * ((1 - a) * at(j, i) + a * at(j, i + 1)) +
           b * ((1 - a) * at(j + 1, i) + a * at(j + 1, i + 1));
  };
  double matched = 0, shifted = 0;
  int n = 0;
  for (int y = 8; y < 152; y += 2)
    for (int x = 8; x < 184; x += 2) {
      const float r = f.left.range.at<float>(y, x);
      if (!std::isfinite(r)) continue;
      const vision::Ray ray = vision::unproject(lw, Vec2(x, y));
      const Vec3 p = ray.origin + r * ray.direction;
      const vision::Projection q = vision::project(rw, p);
      if (!q.ok() || q.pixel.x() < 1 || q.pixel.y() < 1 || q.pixel.x() > 189 || q.pixel.y() > 157)
        continue;
      const int qi = static_cast<int>(std::lround(q.pixel.x())),
                qj = static_cast<int>(std::lround(q.pixel.y()));
      if (std::abs(f.right.range.at<float>(qj, qi) - (p - rw.c).norm()) > 0.01)
        continue;  // occluded
      const double l = f.left.image.at<std::uint8_t>(y, x);
      matched += std::abs(l - bilinear(f.right.image, q.pixel.x(), q.pixel.y()));
      shifted += std::abs(l - bilinear(f.right.image, q.pixel.x() - 6, q.pixel.y()));
      ++n;
    }
  ASSERT_GT(n, 3000);
  EXPECT_LT(matched / n, 2.5);
  EXPECT_LT(matched / n, 0.4 * shifted / n);
}

TEST(Render, RocksAreDarkerThanTheSoil) {
  const Scene s = Scene::withRocks(testing::flatYard(5.0, 0, 0, true), 1,
                                   {testing::roundRock(3.0, 2.5, 0.6, 0.3)});
  const RoverParams rover = bodiless();
  const StereoRig rig("nav", smallMount(frontNavMount(), 128, 128), rover);
  SunParams sun;
  sun.elevation_deg = 85;
  RenderParams rp = quiet();
  rp.shadows = false;
  const Pose pose{0.8, 2.5, 0, 0, 0, 0};
  const StereoFrame f = StereoRenderer(s, rover, rp, sun).render(rig, pose);
  const vision::CameraModel lw = vision::inWorld(f.left.model, pose);
  double rock = 0, soil = 0;
  int nr = 0, ns = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      const float r = f.left.range.at<float>(y, x);
      if (!std::isfinite(r)) continue;
      const vision::Ray ray = vision::unproject(lw, Vec2(x, y));
      const Vec3 p = ray.origin + r * ray.direction;
      const double v = f.left.image.at<std::uint8_t>(y, x);
      if (p.z() > 0.15) {
        rock += v;
        ++nr;
      } else if (p.z() < 1e-4) {
        soil += v;
        ++ns;
      }
    }
  ASSERT_GT(nr, 100);
  ASSERT_GT(ns, 1000);
  EXPECT_LT(rock / nr, 0.65 * soil / ns);
}

TEST(Render, TerrainAndRoverShadowsAreSwitchable) {
  const Scene s = Scene::withRocks(testing::flatYard(5.0, 0, 0, true), 1,
                                   {testing::roundRock(2.2, 2.8, 0.4, 0.3)});
  const RoverParams rover;
  const StereoRig rig("haz", smallMount(frontHazardMount(), 96, 96), rover);
  const Pose pose{1.0, 2.5, 0, 0, 0, 0};
  RenderParams on = quiet(), no_rover = quiet(), off = quiet();
  no_rover.rover_shadow = false;
  off.shadows = false;
  const vision::CameraModel lw = vision::inWorld(rig.models().left, pose);
  // Sun from the south: the rock's shadow falls north of it, beside it in view.
  // Sun from the west, behind the rover: the body and mast shadows fall ahead.
  for (const double azimuth : {270.0, 180.0}) {
    SunParams sun;
    sun.elevation_deg = 30;
    sun.azimuth_deg = azimuth;
    const StereoFrame a = StereoRenderer(s, rover, on, sun).render(rig, pose);
    const StereoFrame b = StereoRenderer(s, rover, no_rover, sun).render(rig, pose);
    const StereoFrame c = StereoRenderer(s, rover, off, sun).render(rig, pose);
    int rock_shadow = 0, rover_shadow = 0, blocked = 0;
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 96; ++x) {
        const float r = c.left.range.at<float>(y, x);
        ASSERT_EQ(std::memcmp(&r, &a.left.range.at<float>(y, x), 4), 0);
        const int va = a.left.image.at<std::uint8_t>(y, x),
                  vb = b.left.image.at<std::uint8_t>(y, x),
                  vc = c.left.image.at<std::uint8_t>(y, x);
        ASSERT_LE(va, vb);  // shadows only darken
        ASSERT_LE(vb, vc);
        if (!std::isfinite(r)) continue;
        const vision::Ray ray = vision::unproject(lw, Vec2(x, y));
        const Vec3 p = ray.origin + r * ray.direction;
        if (vb < vc - 20 && p.z() < 1e-3) {
          // On the ground down-sun of the rock, where the ray to the sun is blocked.
          ++rock_shadow;
          if (azimuth == 270.0) {
            EXPECT_GT(p.y(), 2.8) << x << " " << y;
          } else {
            EXPECT_GT(p.x(), 2.2) << x << " " << y;
          }
          blocked += s.terrain().occluded(p + Vec3(0, 0, 0.001), sun.direction(), 10) ? 1 : 0;
        }
        if (va < vb - 20) ++rover_shadow;
      }
    EXPECT_GE(blocked, rock_shadow * 95 / 100);
    if (azimuth == 270.0) {
      EXPECT_GT(rock_shadow, 30);
    }
    if (azimuth == 180.0) {
      EXPECT_GT(rover_shadow, 30);
    }
  }
}

TEST(Render, TheRoverSeesItsOwnBody) {
  const Scene s = Scene::generate(testing::flatYard(4.0), 1);
  const RoverParams rover;
  const StereoRig rig("haz", smallMount(frontHazardMount(), 64, 64), rover);
  const Pose pose{2, 2, 0, 0, 0, 0.3};
  const StereoFrame f = StereoRenderer(s, rover, quiet(), SunParams{}).render(rig, pose);
  const auto boxes = roverBodyBoxes(rover);
  int body = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const float r = f.left.range.at<float>(y, x);
      const vision::Ray ray = vision::unproject(f.left.model, Vec2(x, y));  // rover frame
      double t = std::numeric_limits<double>::infinity();
      for (const auto& b : boxes) t = std::min(t, boxEntry(b, ray.origin, ray.direction));
      if (std::isfinite(t) && t < (ray.origin.z() / -ray.direction.z())) {
        EXPECT_NEAR(r, t, 1e-4);
        ++body;
      }
    }
  EXPECT_GT(body, 20);  // the bottom rows see the body's front
}

}  // namespace
}  // namespace ftsim::world
