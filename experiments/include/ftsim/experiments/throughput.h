// Throughput vs redundancy: one scenario traverse under each computer
// architecture (a rad-hard master alone, or a master with commercial
// co-processors under a redundancy policy), with every job really run —
// in-process for the master, in worker processes for co-processors — and
// every step charged in modelled time by the calibrated processor models.
//
// Per architecture: modelled compute time per nav cycle (stereo + GESTALT
// with dispatch, transfers, digests and votes), the whole cycle with image
// acquisition and driving, nav cycles and metres per hour, and the speed-up
// over the master-only RAD750 at 133 MHz. Fault-free runs must accept
// exactly the same arcs under every architecture; a difference is reported
// as an error.
//
// Single-threaded; spawns worker processes for co-processor architectures.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/experiments/simulated_rover.h"
#include "ftsim/rh_proc/mission.h"
#include "ftsim/rh_proc/redundancy.h"
#include "ftsim/rh_proc/traverse.h"
#include "ftsim/rh_proc/worker_pool.h"

namespace ftsim::experiments {

using rh_proc::BusParams;
using rh_proc::CycleRecord;
using rh_proc::DecisionCounts;
using rh_proc::MasterCostParams;
using rh_proc::MissionModels;
using rh_proc::Policy;
using rh_proc::ProcessorModel;
using rh_proc::Recovery;
using rh_proc::RedundancyParams;
using rh_proc::SupervisionParams;
using rh_proc::TraverseEnd;
using rh_proc::TraverseParams;

struct ArchitectureParams {
  std::string name;  ///< label in reports
  Policy policy = Policy::kMasterOnly;
  std::string master = "rad750-133";      ///< processor of the rad-hard master
  std::vector<std::string> coprocessors;  ///< processor of each co-processor (worker slot)
  /// Where each co-processor runs: "local" (a spawned worker) or
  /// tcp://HOST:PORT (a worker listening there, `ftsim-coproc --listen`);
  /// empty: all local.
  std::vector<std::string> workers;
  std::string token_file;          ///< token the tcp:// workers expect; needed when any is remote
  std::string bus = "cpci-32-33";  ///< master ↔ co-processor link
  Recovery on_mismatch = Recovery::kRetry;
  Recovery on_lost = Recovery::kRetry;
  int max_retries = 2;
  bool tolerant = false;
  bool restart_on_mismatch = true;

  template <class V>
  void visit(V& v) {
    v("name", name, "", "architecture label");
    v("policy", policy, "", "master-only, simplex, dmr-temporal, dmr-spatial or tmr");
    v("master", master, "", "processor of the rad-hard master (configs/processors)");
    v("coprocessors", coprocessors, "",
      "processor of each co-processor; as many as the policy needs");
    v("workers", workers, "",
      "where each co-processor runs: local or tcp://HOST:PORT (ftsim-coproc --listen); "
      "empty = all local");
    v("token-file", token_file, "", "file with the token of the tcp:// workers");
    v("bus", bus, "", "bus between master and co-processors (configs/buses)");
    v("on-mismatch", on_mismatch, "", "retry, add-replica, fallback-master or stop");
    v("on-lost", on_lost, "", "retry, add-replica, fallback-master or stop");
    v("max-retries", max_retries, "", "extra rounds before falling back; 0..10");
    v("tolerant", tolerant, "", "compare replicas within tolerance instead of bit-exactly");
    v("restart-on-mismatch", restart_on_mismatch, "",
      "restart the co-processors that disagreed (scrubs upsets that persist in a worker)");
  }
  ParamCheck validate() const;
  RedundancyParams redundancy() const;
};

/// The architectures the issue asks for.
std::vector<ArchitectureParams> defaultArchitectures();

struct ThroughputParams {
  std::string scenario =
      "configs/scenarios/pathfinder_17m.yaml";  ///< relative to the working directory
  int cycles = 40;  ///< nav cycles driven under each architecture (the traverse budget), > 0
  std::string processors_dir = "configs/processors";
  std::string buses_dir = "configs/buses";
  std::string baseline = "master-only-rad750-133";  ///< architecture speed-ups are relative to
  /// [s] per stereo pair imaged. Seed Table 2: camera selection 0.97 + exposure
  /// 0.013 + image grab 7.7 + begin processing 0.16 + load 0.014 + MatchStereo call 0.117.
  double acquisition_s = 8.974;
  double drive_s = 15.0;  ///< [s] per step. Seed Table 2: "Done driving commanded arc" 15 s
  MasterCostParams master_costs;
  std::vector<ArchitectureParams> architectures = defaultArchitectures();

  template <class V>
  void visit(V& v) {
    v("scenario", scenario, "",
      "scenario traversed under every architecture (path from the working directory)");
    v("cycles", cycles, "", "navigation cycles per architecture; > 0");
    v("processors-dir", processors_dir, "", "directory of processor files");
    v("buses-dir", buses_dir, "", "directory of bus files");
    v("baseline", baseline, "", "architecture the speed-ups are measured against");
    v("acquisition-s", acquisition_s, "s",
      "image acquisition per stereo pair (seed Table 2); >= 0");
    v("drive-s", drive_s, "s", "driving one step (seed Table 2); >= 0");
    v.section("master-costs", master_costs, "the master's own work per job and its watchdog");
    v("architectures", architectures, "", "computer architectures to compare");
  }
  ParamCheck validate() const;
  /// The master processor of the baseline architecture ("rad750-133" by default).
  std::string baselineMaster() const;
};

struct ArchitectureResult {
  ArchitectureParams arch;
  int cycles = 0;
  double compute_s = 0;       ///< [s] modelled compute per nav cycle (mean)
  double compute_only_s = 0;  ///< [s] the same with free dispatch, transfers, digests, votes
  double overhead_s = 0;      ///< [s] compute_s − compute_only_s: what redundancy adds
  double stereo_s = 0;        ///< [s] of compute_s: stereo jobs
  double gestalt_s = 0;       ///< [s] of compute_s: GESTALT jobs
  double acquisition_s = 0;   ///< [s] per cycle (rear pairs included)
  double drive_s = 0;         ///< [s] per cycle
  double cycle_s = 0;         ///< [s] compute + acquisition + drive (mission clock, per cycle)
  double mission_s = 0;       ///< [s] mission time at the end of the last cycle
  double metres = 0;          ///< [m] true distance driven
  double cycles_per_hour = 0;
  double metres_per_hour = 0;
  double speedup = 0;        ///< baseline compute_s / compute_s
  double cycle_speedup = 0;  ///< baseline cycle_s / cycle_s
  DecisionCounts decisions;
  int worker_losses = 0;  ///< workers lost and replaced during the run
  int workers_spawned = 0;
  bool arcs_match = true;        ///< accepted arcs equal the baseline's
  std::string first_difference;  ///< where they differ, when they do
  double host_s = 0;             ///< [s] host time of the run
  TraverseEnd end = TraverseEnd::kBudget;
};

/// The modelled times of one architecture's cycles, read from the mission
/// clock's records (no processes, no replay).
void summariseModelledTime(ArchitectureResult& r, const std::vector<CycleRecord>& records);

/// The mission clock's models of an architecture (processors by name).
/// Throws ConfigError for an unknown processor.
MissionModels missionModels(const ArchitectureParams& a,
                            const std::map<std::string, ProcessorModel>& processors,
                            const BusParams& bus, const ThroughputParams& params);

/// The same, with the processors and bus loaded from params' directories
/// (ConfigError for an unknown name).
MissionModels missionModelsFor(const ArchitectureParams& a, const ThroughputParams& params);

/// Seams a fault-injection run wraps around one architecture's traverse
/// (every member optional; the defaults leave the run as it is).
struct ArchitectureSeams {
  std::string coproc_path;            ///< worker executable; "" = defaultCoprocPath()
  rh_proc::ChannelWrap channel_wrap;  ///< the pool's master-side channels
  /// Wraps the runner the policy uses; `pool` is null for master-only.
  std::function<rh_proc::ReplicaRunner&(rh_proc::ReplicaRunner&, rh_proc::WorkerPool* pool)> runner;
  /// Wraps the computer the traverse uses.
  std::function<rh_proc::JobComputer&(rh_proc::JobComputer&)> computer;
  /// Wraps the rover's camera port (replay of rendered pairs).
  CameraWrap camera;
  rh_proc::StateHook state_hook;
  rh_proc::TraverseSummary* summary = nullptr;  ///< filled with the traverse's summary
  /// Sees every cycle's record and, for every driven cycle, the view a
  /// diagnostic picture is drawn from (valid during the call only); reports
  /// use it to draw a cycle of a faulty run.
  std::function<void(const CycleRecord&, const rh_proc::CycleView*)> on_cycle = nullptr;
};

/// One architecture's traverse records: the cycles it drove, in mission
/// time. Spawns (and shuts down) its workers. For tests and `throughput`.
std::vector<CycleRecord> runArchitecture(
    const ArchitectureParams& a, const ThroughputParams& params, const world::WorldParams& world,
    const nav::GestaltParams& gestalt, const TraverseParams& traverse,
    const SupervisionParams& supervision, ArchitectureResult* result = nullptr,
    const coproc::ToleranceParams& tolerance = {}, const ArchitectureSeams& seams = {});

/// Every record field a host could change removed: the records as text, one
/// line per cycle and job (mission times, decisions, digests, poses). Equal
/// for runs that decided the same things at the same modelled instants.
std::string modelledRecordText(const std::vector<CycleRecord>& records);

/// Runs every architecture and fills the comparisons. Throws ConfigError
/// for unknown processors, buses or scenario files.
std::vector<ArchitectureResult> runThroughput(const ThroughputParams& params,
                                              const world::WorldParams& world,
                                              const nav::GestaltParams& gestalt,
                                              const TraverseParams& traverse,
                                              const SupervisionParams& supervision,
                                              const coproc::ToleranceParams& tolerance = {});

}  // namespace ftsim::experiments
