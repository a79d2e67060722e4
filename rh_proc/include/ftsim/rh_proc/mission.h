// The mission clock: one discrete-event queue in modelled time for a whole
// traverse, and the resources the master's computer shares.
//
// Everything that happens on the rover is an event on this queue: image
// acquisition, each replica's dispatch, bus transfers in and out, its
// execution on a co-processor, keyed heartbeats while it runs, its watchdog
// deadline, the master's digest of its result, the vote, retries, added
// replicas and fallback runs on the master, and the drive step. Time is
// mission time since the traverse started and never goes back.
//
// Resources serve first come, first served in modelled time: the master CPU
// (dispatching, digesting, voting and running jobs itself), the bus between
// master and co-processors (every transfer), and each co-processor. So
// spatial replicas overlap, temporal ones serialise, and transfers queue for
// the bus — as a consequence of the running simulation, not of a replay.
//
// A replica really runs (in its worker process, or in this process for the
// master); its completion is scheduled at its start + the modelled duration
// of the work it reports (work counts × processor model). Host time never
// enters: the watchdog is a modelled deadline (expected modelled duration ×
// margin), and the only host-side timer — the worker pool's safety net for a
// worker that is really stuck — turns into a modelled hang charged at that
// modelled deadline.
//
// Single-threaded: one Mission per traverse, used from one thread.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/timing/event_queue.h"
#include "ftsim/timing/processor_model.h"

namespace ftsim::rh_proc {

using timing::BusParams;
using timing::EventPriority;
using timing::EventQueue;
using timing::ProcessorModel;
using timing::Row;
using timing::Tick;
using timing::WorkVector;

/// The master's own costs per job and how it watches co-processors (besides
/// digesting, which is per byte and comes from the master's processor model).
struct MasterCostParams {
  double dispatch_ms = 2.0;    ///< [ms] building and sending one replica's job, >= 0
  double vote_ms = 0.5;        ///< [ms] comparing digests and deciding, >= 0
  double watchdog_margin = 3;  ///< deadline = expected modelled duration × this, >= 1
  /// [s] expected modelled duration of a job kind on a co-processor before
  /// one has completed there (afterwards: the longest seen), > 0.
  double first_deadline_s = 30.0;
  double heartbeat_s = 0.25;  ///< [s] modelled interval of keyed pings to a busy co-processor, > 0
  double restart_s = 2.0;     ///< [s] modelled time to restart a lost co-processor's worker, >= 0

  template <class V>
  void visit(V& v) {
    v("dispatch-ms", dispatch_ms, "ms", "master time to dispatch one replica; >= 0");
    v("vote-ms", vote_ms, "ms", "master time to compare digests and decide; >= 0");
    v("watchdog-margin", watchdog_margin, "",
      "a replica's modelled deadline is this x its expected modelled duration; >= 1");
    v("first-deadline-s", first_deadline_s, "s",
      "expected modelled duration of a job kind before one has completed; > 0");
    v("heartbeat-s", heartbeat_s, "s",
      "modelled interval between keyed pings of a busy co-processor (a crash is noticed at the "
      "next one); > 0");
    v("restart-s", restart_s, "s", "modelled time to restart a lost co-processor's worker; >= 0");
  }
  ParamCheck validate() const;
};

/// What the mission clock needs to know about an architecture.
struct MissionModels {
  const ProcessorModel* master = nullptr;
  std::vector<const ProcessorModel*> coprocessors;  ///< by slot
  BusParams bus;
  MasterCostParams costs;
  /// [s] per stereo pair imaged. Seed Table 2: camera selection 0.97 + exposure
  /// 0.013 + image grab 7.7 + begin processing 0.16 + load 0.014 + MatchStereo call 0.117.
  double acquisition_s = 8.974;
  double drive_s = 15.0;  ///< [s] per step. Seed Table 2: "Done driving commanded arc" 15 s
};

/// A first-come-first-served resource in modelled time.
class Resource {
 public:
  /// Occupies the resource for `d` from `now` (or from when it frees up);
  /// returns when that work ends.
  Tick acquire(Tick now, Tick d) {
    const Tick start = timing::max(now, free_at_);
    free_at_ = start + d;
    return free_at_;
  }
  Tick freeAt() const { return free_at_; }

 private:
  Tick free_at_;
};

class Mission {
 public:
  /// `models` must outlive the mission; master set, one model per slot.
  explicit Mission(MissionModels models);

  EventQueue& queue() { return queue_; }
  Tick now() const { return queue_.now(); }
  const MissionModels& models() const { return models_; }

  Resource& masterCpu() { return master_; }
  Resource& bus() { return bus_; }
  Resource& coprocessor(int slot);
  int coprocessors() const { return static_cast<int>(procs_.size()); }

  /// Runs events until `done()`; a bug if the queue runs dry first.
  void runUntil(const std::function<bool()>& done);
  /// Lets `d` of modelled time pass for a rover activity (imaging,
  /// driving); returns when it ended.
  Tick spend(Tick d, const std::string& label);

  /// The navigation cycle being run: the one-off part of "Rover and grid
  /// initialization" is charged in the first cycle only (later GESTALT
  /// jobs pay only its per-cell part, scrolling) — workers are stateless, so
  /// every job reports the call, but the rover initialises once.
  void setCycle(int cycle) { cycle_ = cycle; }
  int cycle() const { return cycle_; }
  /// The modelled seconds of `work` on `p`, with the rule above.
  double seconds(const ProcessorModel& p, WorkVector work) const;

  /// The watchdog's expectation of a job kind on a slot: the longest
  /// modelled duration seen there so far, else first-deadline-s.
  Tick expected(std::uint16_t kind, int slot) const;
  void observe(std::uint16_t kind, int slot, Tick duration);
  /// What the watchdog has learnt, (job kind, slot) → longest duration: a
  /// replay of one job (job-level fault trials) restores the golden run's
  /// at that job, so its deadlines are the ones the traverse had.
  using Expectations = std::map<std::pair<std::uint16_t, int>, Tick>;
  const Expectations& expectations() const { return expected_; }
  void restoreExpectations(Expectations e) { expected_ = std::move(e); }

 private:
  MissionModels models_;
  EventQueue queue_;
  Resource master_, bus_;
  std::vector<Resource> procs_;
  Expectations expected_;
  int cycle_ = 0;
};

}  // namespace ftsim::rh_proc
