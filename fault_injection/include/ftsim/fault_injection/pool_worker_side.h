// The worker side of injection for a real WorkerPool: what FaultyRunner
// cannot do from the master's side of the replica interface, done to the
// process behind a slot.
//
//   data (place=stage), persistent, crash, hang   armed through the
//       FaultArmer for the fault agent of an ftsim-coproc-fi worker; its
//       kFaultReport says what it did
//   frame                                        flipped in transit by the
//       FaultArmer; the pool's loss of the worker is the CRC catching it
//   register                                     ptrace of the job thread
//       (RegisterInjector), armed before the job and finished after it
//   code                                         ptrace POKETEXT into the
//       worker's text before the job (persists until the worker restarts)
//
// With a CPU budget set on the armer (FaultArmer::setRunawayCpu) a register
// or code fault is armed too, for the budget alone: the agent then reports a
// job the upset sent into a loop hung at once (agent.h).
//
// One arm per job: a second armer fault for the same replica is recorded as
// not applied (the armer carries one fault per job frame).
//
// Single-threaded, on the pool's thread.
#pragma once

#include <map>
#include <memory>

#include "ftsim/fault_injection/armer.h"
#include "ftsim/fault_injection/injectors.h"
#include "ftsim/fault_injection/register_injector.h"
#include "ftsim/rh_proc/worker_pool.h"

namespace ftsim::fault_injection {

class PoolWorkerSide : public WorkerSide {
 public:
  /// The armer's channelWrap() must be the pool's channel wrap.
  PoolWorkerSide(rh_proc::WorkerPool& pool, FaultArmer& armer) : pool_(pool), armer_(armer) {}

  void before(int slot, const Fault& f) override;
  std::pair<InjectionStatus, std::string> after(int slot, const Fault& f,
                                                const rh_proc::Execution& e) override;

 private:
  rh_proc::WorkerPool& pool_;
  FaultArmer& armer_;
  // Per fault of the replica now running (keyed by the plan's Fault):
  std::map<const Fault*, std::unique_ptr<RegisterInjector>> tracers_;
  std::map<const Fault*, std::pair<InjectionStatus, std::string>> decided_;  // before the run
  const Fault* armed_ = nullptr;  // the fault the armer carries for this replica
};

}  // namespace ftsim::fault_injection
