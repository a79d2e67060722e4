// Drawing concrete faults: upset arrivals (arrivals.h) on the devices of an
// architecture, turned into Fault values against the golden run's schedule.
//
// Devices: index 0 is the master (rad-hard), 1..N the co-processor slots
// 0..N−1. A co-processor's rate is upsetRate of its susceptibility; the
// master's is its per-bit rate × the bits of the state it keeps — map, pose
// and the I/O buffer holding a job body before dispatch (MasterExposure).
// Upsets in the master's registers and caches are not drawn: its cells are
// hardened and the state that outlives a cycle is what the seams can reach.
//
// Where a co-processor upset lands is drawn by the part's category weights
// (susceptibility.h), then:
//   register      → target register: reg drawn from the job thread's
//                   registers weighted by width (rax…r15, rip 64 bits,
//                   eflags 32, xmm0…xmm15 128), bit within its width,
//                   function "*" (the injector resolves it), and hit = 1 +
//                   ⌊progress × kRegisterHitSpan⌋, progress being how far into
//                   the execution the upset arrived (a later upset, a later
//                   entry);
//   working data  → target data, place drawn by rough byte share of the
//                   job's data (kPlaceShares below), for place stage a
//                   boundary and buffer of the job's stable tables
//                   (vision::stereo_stage, nav::gestalt_stage) weighted by
//                   bytes per pixel / per map cell (kStageBuffers in
//                   draw.cpp), index −1 (the first repetition); bit a 64-bit
//                   draw the injector reduces modulo the buffer's size;
//   code          → target code, function "*", bit a 64-bit draw;
//   persistent    → target persistent, region "*", bit a 64-bit draw;
//   link          → target frame, direction to-worker or to-master evenly,
//                   bit a 64-bit draw;
//   interrupt     → crash-share of them target crash (segv or kill evenly),
//                   the rest target hang (stop or spin evenly), at-stage "*".
// An upset while the slot runs an execution (start <= t < end) hits that
// execution: cycle, job, job_index and replica come from the schedule.
// While the slot is idle, a register, data or link upset finds nothing live
// (idle = true, the caller records it as masked); code, persistent state and
// a functional interrupt persist into the slot's next execution (idle =
// false, `why` says so), or are idle when none follows.
//
// A master upset lands in map, pose or I/O buffer by their bytes:
//   map, pose  → master-map / master-pose at the first cycle that starts at
//                or after the arrival: the injector applies them at a cycle
//                start, and a cycle that already started read its state
//                before the upset. None after: idle.
//   I/O buffer → master-input on the job whose execution contains t (the
//                earliest started, any slot); no execution then: idle.
// Every fault's time is its arrival instant, its cycle the cycle it lands
// in (for an idle fault the cycle in progress).
//
// Deterministic: arrivals from (seed, device) (arrivals.h), what each one
// hits from (seed, device, ordinal); changing one device's schedule or
// susceptibility changes no other device's faults.
//
// Value types; pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ftsim/coproc/jobs.h"
#include "ftsim/fault_injection/arrivals.h"
#include "ftsim/fault_injection/fault.h"
#include "ftsim/fault_injection/susceptibility.h"
#include "ftsim/timing/tick.h"

namespace ftsim::fault_injection {

/// One execution of the golden run: which job ran where and when.
struct ScheduledExecution {
  int slot = -1;  ///< co-processor slot, or −1: on the master
  int cycle = 0;  ///< navigation cycle (0-based)
  coproc::JobKind job = coproc::JobKind::kStereo;
  int job_index = 0;        ///< n-th job of that kind in the cycle
  int replica = 0;          ///< execution index within the job
  timing::Tick start, end;  ///< [mission time] the execution ran in [start, end)
};

/// The master's state exposed to upsets [bytes].
struct MasterExposure {
  std::uint64_t map_bytes = 0;   ///< the map (MasterState)
  std::uint64_t pose_bytes = 0;  ///< the pose estimate
  std::uint64_t io_bytes = 0;    ///< the buffer of a job body before dispatch (e.g. the largest)
};

struct DrawInput {
  Susceptibility master;                     ///< device 0
  std::vector<Susceptibility> coprocessors;  ///< device 1 + slot
  Susceptibility reference;                  ///< the environment's baseline part (loadReference)
  std::vector<ScheduledExecution> schedule;  ///< the golden run's executions
  MasterExposure master_state;
  ArrivalSettings arrivals;  ///< environment, acceleration, seed, horizon
};

struct DrawnFault {
  Fault fault;
  int device = 0;     ///< 0 = master, 1 + slot = co-processor
  bool idle = false;  ///< nothing live was hit: the fault is masked
  std::string why;    ///< where it landed and why, for records
  bool operator==(const DrawnFault&) const = default;
};

/// The span of the execution a register hit's progress maps onto: hit is in
/// [1, kRegisterHitSpan].
inline constexpr std::uint64_t kRegisterHitSpan = 16;

/// Rough byte shares of a job's data by place (input, stage, output): a
/// stereo job's input is the image pair, its stage buffers several image-
/// sized planes, its result a disparity image and points; a GESTALT job's
/// input and result both carry the map, its stage buffers the moments twice.
/// Estimates.
struct PlaceShares {
  double input, stage, output;
};
inline constexpr PlaceShares kStereoPlaceShares{0.3, 0.5, 0.2};
inline constexpr PlaceShares kGestaltPlaceShares{0.3, 0.45, 0.25};

/// [1/s] each device's base rate (index 0 = master), as drawFaults uses.
std::vector<double> deviceRates(const DrawInput& in);

/// The faults of every arrival over [0, horizon), in arrival order (time,
/// then device). Throws InputError for bad settings or a schedule entry that
/// names an unknown slot or an empty/negative span.
std::vector<DrawnFault> drawFaults(const DrawInput& in);

/// Job-level trials (one fault in one replay of a job) draw a single upset
/// conditioned on hitting something live: the device with probability
/// ∝ rate × the time it holds a job in the schedule — a co-processor's
/// executions; the master's I/O buffer while any job is in flight (its map
/// and pose are hit in traverse-level trials only) — the instant uniform over
/// that busy time, then what it hits as drawFaults does. `mix` (when given)
/// replaces every co-processor's category weights (a chosen target mix); the
/// master's I/O buffer is its only job-level target either way.
/// Deterministic from `seed` (arrivals.seed and acceleration are unused).
DrawnFault drawLiveFault(const DrawInput& in, std::uint64_t seed,
                         const std::optional<CategoryArray>& mix = std::nullopt);

/// The expected natural upsets that land on live executions over the
/// schedule, Σ_device rate × busy time, per device (index 0 = master, at the
/// rate of its I/O buffer's bits: the only job-level target it has): what a
/// job-level outcome probability is multiplied by to become a rate.
std::vector<double> liveExposure(const DrawInput& in);

}  // namespace ftsim::fault_injection
