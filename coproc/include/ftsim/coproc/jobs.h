// Jobs the master hands to co-processors, and how a worker runs them.
//
// A job travels as (kind, body bytes); its executor decodes the body, runs
// the computation and encodes the result. The same executors run inside a
// worker process and, for the master-only policy, inside the master, so both
// produce byte-identical results for the same input. Executors are
// re-entrant and keep nothing between jobs but what persistent_state.h
// declares (the stereo pipelines per parameter set).
//
// Stage probes (ftsim/base/stage_probe.h) given to executeJob reach the
// stage boundaries of the job's computation: the stereo pipeline's for
// kStereo (ftsim/vision/stereo.h), gestaltStep's for kGestalt
// (ftsim/nav/gestalt.h); an echo job has none.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "ftsim/base/stage_probe.h"
#include "ftsim/coproc/codec.h"
#include "ftsim/coproc/frame.h"

namespace ftsim::coproc {

enum class JobKind : std::uint16_t {
  /// The protocol's null job: returns its payload, optionally after holding
  /// it for a while. Used to measure round-trip latency and payload
  /// throughput, and to have a job in flight when testing supervision.
  kEcho = 1,
  kStereo = 2,   ///< StereoJob → StereoJobResult (stereo_job.h)
  kGestalt = 3,  ///< GestaltJob → GestaltJobResult (gestalt_job.h)
};

std::string_view toString(JobKind k);

struct EchoJob {
  std::uint32_t hold_ms = 0;  ///< [ms] wait this long before answering
  Bytes payload;
};

Bytes encodeEchoJob(const EchoJob& job);
EchoJob decodeEchoJob(std::span<const std::uint8_t> body);
/// The echo executor: its payload back, after hold-ms.
Bytes runEchoJob(std::span<const std::uint8_t> body, const StageProbes& probes);

/// Runs one job. Never throws: a body that does not decode or validate gives
/// status kRejected with the reason; a failure while running gives kFailed.
/// With `probes` the job's stage boundaries are shown to them (see above);
/// without, the result is the same as without this argument.
ResultMessage executeJob(std::uint16_t kind, std::span<const std::uint8_t> body,
                         const StageProbes& probes = StageProbes::none());

}  // namespace ftsim::coproc
