// The fork server: workers forked from a warmed zygote are this process's
// own children, start with the zygote's warmed persistent state (the same
// as a spawned worker's after the same warm-up job) and serve jobs like a
// spawned worker; a warm-up after a fork, a bad worker command line and a
// lost zygote are errors, not hangs.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "coproc_test_jobs.h"
#include "ftsim/coproc/fork_server.h"
#include "ftsim/coproc/frame.h"
#include "ftsim/coproc/jobs.h"

extern char** environ;

namespace ftsim::coproc {
namespace {

namespace asio = boost::asio;
using asio::local::stream_protocol;

const std::string kCoproc = FTSIM_BINARY_DIR "/bin/ftsim-coproc";

// The parent pid of `pid` (/proc/PID/stat, field 4).
pid_t parentOf(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return -1;
  char state = 0;
  int ppid = -1;
  std::sscanf(stat.c_str() + close + 1, " %c %d", &state, &ppid);
  return ppid;
}

// A master's end of one worker connection, synchronous.
class Connection {
 public:
  explicit Connection(stream_protocol::socket s) : s_(std::move(s)) {}
  std::optional<Frame> exchange(const Frame& f, MessageType want) {
    asio::write(s_, asio::buffer(encodeFrame(f)));
    return readUntil(want);
  }
  std::optional<Frame> readUntil(MessageType want) {
    for (;;) {
      StreamResult r = takeFrames(buf_);
      for (auto& fr : r.frames)
        if (fr.type == want) return fr;
      std::uint8_t chunk[65536];
      boost::system::error_code ec;
      const std::size_t n = s_.read_some(asio::buffer(chunk), ec);
      if (ec) return std::nullopt;
      buf_.insert(buf_.end(), chunk, chunk + n);
    }
  }
  StateReport state() {
    const auto r = exchange({MessageType::kStateRequest, 0, {}}, MessageType::kStateReport);
    EXPECT_TRUE(r);
    return r ? decodeStateReport(r->payload) : StateReport{};
  }

 private:
  stream_protocol::socket s_;
  Bytes buf_;
};

class ForkServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("ftsim-fork-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "w.sock").string();
    acceptor_.open(stream_protocol());
    acceptor_.bind(stream_protocol::endpoint(path_));
    acceptor_.listen();
  }
  void TearDown() override {
    for (const pid_t p : children_) {
      ::kill(p, SIGKILL);
      ::waitpid(p, nullptr, 0);
    }
    std::filesystem::remove_all(dir_);
  }

  std::vector<std::string> workerArgs(const std::string& processor = "g4-7400-500") const {
    return {kCoproc, "--connect", "unix:" + path_, "--processor", processor, "--log-level", "warn"};
  }
  // Accepts the next worker and reads its hello.
  std::pair<Connection, Hello> accept() {
    stream_protocol::socket s(io_);
    acceptor_.accept(s);
    Connection c(std::move(s));
    const auto hello = c.readUntil(MessageType::kHello);
    EXPECT_TRUE(hello);
    return {std::move(c), hello ? decodeHello(hello->payload) : Hello{}};
  }
  pid_t forkOne(ForkServer& server, const std::vector<std::string>& args) {
    std::string error;
    const pid_t pid = server.fork(args, error);
    EXPECT_GT(pid, 0) << error;
    if (pid > 0) children_.push_back(pid);
    return pid;
  }

  std::filesystem::path dir_;
  std::string path_;
  asio::io_context io_;
  stream_protocol::acceptor acceptor_{io_};
  std::vector<pid_t> children_;
};

TEST_F(ForkServerTest, ForkedWorkersAreOurChildrenAndServeJobs) {
  ForkServer server(kCoproc);
  const pid_t pid = forkOne(server, workerArgs("pentium3-500"));
  auto [conn, hello] = accept();
  EXPECT_EQ(hello.pid, pid);
  EXPECT_EQ(hello.processor, "pentium3-500");
  EXPECT_EQ(parentOf(pid), ::getpid());  // re-parented here, not the zygote's
  const Bytes payload = {1, 2, 3};
  const auto res =
      conn.exchange({MessageType::kJob, 4, encode(JobMessage{1, encodeEchoJob({0, payload})})},
                    MessageType::kResult);
  ASSERT_TRUE(res);
  EXPECT_EQ(decodeResult(res->payload).body, payload);
  // Ours to signal and to reap, with its real status.
  // (SIGTERM: a sanitizer's handler would turn a SIGSEGV into an abort.)
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(st));
  EXPECT_EQ(WTERMSIG(st), SIGTERM);
  children_.clear();
  EXPECT_EQ(server.forks(), 1);
}

TEST_F(ForkServerTest, ForkedWorkersStartWithTheWarmedStateOfASpawnedWorker) {
  const StereoJob warm = test::stereoJob(true);
  const Bytes warm_body = encode(warm);
  // A spawned worker after the warm-up job.
  std::vector<std::string> args = workerArgs();
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t spawned = 0;
  ASSERT_EQ(::posix_spawn(&spawned, kCoproc.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  children_.push_back(spawned);
  auto [sconn, shello] = accept();
  ASSERT_EQ(shello.pid, spawned);
  const auto warmed =
      sconn.exchange({MessageType::kJob, 1,
                      encode(JobMessage{static_cast<std::uint16_t>(JobKind::kStereo), warm_body})},
                     MessageType::kResult);
  ASSERT_TRUE(warmed);
  ASSERT_EQ(decodeResult(warmed->payload).status, JobStatus::kOk);
  const StateReport expected = sconn.state();
  ASSERT_EQ(expected.regions.size(), 5u);

  ForkServer server(kCoproc);
  server.warm(static_cast<std::uint16_t>(JobKind::kStereo), warm_body);
  StateReport first;
  for (int i = 0; i < 3; ++i) {
    const pid_t pid = forkOne(server, workerArgs());
    auto [conn, hello] = accept();
    EXPECT_EQ(hello.pid, pid);
    const StateReport got = conn.state();
    ASSERT_EQ(got.regions.size(), expected.regions.size());
    for (std::size_t r = 0; r < got.regions.size(); ++r) {
      EXPECT_EQ(got.regions[r].name, expected.regions[r].name);
      EXPECT_EQ(got.regions[r].size, expected.regions[r].size);
      // The kept parameter struct's bytes include its padding, which holds
      // whatever its process's heap held there: only the maps compare.
      if (got.regions[r].name.find("/rectify/") != std::string::npos) {
        EXPECT_EQ(got.regions[r], expected.regions[r]) << got.regions[r].name;
      }
    }
    if (i == 0) first = got;
    EXPECT_EQ(got.regions, first.regions);  // forks of one zygote: byte for byte, padding too
  }
  // Warm-ups come before forks: a later one would make workers differ.
  EXPECT_THROW(server.warm(static_cast<std::uint16_t>(JobKind::kStereo), warm_body),
               std::runtime_error);
}

TEST_F(ForkServerTest, AFailedWarmUpIsAnError) {
  ForkServer server(kCoproc);
  EXPECT_THROW(server.warm(static_cast<std::uint16_t>(JobKind::kStereo), Bytes{1, 2, 3}),
               std::runtime_error);
}

TEST_F(ForkServerTest, ABadWorkerCommandLineEndsThatWorkerWithTheUsageCode) {
  ForkServer server(kCoproc);
  const pid_t pid = forkOne(server, {kCoproc, "--connect", "tcp://nowhere", "--log-level", "off"});
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  children_.clear();
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 2);
  // The zygote is unaffected.
  const pid_t next = forkOne(server, workerArgs());
  EXPECT_EQ(accept().second.pid, next);
}

TEST_F(ForkServerTest, ALostZygoteIsAnErrorNotAHang) {
  ForkServer server(kCoproc);
  ASSERT_EQ(::kill(server.pid(), SIGKILL), 0);
  std::string error;
  EXPECT_EQ(server.fork(workerArgs(), error), -1);
  EXPECT_NE(error.find("fork server"), std::string::npos) << error;
}

}  // namespace
}  // namespace ftsim::coproc
