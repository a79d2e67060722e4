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
// Threading: one I/O thread (Asio) and one job thread inside the process;
// a job's OpenCV loops use `threads` threads (default 1: the worker stands
// for one processor, and on a shared host several workers with a thread per
// core each would oversubscribe it).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "ftsim/coproc/frame.h"

namespace ftsim::coproc {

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
