// The master-side injectors: each wraps a real interface of the flight
// software (LevelDB's EnvWrapper idea) and applies the faults of a plan when
// the traverse reaches them.
//
//   FaultyComputer  wraps the JobComputer: knows which cycle and which job
//                   of the cycle is running, flips a bit of the master's
//                   copy of a job body before dispatch (master-input, common
//                   mode), and records the fault-free reference of every job
//                   a fault hits (looked up from a golden run's executions
//                   when it has one of the same input, else computed)
//   FaultyRunner    wraps the ReplicaRunner: gives one replica a corrupted
//                   copy of its input, corrupts its output, drops or delays
//                   its answer, and hands worker-side faults (stage buffers,
//                   persistent state, code, registers, frames, crash, hang)
//                   to a WorkerSide for the replica's slot — running that
//                   replica alone so that an arm reaches exactly it
//   beginCycle()    for the Traverse state hook: master-map / master-pose bits in
//                   the rad-hard memory, corrected by EDAC when it is on
//
// Every fault of the plan ends in one Injection record: applied, not applied
// (and why), scrubbed by EDAC, or never reached (the traverse ended first).
//
// Single-threaded, like the traverse it serves.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ftsim/fault_injection/fault.h"
#include "ftsim/rh_proc/redundancy.h"
#include "ftsim/rh_proc/traverse.h"
#include "ftsim/voter/vote.h"

namespace ftsim::fault_injection {

/// What became of one planned fault.
enum class InjectionStatus : std::uint8_t {
  kNotReached,  ///< the traverse ended (or the job never ran) before it
  kApplied,     ///< the bit was flipped / the interrupt happened
  kNotApplied,  ///< it could not be applied (a trigger never fired, no such buffer, …)
  kScrubbed,    ///< EDAC corrected it before anything read it
  kIdle,        ///< it hit a part with nothing live (an environment draw): masked
};
std::span<const EnumName<InjectionStatus>> enumNames(InjectionStatus);

struct Injection {
  Fault fault;
  InjectionStatus status = InjectionStatus::kNotReached;
  std::string detail;  ///< what was done, or why not
  /// The job it hit: index in the faulty run's cycle records and in that
  /// cycle's jobs; −1 for master-state faults and faults never reached.
  int record = -1, job = -1;
  int slot = -1;  ///< co-processor slot of the replica it hit; −1 = none
  /// XXH3-128 of the fault-free result of the job's (unfaulted) input:
  /// from the reference lookup when it has it, else computed in-process;
  /// set for job faults that were reached.
  std::optional<voter::Digest> reference;
};

/// Applies worker-side faults (those FaultyRunner cannot apply from the
/// master's side of the interface) to the process behind a slot.
class WorkerSide {
 public:
  virtual ~WorkerSide() = default;
  /// Just before the replica's job is dispatched to `slot`.
  virtual void before(int slot, const Fault& f) = 0;
  /// After its execution came back (or was lost): what became of the fault.
  virtual std::pair<InjectionStatus, std::string> after(int slot, const Fault& f,
                                                        const rh_proc::Execution& e) = 0;
};

/// The faults of one run and what became of them.
class FaultPlan {
 public:
  explicit FaultPlan(std::vector<Fault> faults, bool edac = true);

  bool edac() const { return edac_; }
  std::vector<Injection>& injections() { return injections_; }
  const std::vector<Injection>& injections() const { return injections_; }
  /// Indices of the plan's faults that hit job (cycle, kind, index).
  std::vector<std::size_t> forJob(int cycle, coproc::JobKind kind, int job_index) const;
  /// Indices of master-state faults of `cycle`.
  std::vector<std::size_t> forMasterState(int cycle) const;

 private:
  bool edac_;
  std::vector<Injection> injections_;
};

class FaultyRunner;

/// Wraps the job computer of a traverse (see above).
class FaultyComputer : public rh_proc::JobComputer {
 public:
  /// The digest of the fault-free result of a job input, when known without
  /// running it (a golden run's execution of the same body); nullopt: not known.
  using ReferenceLookup =
      std::function<std::optional<voter::Digest>(coproc::JobKind kind, const coproc::Bytes& body)>;

  /// `runner` is the FaultyRunner inside `inner` (null for none). Without
  /// `reference`, or where it knows nothing, the reference result is
  /// computed by running the job in this process.
  FaultyComputer(rh_proc::JobComputer& inner, FaultyRunner* runner, FaultPlan& plan,
                 ReferenceLookup reference = nullptr);
  rh_proc::JobDecision run(rh_proc::Mission& mission, coproc::JobKind kind,
                           const coproc::Bytes& body) override;

  /// What the Traverse's state hook calls at the start of each cycle:
  /// applies that cycle's master-state faults and tells the computer which
  /// cycle it is.
  void beginCycle(int cycle, rh_proc::MasterState& state);

  /// For a replay of one job (job-level trials): the next run() is job
  /// `job` of `cycle`'s jobs, the `index`-th of its kind. Applies nothing.
  void atJob(int cycle, coproc::JobKind kind, int index, int job);

 private:
  rh_proc::JobComputer& inner_;
  FaultyRunner* runner_;
  FaultPlan& plan_;
  ReferenceLookup reference_;
  int cycle_ = -1;
  int jobs_in_cycle_ = 0;
  int stereo_jobs_ = 0, gestalt_jobs_ = 0;
};

/// Wraps the replica runner (see above).
class FaultyRunner : public rh_proc::ReplicaRunnerWrapper {
 public:
  /// `worker` may be null (no worker-side faults possible: master-only).
  FaultyRunner(rh_proc::ReplicaRunner& inner, FaultPlan& plan, WorkerSide* worker);

  /// The job now running and the plan's faults that hit it (set by FaultyComputer).
  void setJob(std::vector<std::size_t> faults) { faults_ = std::move(faults); }

  std::vector<rh_proc::Execution> runOnCoprocessors(
      coproc::JobKind kind, std::vector<rh_proc::ReplicaRequest> replicas) override;
  rh_proc::Execution runOnMaster(coproc::JobKind kind, const rh_proc::JobBody& body) override;

 private:
  std::vector<rh_proc::Execution> runOne(coproc::JobKind kind, rh_proc::ReplicaRequest r,
                                         const std::vector<std::size_t>& hits);

  FaultPlan& plan_;
  WorkerSide* worker_;
  std::vector<std::size_t> faults_;
};

/// Flips bit `bit` (mod the size in bits) of `bytes`; returns the bit flipped.
std::uint64_t flipBit(std::span<std::uint8_t> bytes, std::uint64_t bit);

/// Flips a bit of the master's state (kMasterMap: the per-cell arrays of the
/// map, in MapState order; kMasterPose: the six pose doubles); returns what
/// was flipped, for the record.
std::string flipMasterState(rh_proc::MasterState& state, FaultTarget target, std::uint64_t bit);

}  // namespace ftsim::fault_injection
