// The seams where faults will enter below the master: stage probes through
// the job executors, peekHeader, the inbound tap of a channel (caught by the
// CRC like a flip on the wire), the worker's channel wrap (its corrupted
// result is rejected by the receiver), and the persistent state the job
// executors keep between jobs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "coproc_test_jobs.h"
#include "ftsim/coproc/channel.h"
#include "ftsim/coproc/jobs.h"
#include "ftsim/coproc/persistent_state.h"
#include "ftsim/coproc/worker.h"

namespace ftsim::coproc {
namespace {

namespace asio = boost::asio;
using asio::local::stream_protocol;

constexpr auto kStereo = static_cast<std::uint16_t>(JobKind::kStereo);
constexpr auto kGestalt = static_cast<std::uint16_t>(JobKind::kGestalt);

// Flips bit `bit` of value byte `at` of stage/buffer each time it fires.
StageProbes flipper(std::string_view stage, std::string_view buffer, std::size_t at, int bit) {
  return StageProbes([=](const StageBuffer& b) {
    if (b.stage == stage && b.buffer == buffer)
      b.bytes[b.offsetOf(at % b.valueBytes())] ^= std::byte(1u << bit);
  });
}

TEST(JobProbes, StereoJobDisparityFlipChangesTheResultDeterministically) {
  const Bytes body = encode(test::stereoJob());
  const ResultMessage golden = executeJob(kStereo, body);
  ASSERT_EQ(golden.status, JobStatus::kOk) << golden.error;
  EXPECT_EQ(executeJob(kStereo, body, StageProbes{}).body, golden.body);
  // A pixel in the middle of the 160 × 96 output, high byte of its disparity.
  const std::size_t at = 2 * (48 * 160 + 80) + 1;
  const auto probes =
      flipper(vision::stereo_stage::kFilter, vision::stereo_stage::kDisparity, at, 1);
  const ResultMessage a = executeJob(kStereo, body, probes);
  const ResultMessage b = executeJob(kStereo, body, probes);
  ASSERT_EQ(a.status, JobStatus::kOk) << a.error;
  EXPECT_NE(a.body, golden.body);
  EXPECT_EQ(a.body, b.body);
}

TEST(JobProbes, GestaltJobVoteFlipChangesTheResultDeterministically) {
  const Bytes body = encode(test::gestaltJob());
  const ResultMessage golden = executeJob(kGestalt, body);
  ASSERT_EQ(golden.status, JobStatus::kOk) << golden.error;
  EXPECT_EQ(executeJob(kGestalt, body, StageProbes{}).body, golden.body);
  const nav::GestaltOutput g = decodeGestaltResult(golden.body);
  const auto probes =
      flipper(nav::gestalt_stage::kPathVotes, nav::gestalt_stage::kMergedGoodness, g.chosen, 7);
  const ResultMessage a = executeJob(kGestalt, body, probes);
  ASSERT_EQ(a.status, JobStatus::kOk) << a.error;
  EXPECT_NE(a.body, golden.body);
  EXPECT_EQ(a.body, executeJob(kGestalt, body, probes).body);
}

TEST(Frame, PeekHeaderGivesTheTypedHeader) {
  const Bytes f = encodeFrame({MessageType::kResult, 77, {1, 2, 3, 4, 5}});
  const auto h = peekHeader(f);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->type, MessageType::kResult);
  EXPECT_EQ(h->job_id, 77u);
  EXPECT_EQ(h->payload_len, 5u);
  EXPECT_FALSE(peekHeader(std::span(f).first(kHeaderSize - 1)));
  Bytes bad = f;
  bad[6] = 0xEE;  // no such type
  EXPECT_FALSE(peekHeader(bad));
  // The payload is not checked: a corrupted one still peeks.
  Bytes flipped = f;
  flipped[kHeaderSize] ^= 1;
  EXPECT_TRUE(peekHeader(flipped));
}

TEST(Frame, NewMessagesRoundTrip) {
  ResultMessage r{kStereo, JobStatus::kOk, "", {9, 8, 7}};
  r.execution = {4321, 1000, 2500};
  const ResultMessage back = decodeResult(encode(r));
  EXPECT_EQ(back.execution, r.execution);
  EXPECT_EQ(back.body, r.body);
  ResultMessage moved = r;
  const Bytes frame = encodeFrame(MessageType::kResult, 1, resultParts(std::move(moved)));
  EXPECT_EQ(Bytes(frame.begin() + kHeaderSize, frame.end()), encode(r));
  const JobStarted js{99, 123456789};
  EXPECT_EQ(decodeJobStarted(encode(js)), js);
  const StateReport sr{{{"a/b", 16, 1, 2}, {"c", 0, 3, 4}}};
  EXPECT_EQ(decodeStateReport(encode(sr)), sr);
  Bytes lying = encode(StateReport{});
  lying[0] = 0xFF;  // claims 255 regions
  EXPECT_THROW(decodeStateReport(lying), DecodeError);
}

// Runs `io` until `done` or a few seconds have passed.
void runUntil(asio::io_context& io, const std::function<bool()>& done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!done() && std::chrono::steady_clock::now() < until) {
    io.run_for(std::chrono::milliseconds(10));
    io.restart();
  }
}

// What the receiving end of a channel got.
struct Received {
  std::vector<Frame> frames;
  std::optional<CloseReason> closed;
  std::optional<FrameError> error;
  void attach(Channel& ch) {
    ch.start([this](Frame f) { frames.push_back(std::move(f)); },
             [this](CloseReason r, std::optional<FrameError> e, std::string) {
               closed = r;
               error = e;
             });
  }
};

// A connected pair: `tx` sends, `rx` receives (with `tap` installed).
struct Link {
  asio::io_context io;
  std::shared_ptr<Channel> tx, rx;
  Received got;
  explicit Link(InboundTap tap) {
    stream_protocol::socket a(io), b(io);
    asio::local::connect_pair(a, b);
    tx = makeSocketChannel(std::move(a));
    rx = makeSocketChannel(std::move(b));
    rx->setInboundTap(std::move(tap));
    got.attach(*rx);
    tx->start([](Frame) {}, [](CloseReason, std::optional<FrameError>, std::string) {});
  }
};

TEST(InboundTap, SeesHeaderThenPayloadAndPassesAnUntouchedFrame) {
  std::vector<std::pair<InboundPart, std::size_t>> seen;
  Link link([&](InboundPart part, std::span<std::uint8_t> bytes, const FrameHeader* h) {
    seen.emplace_back(part, bytes.size());
    EXPECT_EQ(h != nullptr, part == InboundPart::kPayload);
    if (h) {
      EXPECT_EQ(h->type, MessageType::kHeartbeat);
    }
  });
  link.tx->send(MessageType::kHeartbeat, 3, encode(Heartbeat{11}));
  runUntil(link.io, [&] { return !link.got.frames.empty() || link.got.closed; });
  ASSERT_EQ(link.got.frames.size(), 1u);
  EXPECT_EQ(decodeHeartbeat(link.got.frames[0].payload).key, 11u);
  EXPECT_FALSE(link.got.closed);
  const std::vector<std::pair<InboundPart, std::size_t>> want = {
      {InboundPart::kHeader, kHeaderSize}, {InboundPart::kPayload, 8}};
  EXPECT_EQ(seen, want);
}

TEST(InboundTap, APayloadBitFlippedOnReceiptIsCaughtByTheCrc) {
  Link link([](InboundPart part, std::span<std::uint8_t> bytes, const FrameHeader*) {
    if (part == InboundPart::kPayload) bytes[2] ^= 0x10;
  });
  link.tx->send(MessageType::kHeartbeat, 3, encode(Heartbeat{11}));
  runUntil(link.io, [&] { return link.got.closed.has_value(); });
  EXPECT_TRUE(link.got.frames.empty());
  EXPECT_EQ(link.got.closed, CloseReason::kFrameError);
  EXPECT_EQ(link.got.error, FrameError::kBadCrc);
}

TEST(InboundTap, AHeaderBitFlippedOnReceiptFailsTheHeaderChecks) {
  Link link([](InboundPart part, std::span<std::uint8_t> bytes, const FrameHeader*) {
    if (part == InboundPart::kHeader) bytes[1] ^= 0x01;  // magic
  });
  link.tx->send(MessageType::kHeartbeat, 3, encode(Heartbeat{11}));
  runUntil(link.io, [&] { return link.got.closed.has_value(); });
  EXPECT_EQ(link.got.closed, CloseReason::kFrameError);
  EXPECT_EQ(link.got.error, FrameError::kBadMagic);
}

// Flips one payload bit of the first result frame the worker sends.
class CorruptFirstResult : public ChannelWrapper {
 public:
  using ChannelWrapper::ChannelWrapper;
  void sendEncoded(Bytes frame) override {
    const auto h = peekHeader(frame);
    if (h && h->type == MessageType::kResult && !done_.exchange(true))
      frame[kHeaderSize + h->payload_len / 2] ^= 0x04;
    ChannelWrapper::sendEncoded(std::move(frame));
  }

 private:
  std::atomic<bool> done_{false};
};

// A worker run in this process (runWorker on a thread) connected to a Unix
// socket the test listens on, as the master's pool spawns them.
class InProcessWorker {
 public:
  explicit InProcessWorker(WorkerOptions opt)
      : path_(freshSocketPath()), acceptor_(io_, stream_protocol::endpoint(path_.string())) {
    opt.mode = WorkerOptions::Mode::kConnectUnix;
    opt.unix_path = path_.string();
    thread_ = std::thread([this, opt] { code_ = runWorker(opt); });
    stream_protocol::socket s(io_);
    acceptor_.accept(s);
    channel_ = makeSocketChannel(std::move(s));
    got_.attach(*channel_);
  }
  ~InProcessWorker() {
    channel_->close();
    thread_.join();
    std::filesystem::remove(path_);
  }
  asio::io_context& io() { return io_; }
  Channel& channel() { return *channel_; }
  Received& got() { return got_; }

 private:
  static std::filesystem::path freshSocketPath() {
    auto p = std::filesystem::temp_directory_path() /
             ("ftsim_seams_" + std::to_string(::getpid()) + ".sock");
    std::filesystem::remove(p);
    return p;
  }

  std::filesystem::path path_;
  asio::io_context io_;
  stream_protocol::acceptor acceptor_;
  std::thread thread_;
  std::atomic<int> code_{-1};
  std::shared_ptr<Channel> channel_;
  Received got_;
};

TEST(WorkerChannelWrap, AResultCorruptedByTheWorkersWrapperIsRejectedByTheReceiver) {
  WorkerOptions opt;
  opt.wrap_channel = [](std::shared_ptr<Channel> ch) {
    return std::make_shared<CorruptFirstResult>(std::move(ch));
  };
  InProcessWorker w(opt);
  runUntil(w.io(), [&] { return !w.got().frames.empty() || w.got().closed; });
  ASSERT_EQ(w.got().frames.size(), 1u);
  EXPECT_EQ(w.got().frames[0].type, MessageType::kHello);  // the hello passes the wrapper
  w.channel().send(MessageType::kJob, 1, encode(JobMessage{1, encodeEchoJob({0, Bytes(64, 7)})}));
  runUntil(w.io(), [&] { return w.got().closed.has_value(); });
  EXPECT_EQ(w.got().frames.size(), 1u);
  EXPECT_EQ(w.got().closed, CloseReason::kFrameError);
  EXPECT_EQ(w.got().error, FrameError::kBadCrc);
}

TEST(WorkerProbes, AWorkerRunsItsJobsWithTheProbesOfItsOptions) {
  const Bytes body = encode(test::gestaltJob());
  const ResultMessage golden = executeJob(kGestalt, body);
  const nav::GestaltOutput g = decodeGestaltResult(golden.body);
  WorkerOptions opt;
  opt.probes =
      flipper(nav::gestalt_stage::kPathVotes, nav::gestalt_stage::kMergedGoodness, g.chosen, 7);
  InProcessWorker w(opt);
  w.channel().send(MessageType::kJob, 5, encode(JobMessage{kGestalt, body}));
  runUntil(w.io(), [&] { return w.got().frames.size() >= 2 || w.got().closed; });
  ASSERT_EQ(w.got().frames.size(), 2u);
  const ResultMessage r = decodeResult(w.got().frames[1].payload);
  ASSERT_EQ(r.status, JobStatus::kOk) << r.error;
  EXPECT_NE(r.body, golden.body);
  EXPECT_EQ(r.body, executeJob(kGestalt, body, opt.probes).body);
  // The job ran on the worker's job thread, not on this one.
  EXPECT_NE(r.execution.tid, static_cast<std::int64_t>(::gettid()));
  EXPECT_LE(r.execution.start_ns, r.execution.end_ns);
}

TEST(PersistentState, JobExecutorsDeclareTheirPipelinesAndDigestsFollowTheBytes) {
  const ResultMessage r = executeJob(kStereo, encode(test::stereoJob(true)));
  ASSERT_EQ(r.status, JobStatus::kOk) << r.error;
  const StateReport before = jobPersistentState().report();
  std::vector<std::string> names;
  for (const StateRegion& s : before.regions) names.push_back(s.name);
  const std::vector<std::string> want = {
      "stereo-pipeline/0/params", "stereo-pipeline/0/rectify/0/left-x",
      "stereo-pipeline/0/rectify/0/left-y", "stereo-pipeline/0/rectify/0/right-x",
      "stereo-pipeline/0/rectify/0/right-y"};
  EXPECT_EQ(names, want);
  EXPECT_EQ(before.regions[1].size, 160u * 96u * sizeof(float));
  EXPECT_EQ(jobPersistentState().report(), before);  // digests are stable
  // An upset in a remap table: its digest changes, and only its.
  auto flip = [](std::string_view name, std::span<std::byte> bytes) {
    // An exponent bit of the centre pixel's source row: it samples far away.
    if (name == "stereo-pipeline/0/rectify/0/right-y")
      bytes[(48 * 160 + 80) * sizeof(float) + 3] ^= std::byte{0x20};
  };
  jobPersistentState().forEach(flip);
  const StateReport after = jobPersistentState().report();
  ASSERT_EQ(after.regions.size(), before.regions.size());
  for (std::size_t i = 0; i < after.regions.size(); ++i)
    EXPECT_EQ(after.regions[i] == before.regions[i], i != 4) << after.regions[i].name;
  // The upset persists into the next job that uses the table.
  EXPECT_NE(executeJob(kStereo, encode(test::stereoJob(true))).body, r.body);
  jobPersistentState().forEach(flip);
  EXPECT_EQ(jobPersistentState().report(), before);
  EXPECT_EQ(executeJob(kStereo, encode(test::stereoJob(true))).body, r.body);
}

}  // namespace
}  // namespace ftsim::coproc
