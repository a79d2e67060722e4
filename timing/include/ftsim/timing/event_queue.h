// A discrete-event queue in modelled time.
//
// Events run in order of (time, priority, sequence): earlier time first, then
// the lower-numbered named priority, then the order they were scheduled in
// (FIFO). Scheduling an event before the current time is a bug and aborts:
// modelled time never runs backwards. Callbacks may schedule further events.
//
// Single-threaded: one queue per simulated master, used from one thread.
#pragma once

#include <cstdint>
#include <functional>
#include <queue>
#include <string>
#include <vector>

#include "ftsim/timing/tick.h"

namespace ftsim::timing {

/// Named priorities for events at the same tick (lower runs first): data
/// arriving completes before a processor starts new work, which comes before
/// the master's bookkeeping and votes, then the rover's own activities
/// (imaging, driving) and heartbeats; watchdog deadlines come last so a
/// result arriving exactly at its deadline still counts.
enum class EventPriority : std::uint8_t {
  kTransferDone = 0,
  kComputeDone = 1,
  kDispatch = 2,
  kMasterWork = 3,
  kVote = 4,
  kRover = 5,      ///< image acquisition done, drive step done
  kHeartbeat = 6,  ///< a keyed ping of a co-processor comes due
  kDeadline = 7,
};

class EventQueue {
 public:
  using Callback = std::function<void()>;

  /// Schedules `cb` at `when` (≥ now()).
  void schedule(Tick when, EventPriority priority, Callback cb, std::string label = {});
  /// Schedules `cb` at now() + `delay`.
  void scheduleIn(Tick delay, EventPriority priority, Callback cb, std::string label = {}) {
    schedule(now_ + delay, priority, std::move(cb), std::move(label));
  }

  /// Runs events until none remain; returns the time of the last one.
  Tick run();
  /// Runs the next event; false if there was none.
  bool step();
  /// Runs events until `done()` holds (checked before each event); false if
  /// the queue ran dry first.
  bool runUntil(const std::function<bool()>& done);

  Tick now() const { return now_; }
  bool empty() const { return heap_.empty(); }
  std::size_t pending() const { return heap_.size(); }
  std::uint64_t executed() const { return executed_; }

 private:
  struct Event {
    Tick when;
    EventPriority priority;
    std::uint64_t seq;
    Callback cb;
    std::string label;
  };
  struct Later {
    bool operator()(const Event& a, const Event& b) const {
      if (a.when != b.when) return a.when > b.when;
      if (a.priority != b.priority) return a.priority > b.priority;
      return a.seq > b.seq;
    }
  };
  std::priority_queue<Event, std::vector<Event>, Later> heap_;
  Tick now_;
  std::uint64_t next_seq_ = 0;
  std::uint64_t executed_ = 0;
};

}  // namespace ftsim::timing
