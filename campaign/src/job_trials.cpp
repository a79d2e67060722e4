#include "ftsim/campaign/job_trials.h"

#include <map>
#include <optional>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/coproc/fork_server.h"
#include "ftsim/coproc/nav_jobs.h"
#include "ftsim/experiments/replay.h"
#include "ftsim/experiments/simulated_rover.h"
#include "ftsim/fault_injection/agent.h"
#include "ftsim/fault_injection/armer.h"
#include "ftsim/fault_injection/code_injector.h"
#include "ftsim/fault_injection/injectors.h"
#include "ftsim/fault_injection/pool_worker_side.h"
#include "ftsim/rh_proc/traverse.h"
#include "ftsim/voter/vote.h"

namespace ftsim::campaign {

using coproc::JobKind;
using experiments::ArchitectureParams;
using experiments::GoldenRun;
using experiments::InjectParams;
using experiments::RunInputs;
using fault_injection::Fault;
using fault_injection::FaultTarget;
using rh_proc::CycleRecord;
using rh_proc::JobRecord;

namespace {

// Records every job the traverse hands its computer, with the watchdog's
// expectations at its start.
class RecordingComputer : public rh_proc::JobComputer {
 public:
  RecordingComputer(rh_proc::JobComputer& inner, std::vector<GoldenJob>& out)
      : inner_(inner), out_(out) {}
  rh_proc::JobDecision run(rh_proc::Mission& mission, JobKind kind,
                           const coproc::Bytes& body) override {
    if (mission.cycle() != cycle_) {
      cycle_ = mission.cycle();
      stereo_ = gestalt_ = job_ = 0;
    }
    GoldenJob g;
    g.cycle = cycle_;
    g.kind = kind;
    g.index = kind == JobKind::kStereo ? stereo_++ : gestalt_++;
    g.job = job_++;
    g.body = std::make_shared<const coproc::Bytes>(body);
    g.expectations = mission.expectations();
    out_.push_back(std::move(g));
    return inner_.run(mission, kind, body);
  }

 private:
  rh_proc::JobComputer& inner_;
  std::vector<GoldenJob>& out_;
  int cycle_ = -1, stereo_ = 0, gestalt_ = 0, job_ = 0;
};

// Targets whose upset may stay behind in the worker after its job: the
// state it keeps, a register (any memory it pointed at). (A code bit is
// flipped back instead.)
bool leavesState(FaultTarget t) {
  return t == FaultTarget::kPersistent || t == FaultTarget::kRegister;
}

// An upset of a stereo job's input may change its camera models: the
// pipeline then rectifies them afresh and keeps the maps in a new cache
// slot, which the worker's next trials would see.
bool changesKeptMaps(const Fault& f, const GoldenJob& job) {
  return job.kind == JobKind::kStereo && f.target == FaultTarget::kData &&
         f.place == fault_injection::DataPlace::kInput;
}

// The fields of a cycle record judge() reads of a one-job run, without its
// jobs.
CycleRecord judgedFields(const CycleRecord& c) {
  CycleRecord r;
  r.cycle = c.cycle;
  r.chosen = c.chosen;
  r.command = c.command;
  r.safe = c.safe;
  r.state_digest = c.state_digest;
  r.true_before = c.true_before;
  r.true_after = c.true_after;
  return r;
}

// [ms] the least CPU budget of a trial's job (FaultArmer::setRunawayCpu).
constexpr double kRunawayFloorMs = 100;

}  // namespace

struct JobReplayer::Impl {
  ArchitectureParams arch;
  RunInputs in;
  InjectParams inject;
  const GoldenRun* golden = nullptr;
  std::vector<GoldenJob> jobs;
  rh_proc::MissionModels models;
  fault_injection::FaultArmer armer;
  std::unique_ptr<coproc::ForkServer> zygote;  // outlives the pool, whose workers it forked
  std::unique_ptr<rh_proc::WorkerPool> pool;
  std::unique_ptr<rh_proc::PoolRunner> pool_runner;
  std::unique_ptr<rh_proc::MasterRunner> master_runner;
  std::unique_ptr<fault_injection::PoolWorkerSide> worker_side;
  std::vector<pid_t> pids;  // of each slot's worker trials start from
  // The slot's worker has run a trial's job since it was forked: its heap
  // is no longer the zygote's image.
  std::vector<bool> used;
  std::map<JobKind, std::uint32_t> runaway_cpu_ms;  // CPU budget of a trial's job, by kind
  int restarts = 0;

  rh_proc::ReplicaRunner& runner() {
    if (pool_runner) return *pool_runner;
    return *master_runner;
  }

  // The golden run's first stereo job of the front pair and of the rear
  // pair (if it imaged one), in its order: the fork server runs them once,
  // so that every worker forked from it holds both pairs' rectification
  // maps, in the slots a golden-run worker holds them in from the first
  // rear pair on.
  std::vector<const GoldenJob*> warmUpJobs() const {
    std::vector<const GoldenJob*> out;
    bool front = false, rear = false;
    for (const GoldenJob& j : jobs) {
      if (j.kind != JobKind::kStereo) continue;
      bool& seen = j.index == 0 ? front : rear;
      if (!seen) out.push_back(&j);
      seen = true;
    }
    return out;
  }

  // Notes the slot's worker as the one trials start from.
  void adopt(int slot) { pids[static_cast<std::size_t>(slot)] = pool->pid(slot); }

  // A fresh worker in the slot, forked from the warmed zygote.
  void restart(int slot) {
    pool->restartWorker(slot);
    ++restarts;
    adopt(slot);
    used[static_cast<std::size_t>(slot)] = false;
  }

  // A code or register upset can make the job read memory no correct job
  // reads (a corrupted pointer, a changed load), whose contents depend on
  // every job the worker ran before: such a trial runs on a fresh fork.
  void freshBefore(const Fault& f) {
    if (!pool || (f.target != FaultTarget::kCode && f.target != FaultTarget::kRegister)) return;
    for (int slot = 0; slot < pool->size(); ++slot)
      if (used[static_cast<std::size_t>(slot)]) restart(slot);
  }

  const nav::MapState& inputMap(std::size_t job) const { return jobs[job].gestalt->map; }

  // Why the master would refuse the accepted answer ("" = it uses it), as
  // the traverse checks it.
  std::string masterRefusal(std::size_t job, const coproc::Bytes& accepted) {
    try {
      if (jobs[job].kind == JobKind::kStereo)
        return rh_proc::implausible(coproc::decodeStereoResult(accepted));
      return rh_proc::implausible(coproc::decodeGestaltResult(accepted), in.gestalt, inputMap(job));
    } catch (const coproc::DecodeError& e) {
      return std::string("does not decode: ") + e.what();
    } catch (const InputError& e) {
      return std::string("does not decode: ") + e.what();
    }
  }

  const GoldenJob* jobOf(int cycle, JobKind kind, int index) const {
    for (const GoldenJob& j : jobs)
      if (j.cycle == cycle && j.kind == kind && j.index == index) return &j;
    return nullptr;
  }

  // The cycle's GESTALT step from these inputs; nullopt when it refuses
  // them (range points a wrong answer put out of its reach): the cycle has
  // no arc.
  std::optional<nav::GestaltOutput> gestalt(const coproc::GestaltJob& job) const {
    const coproc::ResultMessage r =
        coproc::executeJob(static_cast<std::uint16_t>(JobKind::kGestalt), coproc::encode(job));
    if (r.status != coproc::JobStatus::kOk) return std::nullopt;
    return coproc::decodeGestaltResult(r.body);
  }

  // The arc the master chooses in the job's cycle when `accepted` is this
  // job's answer, as the traverse would: the cycle's GESTALT steps from the
  // golden run's inputs (map, estimate, goal, the other pair's points) with
  // this answer in place, run fault-free in this process — or nullopt when
  // the cycle would go where the golden run did not (image a rear pair it
  // never imaged): then the traverse itself decides (arcAsGolden).
  std::optional<bool> directArc(std::size_t at, const coproc::Bytes& accepted) const {
    const GoldenJob& job = jobs[at];
    const CycleRecord& gc = golden->records[static_cast<std::size_t>(job.cycle)];
    const auto same = [&](const nav::GestaltOutput& o) {
      return o.chosen == gc.chosen && o.command == gc.command && o.safe == gc.safe;
    };
    const bool rear_camera = !in.traverse.rear_camera.empty();
    const GoldenJob* g0 = jobOf(job.cycle, JobKind::kGestalt, 0);
    const GoldenJob* g1 = jobOf(job.cycle, JobKind::kGestalt, 1);
    if (!g0) return std::nullopt;
    if (job.kind == JobKind::kGestalt) {
      const nav::GestaltOutput o = coproc::decodeGestaltResult(accepted);
      // After the first step asked for the rear pair the second decides.
      if (job.index == 0 && g1 && o.need_rear_images) return true;
      if (job.index == 0 && !g1 && o.need_rear_images && rear_camera) return std::nullopt;
      return same(o);
    }
    const coproc::StereoJobResult r = coproc::decodeStereoResult(accepted);
    coproc::GestaltJob step = *g0->gestalt;
    const std::size_t front_count = step.points.size();
    auto filtered = [&](const std::string& camera, std::uint64_t frame,
                        std::vector<Eigen::Vector3f>& out) {
      const rh_proc::AcquiredPair* pair =
          golden->replay->pairs().find(camera, frame, gc.true_before);
      if (!pair) return false;
      rh_proc::filterRangePoints(in.traverse, in.world.rover.length, in.world.rover.width,
                                 pair->position, r.points, out);
      return true;
    };
    const auto c = static_cast<std::uint64_t>(job.cycle);
    std::vector<Eigen::Vector3f> front;
    if (job.index == 0) {
      if (!filtered(in.traverse.camera, 2 * c, front)) return std::nullopt;
      step.points = front;
      const std::optional<nav::GestaltOutput> o0 = gestalt(step);
      if (!o0) return false;
      if (!o0->need_rear_images || !rear_camera) return same(*o0);
      if (!g1) return std::nullopt;
    } else {
      front = std::move(step.points);
    }
    if (!g1) return std::nullopt;
    // The second step: the front points, then the rear pair's.
    std::vector<Eigen::Vector3f> rear;
    if (job.index == 1) {
      if (!filtered(in.traverse.rear_camera, 2 * c + 1, rear)) return std::nullopt;
    } else {
      const coproc::GestaltJob& golden_second = *g1->gestalt;
      rear.assign(golden_second.points.begin() + static_cast<std::ptrdiff_t>(front_count),
                  golden_second.points.end());
    }
    step.points = std::move(front);
    step.points.insert(step.points.end(), rear.begin(), rear.end());
    const std::optional<nav::GestaltOutput> o1 = gestalt(step);
    return o1 && same(*o1);
  }

  // The arc of the cycle of a silent corruption the direct way could not
  // judge: the traverse to the end of that cycle with the same fault.
  bool arcAsGolden(const Fault& f) {
    experiments::RunOptions cut;
    cut.cycles = f.cycle + 1;
    const experiments::FaultRunResult r =
        experiments::runWithFaults(arch, in, {f}, inject, {}, cut);
    const auto c = static_cast<std::size_t>(f.cycle);
    if (c >= r.records.size() || c >= golden->records.size()) return false;
    const CycleRecord& a = r.records[c];
    const CycleRecord& b = golden->records[c];
    return a.chosen == b.chosen && a.command == b.command && a.safe == b.safe;
  }

  void scrub(const Fault& f, const fault_injection::Injection& injection, const GoldenJob& job,
             JobTrial& out) {
    if (!pool) return;
    for (int slot = 0; slot < pool->size(); ++slot) {
      // An arm whose frame never went (its worker lost first) must not
      // reach the next trial's job.
      armer.disarm(slot);
      // The slot of the replica the fault hit (the only one that really ran
      // unless a restart or a retry on a restarted slot ran others afresh).
      const bool hit = injection.slot == slot;
      const auto i = static_cast<std::size_t>(slot);
      if (pool->pid(slot) != pids[i]) {
        // Lost and replaced during the trial (crash, hang, frame, restart
        // after a mismatch): a fork of the warmed zygote, which may have
        // run the job again since.
        adopt(slot);
        used[i] = true;
        out.scrubbed_worker = true;
      } else if (!hit) {
        continue;
      } else if (injection.status == fault_injection::InjectionStatus::kApplied &&
                 f.target == FaultTarget::kCode) {
        // The same bit flipped again: the code as it was.
        const fault_injection::CodeInjection back =
            fault_injection::injectCodeBit(pool->pid(slot), f);
        if (back.status == fault_injection::TraceStatus::kApplied)
          used[i] = true;
        else
          restart(slot);
        out.scrubbed_worker = true;
      } else if (leavesState(f.target) || changesKeptMaps(f, job)) {
        restart(slot);
        out.scrubbed_worker = true;
      } else {
        used[i] = true;  // it ran the job
      }
    }
  }
};

const std::vector<GoldenJob>& goldenJobs(const ArchitectureParams& arch, const RunInputs& in) {
  static std::map<std::string, std::vector<GoldenJob>> cache;
  const GoldenRun& golden = experiments::goldenRun(arch, in);
  if (const auto it = cache.find(golden.digest); it != cache.end()) return it->second;
  std::vector<GoldenJob> jobs;
  // Replayed from the golden run itself: its pairs and executions serve
  // every step, so this costs no rendering and no job.
  experiments::ArchitectureSeams seams;
  std::unique_ptr<RecordingComputer> recorder;
  std::unique_ptr<experiments::ReplayRunner> replay;
  std::unique_ptr<experiments::ReplayCameraPort> camera;
  seams.computer = [&](rh_proc::JobComputer& real) -> rh_proc::JobComputer& {
    recorder = std::make_unique<RecordingComputer>(real, jobs);
    return *recorder;
  };
  seams.runner = [&](rh_proc::ReplicaRunner& real,
                     rh_proc::WorkerPool*) -> rh_proc::ReplicaRunner& {
    replay = std::make_unique<experiments::ReplayRunner>(real, *golden.replay, arch.coprocessors,
                                                         arch.master);
    return *replay;
  };
  seams.camera = [&](rh_proc::CameraPort& cameras,
                     const rh_proc::GroundTruthPort& truth) -> rh_proc::CameraPort& {
    camera =
        std::make_unique<experiments::ReplayCameraPort>(cameras, truth, golden.replay->pairs());
    return *camera;
  };
  const std::vector<CycleRecord> again =
      experiments::runArchitecture(arch, in.throughput, in.world, in.gestalt, in.traverse,
                                   in.supervision, nullptr, in.tolerance, seams);
  FTSIM_CHECK(
      experiments::modelledRecordText(again) == experiments::modelledRecordText(golden.records),
      "a recorded golden traverse equals the golden run");
  for (GoldenJob& j : jobs) {
    if (j.kind == JobKind::kGestalt)
      j.gestalt = std::make_shared<const coproc::GestaltJob>(coproc::decodeGestaltJob(*j.body));
    const CycleRecord& c = golden.records[static_cast<std::size_t>(j.cycle)];
    auto judged = std::make_shared<std::vector<CycleRecord>>(1, judgedFields(c));
    judged->front().jobs.push_back(c.jobs[static_cast<std::size_t>(j.job)]);
    j.judged = std::move(judged);
  }
  return cache.emplace(golden.digest, std::move(jobs)).first->second;
}

JobReplayer::JobReplayer(const ArchitectureParams& arch, const RunInputs& in,
                         const InjectParams& inject)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.arch = arch;
  s.in = in;
  s.inject = inject;
  s.golden = &experiments::goldenRun(arch, in);
  s.jobs = goldenJobs(arch, in);
  s.models = experiments::missionModelsFor(arch, in.throughput);
  if (arch.policy == rh_proc::Policy::kMasterOnly) {
    s.master_runner = std::make_unique<rh_proc::MasterRunner>(arch.master);
    return;
  }
  const std::string worker = experiments::faultyWorkerPath(inject);
  s.zygote = std::make_unique<coproc::ForkServer>(worker);
  for (const GoldenJob* w : s.warmUpJobs())
    s.zygote->warm(static_cast<std::uint16_t>(w->kind), *w->body);
  s.pool = std::make_unique<rh_proc::WorkerPool>(worker, arch.coprocessors, in.supervision,
                                                 s.armer.channelWrap());
  s.pool->setLauncher([z = s.zygote.get()](const std::vector<std::string>& args,
                                           std::string& error) { return z->fork(args, error); });
  // A worker the agent stopped or spun is declared hung at the next
  // heartbeat (the modelled hang is the mission clock's either way).
  s.pool->setHangCheck([](int, pid_t pid) { return fault_injection::agentReportsHang(pid); });
  s.pool->start();
  s.pool_runner = std::make_unique<rh_proc::PoolRunner>(*s.pool, arch.master);
  s.worker_side = std::make_unique<fault_injection::PoolWorkerSide>(*s.pool, s.armer);
  s.pids.assign(static_cast<std::size_t>(s.pool->size()), 0);
  s.used.assign(static_cast<std::size_t>(s.pool->size()), false);
  for (int slot = 0; slot < s.pool->size(); ++slot) s.adopt(slot);
  // A trial's job that burns many times the CPU its kind took in the golden
  // run (host time: only how long the host waits for a runaway loop depends
  // on it) is reported hung by the agent at once (agent.h).
  std::map<JobKind, double> slowest_ms;
  for (const CycleRecord& c : s.golden->records)
    for (const JobRecord& j : c.jobs)
      for (const rh_proc::Execution& e : j.decision.executions)
        slowest_ms[j.kind] = std::max(slowest_ms[j.kind], e.host_ms);
  for (const auto& [kind, ms] : slowest_ms)
    s.runaway_cpu_ms[kind] =
        static_cast<std::uint32_t>(std::max(kRunawayFloorMs, in.supervision.deadline_margin * ms));
}

JobReplayer::~JobReplayer() = default;

const ArchitectureParams& JobReplayer::architecture() const { return impl_->arch; }
const GoldenRun& JobReplayer::golden() const { return *impl_->golden; }
const std::vector<GoldenJob>& JobReplayer::jobs() const { return impl_->jobs; }
int JobReplayer::restarts() const { return impl_->restarts; }

bool JobReplayer::runFaultFree(std::size_t index) {
  Impl& s = *impl_;
  const GoldenJob& job = s.jobs.at(index);
  const JobRecord& golden_job = s.golden->records[static_cast<std::size_t>(job.cycle)]
                                    .jobs[static_cast<std::size_t>(job.job)];
  rh_proc::Mission mission(s.models);
  mission.setCycle(job.cycle);
  mission.restoreExpectations(job.expectations);
  rh_proc::PolicyComputer policy(s.arch.redundancy(), s.runner(), s.in.tolerance);
  const rh_proc::JobDecision d = policy.run(mission, job.kind, *job.body);
  return d.accepted && golden_job.decision.accepted &&
         voter::digest(*d.accepted) == voter::digest(*golden_job.decision.accepted);
}

JobTrial JobReplayer::run(const Fault& fault) {
  Impl& s = *impl_;
  const GoldenJob* found = s.jobOf(fault.cycle, fault.job, fault.job_index);
  if (!found || fault_injection::hitsMasterState(fault.target))
    throw InputError("fault " + fault_injection::format(fault) + ": the golden run of " +
                     s.arch.name + " has no such job (expected a job fault on one of its " +
                     std::to_string(s.jobs.size()) + " jobs)");
  const auto at = static_cast<std::size_t>(found - s.jobs.data());
  const GoldenJob& job = *found;
  s.freshBefore(fault);
  const CycleRecord& golden_cycle = s.golden->records[static_cast<std::size_t>(job.cycle)];
  const JobRecord& golden_job = golden_cycle.jobs[static_cast<std::size_t>(job.job)];

  rh_proc::Mission mission(s.models);
  mission.setCycle(job.cycle);
  mission.restoreExpectations(job.expectations);
  fault_injection::FaultPlan plan({fault}, s.inject.edac);
  // Replicas the fault does not reach are served from the golden run; the
  // one it reaches (its slot tainted by the worker side) really runs.
  const experiments::ReplayCache& cache = *s.golden->replay;
  experiments::ReplayRunner replay(s.runner(), cache, s.arch.coprocessors, s.arch.master);
  std::optional<experiments::TaintingWorkerSide> tainting;
  if (s.worker_side) tainting.emplace(*s.worker_side, replay);
  fault_injection::FaultyRunner runner(replay, plan, tainting ? &*tainting : nullptr);
  rh_proc::PolicyComputer policy(s.arch.redundancy(), runner, s.in.tolerance);
  fault_injection::FaultyComputer computer(
      policy, &runner, plan, [&cache](coproc::JobKind kind, const coproc::Bytes& body) {
        return cache.referenceDigest(kind, body);
      });
  computer.atJob(job.cycle, job.kind, job.index, job.job);
  if (const auto it = s.runaway_cpu_ms.find(job.kind); it != s.runaway_cpu_ms.end())
    s.armer.setRunawayCpu(it->second);

  JobRecord jr;
  jr.kind = job.kind;
  jr.body_bytes = job.body->size();
  jr.decision = computer.run(mission, job.kind, *job.body);
  if (jr.decision.accepted) jr.rejected_by_master = s.masterRefusal(at, *jr.decision.accepted);

  // Judged as a one-cycle, one-job run beside the golden cycle's job (the
  // record's fields judge() reads; its other jobs' results stay behind).
  // Records are moved, never copied: a stereo job's holds its results.
  const std::vector<CycleRecord>& gv = *job.judged;
  std::vector<CycleRecord> fv(1);
  CycleRecord& f = fv.front();
  f = judgedFields(gv.front());
  f.jobs.push_back(std::move(jr));
  std::vector<fault_injection::Injection> injections = plan.injections();
  for (auto& i : injections)
    if (i.record >= 0) i.record = i.job = 0;
  fault_injection::RunVerdict v =
      fault_injection::judge({&gv, s.golden->summary}, {&fv, s.golden->summary}, injections);
  JobTrial out;
  out.fault = v.faults.front();
  if (!v.jobs.empty()) out.job = v.jobs.front();
  out.job.cycle = job.cycle;
  out.job.kind = job.kind;
  const JobRecord& ran = fv.front().jobs.front();
  const bool accepted = ran.decision.accepted && ran.rejected_by_master.empty();
  if (!accepted) {
    out.arc_as_golden = false;
  } else if (golden_job.decision.accepted && voter::digest(*ran.decision.accepted) ==
                                                 voter::digest(*golden_job.decision.accepted)) {
    out.arc_as_golden = true;
  } else {
    const std::optional<bool> direct = s.directArc(at, *ran.decision.accepted);
    out.arc_as_golden = direct ? *direct : s.arcAsGolden(fault);
  }
  out.job.arc_as_golden = out.arc_as_golden;
  s.scrub(fault, plan.injections().front(), job, out);
  return out;
}

}  // namespace ftsim::campaign
