// Jobs the master hands to co-processors, and how a worker runs them.
//
// A job travels as (kind, body bytes); its executor decodes the body, runs
// the computation and encodes the result. The same executors run inside a
// worker process and, for the master-only policy, inside the master, so both
// produce byte-identical results for the same input. Executors are stateless
// and re-entrant: workers keep nothing between jobs.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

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

/// Runs one job. Never throws: a body that does not decode or validate gives
/// status kRejected with the reason; a failure while running gives kFailed.
ResultMessage executeJob(std::uint16_t kind, std::span<const std::uint8_t> body);

}  // namespace ftsim::coproc
