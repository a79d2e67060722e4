// Fast-forward for faulty traverses: a faulty run re-uses its golden run's
// work wherever its inputs are the golden run's, and does the work itself
// everywhere else.
//
// Two kinds of work are re-used, each keyed by everything it depends on:
//
//   stereo pairs   rendering is a pure function of the world (scene, rig),
//                  the camera, the exposure number and the rover's TRUE pose
//                  (world::StereoRenderer::render is const and seeds its
//                  noise from the frame), so a pair is kept under (camera,
//                  frame, the six pose doubles bit for bit) in a PairCache of
//                  one world — shared by every architecture's golden run,
//                  since all drive the same arcs;
//   executions     a job executor is a pure function of its body (workers are
//                  stateless but for caches of derived tables, see
//                  coproc/persistent_state.h), so a clean execution (status
//                  ok, no losses) is kept under (job kind, where it ran, the
//                  XXH3-128 of its body).
//
// A faulty run therefore renders only where the rover's true pose left the
// golden path, and runs a replica only when its body differs from every
// golden body (a master-input or input-data fault, a master state a fault
// changed) or when a worker-side fault reached its slot: ReplayRunner::taint
// marks the slot, and every replica there really runs until the slot's
// worker is restarted (a fresh process is the scrub for code and persistent
// upsets; a crash's respawn is not trusted as one). Output, drop and delay
// faults are applied by FaultyRunner after the run, replayed or not.
//
// A worker's results do not depend on the jobs it ran before, but what a
// fault does to it may: the persistent regions an upset can hit exist only
// once a stereo job built them, a code upset in the code that builds them
// matters only if it runs after the upset, a flipped pointer lands where the
// worker's heap history put things. So a worker must have run exactly what
// it ran in the full run before a fault is armed for it: taint(slot) first
// really runs, in order, every replica served to that slot since its last
// restart (their results are dropped: they are the recorded ones). The
// bodies are kept for that until the slot restarts (they are shared with
// the traverse's requests, not copied).
//
// A replayed Execution equals the real one in every field the mission clock
// and modelledRecordText read (completed, rejected, bytes in/out, result,
// digest, work, work_known, attempts, no losses); its host_ms is 0.
//
// Keys are 128-bit digests of the bodies, not the bodies: a collision would
// replay the wrong result, at odds of about 2^-128 per pair of bodies.
//
// Threading: recording (put, record) is single-threaded. Once recorded, a
// cache may be read from several threads at once (find and the counters are
// const and atomic); the wrappers are single-threaded, like the traverse.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "ftsim/coproc/jobs.h"
#include "ftsim/fault_injection/injectors.h"
#include "ftsim/rh_proc/ports.h"
#include "ftsim/rh_proc/redundancy.h"
#include "ftsim/voter/vote.h"

namespace ftsim::experiments {

/// The stereo pairs rendered in one world (a scenario and its world
/// parameters), by camera, exposure and exact true pose.
class PairCache {
 public:
  /// The pair `camera` delivered for exposure `frame` at true pose `pose`
  /// (bit-exact), or null.
  const rh_proc::AcquiredPair* find(const std::string& camera, std::uint64_t frame,
                                    const vision::Pose& pose) const;
  /// Keeps a deep copy of `pair`; a key already held keeps its first pair.
  void put(const std::string& camera, std::uint64_t frame, const vision::Pose& pose,
           const rh_proc::AcquiredPair& pair);
  std::size_t size() const { return pairs_.size(); }
  std::size_t bytes() const { return bytes_; }  ///< [bytes] image memory held

 private:
  std::unordered_map<std::string, rh_proc::AcquiredPair> pairs_;
  std::size_t bytes_ = 0;
};

/// Where an execution ran. Results are kept apart per place, so that a
/// replayed master execution is always a master execution's result.
enum class ExecutedOn : std::uint8_t { kCoprocessor, kMaster };

/// What a clean execution returned: the fields a runner fills from its result.
struct RecordedExecution {
  coproc::Bytes result;  ///< canonical result body
  voter::Digest digest;  ///< of result
  rh_proc::WorkVector work;
  bool work_known = false;
  int attempts = 0;  ///< dispatches the pool made (1 for a co-processor, 0 on the master)
};

/// What a golden run saw, for faulty runs to replay: its stereo pairs (in a
/// PairCache that may be shared with other golden runs of the same world)
/// and every clean execution by (job kind, where, XXH3-128 of its body).
class ReplayCache {
 public:
  /// `pairs` null: a cache of its own.
  explicit ReplayCache(std::shared_ptr<PairCache> pairs = nullptr);
  ReplayCache(const ReplayCache&) = delete;
  ReplayCache& operator=(const ReplayCache&) = delete;

  const PairCache& pairs() const { return *pairs_; }
  PairCache& pairs() { return *pairs_; }

  /// The recorded execution of `kind` on `on` for a body of digest `body`,
  /// or null. Counted in hits()/misses().
  const RecordedExecution* find(coproc::JobKind kind, ExecutedOn on,
                                const voter::Digest& body) const;
  const RecordedExecution* find(coproc::JobKind kind, ExecutedOn on,
                                const coproc::Bytes& body) const {
    return find(kind, on, voter::digest(body));
  }
  /// Keeps `e` when it completed (status ok) with no losses; returns whether
  /// it was kept. A key already held keeps its first execution.
  bool record(coproc::JobKind kind, ExecutedOn on, const voter::Digest& body,
              const rh_proc::Execution& e);

  /// The digest of the fault-free result of `body`: a master execution's
  /// when one is held, else a co-processor's (same executor, same ISA: the
  /// same bytes); nullopt when neither is. FaultyComputer's reference lookup.
  std::optional<voter::Digest> referenceDigest(coproc::JobKind kind,
                                               const coproc::Bytes& body) const;

  std::size_t executions() const { return executions_.size(); }
  std::size_t bytes() const { return bytes_; }  ///< [bytes] result bodies held (pairs apart)
  std::uint64_t hits() const { return hits_.load(std::memory_order_relaxed); }
  std::uint64_t misses() const { return misses_.load(std::memory_order_relaxed); }

 private:
  struct Key {
    coproc::JobKind kind;
    ExecutedOn on;
    voter::Digest body;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };

  std::shared_ptr<PairCache> pairs_;
  std::unordered_map<Key, RecordedExecution, KeyHash> executions_;
  std::size_t bytes_ = 0;
  mutable std::atomic<std::uint64_t> hits_{0}, misses_{0};
};

/// Lookups of one faulty run (or one golden run's pairs).
struct ReplayStats {
  std::uint64_t pair_hits = 0, pair_misses = 0;
  std::uint64_t execution_hits = 0, execution_misses = 0;
  /// Of execution_misses: replicas that ran because a fault had reached their slot.
  std::uint64_t tainted = 0;
  /// Served replicas run again, before a fault was armed for their slot, to
  /// give its worker the full run's history (not in execution_*).
  std::uint64_t caught_up = 0;
};

/// CameraPort wrapper: a pair `from` holds for (camera, frame,
/// truth.true_pose) is served from it (a deep copy); otherwise the inner
/// port renders it and, when `record_into` is given (it may be `from`), the
/// cache keeps it.
class ReplayCameraPort : public rh_proc::CameraPort {
 public:
  ReplayCameraPort(rh_proc::CameraPort& inner, const rh_proc::GroundTruthPort& truth,
                   const PairCache& from, PairCache* record_into = nullptr);
  rh_proc::AcquiredPair acquire(const std::string& camera, std::uint64_t frame) override;
  std::uint64_t hits() const { return hits_; }
  std::uint64_t misses() const { return misses_; }

 private:
  rh_proc::CameraPort& inner_;
  const rh_proc::GroundTruthPort& truth_;
  const PairCache& from_;
  PairCache* into_;
  std::uint64_t hits_ = 0, misses_ = 0;
};

/// ReplicaRunner wrapper of a golden run: every replica really runs; the
/// clean executions are recorded into the cache.
class RecordingRunner : public rh_proc::ReplicaRunnerWrapper {
 public:
  RecordingRunner(rh_proc::ReplicaRunner& inner, ReplayCache& into)
      : ReplicaRunnerWrapper(inner), into_(into) {}
  std::vector<rh_proc::Execution> runOnCoprocessors(
      coproc::JobKind kind, std::vector<rh_proc::ReplicaRequest> replicas) override;
  rh_proc::Execution runOnMaster(coproc::JobKind kind, const rh_proc::JobBody& body) override;

 private:
  ReplayCache& into_;
};

/// ReplicaRunner wrapper of a faulty run: a replica on a clean slot whose
/// (kind, body) the cache holds gets the recorded result without dispatch
/// (master executions too); the rest run on the inner runner, in one batch.
/// taint(slot) marks a slot a fault reached (a worker-side arm) until
/// restartCoprocessor(slot) passes through.
class ReplayRunner : public rh_proc::ReplicaRunnerWrapper {
 public:
  /// `coprocessors`: the processor of each slot, `master`: the master's, as
  /// the inner runner names them in Execution::processor.
  ReplayRunner(rh_proc::ReplicaRunner& inner, const ReplayCache& cache,
               std::vector<std::string> coprocessors, std::string master);

  std::vector<rh_proc::Execution> runOnCoprocessors(
      coproc::JobKind kind, std::vector<rh_proc::ReplicaRequest> replicas) override;
  rh_proc::Execution runOnMaster(coproc::JobKind kind, const rh_proc::JobBody& body) override;
  void restartCoprocessor(int slot) override;

  /// Runs on the inner runner the replicas served to `slot` since its last
  /// restart (in order, results dropped); then every replica on `slot`
  /// really runs until the slot is restarted.
  void taint(int slot);
  bool tainted(int slot) const;
  /// pair_* stay 0 (the camera port counts those).
  const ReplayStats& stats() const { return stats_; }

 private:
  const ReplayCache& cache_;
  std::vector<std::string> coprocessors_;
  std::string master_;
  struct Served {
    coproc::JobKind kind;
    rh_proc::JobBody body;
  };
  std::vector<bool> tainted_;              // by slot
  std::vector<std::vector<Served>> owed_;  // by slot: served since its last restart
  ReplayStats stats_;
};

/// WorkerSide wrapper: taints the slot in the ReplayRunner before the inner
/// side arms a fault for it, so that the armed replica (and every later one
/// on that worker, until its restart) really runs.
class TaintingWorkerSide : public fault_injection::WorkerSide {
 public:
  TaintingWorkerSide(fault_injection::WorkerSide& inner, ReplayRunner& replay)
      : inner_(inner), replay_(replay) {}
  void before(int slot, const fault_injection::Fault& f) override;
  std::pair<fault_injection::InjectionStatus, std::string> after(
      int slot, const fault_injection::Fault& f, const rh_proc::Execution& e) override {
    return inner_.after(slot, f, e);
  }

 private:
  fault_injection::WorkerSide& inner_;
  ReplayRunner& replay_;
};

}  // namespace ftsim::experiments
