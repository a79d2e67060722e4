#include "ftsim/coproc/jobs.h"

#include <chrono>
#include <thread>

#include "ftsim/base/errors.h"
#include "ftsim/coproc/nav_jobs.h"

namespace ftsim::coproc {

std::string_view toString(JobKind k) {
  switch (k) {
    case JobKind::kEcho:
      return "echo";
    case JobKind::kStereo:
      return "stereo";
    case JobKind::kGestalt:
      return "gestalt";
  }
  return "?";
}

Bytes encodeEchoJob(const EchoJob& job) {
  Encoder e;
  e.put<std::uint32_t>(job.hold_ms);
  e.putBytes(job.payload);
  return e.take();
}

EchoJob decodeEchoJob(std::span<const std::uint8_t> body) {
  Decoder d(body);
  EchoJob j;
  j.hold_ms = d.get<std::uint32_t>();
  j.payload = d.getBytes();
  d.expectEnd();
  return j;
}

namespace {

ResultMessage runEcho(std::span<const std::uint8_t> body) {
  EchoJob job = decodeEchoJob(body);
  if (job.hold_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(job.hold_ms));
  return {static_cast<std::uint16_t>(JobKind::kEcho), JobStatus::kOk, "", std::move(job.payload)};
}

}  // namespace

ResultMessage executeJob(std::uint16_t kind, std::span<const std::uint8_t> body,
                         const StageProbes& probes) {
  try {
    switch (static_cast<JobKind>(kind)) {
      case JobKind::kEcho:
        return runEcho(body);
      case JobKind::kStereo:
        return {kind, JobStatus::kOk, "", runStereoJob(body, probes)};
      case JobKind::kGestalt:
        return {kind, JobStatus::kOk, "", runGestaltJob(body, probes)};
      default:
        return {kind, JobStatus::kRejected, "unknown job kind " + std::to_string(kind), {}};
    }
  } catch (const DecodeError& e) {
    return {kind, JobStatus::kRejected, std::string("malformed job: ") + e.what(), {}};
  } catch (const InputError& e) {
    return {kind, JobStatus::kRejected, std::string("invalid job: ") + e.what(), {}};
  } catch (const std::exception& e) {
    return {kind, JobStatus::kFailed, e.what(), {}};
  }
}

}  // namespace ftsim::coproc
