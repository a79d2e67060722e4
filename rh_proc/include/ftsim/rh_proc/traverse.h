// The closed navigation loop of one traverse — the master's flight software:
//
//   acquire the stereo pair (CameraPort; the simulated world renders it at
//   the rover's TRUE pose)
//   → StereoJob → range points (rover frame)
//   → GestaltJob with the ODOMETRY pose estimate and the master's map
//     (and, when the best forward vote is below min-fwd-threshold, the rear
//     pair's points as well)
//   → the chosen arc, driven one step (MobilityPort; the world adds slip)
//   → next cycle
//
// until the true position is within the goal tolerance, the odometry
// estimate says it is (the rover stops there: arrived-off-goal), the rover
// enters a hazard (ground truth, read through GroundTruthPort by the
// experiment's end conditions only), GESTALT finds no safe arc, or the cycle
// budget runs out.
//
// Everything runs on the mission clock (mission.h): acquisition, every job
// under its redundancy policy, the drive step. Cycle and job records carry
// mission time, and the master's state digest after each cycle.
//
// In front of GESTALT the master filters the range points as a real rover's
// navigation software would: points over the rover's own footprint (its
// body and mast, which the renderer draws into the images, and the ground
// they hide) are masked, and points beyond max-point-range from their pair
// are dropped (see TraverseParams for the measured errors behind it).
//
// Jobs go through a JobComputer: on the master alone or through a redundancy
// policy on worker processes — the loop is the same, so all accept the same
// arcs. The authoritative state (MasterState: map, pose estimate) stays
// here, on the master.
//
// Deterministic for a scenario seed: the same config and seed give the same
// records (host times excepted) on a quiet or a loaded host. Single-threaded;
// one Traverse per thread.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/coproc/job_kinds.h"
#include "ftsim/coproc/nav_jobs.h"
#include "ftsim/nav/gestalt_params.h"
#include "ftsim/rh_proc/master_state.h"
#include "ftsim/rh_proc/mission.h"
#include "ftsim/rh_proc/ports.h"
#include "ftsim/rh_proc/redundancy.h"
#include "ftsim/vision/stereo_params.h"

namespace ftsim::rh_proc {

/// The stereo set-up of navigation imaging (512×512 pairs reduced by the
/// pyramid, as the seed's Table 2: "512×512 down to 128×128").
vision::StereoParams traverseStereoDefaults();

struct TraverseParams {
  std::string camera = "front-haz";      ///< pair imaged every cycle
  std::string rear_camera = "rear-haz";  ///< pair added when forward votes are poor; "" = none
  int max_cycles = 150;                  ///< step budget, > 0
  bool stop_at_hazard = true;            ///< end the traverse when ground truth says hazard
  int picture_every = 10;                ///< diagnostic picture every N cycles; 0 = none
  /// [m] Self mask: range points whose rover-frame (x, y) fall inside the
  /// rover's own footprint (world.rover length × width) grown by this much
  /// are dropped before GESTALT (the body, the mast and the ground hidden
  /// under them); < 0 = off.
  double self_mask_margin = 0.05;
  /// [m] Range points farther than this from the stereo pair that imaged
  /// them are dropped before GESTALT; 0 = keep all. For the default front
  /// hazard pair (10 cm baseline, 256 px after the pyramid) the height error
  /// of triangulated points against the true surface grows from under 1 %
  /// of points off by > 5 cm within 1.5 m to 10–20 % at 1.5–3 m and over
  /// 40 % beyond; those points raise false step and roughness hazards over
  /// flat sand (measured on the default scenario, k = 0.02).
  double max_point_range = 1.5;
  vision::StereoParams stereo = traverseStereoDefaults();

  template <class V>
  void visit(V& v) {
    v("camera", camera, "",
      "stereo pair imaged every cycle (front-haz, front-nav, rear-haz, body: world.cameras)");
    v("rear-camera", rear_camera, "",
      "pair added when the best forward vote is below min-fwd-threshold; '' = none");
    v("max-cycles", max_cycles, "", "navigation cycles before the traverse gives up; > 0");
    v("stop-at-hazard", stop_at_hazard, "", "end the traverse when the rover enters a hazard");
    v("picture-every", picture_every, "", "write a diagnostic picture every N cycles; 0 = none");
    v("self-mask-margin", self_mask_margin, "m",
      "drop range points over the rover's own footprint grown by this much; < 0 = off");
    v("max-point-range", max_point_range, "m",
      "drop range points farther than this from their stereo pair; 0 = keep all");
    v.section("stereo", stereo,
              "stereo of navigation imaging; differs from ftsim stereo's Middlebury-tuned "
              "default (full resolution, 7x7, max-cost 14) because the rendered 512x512 pairs "
              "are reduced one level (seed Table 2) and searched over a depth range through "
              "the models, and the 9x9 window with uniqueness 15 is the set-up the traverse "
              "sweep was measured with (max-cost was tuned on Middlebury only)");
  }
  ParamCheck validate() const;
};

/// The master's check of a trusted answer before it acts on it (the answer
/// may be garbage: a simplex co-processor, or replicas that agree on an
/// upset input): "" when it is plausible, else why not. A GESTALT answer
/// must choose a candidate arc, command that arc, and keep the geometry of
/// `map_in` (the map the master sent) with an origin in range.
std::string implausible(const coproc::StereoJobResult& r);
std::string implausible(const nav::GestaltOutput& o, const nav::GestaltParams& gestalt,
                        const nav::MapState& map_in);

/// What the master's range-point filter in front of GESTALT dropped.
struct PointFilterCounts {
  std::size_t self_masked = 0, out_of_range = 0;
};
/// The master's range-point filter (TraverseParams: the self mask over a
/// rover of `rover_length` × `rover_width` [m], and max-point-range from the
/// pair's position [m, rover frame]): appends the points it keeps to `out`.
PointFilterCounts filterRangePoints(const TraverseParams& params, double rover_length,
                                    double rover_width, const Eigen::Vector3f& pair_position,
                                    const std::vector<Eigen::Vector3f>& points,
                                    std::vector<Eigen::Vector3f>& out);

/// Runs one job on the mission clock and says which result to trust (see
/// redundancy.h).
class JobComputer {
 public:
  virtual ~JobComputer() = default;
  virtual JobDecision run(Mission& mission, coproc::JobKind kind, const coproc::Bytes& body) = 0;
};

/// Jobs through a redundancy policy (master-only included).
class PolicyComputer : public JobComputer {
 public:
  PolicyComputer(const RedundancyParams& params, ReplicaRunner& runner,
                 const coproc::ToleranceParams& tolerance = {})
      : params_(params), runner_(runner), tolerance_(tolerance) {}
  JobDecision run(Mission& mission, coproc::JobKind kind, const coproc::Bytes& body) override;

 private:
  RedundancyParams params_;
  ReplicaRunner& runner_;
  coproc::ToleranceParams tolerance_;
};

/// Everything on the master, in this process (the master-only policy).
class InProcessComputer : public JobComputer {
 public:
  explicit InProcessComputer(std::string master = "rad750-133");
  JobDecision run(Mission& mission, coproc::JobKind kind, const coproc::Bytes& body) override {
    return policy_.run(mission, kind, body);
  }

 private:
  MasterRunner runner_;
  PolicyComputer policy_;
};

/// One job of a cycle, as the master saw it.
struct JobRecord {
  coproc::JobKind kind = coproc::JobKind::kStereo;
  std::size_t body_bytes = 0;
  JobDecision decision;  ///< with its mission times (decision.time)
  WorkVector work;       ///< of the accepted result
  Tick acquisition;      ///< [mission time] image acquisition before a stereo job; 0 otherwise
  double host_ms = 0;
  /// Why the master refused the accepted result (it did not decode, or was
  /// implausible: a non-finite point, a command that is not the chosen
  /// arc's, a map whose geometry changed); "" when it used it.
  std::string rejected_by_master;
};

/// What happened in one navigation cycle.
struct CycleRecord {
  int cycle = 0;
  Tick start, end;             ///< mission time at the cycle's start and after its drive
  Tick drive;                  ///< [mission time] spent driving
  voter::Digest state_digest;  ///< MasterState::digest() at the end of the cycle
  vision::Pose true_before, estimate_before;  ///< at imaging time
  vision::Pose true_after, estimate_after;    ///< after driving
  std::uint32_t chosen = 0;
  nav::DriveCommand command;
  nav::VoteRow waypoint, hazard, merged;
  bool rear_imaged = false;
  bool safe = false;                     ///< GESTALT found an arc that is not vetoed
  unsigned hazards = 0;                  ///< world::Hazard bits entered while driving
  double distance_to_goal = 0;           ///< [m] true, after driving
  double path_length = 0;                ///< [m] true, since the start
  double odometry_error = 0;             ///< [m]
  std::size_t stereo_points = 0;         ///< from stereo, forward (+ rear) pairs
  std::size_t points_self_masked = 0;    ///< of those, dropped by the self mask
  std::size_t points_out_of_range = 0;   ///< of those, dropped beyond max-point-range
  std::size_t gestalt_points = 0;        ///< given to GESTALT (the rest)
  vision::StereoWorkCounts stereo_work;  ///< forward (+ rear) pairs
  nav::GestaltWorkCounts gestalt_work;   ///< of the accepted step
  std::vector<JobRecord> jobs;           ///< stereo (1–2), GESTALT (1–2)
  /// Host time [ms]: render, stereo, gestalt (job round trips), drive.
  double host_render_ms = 0, host_stereo_ms = 0, host_gestalt_ms = 0, host_drive_ms = 0;
};

/// How a traverse ended. kReachedGoal: the true position is within the
/// scenario's goal-tolerance. kNoSafeArc: GESTALT vetoed every arc and point
/// turn (the rover stops rather than drive into a hazard it sees; that
/// cycle is recorded, not driven). kArrivedOffGoal: the rover's odometry
/// estimate is within goal-tolerance but the truth is not (it stops where
/// it believes the goal is; final_distance is the odometry miss).
enum class TraverseEnd : std::uint8_t {
  kReachedGoal,
  kHazard,
  kBudget,
  kNoResult,
  kNoSafeArc,
  kArrivedOffGoal
};
std::string_view toString(TraverseEnd e);

struct TraverseSummary {
  TraverseEnd end = TraverseEnd::kBudget;
  int cycles = 0;
  double path_length = 0;        ///< [m] true
  double straight_distance = 0;  ///< [m] start to goal
  double final_distance = 0;     ///< [m] true position to goal at the end
  /// [m] the rover's estimate to the goal at the end (kArrivedOffGoal when
  /// within goal-tolerance while final_distance is not).
  double final_estimated_distance = 0;
  unsigned hazards = 0;  ///< every hazard bit entered
  std::uint64_t seed = 0;
};

/// Observers for output: each cycle's record, and when a diagnostic picture
/// is due, the inputs to draw it.
struct CycleView {
  const CycleRecord& record;
  const cv::Mat& left_image;               ///< forward left image
  const coproc::StereoJobResult& stereo;   ///< forward pair
  const nav::GestaltOutput& gestalt;       ///< accepted step
  const vision::StereoModels& raw_models;  ///< forward pair, rover frame
};

/// What the flight software is told about its task and its body.
struct FlightSetup {
  Eigen::Vector2d goal{0, 0};   ///< [m] world x, y of the commanded goal
  double goal_tolerance = 0.5;  ///< [m] the rover stops when its estimate is this close
  double rover_length = 1.04;   ///< [m] body length (self mask)
  double rover_width = 0.84;    ///< [m] body width (self mask)
  std::uint64_t seed = 0;       ///< the scenario seed, for the summary
};

/// Sees (and may change) the master's state at the start of every cycle,
/// before imaging: the seam a master-state fault injector uses.
using StateHook = std::function<void(int cycle, MasterState& state)>;

class Traverse {
 public:
  /// Ports and mission must outlive the traverse.
  Traverse(const TraverseParams& params, const nav::GestaltParams& gestalt, FlightSetup setup,
           RoverPorts ports, JobComputer& computer, Mission& mission);
  ~Traverse();

  /// Runs the whole traverse. `on_cycle` sees every cycle; `picture_due`
  /// cycles (per picture-every) also get the view for a diagnostic picture.
  TraverseSummary run(
      const std::function<void(const CycleRecord&, const CycleView* picture)>& on_cycle = nullptr);

  void setStateHook(StateHook hook);
  const MasterState& masterState() const;
  const std::vector<CycleRecord>& records() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace ftsim::rh_proc
