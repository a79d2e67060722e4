#include "ftsim/fault_injection/injectors.h"

#include <algorithm>
#include <array>
#include <cstring>

#include "ftsim/base/check.h"
#include "ftsim/coproc/jobs.h"

namespace ftsim::fault_injection {
namespace {

constexpr std::array<EnumName<InjectionStatus>, 5> kStatusNames{{
    {InjectionStatus::kNotReached, "not-reached"},
    {InjectionStatus::kApplied, "applied"},
    {InjectionStatus::kNotApplied, "not-applied"},
    {InjectionStatus::kScrubbed, "scrubbed"},
    {InjectionStatus::kIdle, "idle"},
}};

std::string bitText(std::uint64_t bit, std::size_t bytes) {
  return "bit " + std::to_string(bit) + " of " + std::to_string(bytes) + " bytes";
}

}  // namespace

std::span<const EnumName<InjectionStatus>> enumNames(InjectionStatus) { return kStatusNames; }

std::uint64_t flipBit(std::span<std::uint8_t> bytes, std::uint64_t bit) {
  FTSIM_CHECK(!bytes.empty(), "flipBit needs bytes");
  const std::uint64_t b = bit % (static_cast<std::uint64_t>(bytes.size()) * 8);
  bytes[b / 8] ^= static_cast<std::uint8_t>(1u << (b % 8));
  return b;
}

std::string flipMasterState(rh_proc::MasterState& state, FaultTarget target, std::uint64_t bit) {
  if (target == FaultTarget::kMasterPose) {
    std::array<double*, 6> f = {&state.estimate.x,    &state.estimate.y,     &state.estimate.z,
                                &state.estimate.roll, &state.estimate.pitch, &state.estimate.yaw};
    static constexpr std::array<const char*, 6> kNames = {"x", "y", "z", "roll", "pitch", "yaw"};
    const std::uint64_t b = bit % (6 * 64);
    std::uint64_t word = 0;
    std::memcpy(&word, f[b / 64], 8);
    word ^= std::uint64_t{1} << (b % 64);
    std::memcpy(f[b / 64], &word, 8);
    return "pose." + std::string(kNames[b / 64]) + " bit " + std::to_string(b % 64);
  }
  FTSIM_CHECK(target == FaultTarget::kMasterMap, "not a master-state target");
  nav::MapState& m = state.map;
  // The per-cell arrays, in MapState order: the map's bulk (the geometry
  // header is 60 of its bytes and is not modelled as hit).
  struct Part {
    const char* name;
    std::span<std::uint8_t> bytes;
  };
  const std::array<Part, 5> parts = {{
      {"moments",
       {reinterpret_cast<std::uint8_t*>(m.moments.data()),
        m.moments.size() * sizeof(nav::CellMoments)}},
      {"goodness", {m.goodness.data(), m.goodness.size()}},
      {"certainty", {m.certainty.data(), m.certainty.size()}},
      {"unknown", {m.unknown.data(), m.unknown.size()}},
      {"idle", {reinterpret_cast<std::uint8_t*>(m.idle.data()), m.idle.size() * 4}},
  }};
  std::uint64_t total = 0;
  for (const Part& p : parts) total += p.bytes.size() * 8;
  if (total == 0) return "";
  std::uint64_t b = bit % total;
  for (const Part& p : parts) {
    const std::uint64_t n = p.bytes.size() * 8;
    if (b < n) {
      flipBit(p.bytes, b);
      return "map." + std::string(p.name) + " byte " + std::to_string(b / 8) + " bit " +
             std::to_string(b % 8);
    }
    b -= n;
  }
  return "";
}

FaultPlan::FaultPlan(std::vector<Fault> faults, bool edac) : edac_(edac) {
  for (Fault& f : faults) injections_.push_back({std::move(f), {}, {}, -1, -1, -1, {}});
}

std::vector<std::size_t> FaultPlan::forJob(int cycle, coproc::JobKind kind, int job_index) const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < injections_.size(); ++i) {
    const Fault& f = injections_[i].fault;
    if (hitsMasterState(f.target)) continue;
    if (injections_[i].status != InjectionStatus::kNotReached) continue;
    if (f.cycle == cycle && f.job == kind && f.job_index == job_index) out.push_back(i);
  }
  return out;
}

std::vector<std::size_t> FaultPlan::forMasterState(int cycle) const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < injections_.size(); ++i) {
    const Fault& f = injections_[i].fault;
    if (hitsMasterState(f.target) && f.cycle == cycle &&
        injections_[i].status == InjectionStatus::kNotReached)
      out.push_back(i);
  }
  return out;
}

FaultyComputer::FaultyComputer(rh_proc::JobComputer& inner, FaultyRunner* runner, FaultPlan& plan,
                               ReferenceLookup reference)
    : inner_(inner), runner_(runner), plan_(plan), reference_(std::move(reference)) {}

void FaultyComputer::beginCycle(int cycle, rh_proc::MasterState& state) {
  cycle_ = cycle;
  jobs_in_cycle_ = stereo_jobs_ = gestalt_jobs_ = 0;
  for (const std::size_t i : plan_.forMasterState(cycle)) {
    Injection& in = plan_.injections()[i];
    if (plan_.edac()) {
      // SECDED over each 64-bit word: a single flipped bit is corrected
      // when the word is read (and written back by the scrubber).
      in.status = InjectionStatus::kScrubbed;
      in.detail = "EDAC corrected the single-bit upset";
      continue;
    }
    in.detail = flipMasterState(state, in.fault.target, in.fault.bit);
    in.status = in.detail.empty() ? InjectionStatus::kNotApplied : InjectionStatus::kApplied;
    if (in.detail.empty()) in.detail = "the map is empty";
  }
}

void FaultyComputer::atJob(int cycle, coproc::JobKind kind, int index, int job) {
  cycle_ = cycle;
  jobs_in_cycle_ = job;
  stereo_jobs_ = kind == coproc::JobKind::kStereo ? index : 0;
  gestalt_jobs_ = kind == coproc::JobKind::kStereo ? 0 : index;
}

rh_proc::JobDecision FaultyComputer::run(rh_proc::Mission& mission, coproc::JobKind kind,
                                         const coproc::Bytes& body) {
  const int index = kind == coproc::JobKind::kStereo ? stereo_jobs_++ : gestalt_jobs_++;
  const int job = jobs_in_cycle_++;
  const std::vector<std::size_t> hits = plan_.forJob(cycle_, kind, index);
  if (hits.empty()) {
    if (runner_) runner_->setJob({});
    return inner_.run(mission, kind, body);
  }
  // The fault-free answer to the master's own (unfaulted) input: what every
  // replica should have returned. Known when a golden run executed this
  // very body; otherwise (the input left the golden run's) run it here.
  std::optional<voter::Digest> reference = reference_ ? reference_(kind, body) : std::nullopt;
  if (!reference) {
    const coproc::ResultMessage ref = coproc::executeJob(static_cast<std::uint16_t>(kind), body);
    if (ref.status == coproc::JobStatus::kOk) reference = voter::digest(ref.body);
  }
  std::vector<std::size_t> replica_faults;
  coproc::Bytes sent = body;
  bool common_mode = false;
  for (const std::size_t i : hits) {
    Injection& in = plan_.injections()[i];
    in.record = cycle_;
    in.job = job;
    in.reference = reference;
    if (in.fault.target == FaultTarget::kMasterInput) {
      const std::uint64_t b = flipBit(sent, in.fault.bit);
      in.status = InjectionStatus::kApplied;
      in.detail = "the master's copy of the job body, " + bitText(b, sent.size()) +
                  ", before dispatch: every replica gets it";
      common_mode = true;
    } else {
      replica_faults.push_back(i);
    }
  }
  if (runner_) runner_->setJob(replica_faults);
  rh_proc::JobDecision d = inner_.run(mission, kind, common_mode ? sent : body);
  if (runner_) runner_->setJob({});
  for (const std::size_t i : replica_faults) {
    Injection& in = plan_.injections()[i];
    if (in.status != InjectionStatus::kNotReached) continue;
    in.status = InjectionStatus::kNotApplied;
    in.detail = runner_ ? "the job had no replica " + std::to_string(in.fault.replica) +
                              " on a co-processor"
                        : "no co-processor ran the job";
  }
  return d;
}

FaultyRunner::FaultyRunner(rh_proc::ReplicaRunner& inner, FaultPlan& plan, WorkerSide* worker)
    : ReplicaRunnerWrapper(inner), plan_(plan), worker_(worker) {}

std::vector<rh_proc::Execution> FaultyRunner::runOnCoprocessors(
    coproc::JobKind kind, std::vector<rh_proc::ReplicaRequest> replicas) {
  std::vector<rh_proc::Execution> out;
  std::vector<rh_proc::ReplicaRequest> batch;
  auto flush = [&] {
    if (batch.empty()) return;
    for (rh_proc::Execution& e : inner_.runOnCoprocessors(kind, std::move(batch)))
      out.push_back(std::move(e));
    batch.clear();
  };
  for (rh_proc::ReplicaRequest& r : replicas) {
    std::vector<std::size_t> hits;
    for (const std::size_t i : faults_) {
      const Injection& in = plan_.injections()[i];
      if (in.fault.replica == r.replica && in.status == InjectionStatus::kNotReached)
        hits.push_back(i);
    }
    if (hits.empty()) {
      batch.push_back(std::move(r));
      continue;
    }
    // Alone, so that whatever is armed for its slot reaches exactly it.
    flush();
    for (rh_proc::Execution& e : runOne(kind, std::move(r), hits)) out.push_back(std::move(e));
  }
  flush();
  return out;
}

std::vector<rh_proc::Execution> FaultyRunner::runOne(coproc::JobKind kind,
                                                     rh_proc::ReplicaRequest r,
                                                     const std::vector<std::size_t>& hits) {
  for (const std::size_t i : hits) {
    Injection& in = plan_.injections()[i];
    in.slot = r.slot;
    const Fault& f = in.fault;
    if (f.target == FaultTarget::kData && f.place == DataPlace::kInput) {
      coproc::Bytes copy = r.body.bytes();
      if (copy.empty()) {
        in.status = InjectionStatus::kNotApplied;
        in.detail = "the job body is empty";
        continue;
      }
      const std::uint64_t b = flipBit(copy, f.bit);
      r.body = rh_proc::JobBody(std::move(copy));  // this replica's own copy
      in.status = InjectionStatus::kApplied;
      in.detail = "the replica's input, " + bitText(b, r.body.bytes().size());
    } else if (f.target == FaultTarget::kData && f.place == DataPlace::kOutput) {
      // after the run
    } else if (f.target == FaultTarget::kDrop || f.target == FaultTarget::kDelay) {
      // after the run
    } else if (worker_) {
      worker_->before(r.slot, f);
    } else {
      in.status = InjectionStatus::kNotApplied;
      in.detail = "no worker-side injector for this computer";
    }
  }
  std::vector<rh_proc::ReplicaRequest> one;
  one.push_back(std::move(r));
  const int slot = one[0].slot;
  std::vector<rh_proc::Execution> ran = inner_.runOnCoprocessors(kind, std::move(one));
  FTSIM_CHECK(ran.size() == 1, "one execution per request");
  rh_proc::Execution& e = ran[0];
  for (const std::size_t i : hits) {
    Injection& in = plan_.injections()[i];
    if (in.status != InjectionStatus::kNotReached) continue;
    const Fault& f = in.fault;
    const bool answered = e.completed && !e.result.empty();
    if (f.target == FaultTarget::kData && f.place == DataPlace::kOutput) {
      if (!answered) {
        in.status = InjectionStatus::kNotApplied;
        in.detail = "the replica returned no output";
        continue;
      }
      const std::uint64_t b = flipBit(e.result, f.bit);
      rh_proc::describeResult(kind, e);  // the master sees (and digests) what arrives
      in.status = InjectionStatus::kApplied;
      in.detail = "the replica's output, " + bitText(b, e.result.size());
    } else if (f.target == FaultTarget::kDrop) {
      if (!e.completed) {
        in.status = InjectionStatus::kNotApplied;
        in.detail = "the replica had no answer to drop";
        continue;
      }
      e.completed = false;
      e.result.clear();
      e.bytes_out = 0;
      in.status = InjectionStatus::kApplied;
      in.detail = "the answer was lost in transit";
    } else if (f.target == FaultTarget::kDelay) {
      if (!e.completed) {
        in.status = InjectionStatus::kNotApplied;
        in.detail = "the replica had no answer to delay";
        continue;
      }
      // Saturating: several delays of one answer add up to a year at most.
      e.answer_delay =
          timing::Tick::fromSeconds(std::min(3.2e7, e.answer_delay.seconds() + f.delay_s));
      in.status = InjectionStatus::kApplied;
      in.detail = "the answer arrived " + std::to_string(f.delay_s) + " s late";
    } else if (worker_) {
      auto [status, detail] = worker_->after(slot, f, e);
      in.status = status;
      in.detail = std::move(detail);
    }
  }
  return ran;
}

rh_proc::Execution FaultyRunner::runOnMaster(coproc::JobKind kind, const rh_proc::JobBody& body) {
  return inner_.runOnMaster(kind, body);  // the rad-hard master: hit only through its state
}

}  // namespace ftsim::fault_injection
