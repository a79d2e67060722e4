// Frames of the master ↔ co-processor protocol.
//
// Every message is a 24-byte little-endian header followed by a payload:
//
//   offset  size  field
//        0     4  magic "FTSM"
//        4     2  protocol version (kProtocolVersion)
//        6     2  message type (MessageType)
//        8     8  job id (0 when the message is about no job)
//       16     4  payload length [bytes], at most the configured cap
//       20     4  CRC-32C of the payload
//
// A reader takes the header first (parseHeader), then exactly `payload_len`
// bytes (verifyPayload). Any error is a FrameError; the receiver drops the
// connection — it never trusts a length it has not checked against the cap.
// Socket-free: sessions in coproc/rh_proc do the I/O. Thread-safe functions.
//
// Version 2 added kJobStarted, kStateRequest and kStateReport and the job
// thread's id and start / end instants in every result.
//
// kFaultArm and kFaultReport exist only between a fault-injecting master
// (fault_injection::FaultArmer) and a worker with the fault agent
// (ftsim-coproc-fi). A flight worker (ftsim-coproc) and the master's pool
// treat them as unexpected messages — a protocol error that drops the
// connection — so an unarmed worker cannot be told to corrupt itself. They
// came without a version bump: no flight peer sends them, and a version-2
// peer drops a connection that carries them just the same (unknown type).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "ftsim/coproc/codec.h"

namespace ftsim::coproc {

constexpr std::uint32_t kFrameMagic = 0x4D535446u;  // bytes 'F' 'T' 'S' 'M'
constexpr std::uint16_t kProtocolVersion = 2;
constexpr std::size_t kHeaderSize = 24;
constexpr std::uint32_t kDefaultMaxPayload = 64u << 20;  // 64 MiB

enum class MessageType : std::uint16_t {
  kHello = 1,         ///< worker → master: version, processor model, pid
  kAuth = 2,          ///< master → TCP worker: the shared token
  kAuthResult = 3,    ///< TCP worker → master: accepted or refused
  kHeartbeat = 4,     ///< master → worker: a keyed ping
  kHeartbeatAck = 5,  ///< worker → master: the same key back
  kJob = 6,           ///< master → worker: a job to run
  kResult = 7,        ///< worker → master: the job's result
  kShutdown = 8,      ///< master → worker: exit cleanly
  kReject = 9,        ///< either way: why the sender drops the connection
  /// worker → master, only when the worker was started with
  /// --report-job-start (WorkerOptions::report_job_start): the job thread
  /// began the job (JobStarted). A master that does not expect it drops the
  /// worker, so it is off by default.
  kJobStarted = 10,
  kStateRequest = 11,  ///< → worker: report the persistent state it keeps (no payload)
  kStateReport = 12,   ///< worker →: the persistent regions (StateReport)
  /// master → fault-agent worker: one fault (FaultArm) for the job whose
  /// kJob frame follows; its job id is that job's.
  kFaultArm = 13,
  /// fault-agent worker → master: what the agent did with the arm
  /// (FaultReport), sent just before that job's kResult, same job id.
  kFaultReport = 14,
};

std::string_view toString(MessageType t);

enum class FrameError : std::uint8_t {
  kBadMagic = 1,
  kBadVersion,
  kUnknownType,
  kTooLarge,
  kBadCrc,
  kMalformedPayload,
};

std::string_view toString(FrameError e);

struct FrameHeader {
  std::uint32_t magic = kFrameMagic;
  std::uint16_t version = kProtocolVersion;
  MessageType type = MessageType::kHello;
  std::uint64_t job_id = 0;
  std::uint32_t payload_len = 0;
  std::uint32_t crc = 0;
};

struct Frame {
  MessageType type = MessageType::kHello;
  std::uint64_t job_id = 0;
  Bytes payload;
};

/// Header followed by payload, with the CRC filled in.
Bytes encodeFrame(const Frame& frame);

/// The 24 header bytes of a frame whose payload has `payload_len` bytes and
/// CRC-32C `crc`.
std::array<std::uint8_t, kHeaderSize> encodeHeader(MessageType type, std::uint64_t job_id,
                                                   std::uint32_t payload_len, std::uint32_t crc);

/// A message payload held as a small head followed by a shared, immutable
/// body (a job or result body of up to megabytes), with the CRC-32C of the
/// whole payload (head ‖ body) computed once. On the wire it is the same
/// payload as the contiguous encoding; it only lets a channel send it
/// without copying the body (gather write), and the same job to several
/// replicas without copying or checksumming it again.
struct MessageParts {
  Bytes head;
  std::shared_ptr<const Bytes> body;  ///< never null
  std::uint32_t crc = 0;              ///< of head ‖ body
  std::size_t size() const { return head.size() + body->size(); }
};

/// Header, head and body as one contiguous frame (what encodeFrame gives for
/// the same payload).
Bytes encodeFrame(MessageType type, std::uint64_t job_id, const MessageParts& parts);

/// The header in the first kHeaderSize bytes, or the reason to drop.
struct HeaderResult {
  std::optional<FrameError> error;
  FrameHeader header;
};
HeaderResult parseHeader(std::span<const std::uint8_t> bytes,
                         std::uint32_t max_payload = kDefaultMaxPayload);

/// The typed header of an encoded frame (what a channel wrapper is given),
/// without checking its CRC or length against a cap; nullopt when `frame` is
/// shorter than a header or its magic, version or type is not one of ours.
std::optional<FrameHeader> peekHeader(std::span<const std::uint8_t> frame);

/// Checks the payload against the header's CRC.
std::optional<FrameError> verifyPayload(const FrameHeader& header,
                                        std::span<const std::uint8_t> payload);

/// Splits a byte stream into frames (for tests and simple readers): consumes
/// whole frames from `buffer`, leaving a partial one in place.
struct StreamResult {
  std::vector<Frame> frames;
  std::optional<FrameError> error;  ///< set: stop reading, drop the connection
};
StreamResult takeFrames(Bytes& buffer, std::uint32_t max_payload = kDefaultMaxPayload);

// --- Message payloads -------------------------------------------------------

struct Hello {
  std::uint16_t protocol_version = kProtocolVersion;
  std::string processor;  ///< processor model the worker stands for, e.g. "ppc7455-1000"
  std::int64_t pid = 0;
  bool operator==(const Hello&) const = default;
};

struct Auth {
  std::string token;
};

struct AuthResult {
  bool accepted = false;
  std::string reason;
};

struct Heartbeat {
  std::uint64_t key = 0;
};

/// A job: its kind and the encoded job body (see jobs.h).
struct JobMessage {
  std::uint16_t kind = 0;
  Bytes body;
};

enum class JobStatus : std::uint8_t {
  kOk = 0,
  kRejected = 1,  ///< the worker could not decode or validate the job
  kFailed = 2,    ///< the job ran and reported an error
};

/// Host facts about one job's execution in a worker (informational: never
/// digested or voted on; zero when the job did not run in a worker).
struct JobExecution {
  std::int64_t tid = 0;       ///< Linux thread id (gettid) of the job thread
  std::int64_t start_ns = 0;  ///< [ns] CLOCK_MONOTONIC when the job thread began the job
  std::int64_t end_ns = 0;    ///< [ns] CLOCK_MONOTONIC when it finished
  bool operator==(const JobExecution&) const = default;
};

struct ResultMessage {
  std::uint16_t kind = 0;
  JobStatus status = JobStatus::kOk;
  std::string error;  ///< why, when status is not kOk
  Bytes body;
  JobExecution execution{};  ///< encoded before the body (the body stays the payload's tail)
};

/// kJobStarted: the job thread and instant; the job id is the frame's.
struct JobStarted {
  std::int64_t tid = 0;       ///< Linux thread id (gettid) of the job thread
  std::int64_t start_ns = 0;  ///< [ns] CLOCK_MONOTONIC
  bool operator==(const JobStarted&) const = default;
};

/// One region of state a worker keeps between jobs (persistent_state.h).
struct StateRegion {
  std::string name;
  std::uint64_t size = 0;                         ///< [bytes]
  std::uint64_t digest_low = 0, digest_high = 0;  ///< XXH3-128 of the bytes
  bool operator==(const StateRegion&) const = default;
};

struct StateReport {
  std::vector<StateRegion> regions;
  bool operator==(const StateReport&) const = default;
};

struct Reject {
  std::string reason;
};

/// kFaultArm: the fault in its text form (fault_injection::format(Fault));
/// coproc does not parse it. With a CPU budget the agent reports the armed
/// job's thread hung once it has burnt that much CPU in the job (agent.h).
struct FaultArm {
  std::string fault;
  std::uint32_t runaway_cpu_ms = 0;  ///< [ms] CPU budget of the armed job; 0 = none
  bool operator==(const FaultArm&) const = default;
};

/// kFaultReport: whether the agent applied the armed fault, and what it did
/// or why not (e.g. "flipped bit 5 of byte 1234 of filter/disparity", "stage
/// 'foo' never reached").
struct FaultReport {
  bool applied = false;
  std::string detail;
  bool operator==(const FaultReport&) const = default;
};

Bytes encode(const Hello& m);
Bytes encode(const Auth& m);
Bytes encode(const AuthResult& m);
Bytes encode(const Heartbeat& m);
Bytes encode(const JobMessage& m);
Bytes encode(const ResultMessage& m);
Bytes encode(const Reject& m);
Bytes encode(const JobStarted& m);
Bytes encode(const StateReport& m);
Bytes encode(const FaultArm& m);
Bytes encode(const FaultReport& m);

/// The payload of a JobMessage / ResultMessage as parts (see MessageParts),
/// byte-identical to encode(JobMessage) / encode(ResultMessage); the body is
/// shared or moved, not copied.
MessageParts jobParts(std::uint16_t kind, std::shared_ptr<const Bytes> body);
MessageParts resultParts(ResultMessage&& m);

/// Decoders throw DecodeError on a malformed payload.
Hello decodeHello(std::span<const std::uint8_t> p);
Auth decodeAuth(std::span<const std::uint8_t> p);
AuthResult decodeAuthResult(std::span<const std::uint8_t> p);
Heartbeat decodeHeartbeat(std::span<const std::uint8_t> p);
JobMessage decodeJob(std::span<const std::uint8_t> p);
ResultMessage decodeResult(std::span<const std::uint8_t> p);
/// Same checks as decodeJob; the body is a view into `p` (no copy).
struct JobView {
  std::uint16_t kind = 0;
  std::span<const std::uint8_t> body;
};
JobView decodeJobView(std::span<const std::uint8_t> p);
/// Same checks as decodeResult; takes the body out of `p` in place (no new
/// buffer, no second copy of the body).
ResultMessage decodeResult(Bytes&& p);
Reject decodeReject(std::span<const std::uint8_t> p);
JobStarted decodeJobStarted(std::span<const std::uint8_t> p);
StateReport decodeStateReport(std::span<const std::uint8_t> p);
FaultArm decodeFaultArm(std::span<const std::uint8_t> p);
FaultReport decodeFaultReport(std::span<const std::uint8_t> p);

}  // namespace ftsim::coproc
