#include "ftsim/coproc/fork_server.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "ftsim/coproc/jobs.h"
#include "ftsim/coproc/worker.h"

extern char** environ;

namespace ftsim::coproc {
namespace {

enum class Op : std::uint8_t { kWarm = 1, kFork = 2 };

// The fd the zygote's end of the socket pair gets in the zygote.
constexpr int kZygoteFd = 3;
// [bytes] the largest fork request (a worker's command line); warm-up jobs
// may be larger (they are read into the heap, before any fork).
constexpr std::size_t kMaxForkRequest = 64 << 10;
// [ms] for the zygote to answer a request before the master gives it up.
constexpr int kReplyTimeoutMs = 30000;
// [ms] for a forked worker to be re-parented to its master.
constexpr int kReparentTimeoutMs = 5000;

bool readFull(int fd, void* p, std::size_t n) {
  auto* c = static_cast<std::uint8_t*>(p);
  while (n > 0) {
    const ssize_t r = ::read(fd, c, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    c += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

bool writeFull(int fd, const void* p, std::size_t n) {
  const auto* c = static_cast<const std::uint8_t*>(p);
  while (n > 0) {
    const ssize_t r = ::send(fd, c, n, MSG_NOSIGNAL);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    c += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

// A reply written without touching the heap (the zygote's heap must be the
// same at every fork): u64 length, bool ok, i64 pid, string error.
bool reply(int fd, bool ok, std::int64_t pid, const char* error) {
  std::array<std::uint8_t, 8 + 1 + 8 + 4 + 256> buf{};
  const std::uint32_t n =
      static_cast<std::uint32_t>(std::min<std::size_t>(std::strlen(error), 256));
  const std::uint64_t len = 1 + 8 + 4 + n;
  std::memcpy(buf.data(), &len, 8);
  buf[8] = ok ? 1 : 0;
  std::memcpy(buf.data() + 9, &pid, 8);
  std::memcpy(buf.data() + 17, &n, 4);
  std::memcpy(buf.data() + 21, error, n);
  return writeFull(fd, buf.data(), 8 + len);
}

// Request bytes of a fork: static, so reading one allocates nothing.
std::array<std::uint8_t, kMaxForkRequest> g_request;

// In the worker: wait until the intermediate child's exit has re-parented
// this process to `master`, then run it.
[[noreturn]] void runForked(std::span<const std::uint8_t> request, std::int64_t master,
                            const ForkedWorkerMain& worker) {
  for (int waited_us = 0; ::getppid() != static_cast<pid_t>(master); waited_us += 20) {
    if (waited_us > kReparentTimeoutMs * 1000) {
      std::fprintf(stderr,
                   "ftsim fork server: worker %d was not re-parented to master %lld (is it a "
                   "child subreaper?)\n",
                   static_cast<int>(::getpid()), static_cast<long long>(master));
      std::_Exit(kWorkerExitIoError);
    }
    const timespec t{0, 20'000};
    ::nanosleep(&t, nullptr);
  }
  std::vector<std::string> argv;
  try {
    Decoder d(request);
    d.get<std::uint8_t>();
    d.get<std::int64_t>();
    const auto count = d.get<std::uint32_t>();
    for (std::uint32_t i = 0; i < count; ++i) argv.push_back(d.getString(4096));
    if (d.remaining() != 0) throw DecodeError("bytes left over");
  } catch (const DecodeError& e) {
    std::fprintf(stderr, "ftsim fork server: malformed fork request: %s\n", e.what());
    std::_Exit(kWorkerExitProtocol);
  }
  std::_Exit(worker(argv));
}

// A worker forked from the zygote's image; its pid, or -errno. The
// intermediate child of the double fork is a vfork: it borrows the zygote's
// memory and stack (the zygote waits until it exits), so making it copies
// no page tables — only the worker's fork does, and the worker then runs
// on the zygote's own main stack as a plain fork would. The intermediate
// child does nothing but fork, store the pid where the zygote reads it, and
// _exit, which re-parents the worker to the master.
std::int64_t forkWorker(int fd, std::span<const std::uint8_t> request, std::int64_t master,
                        const ForkedWorkerMain& worker) {
  volatile std::int64_t result = -EIO;
  const pid_t a = ::vfork();
  if (a == 0) {
    const pid_t b = ::fork();
    if (b == 0) {
      ::close(fd);
      runForked(request, master, worker);
    }
    result = b > 0 ? b : -errno;
    ::_exit(0);
  }
  if (a < 0) return -errno;
  int st = 0;
  while (::waitpid(a, &st, 0) < 0 && errno == EINTR) {
  }
  return result;
}

}  // namespace

int runForkServer(int fd, const StageProbes& probes, const ForkedWorkerMain& worker) {
  // Spawned by a master: go with it.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  const pid_t master = ::getppid();
  bool forked = false;
  for (;;) {
    std::uint64_t len = 0;
    if (!readFull(fd, &len, sizeof len)) return kWorkerExitOk;  // the master closed it
    if (len < 1 || len > (std::uint64_t{1} << 32)) return kWorkerExitProtocol;
    std::span<std::uint8_t> request;
    Bytes warm_bytes;  // left empty (no allocation) unless this is a warm-up
    if (len <= g_request.size()) {
      if (!readFull(fd, g_request.data(), len)) return kWorkerExitOk;
      request = std::span<std::uint8_t>(g_request.data(), len);
    } else {
      warm_bytes.resize(len);
      if (!readFull(fd, warm_bytes.data(), len)) return kWorkerExitOk;
      request = warm_bytes;
    }
    const std::uint8_t op = request[0];
    if (op == static_cast<std::uint8_t>(Op::kWarm)) {
      if (forked) {
        reply(fd, false, 0, "warm-up after a fork: forked workers would differ");
        continue;
      }
      try {
        Decoder d(request.subspan(1));
        const auto kind = d.get<std::uint16_t>();
        const auto body = d.getByteSpan();
        if (d.remaining() != 0) throw DecodeError("bytes left over");
        const ResultMessage r = executeJob(kind, body, probes);
        if (r.status != JobStatus::kOk) {
          reply(fd, false, 0, ("warm-up job failed: " + r.error).c_str());
          continue;
        }
      } catch (const DecodeError&) {
        return kWorkerExitProtocol;
      }
      reply(fd, true, 0, "");
      continue;
    }
    if (op != static_cast<std::uint8_t>(Op::kFork) || request.size() < 1 + 8 + 4)
      return kWorkerExitProtocol;
    std::int64_t requested_master = 0;
    std::memcpy(&requested_master, request.data() + 1, 8);
    if (requested_master != master) {
      reply(fd, false, 0, "fork requested for another master");
      continue;
    }
    forked = true;
    const std::int64_t b = forkWorker(fd, request, master, worker);
    if (b > 0)
      reply(fd, true, b, "");
    else
      reply(fd, false, 0, std::strerror(static_cast<int>(-b)));
  }
}

ForkServer::ForkServer(const std::string& executable) : executable_(executable) {
  // Forked workers are re-parented here when their intermediate parent exits.
  if (::prctl(PR_SET_CHILD_SUBREAPER, 1) != 0)
    throw std::runtime_error(std::string("cannot become a child subreaper: ") +
                             std::strerror(errno));
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  // dup2 clears close-on-exec on the copy the zygote keeps.
  posix_spawn_file_actions_adddup2(&fa, sv[1], kZygoteFd);
  std::vector<std::string> args = {executable, "--fork-server", std::to_string(kZygoteFd),
                                   "--log-level", "warn"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = ::posix_spawn(&pid_, executable.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(sv[1]);
  if (rc != 0) {
    ::close(sv[0]);
    throw std::runtime_error("cannot spawn the fork server " + executable + ": " +
                             std::strerror(rc));
  }
  fd_ = sv[0];
}

ForkServer::~ForkServer() {
  if (fd_ >= 0) ::close(fd_);
  if (pid_ > 0) {
    int st = 0;
    while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
  }
}

bool ForkServer::exchange(const Bytes& request, bool& ok, std::int64_t& pid, std::string& error) {
  const std::uint64_t len = request.size();
  if (!writeFull(fd_, &len, sizeof len) || !writeFull(fd_, request.data(), request.size())) {
    error = "the fork server is gone";
    return false;
  }
  pollfd p{fd_, POLLIN, 0};
  int n = 0;
  while ((n = ::poll(&p, 1, kReplyTimeoutMs)) < 0 && errno == EINTR) {
  }
  std::uint64_t reply_len = 0;
  if (n != 1 || !readFull(fd_, &reply_len, sizeof reply_len) || reply_len > (1 << 20)) {
    error = n == 0 ? "the fork server did not answer" : "the fork server is gone";
    return false;
  }
  Bytes r(reply_len);
  if (!readFull(fd_, r.data(), r.size())) {
    error = "the fork server is gone";
    return false;
  }
  try {
    Decoder d(r);
    ok = d.getBool();
    pid = d.get<std::int64_t>();
    error = d.getString(256);
    if (d.remaining() != 0) throw DecodeError("bytes left over");
  } catch (const DecodeError& e) {
    error = std::string("malformed fork-server reply: ") + e.what();
    return false;
  }
  return true;
}

void ForkServer::warm(std::uint16_t kind, const Bytes& body) {
  Encoder e;
  e.put<std::uint8_t>(static_cast<std::uint8_t>(Op::kWarm));
  e.put<std::uint16_t>(kind);
  e.putBytes(body);
  bool ok = false;
  std::int64_t pid = 0;
  std::string error;
  if (!exchange(e.bytes(), ok, pid, error) || !ok)
    throw std::runtime_error("fork server of " + executable_ + ": " + error);
}

pid_t ForkServer::fork(const std::vector<std::string>& argv, std::string& error) {
  Encoder e;
  e.put<std::uint8_t>(static_cast<std::uint8_t>(Op::kFork));
  e.put<std::int64_t>(::getpid());
  e.put<std::uint32_t>(static_cast<std::uint32_t>(argv.size()));
  for (const auto& a : argv) e.putString(a);
  if (e.size() > kMaxForkRequest) {
    error = "worker command line too long for the fork server";
    return -1;
  }
  bool ok = false;
  std::int64_t pid = 0;
  if (!exchange(e.bytes(), ok, pid, error)) return -1;
  if (!ok || pid <= 0) {
    if (error.empty()) error = "the fork server gave no pid";
    return -1;
  }
  ++forks_;
  return static_cast<pid_t>(pid);
}

}  // namespace ftsim::coproc
