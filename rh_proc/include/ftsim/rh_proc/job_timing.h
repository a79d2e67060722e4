// Modelled time of one job under a redundancy policy.
//
// The executions of a JobDecision are replayed on a discrete-event queue with
// four kinds of resource, each serving requests first come, first served:
// the master CPU (dispatching, digesting results, voting, and running jobs
// itself), the shared bus (every transfer in or out), and each co-processor.
// Spatial replicas therefore overlap, temporal replicas (same co-processor)
// serialise, and transfers queue for the bus. Rounds (retries) follow one
// another; an execution that was lost holds its co-processor until the
// watchdog fires (its expected time × margin) and sends nothing back.
//
// Deterministic: the result depends only on work counts, byte counts and
// the models. Single-threaded.
#pragma once

#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/rh_proc/redundancy.h"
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

/// The master's own costs per job (besides digesting, which is per byte and
/// comes from the master's processor model).
struct MasterCostParams {
  double dispatch_ms = 2.0;  ///< [ms] building and sending one replica's job, >= 0
  double vote_ms = 0.5;      ///< [ms] comparing digests and deciding, >= 0
  double watchdog_margin =
      3;  ///< a lost replica holds its co-processor this × its expected time, >= 1

  template <class V>
  void visit(V& v) {
    v("dispatch-ms", dispatch_ms, "ms", "master time to dispatch one replica; >= 0");
    v("vote-ms", vote_ms, "ms", "master time to compare digests and decide; >= 0");
    v("watchdog-margin", watchdog_margin, "",
      "a lost replica holds its co-processor this x its expected time; >= 1");
  }
  ParamCheck validate() const;
};

/// What the timing replay needs to know about an architecture.
struct TimingSetup {
  const ProcessorModel* master = nullptr;
  std::vector<const ProcessorModel*> coprocessors;  ///< by slot
  BusParams bus;
  MasterCostParams costs;
};

struct JobTime {
  Tick start, end;    ///< when the job was handed over / its result accepted
  Tick compute_only;  ///< the same replay with free transfers, dispatch, digests and votes
  double replica_compute_s = 0;  ///< Σ compute of every execution (processor-seconds)
  double transfer_s = 0;         ///< Σ bus time
  double master_overhead_s = 0;  ///< Σ dispatch + digest + vote time on the master
  Tick elapsed() const { return end - start; }
};

/// Replays the decision's executions from `start`. `work[i]` is the work of
/// execution i (for a lost execution: the work it would have done).
JobTime timeJob(EventQueue& queue, Tick start, const TimingSetup& setup,
                const JobDecision& decision, const std::vector<WorkVector>& work);

}  // namespace ftsim::rh_proc
