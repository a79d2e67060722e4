// Rigid poses and the frame conventions every module shares.
//
// Frames are right-handed with z up. The world (Mars yard) frame has x east,
// y north. The rover body frame has x forward, y left, z up (REP-103), origin
// on the ground plane midway between the wheels; camera models of mounted
// cameras and stereo range points are expressed in the rover frame.
//
// Orientation is yaw about z, then pitch about the new y, then roll about the
// new x (R = Rz(yaw)·Ry(pitch)·Rx(roll)). With y to the left, pitch > 0 is
// nose down and roll > 0 is left side up. Angles in radians, lengths in
// metres. Value type; thread-safe.
#pragma once

#include <Eigen/Geometry>

#include "ftsim/vision/camera_model.h"

namespace ftsim::vision {

struct Pose {
  double x = 0, y = 0, z = 0;             ///< position [m]
  double roll = 0, pitch = 0, yaw = 0;    ///< [rad]

  Vec3 position() const { return {x, y, z}; }
  /// Body-to-world rotation.
  Mat3 rotation() const {
    return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
            Eigen::AngleAxisd(roll, Vec3::UnitX()))
        .toRotationMatrix();
  }
  /// A body-frame point in the world frame.
  Vec3 toWorld(const Vec3& body) const { return rotation() * body + position(); }
  /// A world-frame point in the body frame.
  Vec3 toBody(const Vec3& world) const { return rotation().transpose() * (world - position()); }

  bool operator==(const Pose&) const = default;
};

/// A camera model given in the rover frame, placed in the world at `pose`.
inline CameraModel inWorld(const CameraModel& rover_frame_model, const Pose& pose) {
  return transformed(rover_frame_model, pose.rotation(), pose.position());
}

}  // namespace ftsim::vision
