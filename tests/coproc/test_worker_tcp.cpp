// A worker listening on TCP (a co-processor on another host): a master
// without the token is refused and logged; one with it gets the hello,
// heartbeat answers and job results.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <boost/asio.hpp>
#include <filesystem>
#include <fstream>
#include <thread>

#include "ftsim/base/file_io.h"
#include "ftsim/coproc/frame.h"
#include "ftsim/coproc/jobs.h"

extern char** environ;

namespace ftsim::coproc {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;

class TcpWorker : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("ftsim_tcp_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "token") << "s3cret-token\n";
    const std::string out = (dir_ / "out").string(), err = (dir_ / "err").string();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    std::vector<std::string> args = {FTSIM_BINARY_DIR "/bin/ftsim-coproc",
                                     "--listen",
                                     "tcp://127.0.0.1:0",
                                     "--token-file",
                                     (dir_ / "token").string(),
                                     "--processor",
                                     "pentium3-500"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ASSERT_EQ(posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    // The worker prints its port once it listens.
    const std::string prefix = "listening on tcp://127.0.0.1:";
    for (int i = 0; i < 500 && port_ == 0; ++i) {
      const std::string text = readFile(out);
      const auto at = text.find(prefix);
      if (at != std::string::npos && text.find('\n', at) != std::string::npos)
        port_ = static_cast<std::uint16_t>(std::stoi(text.substr(at + prefix.size())));
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_NE(port_, 0);
  }
  void TearDown() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    std::filesystem::remove_all(dir_);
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

  std::filesystem::path dir_;
  pid_t pid_ = 0;
  std::uint16_t port_ = 0;
  Bytes buf_;
  asio::io_context io_;
};

TEST_F(TcpWorker, PeerWithoutTheTokenIsRefusedAndLogged) {
  tcp::socket s(io_);
  s.connect({asio::ip::make_address("127.0.0.1"), port_});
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
  EXPECT_NE(readFile((dir_ / "err").string()).find("refused peer 127.0.0.1"), std::string::npos);
}

TEST_F(TcpWorker, PeerThatSkipsAuthIsRefused) {
  tcp::socket s(io_);
  s.connect({asio::ip::make_address("127.0.0.1"), port_});
  const auto reply =
      exchange(s, {MessageType::kHeartbeat, 0, encode(Heartbeat{1})}, MessageType::kAuthResult);
  ASSERT_TRUE(reply);
  EXPECT_FALSE(decodeAuthResult(reply->payload).accepted);
}

TEST_F(TcpWorker, MasterWithTheTokenGetsHelloHeartbeatsAndResults) {
  tcp::socket s(io_);
  s.connect({asio::ip::make_address("127.0.0.1"), port_});
  asio::write(s, asio::buffer(encodeFrame({MessageType::kAuth, 0, encode(Auth{"s3cret-token"})})));
  const auto hello = readUntil(s, MessageType::kHello);
  ASSERT_TRUE(hello);
  const Hello h = decodeHello(hello->payload);
  EXPECT_EQ(h.processor, "pentium3-500");
  EXPECT_EQ(h.pid, pid_);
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
  s.connect({asio::ip::make_address("127.0.0.1"), port_});
  Bytes junk = encodeFrame({MessageType::kAuth, 0, encode(Auth{"s3cret-token"})});
  junk[0] = 'X';  // bad magic
  asio::write(s, asio::buffer(junk));
  EXPECT_FALSE(readUntil(s, MessageType::kHello));
}

}  // namespace
}  // namespace ftsim::coproc
