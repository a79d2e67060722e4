#include "ftsim/coproc/frame.h"

#include <bit>
#include <cstring>
#include <limits>

#include "ftsim/coproc/crc32c.h"

namespace ftsim::coproc {
namespace {

bool knownType(std::uint16_t t) {
  return t >= static_cast<std::uint16_t>(MessageType::kHello) &&
         t <= static_cast<std::uint16_t>(MessageType::kFaultReport);
}

}  // namespace

std::string_view toString(MessageType t) {
  switch (t) {
    case MessageType::kHello:
      return "hello";
    case MessageType::kAuth:
      return "auth";
    case MessageType::kAuthResult:
      return "auth-result";
    case MessageType::kHeartbeat:
      return "heartbeat";
    case MessageType::kHeartbeatAck:
      return "heartbeat-ack";
    case MessageType::kJob:
      return "job";
    case MessageType::kResult:
      return "result";
    case MessageType::kShutdown:
      return "shutdown";
    case MessageType::kReject:
      return "reject";
    case MessageType::kJobStarted:
      return "job-started";
    case MessageType::kStateRequest:
      return "state-request";
    case MessageType::kStateReport:
      return "state-report";
    case MessageType::kFaultArm:
      return "fault-arm";
    case MessageType::kFaultReport:
      return "fault-report";
  }
  return "?";
}

std::string_view toString(FrameError e) {
  switch (e) {
    case FrameError::kBadMagic:
      return "bad magic";
    case FrameError::kBadVersion:
      return "unsupported protocol version";
    case FrameError::kUnknownType:
      return "unknown message type";
    case FrameError::kTooLarge:
      return "payload over the size cap";
    case FrameError::kBadCrc:
      return "payload CRC mismatch";
    case FrameError::kMalformedPayload:
      return "malformed payload";
  }
  return "?";
}

std::array<std::uint8_t, kHeaderSize> encodeHeader(MessageType type, std::uint64_t job_id,
                                                   std::uint32_t payload_len, std::uint32_t crc) {
  static_assert(std::endian::native == std::endian::little, "little-endian hosts only");
  std::array<std::uint8_t, kHeaderSize> h{};
  auto put = [&h](std::size_t at, auto v) { std::memcpy(h.data() + at, &v, sizeof(v)); };
  put(0, kFrameMagic);
  put(4, kProtocolVersion);
  put(6, static_cast<std::uint16_t>(type));
  put(8, job_id);
  put(16, payload_len);
  put(20, crc);
  return h;
}

namespace {
// Header and payload pieces as one frame: one copy of each piece, without
// zero-filling the frame first.
template <class... Pieces>
Bytes joinFrame(const std::array<std::uint8_t, kHeaderSize>& header, const Pieces&... pieces) {
  Bytes out(header.begin(), header.end());
  out.reserve(kHeaderSize + (pieces.size() + ...));
  (out.insert(out.end(), pieces.begin(), pieces.end()), ...);
  return out;
}
}  // namespace

Bytes encodeFrame(const Frame& frame) {
  return joinFrame(
      encodeHeader(frame.type, frame.job_id, static_cast<std::uint32_t>(frame.payload.size()),
                   crc32c(frame.payload)),
      frame.payload);
}

Bytes encodeFrame(MessageType type, std::uint64_t job_id, const MessageParts& parts) {
  return joinFrame(encodeHeader(type, job_id, static_cast<std::uint32_t>(parts.size()), parts.crc),
                   parts.head, *parts.body);
}

HeaderResult parseHeader(std::span<const std::uint8_t> bytes, std::uint32_t max_payload) {
  HeaderResult r;
  Decoder d(bytes.first(kHeaderSize));
  r.header.magic = d.get<std::uint32_t>();
  r.header.version = d.get<std::uint16_t>();
  const auto type = d.get<std::uint16_t>();
  r.header.job_id = d.get<std::uint64_t>();
  r.header.payload_len = d.get<std::uint32_t>();
  r.header.crc = d.get<std::uint32_t>();
  if (r.header.magic != kFrameMagic)
    r.error = FrameError::kBadMagic;
  else if (r.header.version != kProtocolVersion)
    r.error = FrameError::kBadVersion;
  else if (!knownType(type))
    r.error = FrameError::kUnknownType;
  else if (r.header.payload_len > max_payload)
    r.error = FrameError::kTooLarge;
  r.header.type = static_cast<MessageType>(type);
  return r;
}

std::optional<FrameHeader> peekHeader(std::span<const std::uint8_t> frame) {
  if (frame.size() < kHeaderSize) return std::nullopt;
  const HeaderResult h = parseHeader(frame, std::numeric_limits<std::uint32_t>::max());
  if (h.error) return std::nullopt;
  return h.header;
}

std::optional<FrameError> verifyPayload(const FrameHeader& header,
                                        std::span<const std::uint8_t> payload) {
  if (payload.size() != header.payload_len || crc32c(payload) != header.crc)
    return FrameError::kBadCrc;
  return std::nullopt;
}

StreamResult takeFrames(Bytes& buffer, std::uint32_t max_payload) {
  StreamResult r;
  std::size_t pos = 0;
  while (buffer.size() - pos >= kHeaderSize) {
    const std::span<const std::uint8_t> rest(buffer.data() + pos, buffer.size() - pos);
    const HeaderResult h = parseHeader(rest, max_payload);
    if (h.error) {
      r.error = h.error;
      break;
    }
    if (rest.size() - kHeaderSize < h.header.payload_len) break;  // wait for more
    const auto payload = rest.subspan(kHeaderSize, h.header.payload_len);
    if (const auto e = verifyPayload(h.header, payload)) {
      r.error = e;
      break;
    }
    r.frames.push_back(
        Frame{h.header.type, h.header.job_id, Bytes(payload.begin(), payload.end())});
    pos += kHeaderSize + h.header.payload_len;
  }
  buffer.erase(buffer.begin(), buffer.begin() + static_cast<long>(pos));
  return r;
}

Bytes encode(const Hello& m) {
  Encoder e;
  e.put<std::uint16_t>(m.protocol_version);
  e.putString(m.processor);
  e.put<std::int64_t>(m.pid);
  return e.take();
}
Bytes encode(const Auth& m) {
  Encoder e;
  e.putString(m.token);
  return e.take();
}
Bytes encode(const AuthResult& m) {
  Encoder e;
  e.putBool(m.accepted);
  e.putString(m.reason);
  return e.take();
}
Bytes encode(const Heartbeat& m) {
  Encoder e;
  e.put<std::uint64_t>(m.key);
  return e.take();
}
Bytes encode(const JobMessage& m) {
  Encoder e;
  e.put<std::uint16_t>(m.kind);
  e.putBytes(m.body);
  return e.take();
}
namespace {
// Everything of a ResultMessage before its body.
void putResultHead(Encoder& e, const ResultMessage& m) {
  e.put<std::uint16_t>(m.kind);
  e.put<std::uint8_t>(static_cast<std::uint8_t>(m.status));
  e.putString(m.error);
  e.put<std::int64_t>(m.execution.tid);
  e.put<std::int64_t>(m.execution.start_ns);
  e.put<std::int64_t>(m.execution.end_ns);
}
}  // namespace

Bytes encode(const ResultMessage& m) {
  Encoder e;
  putResultHead(e, m);
  e.putBytes(m.body);
  return e.take();
}
MessageParts jobParts(std::uint16_t kind, std::shared_ptr<const Bytes> body) {
  Encoder e;
  e.put<std::uint16_t>(kind);
  e.put<std::uint64_t>(body->size());
  MessageParts p{e.take(), std::move(body), 0};
  p.crc = crc32c(*p.body, crc32c(p.head));
  return p;
}

MessageParts resultParts(ResultMessage&& m) {
  Encoder e;
  putResultHead(e, m);
  e.put<std::uint64_t>(m.body.size());
  MessageParts p{e.take(), std::make_shared<const Bytes>(std::move(m.body)), 0};
  p.crc = crc32c(*p.body, crc32c(p.head));
  return p;
}

Bytes encode(const Reject& m) {
  Encoder e;
  e.putString(m.reason);
  return e.take();
}
Bytes encode(const JobStarted& m) {
  Encoder e;
  e.put<std::int64_t>(m.tid);
  e.put<std::int64_t>(m.start_ns);
  return e.take();
}
Bytes encode(const StateReport& m) {
  Encoder e;
  e.put<std::uint32_t>(static_cast<std::uint32_t>(m.regions.size()));
  for (const StateRegion& r : m.regions) {
    e.putString(r.name);
    e.put<std::uint64_t>(r.size);
    e.put<std::uint64_t>(r.digest_low);
    e.put<std::uint64_t>(r.digest_high);
  }
  return e.take();
}

Bytes encode(const FaultArm& m) {
  Encoder e;
  e.putString(m.fault);
  e.put<std::uint32_t>(m.runaway_cpu_ms);
  return e.take();
}
Bytes encode(const FaultReport& m) {
  Encoder e;
  e.putBool(m.applied);
  e.putString(m.detail);
  return e.take();
}

Hello decodeHello(std::span<const std::uint8_t> p) {
  Decoder d(p);
  Hello m;
  m.protocol_version = d.get<std::uint16_t>();
  m.processor = d.getString(256);
  m.pid = d.get<std::int64_t>();
  d.expectEnd();
  return m;
}
Auth decodeAuth(std::span<const std::uint8_t> p) {
  Decoder d(p);
  Auth m{d.getString(4096)};
  d.expectEnd();
  return m;
}
AuthResult decodeAuthResult(std::span<const std::uint8_t> p) {
  Decoder d(p);
  AuthResult m;
  m.accepted = d.getBool();
  m.reason = d.getString(4096);
  d.expectEnd();
  return m;
}
Heartbeat decodeHeartbeat(std::span<const std::uint8_t> p) {
  Decoder d(p);
  Heartbeat m{d.get<std::uint64_t>()};
  d.expectEnd();
  return m;
}
JobView decodeJobView(std::span<const std::uint8_t> p) {
  Decoder d(p);
  JobView m;
  m.kind = d.get<std::uint16_t>();
  m.body = d.getByteSpan();
  d.expectEnd();
  return m;
}
JobMessage decodeJob(std::span<const std::uint8_t> p) {
  const JobView v = decodeJobView(p);
  JobMessage m;
  m.kind = v.kind;
  m.body.assign(v.body.begin(), v.body.end());
  return m;
}

namespace {
// A ResultMessage's fields, with its body left as a view into `p`.
ResultMessage decodeResultHead(std::span<const std::uint8_t> p,
                               std::span<const std::uint8_t>& body) {
  Decoder d(p);
  ResultMessage m;
  m.kind = d.get<std::uint16_t>();
  const auto s = d.get<std::uint8_t>();
  if (s > static_cast<std::uint8_t>(JobStatus::kFailed)) throw DecodeError("unknown job status");
  m.status = static_cast<JobStatus>(s);
  m.error = d.getString(1 << 16);
  m.execution.tid = d.get<std::int64_t>();
  m.execution.start_ns = d.get<std::int64_t>();
  m.execution.end_ns = d.get<std::int64_t>();
  body = d.getByteSpan();
  d.expectEnd();
  return m;
}
}  // namespace

ResultMessage decodeResult(std::span<const std::uint8_t> p) {
  std::span<const std::uint8_t> body;
  ResultMessage m = decodeResultHead(p, body);
  m.body.assign(body.begin(), body.end());
  return m;
}
ResultMessage decodeResult(Bytes&& p) {
  std::span<const std::uint8_t> body;
  ResultMessage m = decodeResultHead(p, body);
  // The body is the payload's tail: shift it to the front and drop the rest.
  const auto at = static_cast<long>(body.data() - p.data());
  p.erase(p.begin(), p.begin() + at);
  m.body = std::move(p);
  return m;
}
Reject decodeReject(std::span<const std::uint8_t> p) {
  Decoder d(p);
  Reject m{d.getString(4096)};
  d.expectEnd();
  return m;
}
JobStarted decodeJobStarted(std::span<const std::uint8_t> p) {
  Decoder d(p);
  JobStarted m;
  m.tid = d.get<std::int64_t>();
  m.start_ns = d.get<std::int64_t>();
  d.expectEnd();
  return m;
}
StateReport decodeStateReport(std::span<const std::uint8_t> p) {
  Decoder d(p);
  StateReport m;
  const auto n = d.get<std::uint32_t>();
  // Each region takes at least 28 bytes (a name length, three words).
  if (n > d.remaining() / 28) throw DecodeError("more state regions than the payload holds");
  m.regions.resize(n);
  for (StateRegion& r : m.regions) {
    r.name = d.getString(4096);
    r.size = d.get<std::uint64_t>();
    r.digest_low = d.get<std::uint64_t>();
    r.digest_high = d.get<std::uint64_t>();
  }
  d.expectEnd();
  return m;
}

FaultArm decodeFaultArm(std::span<const std::uint8_t> p) {
  Decoder d(p);
  FaultArm m;
  m.fault = d.getString(4096);
  m.runaway_cpu_ms = d.get<std::uint32_t>();
  d.expectEnd();
  return m;
}
FaultReport decodeFaultReport(std::span<const std::uint8_t> p) {
  Decoder d(p);
  FaultReport m;
  m.applied = d.getBool();
  m.detail = d.getString(4096);
  d.expectEnd();
  return m;
}

}  // namespace ftsim::coproc
