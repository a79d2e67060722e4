// The fault agent: the part of fault injection that acts inside a
// co-processor worker process (ftsim-coproc-fi).
//
// It is installed through the worker's own seams — a stage probe
// (WorkerOptions::probes) and a channel wrapper (WorkerOptions::wrap_channel)
// — so the worker's code has no fault-injection branch. The wrapper consumes
// the kFaultArm frames a fault-injecting master (FaultArmer, armer.h) sends
// just before the kJob they are for (same job id), and sends the agent's
// kFaultReport just before that job's kResult. It takes arms only once the
// worker has said hello on the connection, i.e. from an authenticated master;
// before that they reach the worker, which refuses them.
//
// An arm applies to that one job — a transient upset — except what persists
// by nature:
//   target=data, place=stage  flips `bit` (reduced modulo the buffer's value
//       bits; row padding is not part of the value) of the first buffer shown
//       during the job that matches `stage`, `buffer` (* = any) and `index`
//       (−1 = any repetition, so the first time the boundary fires); none
//       shown → not applied ("stage 'foo' never reached").
//   target=persistent  flips a bit of the region `region` of the worker's
//       persistent state (persistent_state.h) when armed, before the job; it
//       lasts for every later job of this worker until it restarts. With
//       region=*, `bit` counts over all regions in forEach order (reduced
//       modulo their total). No such region → not applied.
//   target=crash, hang  at the first boundary of stage `at_stage` (* = the
//       job's first boundary): segv — the job thread raises SIGSEGV (no core
//       file); kill — SIGKILL to the process; stop — SIGSTOP to the process
//       (heartbeats stop too); spin — the job thread spins for ever while the
//       I/O thread still answers heartbeats. Boundary never reached → not
//       applied. Before it stops or spins, the job thread takes the name
//       kHangThreadName: the master's pool sees it (agentReportsHang, the
//       pool's HangCheck) at its next heartbeat instead of waiting out its
//       host-side safety nets.
// An arm may carry a CPU budget (FaultArm::runaway_cpu_ms): once the armed
// job's thread has burnt that much CPU in the job — an upset sent it into
// a loop — the agent names it kHangThreadName at the next heartbeat, so the
// master drops the worker at once instead of after the job's host deadline.
// CPU, not wall time: a loaded host does not make a correct job burn more.
// Every other target (input / output data, drop, delay, register, code,
// master-*) is applied master-side or by ptrace: the agent reports it not
// applied ("not a worker-side target"). The agent does not look at cycle,
// job or replica: the master arms the very dispatch the fault is meant for.
//
// Threading: frames are handled on the worker's I/O thread and probes called
// on its job thread; the agent's state is under a mutex, and a probe of an
// unarmed job costs one atomic load. A persistent flip is made on the I/O
// thread when the arm arrives, while the worker is idle (a master arms only
// a job it is about to send, and a worker runs one job at a time).
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "ftsim/base/stage_probe.h"
#include "ftsim/coproc/frame.h"
#include "ftsim/coproc/persistent_state.h"
#include "ftsim/coproc/worker.h"
#include "ftsim/fault_injection/fault.h"

namespace ftsim::fault_injection {

using coproc::FaultReport;

/// Installs a fault agent acting on `state` into `options`: adds its probe
/// to options.probes and wraps options.wrap_channel (the agent's wrapper
/// goes around whatever wrap was there). The agent lives as long as the
/// options' copies of probe and wrap.
void installFaultAgent(coproc::WorkerOptions& options,
                       coproc::PersistentState& state = coproc::jobPersistentState());

/// True for the faults the agent applies: data at a stage, persistent,
/// crash and hang.
bool appliedByAgent(const Fault& f);

/// The name the agent gives the job thread it is about to stop or spin.
inline constexpr const char* kHangThreadName = "ftsim-hang";

/// True when a thread of process `pid` carries kHangThreadName (/proc).
bool agentReportsHang(pid_t pid);

/// True when `b` is a buffer the data/stage fault `f` names (stage, buffer,
/// index; see above).
bool namesStageBuffer(const Fault& f, const StageBuffer& b);

/// Flips value bit `bit` (reduced modulo b.valueBytes() × 8; row padding
/// skipped through offsetOf) of `b`, which must hold a value. Returns what
/// was done, e.g. "flipped bit 5 of filter/disparity at byte 1234" (byte:
/// offset in b.bytes; a repeating boundary's index follows its stage, as in
/// "correlate-row#48/costs").
std::string flipStageBit(const StageBuffer& b, std::uint64_t bit);

/// Flips `bit` of region `region` of `state` (or, for "*", bit counting over
/// all regions in forEach order), reduced modulo the bits there are. Not
/// applied when there is no such region or no bytes to hit.
FaultReport flipPersistentBit(const coproc::PersistentState& state, std::string_view region,
                              std::uint64_t bit);

}  // namespace ftsim::fault_injection
