#include "ftsim/fault_injection/armer.h"

#include <spdlog/spdlog.h>

#include <map>
#include <span>
#include <string>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/coproc/channel.h"

namespace ftsim::fault_injection {

namespace {

using coproc::Channel;
using coproc::MessageType;

constexpr std::uint64_t kHeaderBits = coproc::kHeaderSize * 8;

// A to-master frame arm: the result of job `job_id` on connection `conn`.
struct ResultFlip {
  std::uint64_t conn = 0;
  std::uint64_t job_id = 0;
  std::uint64_t bit = 0;
  std::optional<std::uint64_t> payload_bit;  // set once the header said it lies in the payload
};

struct SlotArms {
  std::optional<Fault> pending;  // waits for the slot's next kJob frame
  std::optional<ResultFlip> result_flip;
  std::optional<FaultReport> report;
};

// Flips bit `b` of `bytes` and says where: "bit 3 of byte 40 (payload byte 16)".
std::string flipFrameBit(std::span<std::uint8_t> bytes, std::uint64_t b, std::size_t first_byte) {
  const auto byte = static_cast<std::size_t>(b / 8);
  const auto in_byte = static_cast<unsigned>(b % 8);
  bytes[byte] ^= static_cast<std::uint8_t>(1u << in_byte);
  const std::size_t at = first_byte + byte;
  return "bit " + std::to_string(in_byte) + " of byte " + std::to_string(at) +
         (at < coproc::kHeaderSize
              ? " (header)"
              : " (payload byte " + std::to_string(at - coproc::kHeaderSize) + ")");
}

}  // namespace

struct FaultArmer::State {
  std::map<int, SlotArms> slots;
  std::uint64_t connections = 0;
  std::uint32_t runaway_cpu_ms = 0;  // sent with every kFaultArm
};

namespace {

using State = FaultArmer::State;

// One connection of a slot: applies the slot's arm to the next job frame,
// flips the armed result as it comes in, keeps the agent's reports from the
// pool. Its handlers and tap capture values, never `this`: the inner channel
// may outlive its wrapper (a read completing after the pool dropped it).
class ArmedChannel final : public coproc::ChannelWrapper {
 public:
  ArmedChannel(std::shared_ptr<Channel> inner, std::shared_ptr<State> state, int slot)
      : ChannelWrapper(std::move(inner)),
        state_(std::move(state)),
        slot_(slot),
        conn_(++state_->connections) {
    ChannelWrapper::setInboundTap([state = state_, slot = slot_, conn = conn_, outer = outer_tap_](
                                      coproc::InboundPart part, std::span<std::uint8_t> bytes,
                                      const coproc::FrameHeader* header) {
      if (*outer) (*outer)(part, bytes, header);
      onInbound(state->slots[slot], conn, part, bytes, header);
    });
  }

  void start(FrameHandler on_frame, CloseHandler on_close) override {
    inner().start(
        [state = state_, slot = slot_, on_frame = std::move(on_frame)](coproc::Frame f) {
          if (f.type != MessageType::kFaultReport) return on_frame(std::move(f));
          FaultReport& r = state->slots[slot].report.emplace();
          try {
            r = coproc::decodeFaultReport(f.payload);
          } catch (const coproc::DecodeError& e) {
            r = {false, std::string("malformed fault report from the worker: ") + e.what()};
          }
          spdlog::debug("worker {}: fault report for job {}: {} ({})", slot, f.job_id,
                        r.applied ? "applied" : "not applied", r.detail);
        },
        [state = state_, slot = slot_, conn = conn_, on_close = std::move(on_close)](
            coproc::CloseReason why, std::optional<coproc::FrameError> fe, std::string detail) {
          SlotArms& s = state->slots[slot];
          if (s.result_flip && s.result_flip->conn == conn) {
            s.report =
                FaultReport{false, "the result of job " + std::to_string(s.result_flip->job_id) +
                                       " never arrived: nothing flipped"};
            s.result_flip.reset();
          }
          on_close(why, fe, std::move(detail));
        });
  }

  void sendEncoded(coproc::Bytes frame) override {
    if (const auto h = coproc::peekHeader(frame); h && h->type == MessageType::kJob) {
      if (auto f = takeArm()) return sendArmedJob(*f, h->job_id, std::move(frame), nullptr);
    }
    inner().sendEncoded(std::move(frame));
  }

  void sendParts(MessageType type, std::uint64_t job_id,
                 const coproc::MessageParts& parts) override {
    if (type == MessageType::kJob) {
      if (auto f = takeArm()) return sendArmedJob(*f, job_id, {}, &parts);
    }
    inner().sendParts(type, job_id, parts);
  }

  // Another tap (an injector further out) sees the bytes before this one.
  void setInboundTap(coproc::InboundTap tap) override { *outer_tap_ = std::move(tap); }

 private:
  std::optional<Fault> takeArm() {
    SlotArms& s = state_->slots[slot_];
    std::optional<Fault> f = std::move(s.pending);
    s.pending.reset();
    return f;
  }

  // Sends job frame `job_id` — `frame` when it came encoded, else `parts` —
  // under arm `f`.
  void sendArmedJob(const Fault& f, std::uint64_t job_id, coproc::Bytes frame,
                    const coproc::MessageParts* parts) {
    SlotArms& s = state_->slots[slot_];
    if (f.target == FaultTarget::kFrame && f.direction == Direction::kToWorker) {
      // The flip works on this connection's own contiguous copy: the shared
      // parts other replicas are sent from stay intact.
      if (parts) frame = coproc::encodeFrame(MessageType::kJob, job_id, *parts);
      const std::string where =
          flipFrameBit(frame, f.bit % (static_cast<std::uint64_t>(frame.size()) * 8), 0);
      // The report leaves the dispatch id out: it counts this pool's
      // dispatches, so it would make a recorded result depend on what ran
      // before it.
      s.report = FaultReport{true, "flipped " + where + " of the job frame to the worker (" +
                                       std::to_string(frame.size()) + " bytes)"};
      spdlog::debug("worker {}: {} (job {})", slot_, s.report->detail, job_id);
      return inner().sendEncoded(std::move(frame));
    }
    if (f.target == FaultTarget::kFrame)
      s.result_flip = ResultFlip{conn_, job_id, f.bit, std::nullopt};
    else
      inner().send(MessageType::kFaultArm, job_id,
                   coproc::encode(coproc::FaultArm{format(f), state_->runaway_cpu_ms}));
    if (parts)
      inner().sendParts(MessageType::kJob, job_id, *parts);
    else
      inner().sendEncoded(std::move(frame));
  }

  // The armed result's bytes as they arrive: the header first (where the
  // bit lands is known once its payload length is), then the payload.
  static void onInbound(SlotArms& s, std::uint64_t conn, coproc::InboundPart part,
                        std::span<std::uint8_t> bytes, const coproc::FrameHeader* header) {
    if (!s.result_flip || s.result_flip->conn != conn) return;
    ResultFlip& rf = *s.result_flip;
    std::string where;
    std::uint64_t frame_bytes = 0;
    if (part == coproc::InboundPart::kHeader) {
      const auto h = coproc::peekHeader(bytes);
      if (!h || h->type != MessageType::kResult || h->job_id != rf.job_id) return;
      frame_bytes = coproc::kHeaderSize + h->payload_len;
      const std::uint64_t b = rf.bit % (frame_bytes * 8);
      if (b >= kHeaderBits) {
        rf.payload_bit = b - kHeaderBits;
        return;
      }
      where = flipFrameBit(bytes, b, 0);
    } else {
      if (!rf.payload_bit || !header || header->type != MessageType::kResult ||
          header->job_id != rf.job_id)
        return;
      frame_bytes = coproc::kHeaderSize + header->payload_len;
      where = flipFrameBit(bytes, *rf.payload_bit, coproc::kHeaderSize);
    }
    s.report = FaultReport{true, "flipped " + where + " of the result frame to the master (" +
                                     std::to_string(frame_bytes) + " bytes)"};
    spdlog::debug("{} (job {})", s.report->detail, rf.job_id);
    s.result_flip.reset();
  }

  std::shared_ptr<State> state_;
  int slot_;
  std::uint64_t conn_;
  std::shared_ptr<coproc::InboundTap> outer_tap_ = std::make_shared<coproc::InboundTap>();
};

}  // namespace

FaultArmer::FaultArmer() : state_(std::make_shared<State>()) {}
FaultArmer::~FaultArmer() = default;

rh_proc::ChannelWrap FaultArmer::channelWrap() const {
  return [state = state_](int slot, std::shared_ptr<Channel> ch) -> std::shared_ptr<Channel> {
    return std::make_shared<ArmedChannel>(std::move(ch), state, slot);
  };
}

void FaultArmer::arm(int slot, const Fault& f) {
  FTSIM_CHECK(slot >= 0, "arming a worker slot < 0");
  if (const ParamCheck e = validate(f))
    throw InputError("fault " + format(f) + ": " + e->key + "=" + e->value + ": expected " +
                     e->expected);
  SlotArms& s = state_->slots[slot];
  s.pending = f;
  s.result_flip.reset();
  s.report.reset();
}

bool FaultArmer::armed(int slot) const {
  const auto it = state_->slots.find(slot);
  return it != state_->slots.end() && (it->second.pending || it->second.result_flip);
}

void FaultArmer::setRunawayCpu(std::uint32_t ms) { state_->runaway_cpu_ms = ms; }
std::uint32_t FaultArmer::runawayCpu() const { return state_->runaway_cpu_ms; }

void FaultArmer::disarm(int slot) {
  const auto it = state_->slots.find(slot);
  if (it == state_->slots.end()) return;
  it->second.pending.reset();
  it->second.result_flip.reset();
  it->second.report.reset();
}

std::optional<FaultReport> FaultArmer::takeReport(int slot) {
  const auto it = state_->slots.find(slot);
  if (it == state_->slots.end()) return std::nullopt;
  std::optional<FaultReport> r = std::move(it->second.report);
  it->second.report.reset();
  return r;
}

}  // namespace ftsim::fault_injection
