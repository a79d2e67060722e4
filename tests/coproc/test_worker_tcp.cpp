// A worker listening on TCP (a co-processor on another host): a master
// without the token is refused and logged; one with it gets the hello,
// heartbeat answers and job results.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <thread>

#include "ftsim/base/file_io.h"
#include "ftsim/coproc/frame.h"
#include "ftsim/coproc/jobs.h"
#include "listening_worker.h"

extern char** environ;

namespace ftsim::coproc {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;

class TcpWorker : public ::testing::Test {
 protected:
  void SetUp() override {
    worker_ = std::make_unique<test::ListeningWorker>(FTSIM_BINARY_DIR "/bin/ftsim-coproc",
                                                      "pentium3-500", "s3cret-token");
  }

  // Sends one frame and reads frames until one of `want` arrives (or EOF).
  std::optional<Frame> exchange(tcp::socket& s, const Frame& f, MessageType want) {
    asio::write(s, asio::buffer(encodeFrame(f)));
    return readUntil(s, want);
  }
  std::optional<Frame> readUntil(tcp::socket& s, MessageType want) {
    for (;;) {
      StreamResult r = takeFrames(buf_);
      for (auto& fr : r.frames)
        if (fr.type == want) return fr;
      std::uint8_t chunk[4096];
      boost::system::error_code ec;
      const std::size_t n = s.read_some(asio::buffer(chunk), ec);
      if (ec) return std::nullopt;
      buf_.insert(buf_.end(), chunk, chunk + n);
    }
  }

  std::unique_ptr<test::ListeningWorker> worker_;
  Bytes buf_;
  asio::io_context io_;
};

TEST_F(TcpWorker, PeerWithoutTheTokenIsRefusedAndLogged) {
  tcp::socket s(io_);
  s.connect({asio::ip::make_address("127.0.0.1"), worker_->port()});
  const auto reply =
      exchange(s, {MessageType::kAuth, 0, encode(Auth{"guess"})}, MessageType::kAuthResult);
  ASSERT_TRUE(reply);
  const AuthResult r = decodeAuthResult(reply->payload);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "wrong token");
  // And the worker hangs up.
  buf_.clear();
  EXPECT_FALSE(readUntil(s, MessageType::kHello));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_NE(worker_->stderrText().find("refused peer 127.0.0.1"), std::string::npos);
}

TEST_F(TcpWorker, PeerThatSkipsAuthIsRefused) {
  tcp::socket s(io_);
  s.connect({asio::ip::make_address("127.0.0.1"), worker_->port()});
  const auto reply =
      exchange(s, {MessageType::kHeartbeat, 0, encode(Heartbeat{1})}, MessageType::kAuthResult);
  ASSERT_TRUE(reply);
  EXPECT_FALSE(decodeAuthResult(reply->payload).accepted);
}

TEST_F(TcpWorker, MasterWithTheTokenGetsHelloHeartbeatsAndResults) {
  tcp::socket s(io_);
  s.connect({asio::ip::make_address("127.0.0.1"), worker_->port()});
  asio::write(s, asio::buffer(encodeFrame({MessageType::kAuth, 0, encode(Auth{"s3cret-token"})})));
  const auto hello = readUntil(s, MessageType::kHello);
  ASSERT_TRUE(hello);
  const Hello h = decodeHello(hello->payload);
  EXPECT_EQ(h.processor, "pentium3-500");
  EXPECT_EQ(h.pid, worker_->pid());
  const auto ack =
      exchange(s, {MessageType::kHeartbeat, 0, encode(Heartbeat{41})}, MessageType::kHeartbeatAck);
  ASSERT_TRUE(ack);
  EXPECT_EQ(decodeHeartbeat(ack->payload).key, 41u);
  const Bytes payload = {9, 8, 7};
  const auto res =
      exchange(s, {MessageType::kJob, 5, encode(JobMessage{1, encodeEchoJob({0, payload})})},
               MessageType::kResult);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->job_id, 5u);
  EXPECT_EQ(decodeResult(res->payload).body, payload);
}

TEST_F(TcpWorker, BadFrameDropsTheConnection) {
  tcp::socket s(io_);
  s.connect({asio::ip::make_address("127.0.0.1"), worker_->port()});
  Bytes junk = encodeFrame({MessageType::kAuth, 0, encode(Auth{"s3cret-token"})});
  junk[0] = 'X';  // bad magic
  asio::write(s, asio::buffer(junk));
  EXPECT_FALSE(readUntil(s, MessageType::kHello));
}

}  // namespace
}  // namespace ftsim::coproc
