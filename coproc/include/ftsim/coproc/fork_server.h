// A fork server ("zygote") for co-processor workers: one worker process
// that never serves a master itself, but holds a warmed-up state and forks
// workers from it on request.
//
// Why: a fault campaign replaces a worker after most upsets that may stay
// behind in it (its kept state, a register, a crash, a hang). An exec of the
// worker plus the warm-up job that puts its caches where a golden-run
// worker's stood costs about 100 ms; a fork of a warmed process costs about
// a millisecond, and every fork starts from exactly the same memory image
// (the zygote allocates nothing between forks, and address-space
// randomisation is off in the fault-injection worker), so a trial never
// depends on which trials ran before it.
//
// The master (ForkServer) spawns the executable with `--fork-server FD` and
// talks to it over a socket pair: warm-up jobs first, run by the zygote on
// its one thread through the same executeJob (and stage probes) a worker
// uses, then fork requests carrying a worker's command line. Each worker is
// double-forked: the intermediate child exits at once, so the worker is
// re-parented to the master — which must be a child subreaper
// (PR_SET_CHILD_SUBREAPER; ForkServer makes it one) — and is then the
// master's own child like a spawned one: the pool waits for it, signals it
// and traces it as before. The worker waits until it is the master's child
// before it arms its parent-death signal (armed earlier, the intermediate
// child's exit would deliver it) and connects.
//
// Wire: each message is a little-endian u64 length and that many bytes
// (codec.h). Requests: u8 op; kWarm: u16 kind, bytes body; kFork: i64
// master pid, u32 count, that many strings (argv, argv[0] the program).
// Replies: bool ok, i64 pid (kFork; 0 for kWarm), string error.
//
// Threading: the zygote is single-threaded by construction (a fork copies
// only the calling thread); a ForkServer is used from one thread.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ftsim/base/stage_probe.h"
#include "ftsim/coproc/codec.h"

namespace ftsim::coproc {

/// Runs a forked worker from its command line (argv[0] the program) and
/// returns its exit code.
using ForkedWorkerMain = std::function<int(const std::vector<std::string>& argv)>;

/// The zygote's loop on `fd` until the master closes it (returns 0) or
/// sends a malformed request (returns kWorkerExitProtocol). Warm-up jobs run
/// with `probes`. In a forked worker it does not return: the worker runs
/// `worker` and exits with its code.
int runForkServer(int fd, const StageProbes& probes, const ForkedWorkerMain& worker);

/// The master's side: a zygote of `executable` (ftsim-coproc or
/// ftsim-coproc-fi), spawned at construction. Makes this process a child
/// subreaper. Throws std::runtime_error when the zygote cannot be started.
class ForkServer {
 public:
  explicit ForkServer(const std::string& executable);
  ~ForkServer();  // closes the socket (the zygote exits) and reaps the zygote
  ForkServer(const ForkServer&) = delete;
  ForkServer& operator=(const ForkServer&) = delete;

  /// Runs a warm-up job in the zygote, before the first fork. Throws
  /// std::runtime_error when the zygote is lost or the job fails.
  void warm(std::uint16_t kind, const Bytes& body);

  /// Forks a worker that runs `argv` (argv[0] the executable, ignored: it
  /// is the zygote's); returns its pid — this process's child — or -1 with
  /// `error` set.
  pid_t fork(const std::vector<std::string>& argv, std::string& error);

  /// The zygote's pid.
  pid_t pid() const { return pid_; }
  /// Workers forked so far.
  int forks() const { return forks_; }

 private:
  bool exchange(const Bytes& request, bool& ok, std::int64_t& pid, std::string& error);

  std::string executable_;
  pid_t pid_ = -1;
  int fd_ = -1;
  int forks_ = 0;
};

}  // namespace ftsim::coproc
