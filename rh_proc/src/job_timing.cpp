#include "ftsim/rh_proc/job_timing.h"

#include <map>
#include <memory>

namespace ftsim::rh_proc {

ParamCheck MasterCostParams::validate() const {
  return firstError({checkThat(dispatch_ms >= 0, "dispatch-ms", dispatch_ms, "a value >= 0"),
                     checkThat(vote_ms >= 0, "vote-ms", vote_ms, "a value >= 0"),
                     checkRange("watchdog-margin", watchdog_margin, 1.0, 1e6)});
}

namespace {

// A first-come-first-served resource in modelled time.
struct Resource {
  Tick free_at;
  // Occupies the resource for `d` from `now` (or when it frees up);
  // returns when the work ends.
  Tick acquire(Tick now, Tick d) {
    const Tick start = max(now, free_at);
    free_at = start + d;
    return free_at;
  }
};

class Replay {
 public:
  Replay(EventQueue& q, const TimingSetup& s, const JobDecision& d,
         const std::vector<WorkVector>& w, bool free_overheads)
      : q_(q), s_(s), d_(d), w_(w), free_(free_overheads) {
    procs_.resize(s.coprocessors.size());
  }

  JobTime run(Tick start) {
    t_.start = start;
    t_.end = start;
    master_.free_at = start;
    bus_.free_at = start;
    for (auto& p : procs_) p.free_at = start;
    // Group executions into rounds, in order.
    for (std::size_t i = 0; i < d_.executions.size(); ++i) {
      const Execution& e = d_.executions[i];
      if (rounds_.empty() || e.slot < 0 || rounds_.back().master || e.round != round_of_.back())
        rounds_.push_back({{}, e.slot < 0}), round_of_.push_back(e.round);
      rounds_.back().members.push_back(i);
    }
    startRound(0, start);
    q_.run();
    return t_;
  }

 private:
  struct Round {
    std::vector<std::size_t> members;
    bool master;
  };

  Tick dur(double seconds) const { return free_ ? Tick() : Tick::fromSeconds(seconds); }

  void startRound(std::size_t r, Tick now) {
    if (r >= rounds_.size()) {
      t_.end = now;
      return;
    }
    const Round& round = rounds_[r];
    if (round.master) {
      // The master runs the job itself: no bus, no vote.
      const std::size_t i = round.members.front();
      const double c = s_.master->seconds(w_[i]);
      t_.replica_compute_s += c;
      const Tick end = master_.acquire(now, Tick::fromSeconds(c));
      q_.schedule(
          end, EventPriority::kComputeDone, [this, r, end] { startRound(r + 1, end); },
          "master compute");
      return;
    }
    pending_ = round.members.size();
    for (const std::size_t i : round.members) {
      const double ds = s_.costs.dispatch_ms * 1e-3;
      t_.master_overhead_s += ds;
      const Tick end = master_.acquire(now, dur(ds));
      q_.schedule(
          end, EventPriority::kDispatch, [this, r, i] { transferIn(r, i); }, "dispatch");
    }
  }

  void transferIn(std::size_t r, std::size_t i) {
    const Execution& e = d_.executions[i];
    const Tick d = dur(s_.bus.transfer(e.bytes_in).seconds());
    t_.transfer_s += d.seconds();
    const Tick end = bus_.acquire(q_.now(), d);
    q_.schedule(
        end, EventPriority::kTransferDone, [this, r, i] { compute(r, i); }, "transfer in");
  }

  void compute(std::size_t r, std::size_t i) {
    const Execution& e = d_.executions[i];
    const ProcessorModel* p = s_.coprocessors.at(static_cast<std::size_t>(e.slot));
    double c = p->seconds(w_[i]);
    if (!e.completed) c *= s_.costs.watchdog_margin;  // held until the watchdog fires
    t_.replica_compute_s += c;
    const Tick end =
        procs_.at(static_cast<std::size_t>(e.slot)).acquire(q_.now(), Tick::fromSeconds(c));
    q_.schedule(
        end, EventPriority::kComputeDone,
        [this, r, i] {
          if (d_.executions[i].completed)
            transferOut(r, i);
          else
            replicaDone(r);
        },
        "compute");
  }

  void transferOut(std::size_t r, std::size_t i) {
    const Tick d = dur(s_.bus.transfer(d_.executions[i].bytes_out).seconds());
    t_.transfer_s += d.seconds();
    const Tick end = bus_.acquire(q_.now(), d);
    q_.schedule(
        end, EventPriority::kTransferDone, [this, r, i] { digest(r, i); }, "transfer out");
  }

  void digest(std::size_t r, std::size_t i) {
    const double ds =
        static_cast<double>(d_.executions[i].bytes_out) * s_.master->spec.digest_ns_per_byte * 1e-9;
    t_.master_overhead_s += ds;
    const Tick end = master_.acquire(q_.now(), dur(ds));
    q_.schedule(
        end, EventPriority::kMasterWork, [this, r] { replicaDone(r); }, "digest");
  }

  void replicaDone(std::size_t r) {
    if (--pending_ > 0) return;
    const double vs = s_.costs.vote_ms * 1e-3;
    t_.master_overhead_s += vs;
    const Tick end = master_.acquire(q_.now(), dur(vs));
    q_.schedule(
        end, EventPriority::kVote, [this, r, end] { startRound(r + 1, end); }, "vote");
  }

  EventQueue& q_;
  const TimingSetup& s_;
  const JobDecision& d_;
  const std::vector<WorkVector>& w_;
  bool free_;
  Resource master_, bus_;
  std::vector<Resource> procs_;
  std::vector<Round> rounds_;
  std::vector<int> round_of_;
  std::size_t pending_ = 0;
  JobTime t_;
};

}  // namespace

JobTime timeJob(EventQueue& queue, Tick start, const TimingSetup& setup,
                const JobDecision& decision, const std::vector<WorkVector>& work) {
  FTSIM_CHECK(work.size() == decision.executions.size(), "one work vector per execution");
  JobTime t = Replay(queue, setup, decision, work, false).run(start);
  // The same replay with free overheads, on a private queue, for the split
  // between compute and redundancy overhead.
  EventQueue scratch;
  scratch.schedule(start, EventPriority::kDispatch, [] {});
  scratch.run();
  const JobTime bare = Replay(scratch, setup, decision, work, true).run(start);
  t.compute_only = bare.elapsed();
  return t;
}

}  // namespace ftsim::rh_proc
