// One traverse with faults, judged against its golden run.
//
// The golden run is the fault-free traverse of the same scenario, seed and
// architecture; it is run once per process and input digest (the
// architecture, the whole configuration and the scenario file) and cached.
// The faulty run is the same traverse with the fault_injection seams in
// place: FaultyComputer and FaultyRunner around the policy, the master's
// state hook, the FaultArmer on the pool's channels, and ftsim-coproc-fi
// (the worker with the fault agent) instead of ftsim-coproc. Then
// fault_injection::judge gives every fault its outcome class.
//
// Faults come given (--fault) or drawn from an environment over the golden
// run's schedule (every execution of every job on the mission clock).
//
// Fast-forward (replay.h, on by default): the golden run records its stereo
// pairs (shared by every architecture's golden run of the same world) and
// its clean executions; the faulty run is served from them wherever its
// inputs are the golden run's, with the same records and verdict as a full
// run. The seams, outermost first: FaultyComputer (reference digests looked
// up from the golden executions) → FaultyRunner → ReplayRunner → the real
// runner; the worker side FaultyRunner arms faults through taints the slot.
//
// Single-threaded; spawns worker processes for co-processor architectures.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ftsim/experiments/replay.h"
#include "ftsim/experiments/throughput.h"
#include "ftsim/fault_injection/draw.h"
#include "ftsim/fault_injection/environment.h"
#include "ftsim/fault_injection/outcome.h"

namespace ftsim::experiments {

/// Everything one traverse needs, as the CLI's Config has it.
struct RunInputs {
  ThroughputParams throughput;  ///< scenario, cycles, models, architectures
  world::WorldParams world;
  nav::GestaltParams gestalt;
  TraverseParams traverse;
  SupervisionParams supervision;
  coproc::ToleranceParams tolerance;
};

struct InjectParams {
  /// The master's memory has EDAC (SECDED per 64-bit word, as the RAD750
  /// boards do): a single-bit upset of the master's state is corrected.
  bool edac = true;
  /// The faulty worker; "" = $FTSIM_COPROC_FI, else ftsim-coproc-fi beside this program.
  std::string coproc_fi_path;

  template <class V>
  void visit(V& v) {
    v("edac", edac, "",
      "the master's memory corrects single-bit upsets (EDAC); false: they persist in its state");
    v("coproc-fi", coproc_fi_path, "",
      "the worker with the fault agent; '' = ftsim-coproc-fi beside ftsim");
  }
  ParamCheck validate() const { return std::nullopt; }
};

struct GoldenRun {
  std::vector<CycleRecord> records;
  rh_proc::TraverseSummary summary;
  std::string digest;  ///< of its inputs (hex)
  /// What it saw, for faulty runs to replay: its executions, and the pairs
  /// of its world (a PairCache shared with the other golden runs there).
  std::shared_ptr<const ReplayCache> replay;
  ReplayStats pairs;  ///< pairs it was served by earlier golden runs (hits) or rendered
};

/// The golden run of `arch`, from the process-wide cache when its inputs
/// were run before.
const GoldenRun& goldenRun(const ArchitectureParams& arch, const RunInputs& in);

struct FaultRunResult {
  const GoldenRun* golden = nullptr;
  std::vector<CycleRecord> records;
  rh_proc::TraverseSummary summary;
  std::vector<fault_injection::Injection> injections;
  fault_injection::RunVerdict verdict;
  ReplayStats replay;  ///< what fast-forward served and what really ran (all 0 when off)
};

struct RunOptions {
  /// Replay the golden run's pairs and executions where the inputs are its
  /// own (replay.h); false: render and run everything (a full run). Off
  /// regardless for an architecture with tcp:// workers, whose restart does
  /// not make a fresh process.
  bool fast_forward = true;
  /// Drive only the first `cycles` cycles (0 = the budget of `in`), judged
  /// against the golden run's first cycles: what a fault does up to the end
  /// of its cycle, replayed from the full golden run.
  int cycles = 0;
  /// Sees every cycle of the faulty run with its view (ArchitectureSeams::on_cycle).
  std::function<void(const CycleRecord&, const rh_proc::CycleView*)> on_cycle = nullptr;
};

/// Runs the traverse with `faults` (drawn ones carry idle flags: `idle[i]`
/// true marks fault i as having hit a part with nothing live) and judges it.
FaultRunResult runWithFaults(const ArchitectureParams& arch, const RunInputs& in,
                             const std::vector<fault_injection::Fault>& faults,
                             const InjectParams& inject, const std::vector<bool>& idle = {},
                             const RunOptions& options = {});

/// The golden run's schedule: every execution of every job on its slot
/// (−1: the master), with its cycle, kind, index in the cycle and replica.
std::vector<fault_injection::ScheduledExecution> scheduleOf(const GoldenRun& golden);

/// Faults drawn from `env` over the golden run of `arch` (devices: the
/// master and each co-processor, with their susceptibility).
std::vector<fault_injection::DrawnFault> drawForRun(const ArchitectureParams& arch,
                                                    const RunInputs& in,
                                                    const fault_injection::Environment& env,
                                                    double acceleration, std::uint64_t seed);

/// What drawForRun draws from: the golden run's schedule of `arch`, its
/// devices' susceptibility and the master's exposed state.
fault_injection::DrawInput drawInputFor(const ArchitectureParams& arch, const RunInputs& in,
                                        const fault_injection::Environment& env,
                                        double acceleration, std::uint64_t seed);

/// The worker with the fault agent: inject.coproc_fi_path, else
/// $FTSIM_COPROC_FI, else ftsim-coproc-fi beside this program.
std::string faultyWorkerPath(const InjectParams& inject);

/// The architecture named `name` in `in.throughput.architectures`; throws
/// InputError listing the names otherwise.
const ArchitectureParams& architectureNamed(const RunInputs& in, const std::string& name);

}  // namespace ftsim::experiments
