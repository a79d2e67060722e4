// The co-processor worker: the process `ftsim-coproc` runs.
//
// A worker stands for one commercial co-processor. It either connects to its
// master over a Unix-domain socket (spawned by the master) or listens on TCP
// for a master on another host, which must first present the shared token;
// a peer without it is refused and logged. After the hello (protocol
// version, processor model, pid) it answers keyed heartbeats at once, runs
// one job at a time on a separate job thread (so heartbeats keep flowing
// while a job runs), and exits cleanly on shutdown or EOF.
//
// Every result carries the job thread's Linux tid and the job's start and
// end instants (CLOCK_MONOTONIC, host time, informational: for a ptrace
// injector that needs the thread and the instant); with report_job_start
// the worker also sends kJobStarted when the job thread begins a job. On a
// kStateRequest it answers kStateReport: the persistent state it keeps
// between jobs (persistent_state.h), digested on the I/O thread.
//
// Seams for fault injection, all empty by default: `probes` reach the stage
// boundaries of every job; `wrap_channel` wraps each master connection's
// channel (as the master's pool does with its ChannelWrap).
//
// Threading: one I/O thread (Asio) and one job thread inside the process;
// a job's OpenCV loops use `threads` threads (default 1: the worker stands
// for one processor, and on a shared host several workers with a thread per
// core each would oversubscribe it).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "ftsim/base/stage_probe.h"
#include "ftsim/coproc/frame.h"

namespace ftsim::coproc {

class Channel;

/// Wraps a connection's channel (e.g. in a ChannelWrapper subclass) before
/// the worker uses it.
using WorkerChannelWrap = std::function<std::shared_ptr<Channel>(std::shared_ptr<Channel>)>;

struct WorkerOptions {
  enum class Mode { kConnectUnix, kListenTcp };
  Mode mode = Mode::kConnectUnix;
  std::string unix_path;               ///< kConnectUnix: the master's socket
  std::string tcp_host = "127.0.0.1";  ///< kListenTcp: address to listen on (loopback by default)
  std::uint16_t tcp_port = 0;          ///< kListenTcp: port; 0 picks a free one (printed)
  std::string token;                   ///< kListenTcp: the shared secret a master must send
  bool serve_forever = true;           ///< kListenTcp: accept a new master after one leaves
  std::string processor = "host";      ///< processor model this worker stands for
  std::uint32_t max_payload = kDefaultMaxPayload;  ///< [bytes] frame payload cap
  std::uint32_t auth_timeout_ms = 5000;            ///< [ms] for a TCP peer to authenticate
  int threads = 1;  ///< OpenCV threads of a job (one co-processor is one processor); 0 = all cores
  /// Send kJobStarted when the job thread begins a job. Off by default: a
  /// master that does not expect the message drops the worker.
  bool report_job_start = false;
  StageProbes probes;              ///< called on the job thread in every job; none by default
  WorkerChannelWrap wrap_channel;  ///< applied to every master connection; none by default
};

/// Exit codes of a worker.
constexpr int kWorkerExitOk = 0;        ///< shutdown requested or master closed
constexpr int kWorkerExitIoError = 1;   ///< connection failed
constexpr int kWorkerExitUsage = 2;     ///< bad command line
constexpr int kWorkerExitProtocol = 3;  ///< the master sent a bad frame

/// Runs the worker until it should exit; returns the exit code.
int runWorker(const WorkerOptions& options);

/// A TCP address written tcp://HOST:PORT (HOST a name, an IPv4 address or
/// an IPv6 one in brackets, tcp://[::1]:7400).
struct TcpEndpoint {
  std::string host;
  std::uint16_t port = 0;
};

/// Parses tcp://HOST:PORT (PORT 0..65535); nullopt when malformed.
std::optional<TcpEndpoint> parseTcpEndpoint(const std::string& text);

/// The shared token in `path` (trailing newlines dropped). Throws
/// ftsim::InputError naming the file when it cannot be read or is empty.
std::string readTokenFile(const std::string& path);

}  // namespace ftsim::coproc
