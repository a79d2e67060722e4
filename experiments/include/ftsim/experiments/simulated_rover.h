// The simulated Mars yard behind the flight software's ports: a scenario's
// scene rendered through the rover's camera pairs (CameraPort), the
// rocker-bogie rover driving with slip and wheel odometry (MobilityPort), and
// the ground truth experiments are scored against (GroundTruthPort).
//
// Also the two set-ups a traverse needs from the same configuration: what
// the flight software is told (FlightSetup) and the mission clock's models.
//
// Single-threaded: one SimulatedRover per traverse.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "ftsim/rh_proc/mission.h"
#include "ftsim/rh_proc/ports.h"
#include "ftsim/rh_proc/traverse.h"
#include "ftsim/world/camera_rig.h"
#include "ftsim/world/render.h"
#include "ftsim/world/rover.h"
#include "ftsim/world/scenario.h"
#include "ftsim/world/scene.h"
#include "ftsim/world/world_params.h"

namespace ftsim::experiments {

class SimulatedRover : public rh_proc::CameraPort,
                       public rh_proc::MobilityPort,
                       public rh_proc::GroundTruthPort {
 public:
  SimulatedRover(const world::ScenarioParams& scenario, const world::WorldParams& world);

  rh_proc::AcquiredPair acquire(const std::string& camera, std::uint64_t frame) override;
  vision::Pose odometryPose() const override { return rover_.odometryPose(); }
  vision::Pose drive(const nav::DriveCommand& command) override;
  rh_proc::TruthReport truth() const override;

  rh_proc::RoverPorts ports() { return {this, this, this}; }
  const world::Scene& scene() const { return scene_; }
  /// The last drive's full outcome (slip, tilt, nearest hazard, …).
  const std::optional<world::MotionOutcome>& lastMotion() const { return last_; }

 private:
  const world::StereoRig& rig(const std::string& camera);

  world::WorldParams world_;
  world::Scene scene_;
  world::StereoRenderer renderer_;
  world::RoverSim rover_;
  std::map<std::string, world::StereoRig> rigs_;
  std::optional<world::MotionOutcome> last_;
};

/// What the flight software is told about the scenario and its rover.
rh_proc::FlightSetup flightSetup(const world::ScenarioParams& scenario,
                                 const world::WorldParams& world);

/// Wraps the rover's camera port (a replay seam): given the simulated
/// rover's cameras and its ground truth, returns the port the flight
/// software images through. The returned port must outlive the traverse.
using CameraWrap = std::function<rh_proc::CameraPort&(rh_proc::CameraPort& cameras,
                                                      const rh_proc::GroundTruthPort& truth)>;

/// A closed-loop traverse of one scenario in the simulated yard: the rover,
/// the mission clock and the flight software together.
class YardTraverse {
 public:
  YardTraverse(const world::ScenarioParams& scenario, const world::WorldParams& world,
               const nav::GestaltParams& gestalt, const rh_proc::TraverseParams& params,
               rh_proc::JobComputer& computer, rh_proc::MissionModels models,
               const CameraWrap& camera_wrap = nullptr);

  rh_proc::TraverseSummary run(
      const std::function<void(const rh_proc::CycleRecord&, const rh_proc::CycleView*)>& on_cycle =
          nullptr) {
    return traverse_.run(on_cycle);
  }
  const world::Scene& scene() const { return rover_.scene(); }
  const std::vector<rh_proc::CycleRecord>& records() const { return traverse_.records(); }
  rh_proc::Traverse& flight() { return traverse_; }
  rh_proc::Mission& mission() { return mission_; }

 private:
  rh_proc::RoverPorts portsWith(const CameraWrap& camera_wrap);

  SimulatedRover rover_;
  rh_proc::Mission mission_;
  rh_proc::Traverse traverse_;
};

/// The processor models by name (configs/processors), loaded once per
/// directory and kept for the life of the program (models are immutable).
const std::map<std::string, timing::ProcessorModel>& processorsIn(const std::string& dir);

/// Mission models of a master-only computer on `master` (from `processors_dir`)
/// with default costs and the seed's acquisition and drive times.
rh_proc::MissionModels masterOnlyModels(const std::string& master = "rad750-133",
                                        const std::string& processors_dir = "configs/processors");

}  // namespace ftsim::experiments
