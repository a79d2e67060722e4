#include "ftsim/rh_proc/traverse.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"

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
  // Which pairs the rover has is the world's configuration: app::Config
  // checks camera and rear-camera against world.cameras.
  if (camera.empty()) return ParamError{"camera", camera, "the name of a stereo pair"};
  if (auto e = stereo.validate()) return e->within("stereo");
  return std::nullopt;
}

JobDecision PolicyComputer::run(Mission& mission, coproc::JobKind kind, const coproc::Bytes& body) {
  const coproc::ToleranceParams tolerance = tolerance_;
  return runRedundant(params_, runner_, mission, kind, body,
                      [kind, tolerance](const coproc::Bytes& a, const coproc::Bytes& b) {
                        return coproc::tolerantAgree(kind, a, b, tolerance);
                      });
}

namespace {
RedundancyParams masterOnly() {
  RedundancyParams p;
  p.policy = Policy::kMasterOnly;
  return p;
}
}  // namespace

std::string implausible(const coproc::StereoJobResult& r) {
  for (const Eigen::Vector3f& q : r.points)
    if (!q.allFinite()) return "a range point is not finite";
  return {};
}

std::string implausible(const nav::GestaltOutput& o, const nav::GestaltParams& gestalt,
                        const nav::MapState& in) {
  const std::vector<nav::Arc> arcs = nav::candidateArcs(gestalt);
  if (o.chosen >= arcs.size()) return "the chosen arc is not a candidate";
  if (!(o.command == nav::commandFor(gestalt, arcs[o.chosen])))
    return "the drive command is not the chosen arc's";
  const nav::MapState& m = o.map;
  if (!m.consistent() || m.xelts != in.xelts || m.yelts != in.yelts || m.xstep != in.xstep ||
      m.ystep != in.ystep || m.x0 != in.x0 || m.y0 != in.y0)
    return "the map's geometry changed";
  // The next step scrolls from this origin (nav::kMaxLatticeCells).
  if (!m.originInRange()) return "the map's origin lies 2^52 or more cells out";
  return {};
}

PointFilterCounts filterRangePoints(const TraverseParams& params, double rover_length,
                                    double rover_width, const Eigen::Vector3f& at,
                                    const std::vector<Eigen::Vector3f>& points,
                                    std::vector<Eigen::Vector3f>& out) {
  PointFilterCounts n;
  const double mx = 0.5 * rover_length + params.self_mask_margin;
  const double my = 0.5 * rover_width + params.self_mask_margin;
  const bool mask = params.self_mask_margin >= 0;
  const double r2 = params.max_point_range * params.max_point_range;
  out.reserve(out.size() + points.size());
  for (const Eigen::Vector3f& q : points) {
    if (mask && std::abs(q.x()) <= mx && std::abs(q.y()) <= my) {
      ++n.self_masked;
    } else if (params.max_point_range > 0 && (q - at).squaredNorm() > r2) {
      ++n.out_of_range;
    } else {
      out.push_back(q);
    }
  }
  return n;
}

InProcessComputer::InProcessComputer(std::string master)
    : runner_(std::move(master)), policy_(masterOnly(), runner_) {}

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
  State(const TraverseParams& p, const nav::GestaltParams& g, FlightSetup fs, RoverPorts ports,
        JobComputer& c, Mission& m)
      : params(p), gestalt(g), setup(fs), ports(ports), computer(c), mission(m) {}

  template <class Result, class Decode>
  std::optional<Result> runJob(coproc::JobKind kind, const coproc::Bytes& body, CycleRecord& rec,
                               Tick acquisition, Decode decode) {
    const auto t0 = Clock::now();
    JobRecord jr;
    jr.kind = kind;
    jr.body_bytes = body.size();
    jr.acquisition = acquisition;
    jr.decision = computer.run(mission, kind, body);
    jr.host_ms = msSince(t0);
    std::optional<Result> out;
    if (jr.decision.accepted) {
      // The trusted answer may still be garbage (a simplex co-processor, or
      // replicas that agree on an upset input): the master checks that it
      // decodes and is plausible before it acts on it, and otherwise has no
      // result (a detected error; it stops safely).
      try {
        out = decode(*jr.decision.accepted);
        jr.work = coproc::workOfResult(kind, *jr.decision.accepted);
      } catch (const coproc::DecodeError& e) {
        out.reset();
        jr.rejected_by_master = std::string("does not decode: ") + e.what();
      } catch (const InputError& e) {
        out.reset();
        jr.rejected_by_master = std::string("does not decode: ") + e.what();
      }
      if (out) {
        if (const std::string why = implausible(*out); !why.empty()) {
          out.reset();
          jr.rejected_by_master = why;
        }
      }
    }
    rec.jobs.push_back(std::move(jr));
    return out;
  }

  std::string implausible(const coproc::StereoJobResult& r) const {
    return rh_proc::implausible(r);
  }
  std::string implausible(const nav::GestaltOutput& o) const {
    return rh_proc::implausible(o, gestalt, state.map);
  }

  std::optional<coproc::StereoJobResult> stereo(const std::string& camera, std::uint64_t frame_no,
                                                CycleRecord& rec, AcquiredPair& pair) {
    auto t0 = Clock::now();
    const Tick before = mission.now();
    pair = ports.cameras->acquire(camera, frame_no);
    mission.spend(Tick::fromSeconds(mission.models().acquisition_s), "acquire " + camera);
    rec.host_render_ms += msSince(t0);
    coproc::StereoJob job{params.stereo, pair.left, pair.right, pair.models};
    t0 = Clock::now();
    auto r = runJob<coproc::StereoJobResult>(
        coproc::JobKind::kStereo, coproc::encode(job), rec, mission.now() - before,
        [](const coproc::Bytes& b) { return coproc::decodeStereoResult(b); });
    rec.host_stereo_ms += msSince(t0);
    return r;
  }

  // The master's range-point filter in front of GESTALT: the self mask and
  // the range limit of the pair (see TraverseParams). Appends to `out`.
  void filterPoints(const coproc::StereoJobResult& r, const AcquiredPair& pair, CycleRecord& rec,
                    std::vector<Eigen::Vector3f>& out) const {
    rec.stereo_points += r.points.size();
    const PointFilterCounts n = filterRangePoints(params, setup.rover_length, setup.rover_width,
                                                  pair.position, r.points, out);
    rec.points_self_masked += n.self_masked;
    rec.points_out_of_range += n.out_of_range;
    rec.gestalt_points = out.size();
  }

  std::optional<nav::GestaltOutput> gestaltStep(std::vector<Eigen::Vector3f> points,
                                                CycleRecord& rec) {
    coproc::GestaltJob job{gestalt, state.map, std::move(points), state.estimate, setup.goal};
    const auto t0 = Clock::now();
    auto r = runJob<nav::GestaltOutput>(
        coproc::JobKind::kGestalt, coproc::encode(job), rec, Tick(),
        [](const coproc::Bytes& b) { return coproc::decodeGestaltResult(b); });
    rec.host_gestalt_ms += msSince(t0);
    return r;
  }

  const TraverseParams params;
  const nav::GestaltParams gestalt;
  const FlightSetup setup;
  RoverPorts ports;
  JobComputer& computer;
  Mission& mission;
  MasterState state;
  StateHook hook;
  std::vector<CycleRecord> records;
};

Traverse::Traverse(const TraverseParams& params, const nav::GestaltParams& gestalt,
                   FlightSetup setup, RoverPorts ports, JobComputer& computer, Mission& mission) {
  FTSIM_CHECK(!params.validate() && !gestalt.validate(),
              "traverse parameters must be validated before use");
  FTSIM_CHECK(ports.cameras && ports.mobility && ports.truth, "a traverse needs all three ports");
  s_ = std::make_unique<State>(params, gestalt, setup, ports, computer, mission);
  s_->state.estimate = ports.mobility->odometryPose();
  s_->state.map = nav::initMap(gestalt, s_->state.estimate);
}

Traverse::~Traverse() = default;
const std::vector<CycleRecord>& Traverse::records() const { return s_->records; }
const MasterState& Traverse::masterState() const { return s_->state; }
void Traverse::setStateHook(StateHook hook) { s_->hook = std::move(hook); }

TraverseSummary Traverse::run(
    const std::function<void(const CycleRecord&, const CycleView*)>& on_cycle) {
  State& s = *s_;
  TraverseSummary sum;
  sum.seed = s.setup.seed;
  const Eigen::Vector2d goal = s.setup.goal;
  auto distance = [&](const vision::Pose& p) { return std::hypot(goal.x() - p.x, goal.y() - p.y); };
  const TruthReport initial = s.ports.truth->truth();
  sum.straight_distance = distance(initial.true_pose);
  sum.final_distance = initial.distance_to_goal;
  // The goal is reached when the true position is within goal-tolerance.
  // The rover itself only knows its odometry estimate: where that says it
  // has arrived but the truth is farther, it stops there (arrived-off-goal)
  // instead of circling a goal it believes it is on.
  sum.final_estimated_distance = distance(s.state.estimate);
  if (sum.final_distance <= s.setup.goal_tolerance) {
    sum.end = TraverseEnd::kReachedGoal;
    return sum;
  }
  TruthReport truth = initial;
  auto finishRecord = [&](CycleRecord& rec) {
    rec.end = s.mission.now();
    s.state.cycle = static_cast<std::uint64_t>(rec.cycle) + 1;
    rec.state_digest = s.state.digest();
  };
  // A cycle that ends without driving: the rover stays where it is; the
  // record (jobs, decisions) is kept.
  auto recordStopped = [&](CycleRecord& rec) {
    rec.true_after = rec.true_before;
    rec.estimate_after = rec.estimate_before;
    rec.distance_to_goal = truth.distance_to_goal;
    rec.path_length = truth.path_length;
    rec.odometry_error = std::hypot(rec.true_before.x - rec.estimate_before.x,
                                    rec.true_before.y - rec.estimate_before.y);
    finishRecord(rec);
    sum.cycles = rec.cycle + 1;
    s.records.push_back(rec);
  };
  // No trusted result: the master stops safely.
  auto stopNoResult = [&](CycleRecord& rec) {
    recordStopped(rec);
    if (on_cycle) on_cycle(s.records.back(), nullptr);
    sum.end = TraverseEnd::kNoResult;
  };
  for (int c = 0; c < s.params.max_cycles; ++c) {
    s.mission.setCycle(c);
    if (s.hook) s.hook(c, s.state);
    CycleRecord rec;
    rec.cycle = c;
    rec.start = s.mission.now();
    rec.true_before = truth.true_pose;
    rec.estimate_before = s.state.estimate;
    AcquiredPair front;
    auto fwd = s.stereo(s.params.camera, 2 * static_cast<std::uint64_t>(c), rec, front);
    if (!fwd) {
      stopNoResult(rec);
      break;
    }
    rec.stereo_work = fwd->work;
    std::vector<Eigen::Vector3f> fwd_points;
    s.filterPoints(*fwd, front, rec, fwd_points);
    auto step = s.gestaltStep(fwd_points, rec);
    if (!step) {
      stopNoResult(rec);
      break;
    }
    if (step->need_rear_images && !s.params.rear_camera.empty()) {
      // Image rearward too, then decide again from the same input map with
      // both pairs' points.
      AcquiredPair rear;
      auto back = s.stereo(s.params.rear_camera, 2 * static_cast<std::uint64_t>(c) + 1, rec, rear);
      if (!back) {
        stopNoResult(rec);
        break;
      }
      rec.rear_imaged = true;
      std::vector<Eigen::Vector3f> both = std::move(fwd_points);
      s.filterPoints(*back, rear, rec, both);
      addCounts(rec.stereo_work, back->work);
      step = s.gestaltStep(std::move(both), rec);
      if (!step) {
        stopNoResult(rec);
        break;
      }
    }
    s.state.map = step->map;
    rec.chosen = step->chosen;
    rec.command = step->command;
    rec.waypoint = step->waypoint;
    rec.hazard = step->hazard;
    rec.merged = step->merged;
    rec.safe = step->safe;
    rec.gestalt_work = step->work;

    if (!step->safe) {
      // Every arc and turn is vetoed: stop here (not driven).
      recordStopped(rec);
      if (on_cycle) {
        const CycleView view{s.records.back(), front.left, *fwd, *step, front.models};
        on_cycle(s.records.back(), &view);  // always worth a picture
      }
      sum.end = TraverseEnd::kNoSafeArc;
      break;
    }
    const auto t0 = Clock::now();
    const Tick drive_start = s.mission.now();
    s.state.estimate = s.ports.mobility->drive(step->command);
    s.mission.spend(Tick::fromSeconds(s.mission.models().drive_s), "drive");
    rec.drive = s.mission.now() - drive_start;
    rec.host_drive_ms = msSince(t0);
    truth = s.ports.truth->truth();
    rec.true_after = truth.true_pose;
    rec.estimate_after = s.state.estimate;
    rec.hazards = truth.hazards;
    rec.distance_to_goal = truth.distance_to_goal;
    rec.path_length = truth.path_length;
    rec.odometry_error =
        std::hypot(truth.true_pose.x - s.state.estimate.x, truth.true_pose.y - s.state.estimate.y);
    finishRecord(rec);

    sum.cycles = c + 1;
    sum.path_length = truth.path_length;
    sum.final_distance = truth.distance_to_goal;
    sum.final_estimated_distance = distance(s.state.estimate);
    sum.hazards |= truth.hazards;
    s.records.push_back(rec);
    if (on_cycle) {
      const bool picture = s.params.picture_every > 0 && c % s.params.picture_every == 0;
      if (picture) {
        const CycleView view{s.records.back(), front.left, *fwd, *step, front.models};
        on_cycle(s.records.back(), &view);
      } else {
        on_cycle(s.records.back(), nullptr);
      }
    }
    if (sum.final_distance <= s.setup.goal_tolerance) {
      sum.end = TraverseEnd::kReachedGoal;
      break;
    }
    if (sum.final_estimated_distance <= s.setup.goal_tolerance) {
      sum.end = TraverseEnd::kArrivedOffGoal;
      break;
    }
    if (truth.hazards && s.params.stop_at_hazard) {
      sum.end = TraverseEnd::kHazard;
      break;
    }
    sum.end = TraverseEnd::kBudget;
  }
  return sum;
}

}  // namespace ftsim::rh_proc
