// Job-level fault trials: one fault injected into one replay of one job of a
// golden traverse, judged per replica, per job and by the arc the master
// accepts.
//
// A JobReplayer holds one architecture's golden traverse and every job of it
// as the master handed it out (its body, and what the watchdog had learnt by
// then: Mission::expectations), and the co-processor workers trials run on
// (ftsim-coproc-fi, the worker with the fault agent, reused from trial to
// trial). A trial replays one job on a fresh mission clock standing where
// the golden run stood, through the same seams a faulty traverse uses
// (FaultyComputer, FaultyRunner, the FaultArmer, ptrace), so a fault does
// here exactly what it does in a traverse. Replicas the fault did not reach
// are served from the golden run's results (experiments::ReplayRunner): the
// master's fault-free replicas are deterministic, so this changes nothing
// but the host time.
//
// The accepted arc: a job whose accepted answer equals the golden one keeps
// the golden arc; a silent corruption (an accepted answer that differs) is
// followed into its cycle — the traverse up to the end of that cycle, with
// the same fault, replayed from the golden run — and its arc compared.
//
// Workers between trials. Every trial starts from the same worker state, so
// a trial's outcome does not depend on which trials ran before it on that
// worker (campaigns split and resume trials freely). Workers are forked from
// a fork server (coproc/fork_server.h) that ran the golden run's first
// front-pair and first rear-pair stereo jobs: every worker starts with both
// pairs' rectification maps, in the cache slots a golden-run worker holds
// them in, and a restart costs a fork (a few ms), not an exec and a warm-up
// (about 100 ms). A code or register trial runs on a fresh fork: a
// corrupted load or pointer reads memory whose contents depend on every job
// the worker ran before. After a trial whose fault may have left something
// behind in the worker (state it keeps, registers, new cached maps from a
// stereo input upset) the worker is restarted; a flipped code bit is
// flipped back. Crashes, hangs and frame faults lose the worker anyway (the
// pool replaces it, from the same fork server). Data upsets are transient:
// the job's buffers are its own.
//
// Single-threaded; one JobReplayer per architecture per process.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ftsim/coproc/nav_jobs.h"
#include "ftsim/experiments/fault_run.h"
#include "ftsim/fault_injection/outcome.h"
#include "ftsim/rh_proc/mission.h"

namespace ftsim::campaign {

/// One job of a golden traverse, as the master handed it out.
struct GoldenJob {
  int cycle = 0;  ///< navigation cycle
  coproc::JobKind kind = coproc::JobKind::kStereo;
  int index = 0;  ///< n-th job of its kind in the cycle
  int job = 0;    ///< index in the cycle's jobs
  std::shared_ptr<const coproc::Bytes> body;
  rh_proc::Mission::Expectations expectations;  ///< the watchdog's, at its start
  /// A GESTALT job's body, decoded (null for stereo).
  std::shared_ptr<const coproc::GestaltJob> gestalt;
  /// The golden cycle as the one-job run a trial of this job is judged
  /// against: the fields judge() reads, and this job's record.
  std::shared_ptr<const std::vector<rh_proc::CycleRecord>> judged;
};

/// The jobs of `arch`'s golden traverse (the traverse run again with a
/// recording computer; its records must equal the golden run's), with what
/// trials read of each (decoded GESTALT bodies, the judged golden record),
/// cached per process by the golden run's input digest like goldenRun
/// itself: compute them before forking trial runners and every runner
/// shares them, copy-on-write, instead of building them again.
const std::vector<GoldenJob>& goldenJobs(const experiments::ArchitectureParams& arch,
                                         const experiments::RunInputs& in);

/// What became of one job-level trial.
struct JobTrial {
  fault_injection::FaultVerdict fault;
  fault_injection::JobVerdict job;  ///< the job it hit (outcome correct when not applied)
  /// The arc of the job's cycle equals the golden one (false also when the
  /// cycle had no arc: a DUE).
  bool arc_as_golden = true;
  bool scrubbed_worker = false;  ///< the trial's worker was restored or restarted afterwards
};

class JobReplayer {
 public:
  /// Takes the golden run and its jobs (from the process's caches, running
  /// them when absent); starts the fork server, warms it and forks the
  /// workers of a co-processor architecture.
  JobReplayer(const experiments::ArchitectureParams& arch, const experiments::RunInputs& in,
              const experiments::InjectParams& inject);
  ~JobReplayer();
  JobReplayer(const JobReplayer&) = delete;
  JobReplayer& operator=(const JobReplayer&) = delete;

  const experiments::ArchitectureParams& architecture() const;
  const experiments::GoldenRun& golden() const;
  const std::vector<GoldenJob>& jobs() const;

  /// Replays the job `fault` names (cycle, job, job_index) with the fault
  /// and judges it. Throws InputError when the golden run has no such job.
  JobTrial run(const fault_injection::Fault& fault);

  /// Runs golden job `index` again for real under the policy, without a
  /// fault and without serving anything from the golden run: what the job
  /// itself costs (the benchmark's fault-free peer). Returns whether the
  /// accepted answer equals the golden one.
  bool runFaultFree(std::size_t index);

  /// Workers restarted for scrubbing so far (for logs and benchmarks).
  int restarts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ftsim::campaign
