#include "ftsim/experiments/replay.h"

#include <cstring>

#include "ftsim/base/check.h"

namespace ftsim::experiments {

namespace {

// camera, '\0', the frame and the six pose doubles as their bytes: equal
// keys are equal renderer inputs (bit for bit; -0.0 and 0.0 apart).
std::string pairKey(const std::string& camera, std::uint64_t frame, const vision::Pose& p) {
  const double pose[6] = {p.x, p.y, p.z, p.roll, p.pitch, p.yaw};
  std::string key = camera;
  key.push_back('\0');
  key.append(reinterpret_cast<const char*>(&frame), sizeof frame);
  key.append(reinterpret_cast<const char*>(pose), sizeof pose);
  return key;
}

std::size_t matBytes(const cv::Mat& m) { return m.total() * m.elemSize(); }

rh_proc::AcquiredPair deepCopy(const rh_proc::AcquiredPair& p) {
  rh_proc::AcquiredPair c = p;
  c.left = p.left.clone();
  c.right = p.right.clone();
  return c;
}

}  // namespace

const rh_proc::AcquiredPair* PairCache::find(const std::string& camera, std::uint64_t frame,
                                             const vision::Pose& pose) const {
  const auto it = pairs_.find(pairKey(camera, frame, pose));
  return it == pairs_.end() ? nullptr : &it->second;
}

void PairCache::put(const std::string& camera, std::uint64_t frame, const vision::Pose& pose,
                    const rh_proc::AcquiredPair& pair) {
  const auto [it, added] = pairs_.try_emplace(pairKey(camera, frame, pose));
  if (!added) return;
  it->second = deepCopy(pair);
  bytes_ += matBytes(it->second.left) + matBytes(it->second.right);
}

ReplayCache::ReplayCache(std::shared_ptr<PairCache> pairs)
    : pairs_(pairs ? std::move(pairs) : std::make_shared<PairCache>()) {}

std::size_t ReplayCache::KeyHash::operator()(const Key& k) const {
  // The body digest is already uniform; mix in kind and place.
  return static_cast<std::size_t>(k.body.low ^ (k.body.high * 0x9e3779b97f4a7c15ULL) ^
                                  (static_cast<std::uint64_t>(k.kind) << 8) ^
                                  static_cast<std::uint64_t>(k.on));
}

const RecordedExecution* ReplayCache::find(coproc::JobKind kind, ExecutedOn on,
                                           const voter::Digest& body) const {
  const auto it = executions_.find(Key{kind, on, body});
  if (it == executions_.end()) {
    misses_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  hits_.fetch_add(1, std::memory_order_relaxed);
  return &it->second;
}

bool ReplayCache::record(coproc::JobKind kind, ExecutedOn on, const voter::Digest& body,
                         const rh_proc::Execution& e) {
  // A rejected job, a lost or timed-out replica, or one the pool re-dispatched
  // is not what a clean run returns: never replayed.
  if (!e.completed || e.rejected || !e.losses.empty() || e.timed_out) return false;
  const auto [it, added] = executions_.try_emplace(Key{kind, on, body});
  if (!added) return false;
  RecordedExecution& r = it->second;
  r.result = e.result;
  r.digest = e.digest;
  r.work = e.work;
  r.work_known = e.work_known;
  r.attempts = e.attempts;
  bytes_ += r.result.size();
  return true;
}

std::optional<voter::Digest> ReplayCache::referenceDigest(coproc::JobKind kind,
                                                          const coproc::Bytes& body) const {
  const voter::Digest d = voter::digest(body);
  for (const ExecutedOn on : {ExecutedOn::kMaster, ExecutedOn::kCoprocessor})
    if (const auto it = executions_.find(Key{kind, on, d}); it != executions_.end())
      return it->second.digest;
  return std::nullopt;
}

ReplayCameraPort::ReplayCameraPort(rh_proc::CameraPort& inner,
                                   const rh_proc::GroundTruthPort& truth, const PairCache& from,
                                   PairCache* record_into)
    : inner_(inner), truth_(truth), from_(from), into_(record_into) {}

rh_proc::AcquiredPair ReplayCameraPort::acquire(const std::string& camera, std::uint64_t frame) {
  const vision::Pose pose = truth_.truth().true_pose;
  if (const rh_proc::AcquiredPair* p = from_.find(camera, frame, pose)) {
    ++hits_;
    return deepCopy(*p);  // the traverse owns what it is given
  }
  ++misses_;
  rh_proc::AcquiredPair pair = inner_.acquire(camera, frame);
  if (into_) into_->put(camera, frame, pose, pair);
  return pair;
}

std::vector<rh_proc::Execution> RecordingRunner::runOnCoprocessors(
    coproc::JobKind kind, std::vector<rh_proc::ReplicaRequest> replicas) {
  std::vector<voter::Digest> bodies;
  for (const rh_proc::ReplicaRequest& r : replicas) bodies.push_back(voter::digest(r.body.bytes()));
  std::vector<rh_proc::Execution> ran = inner_.runOnCoprocessors(kind, std::move(replicas));
  FTSIM_CHECK(ran.size() == bodies.size(), "one execution per replica request");
  for (std::size_t i = 0; i < ran.size(); ++i)
    into_.record(kind, ExecutedOn::kCoprocessor, bodies[i], ran[i]);
  return ran;
}

rh_proc::Execution RecordingRunner::runOnMaster(coproc::JobKind kind,
                                                const rh_proc::JobBody& body) {
  rh_proc::Execution e = inner_.runOnMaster(kind, body);
  into_.record(kind, ExecutedOn::kMaster, voter::digest(body.bytes()), e);
  return e;
}

ReplayRunner::ReplayRunner(rh_proc::ReplicaRunner& inner, const ReplayCache& cache,
                           std::vector<std::string> coprocessors, std::string master)
    : ReplicaRunnerWrapper(inner),
      cache_(cache),
      coprocessors_(std::move(coprocessors)),
      master_(std::move(master)),
      tainted_(coprocessors_.size(), false),
      owed_(coprocessors_.size()) {}

namespace {

// What the real runner would have returned for a clean execution with this
// recorded result (host_ms aside).
rh_proc::Execution replayed(const RecordedExecution& r, std::size_t bytes_in) {
  rh_proc::Execution e;
  e.completed = true;
  e.rejected = false;
  e.bytes_in = bytes_in;
  e.bytes_out = r.result.size();
  e.result = r.result;
  e.digest = r.digest;
  e.work = r.work;
  e.work_known = r.work_known;
  e.attempts = r.attempts;
  return e;
}

}  // namespace

std::vector<rh_proc::Execution> ReplayRunner::runOnCoprocessors(
    coproc::JobKind kind, std::vector<rh_proc::ReplicaRequest> replicas) {
  std::vector<rh_proc::Execution> out(replicas.size());
  std::vector<rh_proc::ReplicaRequest> real;
  std::vector<std::size_t> real_at;
  // Replicas of one job share one body: digest it once.
  const coproc::Bytes* last_body = nullptr;
  voter::Digest last_digest;
  for (std::size_t i = 0; i < replicas.size(); ++i) {
    rh_proc::ReplicaRequest& r = replicas[i];
    if (tainted(r.slot)) {
      ++stats_.tainted;
    } else {
      const coproc::Bytes& body = r.body.bytes();
      if (&body != last_body) {
        last_body = &body;
        last_digest = voter::digest(body);
      }
      if (const RecordedExecution* x = cache_.find(kind, ExecutedOn::kCoprocessor, last_digest)) {
        ++stats_.execution_hits;
        rh_proc::Execution& e = out[i] = replayed(*x, body.size());
        e.slot = r.slot;
        e.replica = r.replica;
        e.round = r.round;
        e.processor = coprocessors_.at(static_cast<std::size_t>(r.slot));
        owed_[static_cast<std::size_t>(r.slot)].push_back({kind, r.body});
        continue;
      }
    }
    ++stats_.execution_misses;
    real_at.push_back(i);
    real.push_back(std::move(r));
  }
  if (!real.empty()) {
    std::vector<rh_proc::Execution> ran = inner_.runOnCoprocessors(kind, std::move(real));
    FTSIM_CHECK(ran.size() == real_at.size(), "one execution per replica request");
    for (std::size_t k = 0; k < ran.size(); ++k) out[real_at[k]] = std::move(ran[k]);
  }
  return out;
}

rh_proc::Execution ReplayRunner::runOnMaster(coproc::JobKind kind, const rh_proc::JobBody& body) {
  // The rad-hard master is reached by faults only through its state, which
  // shows in the body.
  if (const RecordedExecution* x = cache_.find(kind, ExecutedOn::kMaster, body.bytes())) {
    ++stats_.execution_hits;
    rh_proc::Execution e = replayed(*x, body.bytes().size());
    e.slot = -1;
    e.processor = master_;
    return e;
  }
  ++stats_.execution_misses;
  return inner_.runOnMaster(kind, body);
}

void ReplayRunner::restartCoprocessor(int slot) {
  if (slot >= 0 && static_cast<std::size_t>(slot) < tainted_.size()) {
    // A fresh process: no fault in it, and no history to catch up on.
    tainted_[static_cast<std::size_t>(slot)] = false;
    owed_[static_cast<std::size_t>(slot)].clear();
  }
  inner_.restartCoprocessor(slot);
}

void ReplayRunner::taint(int slot) {
  FTSIM_CHECK(slot >= 0 && static_cast<std::size_t>(slot) < tainted_.size(),
              "taint: no such co-processor slot");
  const auto s = static_cast<std::size_t>(slot);
  // The worker's history first: what it ran in the full run, in order (one
  // batch per run of one kind; a slot runs its batch in order).
  std::vector<Served> owed = std::move(owed_[s]);
  owed_[s].clear();
  for (std::size_t i = 0; i < owed.size();) {
    const coproc::JobKind kind = owed[i].kind;
    std::vector<rh_proc::ReplicaRequest> batch;
    for (; i < owed.size() && owed[i].kind == kind; ++i)
      batch.push_back({slot, static_cast<int>(batch.size()), 0, owed[i].body});
    stats_.caught_up += batch.size();
    inner_.runOnCoprocessors(kind, std::move(batch));  // the recorded results: dropped
  }
  tainted_[s] = true;
}

bool ReplayRunner::tainted(int slot) const {
  // A slot the runner was not told of is never replayed.
  return slot < 0 || static_cast<std::size_t>(slot) >= tainted_.size() ||
         tainted_[static_cast<std::size_t>(slot)];
}

void TaintingWorkerSide::before(int slot, const fault_injection::Fault& f) {
  replay_.taint(slot);
  inner_.before(slot, f);
}

}  // namespace ftsim::experiments
