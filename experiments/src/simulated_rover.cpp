#include "ftsim/experiments/simulated_rover.h"

#include <cmath>
#include <mutex>

#include "ftsim/base/errors.h"

namespace ftsim::experiments {

SimulatedRover::SimulatedRover(const world::ScenarioParams& scenario,
                               const world::WorldParams& world)
    : world_(world),
      scene_(world::makeScene(scenario)),
      renderer_(scene_, world.rover, world.render, scenario.sun),
      rover_(scene_, world.rover, world.slip, scenario.start[0], scenario.start[1],
             scenario.startYaw(), world::slipSeed(scenario), scenario.goalPoint()) {}

const world::StereoRig& SimulatedRover::rig(const std::string& camera) {
  auto it = rigs_.find(camera);
  if (it == rigs_.end()) {
    const world::CameraMountParams* mount = world_.cameras.find(camera);
    if (!mount) throw ConfigError("camera '" + camera + "': not a stereo pair of world.cameras");
    it = rigs_.emplace(camera, world::StereoRig(camera, *mount, world_.rover)).first;
  }
  return it->second;
}

rh_proc::AcquiredPair SimulatedRover::acquire(const std::string& camera, std::uint64_t frame) {
  const world::StereoRig& r = rig(camera);
  world::StereoFrame f = renderer_.render(r, rover_.truePose(), frame);
  rh_proc::AcquiredPair p;
  p.left = f.left.image;
  p.right = f.right.image;
  p.models = r.models();
  p.position = Eigen::Vector3f(static_cast<float>(r.mount().x), static_cast<float>(r.mount().y),
                               static_cast<float>(r.mount().z));
  return p;
}

vision::Pose SimulatedRover::drive(const nav::DriveCommand& command) {
  const world::Motion motion = command.kind == nav::ArcKind::kPointTurn
                                   ? world::Motion::pointTurn(command.turn)
                                   : world::Motion::arc(command.curvature, command.length);
  last_ = rover_.execute(motion);
  return last_->odometry_pose;
}

rh_proc::TruthReport SimulatedRover::truth() const {
  rh_proc::TruthReport t;
  t.true_pose = rover_.truePose();
  t.hazards = last_ ? last_->hazards : 0u;
  t.distance_to_goal = last_ ? last_->distance_to_goal : rover_.distanceToGoal();
  t.path_length = rover_.pathLength();
  return t;
}

rh_proc::FlightSetup flightSetup(const world::ScenarioParams& scenario,
                                 const world::WorldParams& world) {
  rh_proc::FlightSetup f;
  f.goal = Eigen::Vector2d(scenario.goal[0], scenario.goal[1]);
  f.goal_tolerance = scenario.goal_tolerance;
  f.rover_length = world.rover.length;
  f.rover_width = world.rover.width;
  f.seed = scenario.seed;
  return f;
}

YardTraverse::YardTraverse(const world::ScenarioParams& scenario, const world::WorldParams& world,
                           const nav::GestaltParams& gestalt, const rh_proc::TraverseParams& params,
                           rh_proc::JobComputer& computer, rh_proc::MissionModels models,
                           const CameraWrap& camera_wrap)
    : rover_(scenario, world),
      mission_(std::move(models)),
      traverse_(params, gestalt, flightSetup(scenario, world), portsWith(camera_wrap), computer,
                mission_) {}

rh_proc::RoverPorts YardTraverse::portsWith(const CameraWrap& camera_wrap) {
  rh_proc::RoverPorts p = rover_.ports();  // rover_ is built before traverse_
  if (camera_wrap) p.cameras = &camera_wrap(*p.cameras, rover_);
  return p;
}

const std::map<std::string, timing::ProcessorModel>& processorsIn(const std::string& dir) {
  static std::mutex mutex;
  static std::map<std::string, std::map<std::string, timing::ProcessorModel>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(dir);
  if (it == cache.end()) it = cache.emplace(dir, timing::loadProcessors(dir)).first;
  return it->second;
}

rh_proc::MissionModels masterOnlyModels(const std::string& master,
                                        const std::string& processors_dir) {
  const auto& procs = processorsIn(processors_dir);
  const auto it = procs.find(master);
  if (it == procs.end())
    throw ConfigError("master = '" + master + "': expected a processor in " + processors_dir);
  rh_proc::MissionModels m;
  m.master = &it->second;
  return m;
}

}  // namespace ftsim::experiments
