// The master's co-processor workers: real `ftsim-coproc` processes it spawns,
// supervises and feeds with jobs.
//
// The pool makes a private runtime directory (mode 0700, under
// XDG_RUNTIME_DIR when set and usable, else TMPDIR, else /tmp) holding the
// Unix socket the workers connect to, spawns one worker per configured slot and
// matches each hello (by pid) to its slot. While jobs run it supervises every
// worker — EOF on its connection, the child's exit (SIGCHLD), keyed
// heartbeats that go unanswered, a per-job deadline of expected host time ×
// margin — and on any of these kills the worker if needed, reaps it, spawns a
// replacement in the same slot and re-dispatches the job it held (bounded
// attempts). Between run() calls nothing watches the workers; run() first
// reaps workers that exited, handles EOFs that arrived, and (after at least
// a heartbeat interval of idleness) declares stopped workers hung, so a
// worker lost while idle is replaced before any job is dispatched to it.
// Every loss is recorded as data, never thrown.
//
// A slot may instead be a remote co-processor (hardware in the loop): a
// worker already listening on TCP (`ftsim-coproc --listen tcp://HOST:PORT
// --token-file F`, run with its default of serving master after master).
// The pool connects, presents the token, checks the hello names the slot's
// processor, and supervises it the same way; on a loss it closes the
// connection and connects again instead of killing and respawning.
//
// Jobs for the same slot run one after another (a worker runs one job at a
// time); jobs for different slots run in parallel. run() drives an Asio event
// loop on the calling thread until every job has an outcome — timers and
// socket events, no busy waiting.
//
// Single-threaded: use a pool from one thread.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/coproc/channel.h"
#include "ftsim/coproc/jobs.h"

namespace ftsim::rh_proc {

/// How the master supervises its workers.
struct SupervisionParams {
  int heartbeat_interval_ms = 250;  ///< [ms] between keyed pings, > 0
  /// Unanswered pings before a worker counts as hung, >= 1. A host-side
  /// safety net only (5 s by default, as generous as the job deadline's
  /// floor): modelled hangs are decided by the mission clock's watchdog.
  int heartbeat_misses = 20;
  double deadline_margin = 10.0;     ///< job deadline = expected host time × this, >= 1
  int min_deadline_ms = 10000;       ///< [ms] floor of a job deadline (host safety net), > 0
  int spawn_timeout_ms = 15000;      ///< [ms] for a spawned worker to say hello, > 0
  int max_attempts = 3;              ///< dispatches of one job before it is lost, >= 1
  int max_payload_mib = 64;          ///< [MiB] frame payload cap, in [1, 1024]
  int worker_address_space_mib = 0;  ///< [MiB] worker address-space limit; 0 = none
  int worker_cpu_seconds = 0;        ///< [s] worker CPU-time limit; 0 = none
  int worker_threads = 1;            ///< OpenCV threads per worker; 0 = one per core

  template <class V>
  void visit(V& v) {
    v("heartbeat-interval", heartbeat_interval_ms, "ms", "time between keyed heartbeats; > 0");
    v("heartbeat-misses", heartbeat_misses, "",
      "unanswered heartbeats before a worker is hung; >= 1");
    v("deadline-margin", deadline_margin, "", "job deadline = expected host time x margin; >= 1");
    v("min-deadline", min_deadline_ms, "ms", "floor of a job deadline; > 0");
    v("spawn-timeout", spawn_timeout_ms, "ms", "time for a spawned worker to say hello; > 0");
    v("max-attempts", max_attempts, "", "dispatches of one job before it counts as lost; >= 1");
    v("max-payload", max_payload_mib, "MiB", "largest frame payload; 1..1024");
    v("worker-address-space", worker_address_space_mib, "MiB",
      "worker address-space limit; 0 = none");
    v("worker-cpu", worker_cpu_seconds, "s", "worker CPU-time limit; 0 = none");
    v("worker-threads", worker_threads, "",
      "OpenCV threads per worker (a co-processor is one processor); 0 = one per core");
  }
  ParamCheck validate() const;
};

/// Why a worker was lost while it held (or waited for) a job.
enum class LossCause : std::uint8_t {
  kExited,       ///< the child process exited or was killed
  kEof,          ///< its connection closed
  kHung,         ///< heartbeats went unanswered
  kDeadline,     ///< the job overran its deadline
  kBadFrame,     ///< it sent a frame that failed the checks
  kSpawnFailed,  ///< a replacement could not be started (or reached) or never said hello
};

std::string_view toString(LossCause c);

struct LossEvent {
  int slot = 0;
  pid_t pid = 0;  ///< the spawned worker's pid; 0 for a remote slot
  LossCause cause = LossCause::kEof;
  std::string detail;
};

/// An immutable job body, shared by every request (replica) that carries it:
/// built once from a Bytes, never copied per request or per dispatch.
class JobBody {
 public:
  JobBody() : p_(std::make_shared<const coproc::Bytes>()) {}
  JobBody(coproc::Bytes b)  // NOLINT(google-explicit-constructor): a body is its bytes
      : p_(std::make_shared<const coproc::Bytes>(std::move(b))) {}
  explicit JobBody(std::shared_ptr<const coproc::Bytes> p)
      : p_(p ? std::move(p) : std::make_shared<const coproc::Bytes>()) {}
  const coproc::Bytes& bytes() const { return *p_; }
  const std::shared_ptr<const coproc::Bytes>& shared() const { return p_; }

 private:
  std::shared_ptr<const coproc::Bytes> p_;
};

struct JobRequest {
  int slot = 0;  ///< which worker runs it
  coproc::JobKind kind = coproc::JobKind::kEcho;
  JobBody body;  ///< requests for the same job (replicas) share one body
  std::chrono::milliseconds expected_host{0};  ///< expected host time; sets the deadline
};

struct JobOutcome {
  bool completed = false;  ///< a result came back (status may still be non-ok)
  coproc::ResultMessage result;
  int attempts = 0;               ///< dispatches made
  double host_ms = 0;             ///< [ms] host time from the last dispatch to its result
  std::vector<LossEvent> losses;  ///< workers lost while holding this job
};

/// Asked at every heartbeat while a spawned worker holds a job: true
/// declares it hung now (LossCause::kHung). A fault injector that stopped or
/// spun the worker itself knows without waiting for missed heartbeats or the
/// job's host deadline; either way the modelled hang is the mission clock's.
using HangCheck = std::function<bool(int slot, pid_t pid)>;

/// Starts a local worker from its command line (args[0] the executable) and
/// returns its pid, or -1 with `error` set. The process must be a child of
/// this one: the pool waits for it and signals it. The default is
/// posix_spawn; a fault campaign forks warmed workers from a fork server
/// (coproc/fork_server.h) instead.
using WorkerLauncher =
    std::function<pid_t(const std::vector<std::string>& args, std::string& error)>;

/// Wraps a worker's channel on the master side (fault injection seam).
using ChannelWrap =
    std::function<std::shared_ptr<coproc::Channel>(int slot, std::shared_ptr<coproc::Channel>)>;

class WorkerPool {
 public:
  /// `coproc_path` is the ftsim-coproc executable; `processors` names the
  /// processor model of each slot.
  WorkerPool(std::string coproc_path, std::vector<std::string> processors,
             SupervisionParams params = {}, ChannelWrap wrap = nullptr);
  ~WorkerPool();  // shuts every worker down and removes the runtime directory
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Makes `slot` a remote co-processor: the worker listening at
  /// `endpoint` (tcp://HOST:PORT), authenticated with `token`. Call before
  /// start(). Throws ftsim::InputError on a malformed endpoint or an empty
  /// token.
  void setRemote(int slot, const std::string& endpoint, std::string token);

  /// Spawns (or connects to) every worker and waits for their hellos.
  /// Throws std::runtime_error if a worker cannot be started at all.
  void start();

  /// Runs the jobs (same-slot jobs in order) and returns one outcome per job.
  /// Requests that share a body and kind (replicas of one job) share one
  /// encoded job payload and its CRC-32C: each dispatch writes only its own
  /// frame header and then the shared bytes.
  std::vector<JobOutcome> run(std::vector<JobRequest> jobs);

  /// Replaces the slot's worker with a fresh process (or a fresh connection
  /// to a remote one) and waits for its hello: the master's scrub for an
  /// upset that persists inside a worker. Not a loss. Call between run()s.
  void restartWorker(int slot);

  /// Starts local workers with `launcher` instead of posix_spawn. Call
  /// before start().
  void setLauncher(WorkerLauncher launcher);

  /// Sets the hang check (see HangCheck); null = none.
  void setHangCheck(HangCheck check);

  int size() const;
  /// The spawned worker's pid; 0 while it has none and always for a remote
  /// slot (whose pid belongs to another host: never signal it).
  pid_t pid(int slot) const;
  /// The pid a remote slot's worker gave in its hello (on its own host).
  std::int64_t remotePid(int slot) const;
  /// tcp://HOST:PORT of a remote slot, "" for a spawned one.
  std::string endpoint(int slot) const;
  const std::string& processor(int slot) const;
  const std::string& runtimeDir() const;
  /// Workers spawned (or connections to remote ones made) so far,
  /// replacements included.
  int spawned() const;
  /// Every loss since the pool started.
  const std::vector<LossEvent>& losses() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The ftsim-coproc executable beside the running ftsim binary, or the
/// FTSIM_COPROC environment variable when set.
std::string defaultCoprocPath();

/// The program `name` beside the running binary, or the environment
/// variable `env` when set (defaultCoprocPath is ("ftsim-coproc", "FTSIM_COPROC")).
std::string programBesideThis(const std::string& name, const char* env);

}  // namespace ftsim::rh_proc
