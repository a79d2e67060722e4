#include "ftsim/rh_proc/worker_pool.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/coproc/worker.h"

extern char** environ;

namespace ftsim::rh_proc {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::local::stream_protocol;
using Clock = std::chrono::steady_clock;

ParamCheck SupervisionParams::validate() const {
  return firstError({
      checkPositive("heartbeat-interval", heartbeat_interval_ms),
      checkRange("heartbeat-misses", heartbeat_misses, 1, 1000),
      checkRange("deadline-margin", deadline_margin, 1.0, 1e6),
      checkPositive("min-deadline", min_deadline_ms),
      checkPositive("spawn-timeout", spawn_timeout_ms),
      checkRange("max-attempts", max_attempts, 1, 100),
      checkRange("max-payload", max_payload_mib, 1, 1024),
      checkRange("worker-address-space", worker_address_space_mib, 0, 1 << 20),
      checkRange("worker-cpu", worker_cpu_seconds, 0, 1 << 24),
      checkRange("worker-threads", worker_threads, 0, 1024),
  });
}

std::string_view toString(LossCause c) {
  switch (c) {
    case LossCause::kExited:
      return "exited";
    case LossCause::kEof:
      return "eof";
    case LossCause::kHung:
      return "hung";
    case LossCause::kDeadline:
      return "deadline";
    case LossCause::kBadFrame:
      return "bad-frame";
    case LossCause::kSpawnFailed:
      return "spawn-failed";
  }
  return "?";
}

namespace {

void setCloseOnExec(int fd) { ::fcntl(fd, F_SETFD, ::fcntl(fd, F_GETFD) | FD_CLOEXEC); }

// Consecutive failed spawns of one slot before the pool gives the slot up.
constexpr int kMaxConsecutiveSpawnFailures = 3;

// What start() appends to the base directory for the longest slot socket
// path it makes (up to 9999 slots).
constexpr std::size_t kRunPathSuffix = sizeof("/ftsim-run-XXXXXX/slot-9999.sock") - 1;

// Where the pool's private runtime directory goes: XDG_RUNTIME_DIR (the
// per-user place meant for sockets) when set and usable, else TMPDIR, else
// /tmp. Usable: an absolute path to a directory we may write in, short
// enough that the slot sockets fit a sockaddr_un.
std::string runtimeBase() {
  const std::size_t max_len = sizeof(sockaddr_un{}.sun_path) - 1 - kRunPathSuffix;
  for (const char* var : {"XDG_RUNTIME_DIR", "TMPDIR"}) {
    const char* v = std::getenv(var);
    if (!v || !*v) continue;
    std::string dir(v);
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    struct stat st {};
    if (dir.front() == '/' && dir.size() <= max_len && ::stat(dir.c_str(), &st) == 0 &&
        S_ISDIR(st.st_mode) && ::access(dir.c_str(), W_OK | X_OK) == 0)
      return dir;
    spdlog::debug(
        "{}={} is not a usable runtime directory (expected an absolute, writable "
        "directory of at most {} characters); trying the next",
        var, v, max_len);
  }
  return "/tmp";
}

// Whether a spawned worker's process is stopped (SIGSTOP, a debugger): such a
// worker cannot answer, and, idle, has no heartbeats to miss.
bool processStopped(pid_t pid) {
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (!f) return false;
  char buf[512];
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  buf[n] = 0;
  // "pid (comm) S ...": the state follows the last ')' (comm may hold one).
  const char* close = std::strrchr(buf, ')');
  return close && close[1] == ' ' && (close[2] == 'T' || close[2] == 't');
}

}  // namespace

class WorkerPool::Impl {
 public:
  void setHangCheck(HangCheck check) { hang_check_ = std::move(check); }
  Impl(std::string coproc_path, std::vector<std::string> processors, SupervisionParams params,
       ChannelWrap wrap)
      : coproc_path_(std::move(coproc_path)),
        params_(params),
        wrap_(std::move(wrap)),
        sigchld_(io_, SIGCHLD),
        resolver_(io_) {
    for (auto& p : processors) slots_.push_back(std::make_unique<Slot>(io_, std::move(p)));
  }

  ~Impl() { shutdownAll(); }

  void setRemote(int slot, const std::string& endpoint, std::string token) {
    FTSIM_CHECK(slot >= 0 && slot < static_cast<int>(slots_.size()), "no such worker slot");
    FTSIM_CHECK(rundir_.empty(), "setRemote after start");
    const auto ep = coproc::parseTcpEndpoint(endpoint);
    if (!ep || ep->port == 0)
      throw InputError("worker endpoint '" + endpoint +
                       "': expected tcp://HOST:PORT, PORT 1..65535");
    if (token.empty()) throw InputError("worker endpoint " + endpoint + ": the token is empty");
    Slot& s = *slots_[slot];
    s.remote = true;
    s.endpoint = endpoint;
    s.remote_host = ep->host;
    s.remote_port = ep->port;
    s.token = std::move(token);
  }

  void start() {
    std::string tmpl = runtimeBase() + "/ftsim-run-XXXXXX";
    if (!::mkdtemp(tmpl.data()))
      throw std::runtime_error("cannot create runtime dir " + tmpl + ": " + std::strerror(errno));
    rundir_ = tmpl;
    ::chmod(rundir_.c_str(), 0700);
    armSigchld();
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      Slot& s = *slots_[i];
      if (s.remote) {
        connectRemote(static_cast<int>(i));
        continue;
      }
      s.socket_path = rundir_ + "/slot-" + std::to_string(i) + ".sock";
      s.acceptor.open(stream_protocol());
      setCloseOnExec(s.acceptor.native_handle());
      s.acceptor.bind(stream_protocol::endpoint(s.socket_path));
      s.acceptor.listen();
      acceptNext(static_cast<int>(i));
      spawn(static_cast<int>(i));
    }
    while (anySpawning()) io_.run_one();
    for (std::size_t i = 0; i < slots_.size(); ++i)
      if (slots_[i]->state != State::kReady)
        throw std::runtime_error("worker " + std::to_string(i) + " (" + slots_[i]->processor +
                                 ") could not be " +
                                 (slots_[i]->remote ? "reached at " + slots_[i]->endpoint
                                                    : "started with " + coproc_path_));
  }

  std::vector<JobOutcome> run(std::vector<JobRequest> jobs) {
    superviseIdle();
    jobs_ = std::move(jobs);
    payloads_.assign(jobs_.size(), nullptr);
    outcomes_.assign(jobs_.size(), JobOutcome{});
    remaining_ = jobs_.size();
    for (std::size_t i = 0; i < jobs_.size(); ++i) {
      FTSIM_CHECK(jobs_[i].slot >= 0 && jobs_[i].slot < static_cast<int>(slots_.size()),
                  "job for a worker slot that does not exist");
      slots_[jobs_[i].slot]->queue.push_back(i);
    }
    running_ = true;
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      Slot& s = *slots_[i];
      if (s.state == State::kReady) startHeartbeats(static_cast<int>(i));
      if (s.state == State::kFailed) failQueued(static_cast<int>(i));
      dispatchNext(static_cast<int>(i));
    }
    while (remaining_ > 0) io_.run_one();
    running_ = false;
    last_run_end_ = Clock::now();
    for (auto& s : slots_) s->heartbeat.cancel();
    payloads_.clear();
    return std::move(outcomes_);
  }

  void setLauncher(WorkerLauncher launcher) {
    FTSIM_CHECK(rundir_.empty(), "setLauncher before start()");
    launcher_ = std::move(launcher);
  }

  void restartWorker(int slot) {
    FTSIM_CHECK(!running_, "restartWorker between runs only");
    Slot& s = *slots_.at(static_cast<std::size_t>(slot));
    if (s.state == State::kFailed) return;
    ++s.generation;  // callbacks of the old worker are stale from here
    s.heartbeat.cancel();
    s.deadline.cancel();
    s.spawn_timer.cancel();
    if (s.channel) s.channel->close();
    s.channel.reset();
    if (s.pid > 0) {
      ::kill(s.pid, SIGKILL);  // our own child: it dies at once, then it is reaped
      int st = 0;
      if (::waitpid(s.pid, &st, 0) != s.pid) zombies_.push_back(s.pid);
      s.pid = 0;
    }
    s.state = State::kDead;
    restart(slot);
    while (s.state == State::kSpawning) io_.run_one();
  }

  int size() const { return static_cast<int>(slots_.size()); }
  pid_t pid(int slot) const { return slots_.at(slot)->pid; }
  std::int64_t remotePid(int slot) const { return slots_.at(slot)->remote_pid; }
  std::string endpoint(int slot) const { return slots_.at(slot)->endpoint; }
  const std::string& processor(int slot) const { return slots_.at(slot)->processor; }
  const std::string& runtimeDir() const { return rundir_; }
  int spawned() const { return spawned_; }
  const std::vector<LossEvent>& losses() const { return losses_; }

 private:
  enum class State { kSpawning, kReady, kDead, kFailed };

  struct Slot {
    Slot(asio::io_context& io, std::string proc)
        : processor(std::move(proc)), acceptor(io), heartbeat(io), deadline(io), spawn_timer(io) {}
    std::string processor;
    std::string socket_path;
    stream_protocol::acceptor acceptor;
    asio::steady_timer heartbeat, deadline, spawn_timer;
    State state = State::kDead;
    pid_t pid = 0;  // a spawned worker's child process (never set for a remote one)
    bool remote = false;
    std::string endpoint, remote_host, token;  // remote: tcp://HOST:PORT, its parts, the token
    std::uint16_t remote_port = 0;
    std::int64_t remote_pid = 0;           // remote: the pid its hello gave (on its own host)
    std::shared_ptr<tcp::socket> dialing;  // remote: the connection being made, if any
    std::uint64_t generation = 0;          // bumps on every spawn; stale callbacks compare it
    std::shared_ptr<coproc::Channel> channel;
    std::deque<std::size_t> queue;       // job indices waiting for this worker
    std::optional<std::size_t> current;  // job index in flight
    std::uint64_t dispatch_id = 0;       // frame job id of the job in flight
    Clock::time_point dispatched_at;
    std::uint64_t heartbeat_key = 0;
    int heartbeats_unanswered = 0;
    int spawn_failures = 0;
  };

  void armSigchld() {
    sigchld_.async_wait([this](const boost::system::error_code& ec, int) {
      if (ec) return;
      reapChildren();
      armSigchld();
    });
  }

  void reapChildren() {
    for (auto it = zombies_.begin(); it != zombies_.end();) {
      int st = 0;
      if (::waitpid(*it, &st, WNOHANG) == *it)
        it = zombies_.erase(it);
      else
        ++it;
    }
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      Slot& s = *slots_[i];
      if (s.pid <= 0) continue;
      int st = 0;
      if (::waitpid(s.pid, &st, WNOHANG) != s.pid) continue;
      const pid_t dead = s.pid;
      s.pid = 0;  // reaped
      const std::string how = WIFSIGNALED(st)
                                  ? "killed by signal " + std::to_string(WTERMSIG(st))
                                  : "exited with status " + std::to_string(WEXITSTATUS(st));
      if (s.state == State::kSpawning || s.state == State::kReady)
        declareLost(static_cast<int>(i), LossCause::kExited,
                    "pid " + std::to_string(dead) + " " + how, dead);
    }
  }

  // Between runs nothing drives the event loop, so a worker that exited,
  // closed its connection or was stopped while idle has not been noticed.
  // Notice it now, before any job is dispatched to it: reap exited children,
  // handle whatever the loop has pending (EOFs, SIGCHLD), and declare stopped
  // workers hung. The replacements spawn at once; run() dispatches to them
  // when they say hello, so no job attempt goes to a dead worker. The
  // stopped check reads /proc (~17 µs a worker, a sixth of an empty job's
  // round trip), so it runs only after at least one heartbeat interval of
  // idleness: back-to-back runs lose at most what heartbeats would catch.
  void superviseIdle() {
    reapChildren();
    io_.poll();
    if (io_.stopped()) io_.restart();  // as poll() leaves it when it runs out of work
    if (Clock::now() - last_run_end_ < std::chrono::milliseconds(params_.heartbeat_interval_ms))
      return;
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      const Slot& s = *slots_[i];
      if (s.state == State::kReady && s.pid > 0 && processStopped(s.pid))
        declareLost(static_cast<int>(i), LossCause::kHung,
                    "pid " + std::to_string(s.pid) + " stopped while idle");
    }
  }

  void spawn(int slot) {
    Slot& s = *slots_[slot];
    ++s.generation;
    std::vector<std::string> args = {
        coproc_path_,
        "--connect",
        "unix:" + s.socket_path,
        "--processor",
        s.processor,
        "--log-level",
        "warn",
        "--max-payload",
        std::to_string(static_cast<std::uint64_t>(params_.max_payload_mib) << 20),
        "--threads",
        std::to_string(params_.worker_threads)};
    if (params_.worker_address_space_mib > 0) {
      args.push_back("--max-address-space");
      args.push_back(std::to_string(params_.worker_address_space_mib));
    }
    if (params_.worker_cpu_seconds > 0) {
      args.push_back("--max-cpu");
      args.push_back(std::to_string(params_.worker_cpu_seconds));
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    std::string error;
    if (launcher_) {
      pid = launcher_(args, error);
    } else {
      const int rc =
          ::posix_spawn(&pid, coproc_path_.c_str(), nullptr, nullptr, argv.data(), environ);
      if (rc != 0) {
        pid = -1;
        error = std::string("posix_spawn failed: ") + std::strerror(rc);
      }
    }
    ++spawned_;
    s.state = State::kSpawning;
    if (pid <= 0) {
      spdlog::error("cannot start {}: {}", coproc_path_, error);
      s.pid = 0;
      asio::post(io_, [this, slot, gen = s.generation, error] {
        if (slots_[slot]->generation == gen) declareLost(slot, LossCause::kSpawnFailed, error);
      });
      return;
    }
    s.pid = pid;
    spdlog::debug("spawned worker {} ({}) pid {}", slot, s.processor, pid);
    s.spawn_timer.expires_after(std::chrono::milliseconds(params_.spawn_timeout_ms));
    s.spawn_timer.async_wait([this, slot, gen = s.generation](const boost::system::error_code& ec) {
      Slot& sl = *slots_[slot];
      if (ec || sl.generation != gen || sl.state != State::kSpawning) return;
      declareLost(slot, LossCause::kSpawnFailed, "no hello within spawn timeout");
    });
  }

  // A remote slot's counterpart of spawn(): resolve, connect, present the
  // token; the hello then makes it ready, as a spawned worker's does.
  void connectRemote(int slot) {
    Slot& s = *slots_[slot];
    ++s.generation;
    ++spawned_;
    s.state = State::kSpawning;
    s.remote_pid = 0;
    const std::uint64_t gen = s.generation;
    auto stale = [this, slot, gen] {
      const Slot& sl = *slots_[slot];
      return sl.generation != gen || sl.state != State::kSpawning;
    };
    auto sock = std::make_shared<tcp::socket>(io_);
    s.dialing = sock;
    resolver_.async_resolve(
        s.remote_host, std::to_string(s.remote_port),
        [this, slot, sock, stale](const boost::system::error_code& ec,
                                  const tcp::resolver::results_type& results) {
          if (stale()) return;
          if (ec)
            return declareLost(slot, LossCause::kSpawnFailed,
                               "cannot resolve " + slots_[slot]->endpoint + ": " + ec.message());
          asio::async_connect(
              *sock, results,
              [this, slot, sock, stale](const boost::system::error_code& ec2,
                                        const tcp::endpoint&) {
                if (stale()) return;
                Slot& sl = *slots_[slot];
                if (ec2)
                  return declareLost(slot, LossCause::kSpawnFailed,
                                     "cannot connect to " + sl.endpoint + ": " + ec2.message());
                sl.dialing.reset();
                setCloseOnExec(sock->native_handle());
                boost::system::error_code ignored;
                sock->set_option(tcp::no_delay(true), ignored);
                attachChannel(slot, coproc::makeSocketChannel(std::move(*sock), maxPayload()));
                sl.channel->send(coproc::MessageType::kAuth, 0,
                                 coproc::encode(coproc::Auth{sl.token}));
              });
        });
    s.spawn_timer.expires_after(std::chrono::milliseconds(params_.spawn_timeout_ms));
    s.spawn_timer.async_wait([this, slot, stale](const boost::system::error_code& ec) {
      if (ec || stale()) return;
      declareLost(slot, LossCause::kSpawnFailed, "no hello within spawn timeout");
    });
  }

  // Starts the slot's worker afresh: respawns a local one, reconnects to a
  // remote one.
  void restart(int slot) {
    if (slots_[slot]->remote)
      connectRemote(slot);
    else
      spawn(slot);
  }

  void acceptNext(int slot) {
    Slot& s = *slots_[slot];
    s.acceptor.async_accept(
        [this, slot](const boost::system::error_code& ec, stream_protocol::socket sock) {
          if (ec) return;  // acceptor closed at shutdown
          setCloseOnExec(sock.native_handle());
          attach(slot, std::move(sock));
          acceptNext(slot);
        });
  }

  void attach(int slot, stream_protocol::socket sock) {
    Slot& s = *slots_[slot];
    if (s.state != State::kSpawning) {
      spdlog::warn("unexpected connection on worker slot {}; closing it", slot);
      return;  // the socket closes as it goes out of scope
    }
    attachChannel(slot, coproc::makeSocketChannel(std::move(sock), maxPayload()));
  }

  std::uint32_t maxPayload() const {
    return static_cast<std::uint32_t>(params_.max_payload_mib) << 20;
  }

  void attachChannel(int slot, std::shared_ptr<coproc::Channel> ch) {
    Slot& s = *slots_[slot];
    if (wrap_) ch = wrap_(slot, ch);
    if (s.channel) s.channel->close();
    s.channel = ch;
    const std::uint64_t gen = s.generation;
    ch->start([this, slot, gen](coproc::Frame f) { onFrame(slot, gen, std::move(f)); },
              [this, slot, gen](coproc::CloseReason r, std::optional<coproc::FrameError> fe,
                                std::string d) { onClose(slot, gen, r, fe, d); });
  }

  void onFrame(int slot, std::uint64_t gen, coproc::Frame f) {
    Slot& s = *slots_[slot];
    if (s.generation != gen) return;
    try {
      switch (f.type) {
        case coproc::MessageType::kAuthResult: {
          if (!s.remote || s.state != State::kSpawning)
            return declareLost(slot, LossCause::kBadFrame, "unexpected auth-result from worker");
          const coproc::AuthResult r = coproc::decodeAuthResult(f.payload);
          if (!r.accepted)
            return declareLost(slot, LossCause::kSpawnFailed,
                               s.endpoint + " refused the master: " + r.reason);
          return;
        }
        case coproc::MessageType::kHello: {
          const coproc::Hello h = coproc::decodeHello(f.payload);
          if (s.remote) {
            if (h.protocol_version != coproc::kProtocolVersion || h.processor != s.processor)
              return declareLost(
                  slot, LossCause::kSpawnFailed,
                  s.endpoint + " is a " + h.processor + " worker speaking protocol " +
                      std::to_string(h.protocol_version) + "; the slot wants " + s.processor +
                      ", protocol " + std::to_string(coproc::kProtocolVersion));
            s.remote_pid = h.pid;
          } else if (h.pid != s.pid || h.protocol_version != coproc::kProtocolVersion) {
            spdlog::warn("worker slot {}: hello from pid {} (expected {}); dropping", slot, h.pid,
                         s.pid);
            return declareLost(slot, LossCause::kBadFrame, "hello from an unexpected process");
          }
          s.state = State::kReady;
          s.spawn_failures = 0;
          s.spawn_timer.cancel();
          spdlog::debug("worker {} ready: {} pid {}", slot, h.processor, h.pid);
          if (running_) {
            startHeartbeats(slot);
            dispatchNext(slot);
          }
          return;
        }
        case coproc::MessageType::kHeartbeatAck:
          if (coproc::decodeHeartbeat(f.payload).key == s.heartbeat_key)
            s.heartbeats_unanswered = 0;
          return;
        case coproc::MessageType::kResult:
          return onResult(slot, f.job_id, coproc::decodeResult(std::move(f.payload)));
        case coproc::MessageType::kReject:
          spdlog::warn("worker {} rejected our frames: {}", slot,
                       coproc::decodeReject(f.payload).reason);
          return;
        default:
          return declareLost(
              slot, LossCause::kBadFrame,
              "unexpected " + std::string(coproc::toString(f.type)) + " from worker");
      }
    } catch (const coproc::DecodeError& e) {
      declareLost(slot, LossCause::kBadFrame, std::string("malformed payload: ") + e.what());
    }
  }

  void onClose(int slot, std::uint64_t gen, coproc::CloseReason r,
               std::optional<coproc::FrameError> fe, const std::string& detail) {
    if (slots_[slot]->generation != gen) return;
    if (r == coproc::CloseReason::kLocal) return;
    if (r == coproc::CloseReason::kFrameError)
      declareLost(slot, LossCause::kBadFrame, fe ? std::string(coproc::toString(*fe)) : detail);
    else
      declareLost(slot, LossCause::kEof, detail);
  }

  void onResult(int slot, std::uint64_t job_id, coproc::ResultMessage r) {
    Slot& s = *slots_[slot];
    if (!s.current || job_id != s.dispatch_id) return;  // a stale answer
    const std::size_t j = *s.current;
    s.current.reset();
    s.deadline.cancel();
    JobOutcome& o = outcomes_[j];
    o.completed = true;
    o.host_ms = std::chrono::duration<double, std::milli>(Clock::now() - s.dispatched_at).count();
    o.result = std::move(r);
    --remaining_;
    dispatchNext(slot);
  }

  void dispatchNext(int slot) {
    Slot& s = *slots_[slot];
    if (!running_ || s.state != State::kReady || s.current || s.queue.empty()) return;
    const std::size_t j = s.queue.front();
    s.queue.pop_front();
    s.current = j;
    s.dispatch_id = ++next_dispatch_id_;
    s.dispatched_at = Clock::now();
    ++outcomes_[j].attempts;
    const JobRequest& req = jobs_[j];
    s.channel->sendParts(coproc::MessageType::kJob, s.dispatch_id, payloadOf(j));
    const auto budget =
        std::max<long>(params_.min_deadline_ms,
                       static_cast<long>(req.expected_host.count() * params_.deadline_margin));
    s.deadline.expires_after(std::chrono::milliseconds(budget));
    s.deadline.async_wait(
        [this, slot, id = s.dispatch_id, budget](const boost::system::error_code& ec) {
          Slot& sl = *slots_[slot];
          if (ec || !sl.current || sl.dispatch_id != id) return;
          declareLost(slot, LossCause::kDeadline,
                      "job overran its " + std::to_string(budget) + " ms deadline");
        });
  }

  // The encoded job message of job `j` (head, shared body, CRC), built once
  // and shared with every other job of this run that has the same body and
  // kind — the replicas of one job — and with re-dispatches after a loss.
  const coproc::MessageParts& payloadOf(std::size_t j) {
    if (!payloads_[j]) {
      const JobRequest& req = jobs_[j];
      for (std::size_t i = 0; i < jobs_.size() && !payloads_[j]; ++i)
        if (i != j && payloads_[i] && jobs_[i].kind == req.kind &&
            jobs_[i].body.shared() == req.body.shared())
          payloads_[j] = payloads_[i];
      if (!payloads_[j])
        payloads_[j] = std::make_shared<const coproc::MessageParts>(
            coproc::jobParts(static_cast<std::uint16_t>(req.kind), req.body.shared()));
    }
    return *payloads_[j];
  }

  void startHeartbeats(int slot) {
    Slot& s = *slots_[slot];
    s.heartbeats_unanswered = 0;
    armHeartbeat(slot, s.generation);
  }

  void armHeartbeat(int slot, std::uint64_t gen) {
    Slot& s = *slots_[slot];
    s.heartbeat.expires_after(std::chrono::milliseconds(params_.heartbeat_interval_ms));
    s.heartbeat.async_wait([this, slot, gen](const boost::system::error_code& ec) {
      Slot& sl = *slots_[slot];
      if (ec || !running_ || sl.generation != gen || sl.state != State::kReady) return;
      if (hang_check_ && sl.pid > 0 && hang_check_(slot, sl.pid))
        return declareLost(slot, LossCause::kHung, "its fault injector reports it hung");
      if (sl.heartbeats_unanswered >= params_.heartbeat_misses)
        return declareLost(slot, LossCause::kHung,
                           std::to_string(sl.heartbeats_unanswered) + " heartbeats unanswered");
      ++sl.heartbeats_unanswered;
      sl.channel->send(coproc::MessageType::kHeartbeat, 0,
                       coproc::encode(coproc::Heartbeat{++sl.heartbeat_key}));
      armHeartbeat(slot, gen);
    });
  }

  // A worker is gone (or must go): kill and reap it, record the loss against
  // the job it held, re-queue that job if attempts remain, and respawn.
  void declareLost(int slot, LossCause cause, const std::string& detail, pid_t reaped = 0) {
    Slot& s = *slots_[slot];
    if (stopping_ || s.state == State::kDead || s.state == State::kFailed) return;
    const bool was_spawning = s.state == State::kSpawning;
    const pid_t who = reaped > 0 ? reaped : s.pid;
    LossEvent ev{slot, who, cause, detail};
    if (s.remote)
      spdlog::warn("worker {} ({} at {}, remote pid {}) lost: {} ({})", slot, s.processor,
                   s.endpoint, s.remote_pid, toString(cause), detail);
    else
      spdlog::warn("worker {} ({}) pid {} lost: {} ({})", slot, s.processor, who, toString(cause),
                   detail);
    losses_.push_back(ev);
    s.state = State::kDead;
    ++s.generation;
    s.heartbeat.cancel();
    s.deadline.cancel();
    s.spawn_timer.cancel();
    if (s.channel) s.channel->close();
    s.channel.reset();
    if (s.dialing) {  // a connection still being made: abandon it
      boost::system::error_code ignored;
      s.dialing->close(ignored);
      s.dialing.reset();
    }
    if (s.pid > 0) {
      ::kill(s.pid, SIGKILL);
      int st = 0;
      if (::waitpid(s.pid, &st, WNOHANG) != s.pid) zombies_.push_back(s.pid);
      s.pid = 0;
    }
    // The job in flight (or the next one, if the worker never came up).
    std::optional<std::size_t> job = s.current;
    s.current.reset();
    if (!job && was_spawning && running_ && !s.queue.empty()) {
      job = s.queue.front();
      s.queue.pop_front();
      ++outcomes_[*job].attempts;  // the attempt went to a worker that never started
    }
    if (job) {
      JobOutcome& o = outcomes_[*job];
      o.losses.push_back(ev);
      if (o.attempts < params_.max_attempts) {
        s.queue.push_front(*job);
      } else {
        spdlog::error("job {} lost after {} attempts", *job, o.attempts);
        --remaining_;
      }
    }
    if (was_spawning) ++s.spawn_failures;
    if (s.spawn_failures >= kMaxConsecutiveSpawnFailures) {
      spdlog::error("worker slot {} ({}): giving up after {} failed starts", slot, s.processor,
                    s.spawn_failures);
      s.state = State::kFailed;
      failQueued(slot);
      return;
    }
    restart(slot);
  }

  void failQueued(int slot) {
    Slot& s = *slots_[slot];
    if (!running_) return;
    for (const std::size_t j : s.queue) {
      outcomes_[j].losses.push_back({slot, 0, LossCause::kSpawnFailed, "worker slot gave up"});
      --remaining_;
    }
    s.queue.clear();
  }

  bool anySpawning() const {
    for (const auto& s : slots_)
      if (s->state == State::kSpawning) return true;
    return false;
  }

  void shutdownAll() {
    running_ = false;
    stopping_ = true;
    for (auto& s : slots_) {
      s->heartbeat.cancel();
      s->deadline.cancel();
      s->spawn_timer.cancel();
      if (s->channel && s->channel->isOpen()) {
        s->channel->send(coproc::MessageType::kShutdown, 0, {});
        s->channel->closeAfterFlush();
      }
    }
    // Give workers a moment to exit on their own (and remote ones their
    // shutdown frame), then make sure.
    const auto until = Clock::now() + std::chrono::seconds(2);
    auto alive = [&] {
      for (auto& s : slots_) {
        if (s->pid <= 0) continue;
        int st = 0;
        if (::waitpid(s->pid, &st, WNOHANG) == s->pid) s->pid = 0;
      }
      for (auto& s : slots_)
        if (s->pid > 0 || (s->remote && s->channel && s->channel->isOpen())) return true;
      return false;
    };
    while (alive() && Clock::now() < until) {
      io_.run_for(std::chrono::milliseconds(20));
    }
    for (auto& s : slots_) {
      if (s->pid > 0) {
        ::kill(s->pid, SIGKILL);
        ::waitpid(s->pid, nullptr, 0);
        s->pid = 0;
      }
      boost::system::error_code ignored;
      s->acceptor.close(ignored);
      if (s->channel) s->channel->close();
    }
    for (const pid_t z : zombies_) ::waitpid(z, nullptr, 0);
    zombies_.clear();
    sigchld_.cancel();
    if (!rundir_.empty()) {
      std::error_code ec;
      std::filesystem::remove_all(rundir_, ec);
    }
  }

  asio::io_context io_;
  std::string coproc_path_;
  SupervisionParams params_;
  ChannelWrap wrap_;
  HangCheck hang_check_;
  asio::signal_set sigchld_;
  WorkerLauncher launcher_;  // empty: posix_spawn
  tcp::resolver resolver_;
  std::string rundir_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<pid_t> zombies_;
  std::vector<JobRequest> jobs_;
  std::vector<std::shared_ptr<const coproc::MessageParts>> payloads_;  // by job, built lazily
  std::vector<JobOutcome> outcomes_;
  std::size_t remaining_ = 0;
  bool running_ = false;
  bool stopping_ = false;  // shutting down: exits are expected, nothing respawns
  std::uint64_t next_dispatch_id_ = 0;
  Clock::time_point last_run_end_{};  // the epoch before the first run
  int spawned_ = 0;
  std::vector<LossEvent> losses_;
};

WorkerPool::WorkerPool(std::string coproc_path, std::vector<std::string> processors,
                       SupervisionParams params, ChannelWrap wrap)
    : impl_(std::make_unique<Impl>(std::move(coproc_path), std::move(processors), params,
                                   std::move(wrap))) {}
WorkerPool::~WorkerPool() = default;
void WorkerPool::setRemote(int slot, const std::string& endpoint, std::string token) {
  impl_->setRemote(slot, endpoint, std::move(token));
}
void WorkerPool::start() { impl_->start(); }
std::vector<JobOutcome> WorkerPool::run(std::vector<JobRequest> jobs) {
  return impl_->run(std::move(jobs));
}
void WorkerPool::restartWorker(int slot) { impl_->restartWorker(slot); }
void WorkerPool::setLauncher(WorkerLauncher launcher) { impl_->setLauncher(std::move(launcher)); }
void WorkerPool::setHangCheck(HangCheck check) { impl_->setHangCheck(std::move(check)); }
int WorkerPool::size() const { return impl_->size(); }
pid_t WorkerPool::pid(int slot) const { return impl_->pid(slot); }
std::int64_t WorkerPool::remotePid(int slot) const { return impl_->remotePid(slot); }
std::string WorkerPool::endpoint(int slot) const { return impl_->endpoint(slot); }
const std::string& WorkerPool::processor(int slot) const { return impl_->processor(slot); }
const std::string& WorkerPool::runtimeDir() const { return impl_->runtimeDir(); }
int WorkerPool::spawned() const { return impl_->spawned(); }
const std::vector<LossEvent>& WorkerPool::losses() const { return impl_->losses(); }

std::string programBesideThis(const std::string& name, const char* env) {
  if (const char* set = std::getenv(env); set && *set) return set;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return name;
  return (exe.parent_path() / name).string();
}

std::string defaultCoprocPath() { return programBesideThis("ftsim-coproc", "FTSIM_COPROC"); }

}  // namespace ftsim::rh_proc
