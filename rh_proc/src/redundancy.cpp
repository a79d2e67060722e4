#include "ftsim/rh_proc/redundancy.h"

#include <chrono>

namespace ftsim::rh_proc {

namespace {
constexpr EnumName<Policy> kPolicyNames[] = {{Policy::kMasterOnly, "master-only"},
                                             {Policy::kSimplex, "simplex"},
                                             {Policy::kDmrTemporal, "dmr-temporal"},
                                             {Policy::kDmrSpatial, "dmr-spatial"},
                                             {Policy::kTmr, "tmr"}};
constexpr EnumName<Recovery> kRecoveryNames[] = {{Recovery::kRetry, "retry"},
                                                 {Recovery::kAddReplica, "add-replica"},
                                                 {Recovery::kFallbackMaster, "fallback-master"}};
}  // namespace

std::span<const EnumName<Policy>> enumNames(Policy) { return kPolicyNames; }
std::span<const EnumName<Recovery>> enumNames(Recovery) { return kRecoveryNames; }

int replicasOf(Policy p) {
  switch (p) {
    case Policy::kMasterOnly:
      return 0;
    case Policy::kSimplex:
      return 1;
    case Policy::kDmrTemporal:
    case Policy::kDmrSpatial:
      return 2;
    case Policy::kTmr:
      return 3;
  }
  return 0;
}

int coprocessorsOf(Policy p) {
  switch (p) {
    case Policy::kMasterOnly:
      return 0;
    case Policy::kSimplex:
    case Policy::kDmrTemporal:
      return 1;
    case Policy::kDmrSpatial:
      return 2;
    case Policy::kTmr:
      return 3;
  }
  return 0;
}

ParamCheck RedundancyParams::validate() const {
  return checkRange("max-retries", max_retries, 0, 10);
}

std::string_view toString(Decision d) {
  switch (d) {
    case Decision::kAgree:
      return "agree";
    case Decision::kMismatch:
      return "mismatch";
    case Decision::kOutvoted:
      return "outvoted";
    case Decision::kLost:
      return "lost";
    case Decision::kRetry:
      return "retry";
    case Decision::kAddReplica:
      return "add-replica";
    case Decision::kFallback:
      return "fallback";
    case Decision::kUnchecked:
      return "unchecked";
  }
  return "?";
}

std::vector<Execution> PoolRunner::runOnCoprocessors(coproc::JobKind kind,
                                                     const coproc::Bytes& body,
                                                     const std::vector<int>& slots) {
  // One copy of the body, shared by every replica's request (the pool sends
  // it to each worker without copying it again).
  const JobBody shared(body);
  std::vector<JobRequest> reqs;
  for (const int s : slots) reqs.push_back({s, kind, shared, expected(kind)});
  std::vector<JobOutcome> out = pool_.run(std::move(reqs));
  std::vector<Execution> ex;
  for (std::size_t i = 0; i < out.size(); ++i) {
    Execution e;
    e.slot = slots[i];
    e.processor = pool_.processor(slots[i]);
    e.bytes_in = body.size();
    e.attempts = out[i].attempts;
    e.losses = std::move(out[i].losses);
    e.host_ms = out[i].host_ms;
    e.completed = out[i].completed && out[i].result.status == coproc::JobStatus::kOk;
    if (e.completed) {
      e.result = std::move(out[i].result.body);
      e.bytes_out = e.result.size();
      auto& avg = expected_ms_[static_cast<std::size_t>(kind) % expected_ms_.size()];
      avg = std::max(avg, e.host_ms);  // deadlines follow the slowest seen
    }
    ex.push_back(std::move(e));
  }
  return ex;
}

Execution executeOnMaster(coproc::JobKind kind, const coproc::Bytes& body,
                          const std::string& master) {
  Execution e;
  e.slot = -1;
  e.processor = master;
  e.bytes_in = body.size();
  const auto t0 = std::chrono::steady_clock::now();
  coproc::ResultMessage r = coproc::executeJob(static_cast<std::uint16_t>(kind), body);
  e.host_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  e.completed = r.status == coproc::JobStatus::kOk;
  if (e.completed) {
    e.result = std::move(r.body);
    e.bytes_out = e.result.size();
  }
  return e;
}

Execution PoolRunner::runOnMaster(coproc::JobKind kind, const coproc::Bytes& body) {
  return executeOnMaster(kind, body, master_);
}

std::chrono::milliseconds PoolRunner::expected(coproc::JobKind kind) const {
  return std::chrono::milliseconds(
      static_cast<long>(expected_ms_[static_cast<std::size_t>(kind) % expected_ms_.size()]));
}

namespace {

// The slots for `n` replicas of a round: temporal policies reuse slot 0,
// spatial ones spread over distinct co-processors starting at `first`.
std::vector<int> placement(Policy p, int n, int first, int available) {
  std::vector<int> slots;
  for (int i = 0; i < n; ++i)
    slots.push_back(p == Policy::kDmrTemporal || p == Policy::kSimplex ? 0
                                                                       : (first + i) % available);
  return slots;
}

class Decider {
 public:
  Decider(const RedundancyParams& params, ReplicaRunner& runner, coproc::JobKind kind,
          const coproc::Bytes& body, const TolerantCompare& tolerant)
      : p_(params), runner_(runner), kind_(kind), body_(body), tolerant_(tolerant) {}

  JobDecision run() {
    if (p_.policy == Policy::kMasterOnly) {
      acceptMaster(false);
      return std::move(d_);
    }
    const int n = replicasOf(p_.policy);
    for (int round = 0;; ++round) {
      const std::size_t first = d_.executions.size();
      addExecutions(runner_.runOnCoprocessors(kind_, body_,
                                              placement(p_.policy, n, 0, runner_.coprocessors())),
                    round);
      std::vector<std::size_t> members;
      for (std::size_t i = first; i < d_.executions.size(); ++i) members.push_back(i);
      const Outcome o = decide(members, n == 1 ? 1 : voter::majorityQuorum(n));
      if (o == Outcome::kAccepted) return std::move(d_);
      const Recovery rec = o == Outcome::kLost ? p_.on_lost : p_.on_mismatch;
      if (rec == Recovery::kAddReplica && n >= 2) {
        // One more replica, then 2 of 3 over everything this round produced.
        ++d_.counts[Decision::kAddReplica];
        addExecutions(runner_.runOnCoprocessors(kind_, body_,
                                                placement(p_.policy, 1, n, runner_.coprocessors())),
                      round);
        members.push_back(d_.executions.size() - 1);
        if (decide(members, 2) == Outcome::kAccepted) return std::move(d_);
        acceptMaster(true);
        return std::move(d_);
      }
      if (rec == Recovery::kRetry && round < p_.max_retries) {
        ++d_.counts[Decision::kRetry];
        continue;
      }
      acceptMaster(true);
      return std::move(d_);
    }
  }

 private:
  enum class Outcome { kAccepted, kMismatch, kLost };

  void addExecutions(std::vector<Execution> ex, int round) {
    for (auto& e : ex) {
      e.round = round;
      if (e.completed)
        e.digest = voter::digest(e.result);
      else
        ++d_.counts[Decision::kLost];
      d_.executions.push_back(std::move(e));
    }
  }

  bool agree(const Execution& a, const Execution& b) const {
    if (p_.tolerant && tolerant_) return tolerant_(a.result, b.result);
    return a.digest == b.digest;
  }

  Outcome decide(const std::vector<std::size_t>& members, std::size_t quorum) {
    std::vector<std::size_t> ok;
    for (const std::size_t i : members)
      if (d_.executions[i].completed) ok.push_back(i);
    if (ok.size() < quorum) return Outcome::kLost;
    if (members.size() == 1) {
      ++d_.counts[Decision::kUnchecked];
      accept(ok[0]);
      return Outcome::kAccepted;
    }
    const voter::VoteResult v = voter::vote(ok.size(), quorum, [&](std::size_t i, std::size_t j) {
      return agree(d_.executions[ok[i]], d_.executions[ok[j]]);
    });
    if (!v.winner) {
      ++d_.counts[Decision::kMismatch];
      return Outcome::kMismatch;
    }
    ++d_.counts[Decision::kAgree];
    d_.counts[Decision::kOutvoted] += static_cast<int>(v.dissenters.size());
    accept(ok[*v.winner]);
    return Outcome::kAccepted;
  }

  void accept(std::size_t i) {
    d_.accepted = d_.executions[i].result;
    d_.accepted_from = static_cast<int>(i);
  }

  void acceptMaster(bool fallback) {
    if (fallback) ++d_.counts[Decision::kFallback];
    Execution e = runner_.runOnMaster(kind_, body_);
    if (e.completed) e.digest = voter::digest(e.result);
    d_.executions.push_back(std::move(e));
    if (d_.executions.back().completed) accept(d_.executions.size() - 1);
  }

  const RedundancyParams& p_;
  ReplicaRunner& runner_;
  coproc::JobKind kind_;
  const coproc::Bytes& body_;
  const TolerantCompare& tolerant_;
  JobDecision d_;
};

}  // namespace

JobDecision runRedundant(const RedundancyParams& params, ReplicaRunner& runner,
                         coproc::JobKind kind, const coproc::Bytes& body,
                         const TolerantCompare& tolerant) {
  return Decider(params, runner, kind, body, tolerant).run();
}

}  // namespace ftsim::rh_proc
