#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "ftsim/vision/rectify.h"
#include "synthetic_cameras.h"

namespace ftsim::vision {
namespace {

using synth::kDeg;
using synth::lookAxes;

// A stereo pair with a 20 cm baseline, toed in and rolled a little so the
// raw epipolar lines are not horizontal.
StereoModels pair(CameraModelType type, double linearity = 1.0) {
  StereoModels p;
  const double f = focalForFieldOfView(320, 70 * kDeg, linearity);
  p.left = makeCahv(320, 240, f, lookAxes(1.0 * kDeg, 20 * kDeg, 0.5 * kDeg), Vec3(0, 0.1, 1.0));
  p.right =
      makeCahv(320, 240, f, lookAxes(-1.5 * kDeg, 21 * kDeg, -0.3 * kDeg), Vec3(0.01, -0.1, 1.01));
  for (CameraModel* m : {&p.left, &p.right}) {
    m->type = type;
    m->o = (m->a + Vec3(0.005, -0.003, 0.002)).normalized();
    m->r = Vec3(0, -0.05, 0.004);
    m->e = Vec3(0.002, 0.001, 0);
    m->linearity = linearity;
  }
  return p;
}

TEST(Rectify, CommonModelsShareAHV) {
  const StereoModels raw = pair(CameraModelType::kCahvor);
  const StereoModels r = rectifiedModels(raw);
  EXPECT_EQ(r.left.type, CameraModelType::kCahv);
  EXPECT_EQ(r.left.a, r.right.a);
  EXPECT_EQ(r.left.h, r.right.h);
  EXPECT_EQ(r.left.v, r.right.v);
  EXPECT_EQ(r.left.c, raw.left.c);
  EXPECT_EQ(r.right.c, raw.right.c);
}

TEST(Rectify, APointLandsOnTheSameRowInBothRectifiedImages) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto [type, lin] :
       {std::pair{CameraModelType::kCahvor, 1.0}, {CameraModelType::kCahvore, 0.5}}) {
    const StereoModels raw = pair(type, lin);
    const StereoModels r = rectifiedModels(raw);
    // Raw images disagree on the row by pixels; rectified ones must not.
    double raw_worst = 0;
    for (int i = 0; i < 200; ++i) {
      const Vec3 p = raw.left.c + (2.5 + u(rng)) * raw.left.a + 0.8 * Vec3(u(rng), u(rng), u(rng));
      const Projection l = project(r.left, p), rr = project(r.right, p);
      ASSERT_TRUE(l.ok() && rr.ok());
      EXPECT_NEAR(l.pixel.y(), rr.pixel.y(), 0.01);
      EXPECT_GT(l.pixel.x(), rr.pixel.x());  // positive disparity
      const Projection rl = project(raw.left, p), rrr = project(raw.right, p);
      if (rl.ok() && rrr.ok())
        raw_worst = std::max(raw_worst, std::abs(rl.pixel.y() - rrr.pixel.y()));
    }
    EXPECT_GT(raw_worst, 1.0);
  }
}

TEST(Rectify, RemapSamplesWhereTheOriginalCameraSawThePoint) {
  const StereoModels raw = pair(CameraModelType::kCahvor);
  const StereoModels r = rectifiedModels(raw);
  const RemapTable t = rectificationMap(raw.left, r.left);
  for (const Vec2& px : {Vec2(160, 120), Vec2(40, 30), Vec2(300, 200)}) {
    const Ray ray = unproject(r.left, px);
    const Projection orig = project(raw.left, ray.origin + 3 * ray.direction);
    ASSERT_TRUE(orig.ok());
    EXPECT_NEAR(t.map_x.at<float>(int(px.y()), int(px.x())), orig.pixel.x(), 1e-3);
    EXPECT_NEAR(t.map_y.at<float>(int(px.y()), int(px.x())), orig.pixel.y(), 1e-3);
  }
}

TEST(Rectify, RectifiedImagesAreRowAligned) {
  // Render a bright dot seen by both raw cameras, rectify both images, and
  // find the dot on the same row.
  const StereoModels raw = pair(CameraModelType::kCahvor);
  const StereoModels r = rectifiedModels(raw);
  const Vec3 dot = raw.left.c + 3.0 * raw.left.a + Vec3(0.2, -0.1, 0.05);
  auto render = [&](const CameraModel& m) {
    cv::Mat img(m.height, m.width, CV_8UC1, cv::Scalar(0));
    const Projection p = project(m, dot);
    cv::circle(img, cv::Point2d(p.pixel.x(), p.pixel.y()), 3, cv::Scalar(255), cv::FILLED);
    return img;
  };
  auto centroidRow = [](const cv::Mat& img) {
    const cv::Moments mo = cv::moments(img);
    return mo.m01 / mo.m00;
  };
  const cv::Mat left = rectifyImage(render(raw.left), rectificationMap(raw.left, r.left));
  const cv::Mat right = rectifyImage(render(raw.right), rectificationMap(raw.right, r.right));
  EXPECT_NEAR(centroidRow(left), centroidRow(right), 0.3);
  EXPECT_NEAR(centroidRow(left), project(r.left, dot).pixel.y(), 0.5);
}

}  // namespace
}  // namespace ftsim::vision
