#include <gtest/gtest.h>

#include "ftsim/vision/camera_model.h"
#include "ftsim/vision/camera_model_check.h"
#include "ftsim/vision/camera_model_io.h"
#include "synthetic_cameras.h"

namespace ftsim::vision {
namespace {

using synth::cahv;
using synth::cahvor;
using synth::cahvore;
using synth::kDeg;

struct Case {
  const char* name;
  CameraModel model;
};

std::vector<Case> allModels() {
  return {{"cahv_60", cahv(60 * kDeg)},
          {"cahv_120", cahv(120 * kDeg)},
          {"cahvor_60", cahvor(60 * kDeg)},
          {"cahvor_90", cahvor(90 * kDeg)},
          {"cahvore_fisheye_120", cahvore(0.0)},
          {"cahvore_general_0.4_120", cahvore(0.4)},
          {"cahvore_perspective_120", cahvore(1.0)},
          {"cahvore_general_0.4_60", cahvore(0.4, 60 * kDeg)}};
}

TEST(CameraModel, RoundTripOverFullImageGridBelowMicroPixel) {
  for (const Case& c : allModels()) {
    SCOPED_TRACE(c.name);
    // Every pixel of the image, at two ranges (the CAHVORE pupil moves).
    for (double range : {0.5, 5.0}) {
      const RoundTripStats s = roundTrip(c.model, 1.0, range);
      EXPECT_EQ(s.pixels, static_cast<long>(c.model.width) * c.model.height);
      EXPECT_EQ(s.failed, 0);
      EXPECT_LT(s.max_error, 1e-6) << "worst pixel " << s.worst_pixel.transpose();
    }
  }
}

TEST(CameraModel, FieldOfViewMatchesConstruction) {
  // Radial terms are tiny for the 120° cases, so the edge-to-edge angle is
  // close to the field of view the focal length was chosen for.
  EXPECT_NEAR(fieldOfView(cahv(60 * kDeg)).horizontal, 60 * kDeg, 0.3 * kDeg);
  EXPECT_NEAR(fieldOfView(cahv(120 * kDeg)).horizontal, 120 * kDeg, 0.3 * kDeg);
  for (double lin : {0.0, 0.4, 1.0})
    EXPECT_NEAR(fieldOfView(cahvore(lin)).horizontal, 120 * kDeg, 3 * kDeg) << lin;
}

TEST(CameraModel, AnalyticJacobianMatchesCentralDifferences) {
  for (const Case& c : allModels()) {
    SCOPED_TRACE(c.name);
    const JacobianStats s = jacobianCheck(c.model, 11, 1.5);
    EXPECT_EQ(s.points, 121);
    EXPECT_LT(s.max_rel_error, 1e-6);
  }
}

TEST(CameraModel, JacobianNearTheOpticalAxis) {
  for (const Case& c : allModels()) {
    SCOPED_TRACE(c.name);
    const Vec3 p = c.model.c + 2.0 * c.model.o.normalized() + Vec3(1e-12, 0, 0);
    const Projection pr = project(c.model, p, true);
    ASSERT_TRUE(pr.ok());
    const Mat23 num = numericJacobian(c.model, p);
    EXPECT_LT((pr.jacobian - num).norm() / num.norm(), 1e-6);
  }
}

TEST(CameraModel, PointsBehindTheCameraAreAStatusNotGarbage) {
  for (const Case& c : allModels()) {
    SCOPED_TRACE(c.name);
    const Vec3 behind = c.model.c - 2.0 * c.model.a;
    const Projection pr = project(c.model, behind);
    EXPECT_FALSE(pr.ok());
  }
  // A perspective CAHVORE cannot image a point 100° off its axis.
  CameraModel m = cahvore(1.0);
  const Vec3 side = m.a.cross(m.v).normalized();
  const Vec3 p = m.c + std::cos(100 * kDeg) * m.o + std::sin(100 * kDeg) * side;
  EXPECT_FALSE(project(m, p).ok());
  // A fisheye does image a point 80° off its axis.
  CameraModel f = cahvore(0.0);
  const Vec3 q =
      f.c + std::cos(80 * kDeg) * f.o + std::sin(80 * kDeg) * f.a.cross(f.v).normalized();
  EXPECT_TRUE(project(f, q).ok());
}

TEST(CameraModel, UnprojectGivesUnitDirectionsPointingForward) {
  for (const Case& c : allModels()) {
    SCOPED_TRACE(c.name);
    const Ray r = unproject(c.model, Vec2(10, 20));
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r.direction.norm(), 1.0, 1e-12);
    EXPECT_GT(r.direction.dot(c.model.a), 0);
  }
}

TEST(CameraModel, CahvoreOriginMovesAlongTheOpticalAxis) {
  const CameraModel m = cahvore(0.4);
  const Ray centre = unproject(m, Vec2(199.5, 149.5));
  const Ray edge = unproject(m, Vec2(0, 0));
  EXPECT_LT((centre.origin - m.c).norm(), 1e-6);
  const Vec3 shift = edge.origin - m.c;
  EXPECT_GT(shift.norm(), 1e-5);
  EXPECT_NEAR(std::abs(shift.normalized().dot(m.o)), 1.0, 1e-12);
}

TEST(CameraModel, RigidTransformMovesTheCamera) {
  for (const Case& c : allModels()) {
    SCOPED_TRACE(c.name);
    const Mat3 r = Eigen::AngleAxisd(0.7, Vec3(0.2, -0.3, 1).normalized()).toRotationMatrix();
    const Vec3 t(3, -2, 0.5);
    const CameraModel moved = transformed(c.model, r, t);
    const Vec3 p = c.model.c + 3 * c.model.a + Vec3(0.1, 0.2, -0.1);
    const Projection a = project(c.model, p), b = project(moved, r * p + t);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_LT((a.pixel - b.pixel).norm(), 1e-9);
  }
}

TEST(CameraModel, HalvingMapsPixelCentresOfTheBoxFilteredImage) {
  for (const Case& c : allModels()) {
    SCOPED_TRACE(c.name);
    const CameraModel h = halved(c.model);
    EXPECT_EQ(h.width, c.model.width / 2);
    EXPECT_EQ(h.height, c.model.height / 2);
    const Vec3 p = c.model.c + 2 * c.model.a + Vec3(0.3, -0.2, 0.1);
    const Projection full = project(c.model, p), half = project(h, p);
    ASSERT_TRUE(full.ok() && half.ok());
    EXPECT_LT((half.pixel - (full.pixel - Vec2(0.5, 0.5)) / 2).norm(), 1e-9);
    // Pixel (0, 0) of the half image is the mean of full pixels (0..1, 0..1).
    const Ray r = unproject(h, Vec2(0, 0));
    const Projection back = project(c.model, r.origin + 2 * r.direction);
    EXPECT_LT((back.pixel - Vec2(0.5, 0.5)).norm(), 1e-6);
  }
}

TEST(CameraModel, RealNavcamProjectsAPointThreeMetresAheadIntoTheImage) {
  const CameraModel m = readCameraModel(
      FTSIM_SOURCE_DIR "/data/mars/NRB_701383954RAS_F0933408NCAM00200M1.cahvor");
  EXPECT_EQ(m.type, CameraModelType::kCahvor);
  EXPECT_EQ(m.width, 1024);
  EXPECT_EQ(m.height, 1024);
  // 3 m ahead of the camera, on the nav-frame plane z = 0 (rover frame: x
  // forward, z down; the mast camera is 1.84 m above it).
  const Vec3 ahead = m.c + Vec3(3, 0, -m.c.z());
  const Projection p = project(m, ahead);
  ASSERT_TRUE(p.ok());
  EXPECT_GT(p.pixel.x(), 0);
  EXPECT_LT(p.pixel.x(), 1023);
  EXPECT_GT(p.pixel.y(), 0);
  EXPECT_LT(p.pixel.y(), 1023);
  // MSL Navcams have a 45° square field of view and ~1220 px focal length.
  EXPECT_NEAR(fieldOfView(m).horizontal / kDeg, 45, 1);
  EXPECT_NEAR(internals(m).hs, 1220, 5);
  const RoundTripStats s = roundTrip(m, 8.0);
  EXPECT_EQ(s.failed, 0);
  EXPECT_LT(s.max_error, 1e-6);
}

TEST(CameraModel, CheckModelRejectsDegenerateVectors) {
  CameraModel m = cahv();
  EXPECT_EQ(checkModel(m), "");
  m.h = 3 * m.a;
  EXPECT_NE(checkModel(m), "");
  m = cahv();
  m.width = 0;
  EXPECT_NE(checkModel(m), "");
}

}  // namespace
}  // namespace ftsim::vision
