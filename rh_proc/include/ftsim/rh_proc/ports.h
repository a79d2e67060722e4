// The flight software's ports to the rover's hardware (F Prime style): the
// navigation loop reaches cameras and wheels only through these small
// interfaces. The simulated world implements them (experiments/), a test
// can script them, and the flight software knows nothing else of the world.
//
// GroundTruthPort is not hardware: it is the experiment's view of what
// really happened, read after each drive for records and for the
// experiment's end conditions (goal reached, hazard entered). The flight
// software never uses it for a decision.
//
// Threading: ports are called from the thread running the traverse.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "ftsim/nav/gestalt.h"
#include "ftsim/vision/pose.h"
#include "ftsim/vision/rectify.h"

namespace ftsim::rh_proc {

/// One stereo pair as a camera pair delivers it.
struct AcquiredPair {
  cv::Mat left, right;          ///< 8-bit images
  vision::StereoModels models;  ///< the pair's camera models, rover frame
  Eigen::Vector3f position;     ///< [m] the pair's midpoint, rover frame
};

class CameraPort {
 public:
  virtual ~CameraPort() = default;
  /// Images the pair `camera` ("front-haz", …); `frame` numbers the exposure.
  virtual AcquiredPair acquire(const std::string& camera, std::uint64_t frame) = 0;
};

class MobilityPort {
 public:
  virtual ~MobilityPort() = default;
  /// The wheel-odometry integrator's pose (what the rover can know).
  virtual vision::Pose odometryPose() const = 0;
  /// Drives one commanded step; returns the odometry pose after it.
  virtual vision::Pose drive(const nav::DriveCommand& command) = 0;
};

/// What really happened (experiment side).
struct TruthReport {
  vision::Pose true_pose;
  unsigned hazards = 0;         ///< world::Hazard bits entered during the last drive
  double distance_to_goal = 0;  ///< [m] true position to the goal
  double path_length = 0;       ///< [m] true distance driven since the start
};

class GroundTruthPort {
 public:
  virtual ~GroundTruthPort() = default;
  virtual TruthReport truth() const = 0;
};

/// The three ports of one rover.
struct RoverPorts {
  CameraPort* cameras = nullptr;
  MobilityPort* mobility = nullptr;
  const GroundTruthPort* truth = nullptr;
};

}  // namespace ftsim::rh_proc
