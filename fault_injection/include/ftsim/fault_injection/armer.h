// The master-side counterpart of the fault agent (agent.h): arms the next
// job a WorkerPool sends to a slot with one fault, and flips bits of frames
// in transit.
//
// channelWrap() is the pool's ChannelWrap: the pool calls it for every new
// connection of a slot (its first worker and each replacement), and all of a
// slot's channels share the armer's state for that slot, so an arm waits
// for the slot's next job frame whichever worker gets it.
//
// arm(slot, f) takes effect right before the NEXT kJob frame goes to `slot`:
//   target=frame, direction=to-worker  bit `bit` (reduced modulo the frame's
//       bits; the 24 header bytes come first) of that job frame is flipped as
//       it goes out: a payload bit fails the worker's CRC check (it drops the
//       connection and exits), a header bit its header checks — or, in the
//       job id, makes its answer stale (the pool's deadline catches that).
//   target=frame, direction=to-master  the same bit of that job's kResult
//       frame is flipped as it is received (Channel::setInboundTap, before
//       any check): the master's CRC (or header) check drops the worker.
//   any other target  a kFaultArm frame carrying the fault goes first, with
//       the job's id, for the fault agent of an ftsim-coproc-fi worker; a
//       flight worker refuses it (a protocol error: the pool loses the worker
//       and re-sends the job).
// An arm is consumed by that one job frame: a job the pool re-sends after
// losing the worker goes unarmed. Frame arms need no agent, so they work
// with the flight worker too.
//
// Reports, the last one per slot (takeReport): the agent's kFaultReport —
// consumed here, the pool never sees one — or, for a frame arm, the
// armer's own: applied with which bit of which frame it flipped (whether a
// check caught it the caller tells from the pool's losses), or not applied
// when the armed result never arrived. There is none when the worker was
// lost before it answered (a crash, a hang, a refused arm).
//
// Single-threaded: use it on the pool's thread; the channels call it from
// the pool's event loop, which WorkerPool::run() drives on that thread.
#pragma once

#include <memory>
#include <optional>

#include "ftsim/coproc/frame.h"
#include "ftsim/fault_injection/fault.h"
#include "ftsim/rh_proc/worker_pool.h"

namespace ftsim::fault_injection {

using coproc::FaultReport;

class FaultArmer {
 public:
  FaultArmer();
  ~FaultArmer();
  FaultArmer(const FaultArmer&) = delete;
  FaultArmer& operator=(const FaultArmer&) = delete;

  /// The wrap to give the WorkerPool. It shares the armer's state, so it
  /// (and the channels it makes) may outlive the armer.
  rh_proc::ChannelWrap channelWrap() const;

  /// Arms the next job frame sent to `slot` (>= 0) with `f` (see above),
  /// replacing an arm still waiting there and dropping the slot's untaken
  /// report. Throws ftsim::InputError when validate(f) fails.
  void arm(int slot, const Fault& f);

  /// True while an arm of `slot` waits for its job frame, or a to-master
  /// frame arm for its result.
  bool armed(int slot) const;

  /// Drops whatever waits for `slot` (an arm, a result flip, a report): a
  /// campaign's next trial must not meet what the last one left armed.
  void disarm(int slot);

  /// The CPU budget [ms] sent with every later kFaultArm (agent.h: the
  /// agent reports an armed job hung that burns it); 0 = none, the default.
  void setRunawayCpu(std::uint32_t ms);
  std::uint32_t runawayCpu() const;

  /// The slot's last report, taken (nullopt when there is none).
  std::optional<FaultReport> takeReport(int slot);

  struct State;

 private:
  std::shared_ptr<State> state_;
};

}  // namespace ftsim::fault_injection
