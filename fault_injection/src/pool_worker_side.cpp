#include "ftsim/fault_injection/pool_worker_side.h"

#include "ftsim/fault_injection/code_injector.h"

namespace ftsim::fault_injection {
namespace {

InjectionStatus statusOf(TraceStatus s) {
  return s == TraceStatus::kApplied ? InjectionStatus::kApplied : InjectionStatus::kNotApplied;
}

// describe() opens with the status, which the injection record keeps apart.
std::string withoutStatus(std::string text) {
  const std::size_t colon = text.find(": ");
  return colon == std::string::npos ? text : text.substr(colon + 2);
}

}  // namespace

void PoolWorkerSide::before(int slot, const Fault& f) {
  const pid_t pid = pool_.pid(slot);
  const bool traced = f.target == FaultTarget::kRegister || f.target == FaultTarget::kCode;
  if (traced && pid <= 0) {
    decided_[&f] = {InjectionStatus::kNotApplied, "the slot has no local worker to trace"};
    return;
  }
  if (traced && !armed_ && armer_.runawayCpu() > 0) {
    // Armed too, for the CPU budget only (the agent leaves a traced fault
    // to ptrace): an upset that sends the job into a loop is then reported
    // hung at once rather than at the job's host deadline.
    armed_ = &f;
    armer_.arm(slot, f);
  }
  if (f.target == FaultTarget::kRegister) {
    tracers_[&f] = std::make_unique<RegisterInjector>(pid, f);
    return;
  }
  if (f.target == FaultTarget::kCode) {
    const CodeInjection c = injectCodeBit(pid, f);
    decided_[&f] = {statusOf(c.status), withoutStatus(describe(c))};
    return;
  }
  if (armed_) {
    decided_[&f] = {InjectionStatus::kNotApplied,
                    "another fault is already armed for this replica (one arm per job)"};
    return;
  }
  armed_ = &f;
  armer_.arm(slot, f);  // the agent (or, for frames, the armer) applies it
}

std::pair<InjectionStatus, std::string> PoolWorkerSide::after(int slot, const Fault& f,
                                                              const rh_proc::Execution& e) {
  if (armed_ == &f && (f.target == FaultTarget::kRegister || f.target == FaultTarget::kCode)) {
    armed_ = nullptr;
    armer_.takeReport(slot);  // the agent's "not a worker-side target": ptrace's record decides
  }
  if (const auto it = decided_.find(&f); it != decided_.end()) {
    auto out = std::move(it->second);
    decided_.erase(it);
    return out;
  }
  if (const auto it = tracers_.find(&f); it != tracers_.end()) {
    const RegisterInjection& r = it->second->finish();
    std::pair<InjectionStatus, std::string> out{statusOf(r.status), withoutStatus(describe(r))};
    tracers_.erase(it);
    return out;
  }
  armed_ = nullptr;
  if (const std::optional<FaultReport> r = armer_.takeReport(slot))
    return {r->applied ? InjectionStatus::kApplied : InjectionStatus::kNotApplied, r->detail};
  // No report: the worker was lost before it answered — by the crash or
  // hang it was armed with, or by what the upset did to the job.
  if (!e.losses.empty())
    return {InjectionStatus::kApplied, "the worker was lost before it reported: " +
                                           std::string(rh_proc::toString(e.losses.front().cause))};
  return {InjectionStatus::kNotApplied, "the worker sent no report"};
}

}  // namespace ftsim::fault_injection
