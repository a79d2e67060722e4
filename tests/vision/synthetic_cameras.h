// Synthetic camera models for tests: CAHV, CAHVOR and CAHVORE with chosen
// fields of view, distortion and linearity.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "ftsim/vision/camera_model.h"

namespace ftsim::vision::synth {

inline constexpr double kDeg = std::numbers::pi / 180;

/// Camera axes for a camera looking along +x of a z-up frame, yawed and
/// pitched down (camera x right, y down, z forward).
inline Mat3 lookAxes(double yaw, double pitch_down, double roll = 0) {
  const Mat3 base = (Mat3() << 0, 0, 1,  // camera z (forward) = frame +x
                     -1, 0, 0,           // camera x (right)   = frame −y
                     0, -1, 0)           // camera y (down)    = frame −z
                        .finished();
  const Mat3 r =
      (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_down, Vec3::UnitY()) *
       Eigen::AngleAxisd(roll, Vec3::UnitX()))
          .toRotationMatrix();
  return r * base;
}

inline CameraModel cahv(double hfov = 60 * kDeg, int w = 400, int h = 300) {
  return makeCahv(w, h, focalForFieldOfView(w, hfov), lookAxes(0.1, 0.3), Vec3(0.2, -0.1, 1.2));
}

inline CameraModel cahvor(double hfov = 60 * kDeg, int w = 400, int h = 300) {
  CameraModel m =
      makeCahv(w, h, focalForFieldOfView(w, hfov), lookAxes(-0.2, 0.4), Vec3(0.1, 0.3, 1.3));
  m.type = CameraModelType::kCahvor;
  // Optical axis a little off the pointing axis, barrel distortion.
  m.o = (m.a + Vec3(0.01, -0.02, 0.005)).normalized();
  m.r = Vec3(-1e-3, -0.08, 0.01);
  return m;
}

inline CameraModel cahvore(double linearity, double hfov = 120 * kDeg, int w = 400, int h = 300) {
  CameraModel m = makeCahv(w, h, focalForFieldOfView(w, hfov, linearity), lookAxes(0.3, 0.6),
                           Vec3(0.4, 0.05, 0.5));
  m.type = CameraModelType::kCahvore;
  m.o = (m.a + Vec3(-0.01, 0.01, 0.02)).normalized();
  m.r = Vec3(2e-4, -0.01, 0.002);
  m.e = Vec3(0.004, 0.002, -0.001);
  m.linearity = linearity;
  return m;
}

}  // namespace ftsim::vision::synth
