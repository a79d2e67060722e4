// Self-consistency measurements of a camera model: the project∘unproject
// round trip over a pixel grid and the analytic Jacobian against central
// differences. Used by `ftsim camera check` and by the tests. Pure functions.
#pragma once

#include "ftsim/vision/camera_model.h"

namespace ftsim::vision {

struct RoundTripStats {
  long pixels = 0;        ///< grid pixels tried
  long failed = 0;        ///< pixels whose ray or re-projection failed
  double max_error = 0;   ///< [px] largest |project(unproject(x)) − x|
  double mean_error = 0;  ///< [px]
  Vec2 worst_pixel = Vec2::Zero();
};

/// Unprojects every `step`-th pixel (image corners included), takes the point
/// `range` metres along each ray and projects it back.
RoundTripStats roundTrip(const CameraModel& m, double step, double range = 2.0);

struct JacobianStats {
  long points = 0;
  double max_rel_error = 0;  ///< max ‖J − J_numeric‖ / ‖J_numeric‖ (Frobenius)
};

/// Compares the analytic Jacobian with central differences at points `range`
/// metres along the rays of a grid of `n`×`n` pixels.
JacobianStats jacobianCheck(const CameraModel& m, int n = 9, double range = 2.0);

/// The Jacobian of `project` by central differences with step `h` [m].
Mat23 numericJacobian(const CameraModel& m, const Vec3& point, double h = 1e-6);

}  // namespace ftsim::vision
