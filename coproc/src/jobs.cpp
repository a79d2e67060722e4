#include "ftsim/coproc/jobs.h"

#include <chrono>
#include <thread>

#include "ftsim/base/errors.h"
#include "ftsim/coproc/job_kinds.h"
#include "ftsim/coproc/nav_jobs.h"

namespace ftsim::coproc {

std::string_view toString(JobKind k) {
  const JobKindInfo* info = findJobKind(static_cast<std::uint16_t>(k));
  return info ? info->name : "?";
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

Bytes runEchoJob(std::span<const std::uint8_t> body, const StageProbes&) {
  EchoJob job = decodeEchoJob(body);
  if (job.hold_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(job.hold_ms));
  return std::move(job.payload);
}

ResultMessage executeJob(std::uint16_t kind, std::span<const std::uint8_t> body,
                         const StageProbes& probes) {
  try {
    const JobKindInfo* info = findJobKind(kind);
    if (!info) return {kind, JobStatus::kRejected, "unknown job kind " + std::to_string(kind), {}};
    return {kind, JobStatus::kOk, "", info->run(body, probes)};
  } catch (const DecodeError& e) {
    return {kind, JobStatus::kRejected, std::string("malformed job: ") + e.what(), {}};
  } catch (const InputError& e) {
    return {kind, JobStatus::kRejected, std::string("invalid job: ") + e.what(), {}};
  } catch (const std::exception& e) {
    return {kind, JobStatus::kFailed, e.what(), {}};
  }
}

}  // namespace ftsim::coproc
