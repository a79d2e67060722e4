#include "ftsim/rh_proc/traverse.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "ftsim/base/check.h"
#include "ftsim/world/render.h"
#include "ftsim/world/rover.h"

namespace ftsim::rh_proc {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
// Adds counters field by field: work-count structs are flat 64-bit integers.
template <class T>
void addCounts(T& into, const T& more) {
  static_assert(std::is_trivially_copyable_v<T> && sizeof(T) % sizeof(std::int64_t) == 0);
  std::int64_t a[sizeof(T) / 8], b[sizeof(T) / 8];
  std::memcpy(a, &into, sizeof(T));
  std::memcpy(b, &more, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T) / 8; ++i) a[i] += b[i];
  std::memcpy(&into, a, sizeof(T));
}

}  // namespace

vision::StereoParams traverseStereoDefaults() {
  vision::StereoParams p;
  p.levels = 1;                 // 512×512 → 256×256
  p.depth_range = {0.35, 6.0};  // [m] the search range, through the rectified models
  p.window = 9;
  p.prefilter = vision::Prefilter::kXGradient;
  p.uniqueness = 15;
  p.blob_min_pixels = 100;
  return p;
}

ParamCheck TraverseParams::validate() const {
  if (auto e = firstError({checkRange("max-cycles", max_cycles, 1, 100000),
                           checkRange("picture-every", picture_every, 0, 100000),
                           checkRange("self-mask-margin", self_mask_margin, -1.0, 1.0),
                           checkRange("max-point-range", max_point_range, 0.0, 1000.0)}))
    return e;
  auto known = [](const std::string& n) { return world::CameraRigsParams{}.find(n) != nullptr; };
  std::string list;
  for (const auto& n : world::CameraRigsParams::names()) list += (list.empty() ? "" : ", ") + n;
  if (!known(camera)) return ParamError{"camera", camera, "one of " + list};
  if (!rear_camera.empty() && !known(rear_camera))
    return ParamError{"rear-camera", rear_camera, "'' or one of " + list};
  if (auto e = stereo.validate()) return e->within("stereo");
  return std::nullopt;
}

JobDecision InProcessComputer::run(coproc::JobKind kind, const coproc::Bytes& body) {
  JobDecision d;
  d.executions.push_back(executeOnMaster(kind, body, master_));
  if (d.executions.back().completed) {
    d.executions.back().digest = voter::digest(d.executions.back().result);
    d.accepted = d.executions.back().result;
    d.accepted_from = 0;
  }
  return d;
}

JobDecision PolicyComputer::run(coproc::JobKind kind, const coproc::Bytes& body) {
  return runRedundant(params_, runner_, kind, body,
                      [kind](const coproc::Bytes& a, const coproc::Bytes& b) {
                        return coproc::tolerantAgree(kind, a, b);
                      });
}

std::string_view toString(TraverseEnd e) {
  switch (e) {
    case TraverseEnd::kReachedGoal:
      return "reached-goal";
    case TraverseEnd::kHazard:
      return "hazard";
    case TraverseEnd::kBudget:
      return "budget";
    case TraverseEnd::kNoResult:
      return "no-result";
    case TraverseEnd::kNoSafeArc:
      return "no-safe-arc";
    case TraverseEnd::kArrivedOffGoal:
      return "arrived-off-goal";
  }
  return "?";
}

struct Traverse::State {
  State(const world::ScenarioParams& sc, const world::WorldParams& w, const nav::GestaltParams& g,
        const TraverseParams& p, JobComputer& c)
      : scenario(sc),
        world(w),
        gestalt(g),
        params(p),
        computer(c),
        scene(world::makeScene(sc)),
        renderer(scene, w.rover, w.render, sc.sun),
        front(p.camera, *w.cameras.find(p.camera), w.rover),
        rover(scene, w.rover, w.slip, sc.start[0], sc.start[1], sc.startYaw(),
              // Slip noise has its own stream of the scenario seed.
              world::slipSeed(sc), sc.goalPoint()) {
    if (!p.rear_camera.empty())
      rear.emplace(p.rear_camera, *w.cameras.find(p.rear_camera), w.rover);
  }

  template <class Result, class Decode>
  std::optional<Result> runJob(coproc::JobKind kind, const coproc::Bytes& body, CycleRecord& rec,
                               Decode decode) {
    const auto t0 = Clock::now();
    JobRecord jr;
    jr.kind = kind;
    jr.body_bytes = body.size();
    jr.decision = computer.run(kind, body);
    jr.host_ms = msSince(t0);
    std::optional<Result> out;
    if (jr.decision.accepted) {
      out = decode(*jr.decision.accepted);
      jr.work = workOfResult(kind, *jr.decision.accepted);
    }
    rec.jobs.push_back(std::move(jr));
    return out;
  }

  std::optional<coproc::StereoJobResult> stereo(const world::StereoRig& rig, std::uint64_t frame_no,
                                                CycleRecord& rec, cv::Mat* left_out) {
    auto t0 = Clock::now();
    const world::StereoFrame frame = renderer.render(rig, rover.truePose(), frame_no);
    rec.host_render_ms += msSince(t0);
    if (left_out) *left_out = frame.left.image;
    coproc::StereoJob job{params.stereo, frame.left.image, frame.right.image, rig.models()};
    t0 = Clock::now();
    auto r = runJob<coproc::StereoJobResult>(
        coproc::JobKind::kStereo, coproc::encode(job), rec,
        [](const coproc::Bytes& b) { return coproc::decodeStereoResult(b); });
    rec.host_stereo_ms += msSince(t0);
    return r;
  }

  // The master's range-point filter in front of GESTALT: the self mask and
  // the range limit of the pair (see TraverseParams). Appends to `out`.
  void filterPoints(const coproc::StereoJobResult& r, const world::StereoRig& rig, CycleRecord& rec,
                    std::vector<Eigen::Vector3f>& out) const {
    const double mx = 0.5 * world.rover.length + params.self_mask_margin;
    const double my = 0.5 * world.rover.width + params.self_mask_margin;
    const bool mask = params.self_mask_margin >= 0;
    const Eigen::Vector3f pair(static_cast<float>(rig.mount().x), static_cast<float>(rig.mount().y),
                               static_cast<float>(rig.mount().z));
    const double r2 = params.max_point_range * params.max_point_range;
    rec.stereo_points += r.points.size();
    out.reserve(out.size() + r.points.size());
    for (const Eigen::Vector3f& q : r.points) {
      if (mask && std::abs(q.x()) <= mx && std::abs(q.y()) <= my) {
        ++rec.points_self_masked;
      } else if (params.max_point_range > 0 && (q - pair).squaredNorm() > r2) {
        ++rec.points_out_of_range;
      } else {
        out.push_back(q);
      }
    }
    rec.gestalt_points = out.size();
  }

  std::optional<nav::GestaltOutput> gestaltStep(std::vector<Eigen::Vector3f> points,
                                                CycleRecord& rec) {
    coproc::GestaltJob job{gestalt, map, std::move(points), rover.odometryPose(),
                           scenario.goalPoint()};
    const auto t0 = Clock::now();
    auto r = runJob<nav::GestaltOutput>(
        coproc::JobKind::kGestalt, coproc::encode(job), rec,
        [](const coproc::Bytes& b) { return coproc::decodeGestaltResult(b); });
    rec.host_gestalt_ms += msSince(t0);
    return r;
  }

  const world::ScenarioParams scenario;
  const world::WorldParams world;
  const nav::GestaltParams gestalt;
  const TraverseParams params;
  JobComputer& computer;
  world::Scene scene;
  world::StereoRenderer renderer;
  world::StereoRig front;
  std::optional<world::StereoRig> rear;
  world::RoverSim rover;
  nav::MapState map;
  std::vector<CycleRecord> records;
};

Traverse::Traverse(const world::ScenarioParams& scenario, const world::WorldParams& world,
                   const nav::GestaltParams& gestalt, const TraverseParams& params,
                   JobComputer& computer) {
  FTSIM_CHECK(
      !params.validate() && !gestalt.validate() && !world.validate() && !scenario.validate(),
      "traverse parameters must be validated before use");
  s_ = std::make_unique<State>(scenario, world, gestalt, params, computer);
  s_->map = nav::initMap(gestalt, s_->rover.odometryPose());
}

Traverse::~Traverse() = default;
const world::Scene& Traverse::scene() const { return s_->scene; }
const std::vector<CycleRecord>& Traverse::records() const { return s_->records; }

TraverseSummary Traverse::run(
    const std::function<void(const CycleRecord&, const CycleView*)>& on_cycle) {
  State& s = *s_;
  TraverseSummary sum;
  sum.seed = s.scenario.seed;
  const vision::Pose start = s.rover.truePose();
  sum.straight_distance = std::hypot(s.scenario.goal[0] - start.x, s.scenario.goal[1] - start.y);
  sum.final_distance = s.rover.distanceToGoal();
  // The goal is reached when the true position is within goal-tolerance.
  // The rover itself only knows its odometry estimate: where that says it
  // has arrived but the truth is farther, it stops there (arrived-off-goal)
  // instead of circling a goal it believes it is on.
  auto estimatedDistance = [&](const vision::Pose& est) {
    return std::hypot(s.scenario.goal[0] - est.x, s.scenario.goal[1] - est.y);
  };
  sum.final_estimated_distance = estimatedDistance(s.rover.odometryPose());
  if (sum.final_distance <= s.scenario.goal_tolerance) {
    sum.end = TraverseEnd::kReachedGoal;
    return sum;
  }
  for (int c = 0; c < s.params.max_cycles; ++c) {
    CycleRecord rec;
    rec.cycle = c;
    rec.true_before = s.rover.truePose();
    rec.estimate_before = s.rover.odometryPose();
    cv::Mat left;
    auto fwd = s.stereo(s.front, 2 * static_cast<std::uint64_t>(c), rec, &left);
    if (!fwd) {
      sum.end = TraverseEnd::kNoResult;
      break;
    }
    rec.stereo_work = fwd->work;
    std::vector<Eigen::Vector3f> fwd_points;
    s.filterPoints(*fwd, s.front, rec, fwd_points);
    auto step = s.gestaltStep(fwd_points, rec);
    if (!step) {
      sum.end = TraverseEnd::kNoResult;
      break;
    }
    if (step->need_rear_images && s.rear) {
      // Image rearward too, then decide again from the same input map with
      // both pairs' points.
      auto back = s.stereo(*s.rear, 2 * static_cast<std::uint64_t>(c) + 1, rec, nullptr);
      if (!back) {
        sum.end = TraverseEnd::kNoResult;
        break;
      }
      rec.rear_imaged = true;
      std::vector<Eigen::Vector3f> both = std::move(fwd_points);
      s.filterPoints(*back, *s.rear, rec, both);
      addCounts(rec.stereo_work, back->work);
      step = s.gestaltStep(std::move(both), rec);
      if (!step) {
        sum.end = TraverseEnd::kNoResult;
        break;
      }
    }
    s.map = step->map;
    rec.chosen = step->chosen;
    rec.command = step->command;
    rec.waypoint = step->waypoint;
    rec.hazard = step->hazard;
    rec.merged = step->merged;
    rec.safe = step->safe;
    rec.gestalt_work = step->work;

    if (!step->safe) {
      // Every arc and turn is vetoed: stop here (not driven).
      rec.true_after = rec.true_before;
      rec.estimate_after = rec.estimate_before;
      rec.distance_to_goal = s.rover.distanceToGoal();
      rec.path_length = s.rover.pathLength();
      rec.odometry_error = std::hypot(rec.true_before.x - rec.estimate_before.x,
                                      rec.true_before.y - rec.estimate_before.y);
      sum.cycles = c + 1;
      s.records.push_back(rec);
      if (on_cycle) {
        const CycleView view{s.records.back(), left, *fwd, *step, s.front.models(), &s.scene};
        on_cycle(s.records.back(), &view);  // always worth a picture
      }
      sum.end = TraverseEnd::kNoSafeArc;
      break;
    }
    const auto t0 = Clock::now();
    const world::Motion motion =
        step->command.kind == nav::ArcKind::kPointTurn
            ? world::Motion::pointTurn(step->command.turn)
            : world::Motion::arc(step->command.curvature, step->command.length);
    const world::MotionOutcome out = s.rover.execute(motion);
    rec.host_drive_ms = msSince(t0);
    rec.true_after = out.true_pose;
    rec.estimate_after = out.odometry_pose;
    rec.hazards = out.hazards;
    rec.distance_to_goal = out.distance_to_goal;
    rec.path_length = out.path_length;
    rec.odometry_error = out.odometry_error;

    sum.cycles = c + 1;
    sum.path_length = out.path_length;
    sum.final_distance = out.distance_to_goal;
    sum.final_estimated_distance = estimatedDistance(out.odometry_pose);
    sum.hazards |= out.hazards;
    s.records.push_back(rec);
    if (on_cycle) {
      const bool picture = s.params.picture_every > 0 && c % s.params.picture_every == 0;
      if (picture) {
        const CycleView view{s.records.back(), left, *fwd, *step, s.front.models(), &s.scene};
        on_cycle(s.records.back(), &view);
      } else {
        on_cycle(s.records.back(), nullptr);
      }
    }
    if (sum.final_distance <= s.scenario.goal_tolerance) {
      sum.end = TraverseEnd::kReachedGoal;
      break;
    }
    if (sum.final_estimated_distance <= s.scenario.goal_tolerance) {
      sum.end = TraverseEnd::kArrivedOffGoal;
      break;
    }
    if (out.hazards && s.params.stop_at_hazard) {
      sum.end = TraverseEnd::kHazard;
      break;
    }
    sum.end = TraverseEnd::kBudget;
  }
  return sum;
}

}  // namespace ftsim::rh_proc
