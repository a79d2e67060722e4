#include "ftsim/coproc/worker.h"

#include <pthread.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <thread>

#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/coproc/channel.h"
#include "ftsim/coproc/jobs.h"
#include "ftsim/coproc/persistent_state.h"

namespace ftsim::coproc {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;

// Jobs accepted and not yet finished, over every connection of the process.
std::atomic<int> g_jobs_running{0};
using asio::local::stream_protocol;

// [ns] CLOCK_MONOTONIC: the clock a ptrace injector on the same host reads.
std::int64_t monotonicNs() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

// The channel of a new connection, wrapped when the options say so.
std::shared_ptr<Channel> workerChannel(std::shared_ptr<Channel> ch, const WorkerOptions& opt) {
  return opt.wrap_channel ? opt.wrap_channel(std::move(ch)) : ch;
}

// Compares without an early exit, so timing does not reveal the token.
bool sameToken(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// One master connection: hello, heartbeats, one job at a time.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(asio::io_context& io, asio::io_context& jobs, std::shared_ptr<Channel> channel,
          const WorkerOptions& opt, bool needs_auth, std::string peer)
      : io_(io),
        jobs_(jobs),
        channel_(std::move(channel)),
        opt_(opt),
        authenticated_(!needs_auth),
        peer_(std::move(peer)),
        auth_timer_(io) {}

  /// Runs until the connection closes; then calls `done` with an exit code.
  void start(std::function<void(int)> done) {
    done_ = std::move(done);
    auto self = shared_from_this();
    channel_->start([self](Frame f) { self->onFrame(std::move(f)); },
                    [self](CloseReason r, std::optional<FrameError> fe, std::string detail) {
                      self->onClose(r, fe, detail);
                    });
    if (authenticated_) {
      sendHello();
    } else {
      auth_timer_.expires_after(std::chrono::milliseconds(opt_.auth_timeout_ms));
      auth_timer_.async_wait([self](const boost::system::error_code& ec) {
        if (ec || self->authenticated_) return;
        spdlog::warn("refused peer {}: no token within {} ms", self->peer_,
                     self->opt_.auth_timeout_ms);
        self->channel_->close();
      });
    }
  }

 private:
  void sendHello() {
    channel_->send(
        MessageType::kHello, 0,
        encode(Hello{kProtocolVersion, opt_.processor, static_cast<std::int64_t>(::getpid())}));
  }

  void refuse(const std::string& why) {
    spdlog::warn("refused peer {}: {}", peer_, why);
    channel_->send(MessageType::kAuthResult, 0, encode(AuthResult{false, why}));
    channel_->closeAfterFlush();
  }

  void onFrame(Frame f) {
    try {
      handle(f);
    } catch (const DecodeError& e) {
      spdlog::error("malformed {} payload from {}: {}", toString(f.type), peer_, e.what());
      channel_->send(MessageType::kReject, 0,
                     encode(Reject{std::string("malformed payload: ") + e.what()}));
      exit_code_ = kWorkerExitProtocol;
      channel_->closeAfterFlush();
    }
  }

  // May take f.payload (a job keeps its frame's bytes while it runs).
  void handle(Frame& f) {
    if (!authenticated_) {
      if (f.type != MessageType::kAuth) return refuse("first message was not auth");
      if (!sameToken(decodeAuth(f.payload).token, opt_.token)) return refuse("wrong token");
      authenticated_ = true;
      auth_timer_.cancel();
      spdlog::info("accepted master {}", peer_);
      channel_->send(MessageType::kAuthResult, 0, encode(AuthResult{true, ""}));
      sendHello();
      return;
    }
    switch (f.type) {
      case MessageType::kHeartbeat:
        // Answered from the I/O thread, even while a job runs.
        channel_->send(MessageType::kHeartbeatAck, f.job_id,
                       encode(Heartbeat{decodeHeartbeat(f.payload).key}));
        return;
      case MessageType::kJob: {
        const JobView v = decodeJobView(f.payload);  // checks the message; body is a view
        return startJob(f.job_id, v.kind, v.body, std::move(f.payload));
      }
      case MessageType::kStateRequest:
        channel_->send(MessageType::kStateReport, f.job_id, encode(jobPersistentState().report()));
        return;
      case MessageType::kShutdown:
        spdlog::debug("shutdown requested");
        shutdown_requested_ = true;
        channel_->closeAfterFlush();
        return;
      default:
        spdlog::error("unexpected {} message from {}", toString(f.type), peer_);
        channel_->send(MessageType::kReject, 0, encode(Reject{"unexpected message"}));
        exit_code_ = kWorkerExitProtocol;
        channel_->closeAfterFlush();
    }
  }

  // `body` points into `payload`, which the job owns until it has run (no
  // copy of the job body). The result goes back as parts: its body is moved,
  // not copied, into the frame being written.
  void startJob(std::uint64_t job_id, std::uint16_t kind, std::span<const std::uint8_t> body,
                Bytes payload) {
    // Busy also while a job of an earlier connection still runs (a master
    // that gave up on it and reconnected): the job thread runs one at a time.
    if (busy_ || g_jobs_running.load() > 0) {
      channel_->send(
          MessageType::kResult, job_id,
          encode(ResultMessage{kind, JobStatus::kRejected, "busy: one job at a time", {}}));
      return;
    }
    busy_ = true;
    ++g_jobs_running;  // counted from acceptance: a job queued counts as running
    auto self = shared_from_this();
    asio::post(jobs_, [self, job_id, kind, body, payload = std::move(payload)]() mutable {
      JobExecution ex;
      ex.tid = static_cast<std::int64_t>(::gettid());
      ex.start_ns = monotonicNs();
      if (self->opt_.report_job_start)
        asio::post(self->io_, [self, job_id, started = JobStarted{ex.tid, ex.start_ns}] {
          if (self->channel_->isOpen())
            self->channel_->send(MessageType::kJobStarted, job_id, encode(started));
        });
      ResultMessage r = executeJob(kind, body, self->opt_.probes);
      ex.end_ns = monotonicNs();
      r.execution = ex;
      // The job's bytes are released here, on the job thread, as in-process.
      Bytes().swap(payload);
      // Encoded (head, CRC) on the job thread, which is otherwise idle now.
      auto parts = std::make_shared<const MessageParts>(resultParts(std::move(r)));
      --g_jobs_running;
      asio::post(self->io_, [self, job_id, parts = std::move(parts)] {
        self->busy_ = false;
        if (self->channel_->isOpen())
          self->channel_->sendParts(MessageType::kResult, job_id, *parts);
      });
    });
  }

  void onClose(CloseReason r, std::optional<FrameError> fe, const std::string& detail) {
    auth_timer_.cancel();
    int code = exit_code_;
    if (r == CloseReason::kFrameError) {
      spdlog::error("dropping connection to {}: {}", peer_, fe ? toString(*fe) : "bad frame");
      code = kWorkerExitProtocol;
    } else if (r == CloseReason::kIoError) {
      spdlog::error("connection to {} failed: {}", peer_, detail);
      code = kWorkerExitIoError;
    } else {
      spdlog::debug("connection to {} closed ({})", peer_,
                    shutdown_requested_ ? "shutdown" : detail);
    }
    if (done_) {
      auto d = std::move(done_);
      done_ = nullptr;
      d(code);
    }
  }

  asio::io_context& io_;
  asio::io_context& jobs_;
  std::shared_ptr<Channel> channel_;
  const WorkerOptions& opt_;
  bool authenticated_;
  std::string peer_;
  asio::steady_timer auth_timer_;
  bool busy_ = false;
  bool shutdown_requested_ = false;
  int exit_code_ = kWorkerExitOk;
  std::function<void(int)> done_;
};

class TcpServer {
 public:
  TcpServer(asio::io_context& io, asio::io_context& jobs, const WorkerOptions& opt)
      : io_(io),
        jobs_(jobs),
        opt_(opt),
        acceptor_(io, tcp::endpoint(asio::ip::make_address(opt.tcp_host), opt.tcp_port)) {
    // The port line is how a launcher learns an ephemeral port.
    std::printf("ftsim-coproc listening on tcp://%s:%u\n", opt.tcp_host.c_str(),
                static_cast<unsigned>(acceptor_.local_endpoint().port()));
    std::fflush(stdout);
  }

  void acceptNext() {
    acceptor_.async_accept([this](const boost::system::error_code& ec, tcp::socket s) {
      if (ec) {
        spdlog::error("accept failed: {}", ec.message());
        exit_code_ = kWorkerExitIoError;
        io_.stop();
        return;
      }
      boost::system::error_code ep_ec;
      const auto ep = s.remote_endpoint(ep_ec);
      const std::string peer =
          ep_ec ? "?" : ep.address().to_string() + ":" + std::to_string(ep.port());
      auto session = std::make_shared<Session>(
          io_, jobs_, workerChannel(makeSocketChannel(std::move(s), opt_.max_payload), opt_), opt_,
          true, peer);
      session->start([this](int) {
        if (opt_.serve_forever)
          acceptNext();
        else
          io_.stop();
      });
    });
  }

  int exitCode() const { return exit_code_; }

 private:
  asio::io_context& io_;
  asio::io_context& jobs_;
  const WorkerOptions& opt_;
  tcp::acceptor acceptor_;
  int exit_code_ = kWorkerExitOk;
};

}  // namespace

std::optional<TcpEndpoint> parseTcpEndpoint(const std::string& text) {
  const auto colon = text.rfind(':');
  if (text.rfind("tcp://", 0) != 0 || colon == std::string::npos || colon <= 6) return std::nullopt;
  const std::string port = text.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  const long n = std::stol(port);
  if (n > 65535) return std::nullopt;
  std::string host = text.substr(6, colon - 6);
  if (host.front() == '[') {  // an IPv6 literal, tcp://[::1]:7400
    if (host.size() < 3 || host.back() != ']') return std::nullopt;
    host = host.substr(1, host.size() - 2);
  }
  return TcpEndpoint{host, static_cast<std::uint16_t>(n)};
}

std::string readTokenFile(const std::string& path) {
  std::string token = readFile(path);
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r')) token.pop_back();
  if (token.empty())
    throw InputError("token file " + path + " is empty; expected the shared token");
  return token;
}

int runWorker(const WorkerOptions& opt) {
  // 0: OpenCV's default (a thread per core); N: N threads (1 runs loops inline).
  cv::setNumThreads(opt.threads == 0 ? -1 : opt.threads);
  asio::io_context io;
  asio::io_context jobs;
  auto job_guard = asio::make_work_guard(jobs);
  std::thread job_thread([&jobs] { jobs.run(); });
  ::pthread_setname_np(job_thread.native_handle(), "ftsim-job");  // how a ptrace injector finds it
  int code = kWorkerExitOk;
  try {
    if (opt.mode == WorkerOptions::Mode::kConnectUnix) {
      // Spawned by a master: go with it. A worker a fault stopped (SIGSTOP)
      // never sees its connection close; SIGKILL reaches it anyway.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      stream_protocol::socket s(io);
      s.connect(stream_protocol::endpoint(opt.unix_path));
      auto session = std::make_shared<Session>(
          io, jobs, workerChannel(makeSocketChannel(std::move(s), opt.max_payload), opt), opt,
          false, "unix:" + opt.unix_path);
      session->start([&](int c) {
        code = c;
        io.stop();
      });
      io.run();
    } else {
      TcpServer server(io, jobs, opt);
      server.acceptNext();
      io.run();
      code = server.exitCode();
    }
  } catch (const boost::system::system_error& e) {
    spdlog::error("worker: {}", e.what());
    code = kWorkerExitIoError;
  }
  job_guard.reset();
  jobs.stop();
  // A job still running is abandoned with the process (the caller exits
  // without waiting for it); otherwise the job thread ends now.
  if (g_jobs_running.load() == 0)
    job_thread.join();
  else
    job_thread.detach();
  return code;
}

}  // namespace ftsim::coproc
