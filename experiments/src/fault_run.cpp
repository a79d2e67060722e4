#include "ftsim/experiments/fault_run.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/coproc/nav_jobs.h"
#include "ftsim/fault_injection/agent.h"
#include "ftsim/fault_injection/armer.h"
#include "ftsim/fault_injection/pool_worker_side.h"
#include "ftsim/fault_injection/susceptibility.h"

namespace ftsim::experiments {

using namespace fault_injection;  // NOLINT: this file drives it
using rh_proc::CycleRecord;

namespace {

std::string inputDigest(const ArchitectureParams& arch, const RunInputs& in) {
  std::string text = dumpParams(arch) + dumpParams(in.throughput) + dumpParams(in.world) +
                     dumpParams(in.gestalt) + dumpParams(in.traverse) + dumpParams(in.supervision) +
                     dumpParams(in.tolerance);
  std::error_code ec;
  if (std::filesystem::exists(in.throughput.scenario, ec)) text += readFile(in.throughput.scenario);
  return voter::digestHex(text);
}

// The world a pair is rendered in: the world parameters and the scenario
// (its file's text and path).
std::string worldDigest(const RunInputs& in) {
  std::string text = dumpParams(in.world) + in.throughput.scenario + '\n';
  std::error_code ec;
  if (std::filesystem::exists(in.throughput.scenario, ec)) text += readFile(in.throughput.scenario);
  return voter::digestHex(text);
}

// The pairs of one world, shared by its golden runs for the whole process.
std::shared_ptr<PairCache> pairsOfWorld(const RunInputs& in) {
  static std::map<std::string, std::shared_ptr<PairCache>> worlds;
  auto& p = worlds[worldDigest(in)];
  if (!p) p = std::make_shared<PairCache>();
  return p;
}

bool allLocal(const ArchitectureParams& arch) {
  return std::all_of(arch.workers.begin(), arch.workers.end(),
                     [](const std::string& w) { return w == "local"; });
}

// The processor of each co-processor slot, as the pool names it.
std::vector<std::string> slotProcessors(const rh_proc::WorkerPool* pool) {
  std::vector<std::string> names;
  if (pool)
    for (int i = 0; i < pool->size(); ++i) names.push_back(pool->processor(i));
  return names;
}
}  // namespace

std::string faultyWorkerPath(const InjectParams& inject) {
  if (!inject.coproc_fi_path.empty()) return inject.coproc_fi_path;
  return rh_proc::programBesideThis("ftsim-coproc-fi", "FTSIM_COPROC_FI");
}

const ArchitectureParams& architectureNamed(const RunInputs& in, const std::string& name) {
  std::string names;
  for (const ArchitectureParams& a : in.throughput.architectures) {
    if (a.name == name) return a;
    names += (names.empty() ? "" : ", ") + a.name;
  }
  throw InputError("--architecture " + name + ": no such architecture; expected one of " + names);
}

const GoldenRun& goldenRun(const ArchitectureParams& arch, const RunInputs& in) {
  static std::map<std::string, GoldenRun> cache;
  const std::string key = inputDigest(arch, in);
  if (const auto it = cache.find(key); it != cache.end()) return it->second;
  GoldenRun g;
  g.digest = key;
  auto replay = std::make_shared<ReplayCache>(pairsOfWorld(in));
  std::unique_ptr<RecordingRunner> recorder;
  std::unique_ptr<ReplayCameraPort> camera;
  ArchitectureSeams seams;
  seams.summary = &g.summary;
  seams.runner = [&](rh_proc::ReplicaRunner& real,
                     rh_proc::WorkerPool*) -> rh_proc::ReplicaRunner& {
    recorder = std::make_unique<RecordingRunner>(real, *replay);
    return *recorder;
  };
  // Every execution runs; pairs an earlier golden run of this world
  // rendered at the same true pose are served (the renderer's inputs are
  // the key), the others rendered and kept.
  seams.camera = [&](rh_proc::CameraPort& cameras,
                     const rh_proc::GroundTruthPort& truth) -> rh_proc::CameraPort& {
    camera = std::make_unique<ReplayCameraPort>(cameras, truth, replay->pairs(), &replay->pairs());
    return *camera;
  };
  g.records = runArchitecture(arch, in.throughput, in.world, in.gestalt, in.traverse,
                              in.supervision, nullptr, in.tolerance, seams);
  g.pairs.pair_hits = camera->hits();
  g.pairs.pair_misses = camera->misses();
  g.replay = std::move(replay);
  return cache.emplace(key, std::move(g)).first->second;
}

FaultRunResult runWithFaults(const ArchitectureParams& arch, const RunInputs& in,
                             const std::vector<Fault>& faults, const InjectParams& inject,
                             const std::vector<bool>& idle, const RunOptions& options) {
  FaultRunResult out;
  out.golden = &goldenRun(arch, in);
  const ReplayCache* replay =
      options.fast_forward && allLocal(arch) ? out.golden->replay.get() : nullptr;
  FaultPlan plan(faults, inject.edac);
  for (std::size_t i = 0; i < idle.size() && i < plan.injections().size(); ++i)
    if (idle[i]) {
      plan.injections()[i].status = InjectionStatus::kIdle;
      plan.injections()[i].detail = "nothing live on the part it hit";
    }
  FaultArmer armer;
  std::unique_ptr<PoolWorkerSide> worker;
  std::unique_ptr<ReplayRunner> replayer;
  std::unique_ptr<TaintingWorkerSide> tainting;
  std::unique_ptr<FaultyRunner> runner;
  std::unique_ptr<FaultyComputer> computer;
  std::unique_ptr<ReplayCameraPort> camera;
  ArchitectureSeams seams;
  seams.coproc_path = faultyWorkerPath(inject);
  seams.channel_wrap = armer.channelWrap();
  seams.runner = [&](rh_proc::ReplicaRunner& real,
                     rh_proc::WorkerPool* pool) -> rh_proc::ReplicaRunner& {
    if (pool) {
      worker = std::make_unique<PoolWorkerSide>(*pool, armer);
      // A worker the agent stopped or spun is declared hung at the next
      // heartbeat, not after the host-side safety nets (same modelled hang).
      pool->setHangCheck([](int, pid_t pid) { return agentReportsHang(pid); });
    }
    WorkerSide* side = worker.get();
    rh_proc::ReplicaRunner* inner = &real;
    if (replay) {
      replayer = std::make_unique<ReplayRunner>(real, *replay, slotProcessors(pool), arch.master);
      inner = replayer.get();
      if (worker) {
        tainting = std::make_unique<TaintingWorkerSide>(*worker, *replayer);
        side = tainting.get();
      }
    }
    runner = std::make_unique<FaultyRunner>(*inner, plan, side);
    return *runner;
  };
  seams.computer = [&](rh_proc::JobComputer& real) -> rh_proc::JobComputer& {
    FaultyComputer::ReferenceLookup lookup;
    if (replay)
      lookup = [replay](coproc::JobKind kind, const coproc::Bytes& body) {
        return replay->referenceDigest(kind, body);
      };
    computer = std::make_unique<FaultyComputer>(real, runner.get(), plan, std::move(lookup));
    return *computer;
  };
  if (replay)
    seams.camera = [&](rh_proc::CameraPort& cameras,
                       const rh_proc::GroundTruthPort& truth) -> rh_proc::CameraPort& {
      camera = std::make_unique<ReplayCameraPort>(cameras, truth, replay->pairs());
      return *camera;
    };
  // Called by the traverse, after seams.computer made the computer.
  seams.state_hook = [&](int cycle, rh_proc::MasterState& state) {
    computer->beginCycle(cycle, state);
  };
  seams.summary = &out.summary;
  seams.on_cycle = options.on_cycle;
  ThroughputParams throughput = in.throughput;
  if (options.cycles > 0) throughput.cycles = std::min(options.cycles, throughput.cycles);
  out.records = runArchitecture(arch, throughput, in.world, in.gestalt, in.traverse, in.supervision,
                                nullptr, in.tolerance, seams);
  if (replayer) out.replay = replayer->stats();
  if (camera) {
    out.replay.pair_hits = camera->hits();
    out.replay.pair_misses = camera->misses();
  }
  out.injections = plan.injections();
  if (options.cycles > 0 && options.cycles < static_cast<int>(out.golden->records.size())) {
    // The golden run as far as this one was driven.
    const std::vector<CycleRecord> prefix(out.golden->records.begin(),
                                          out.golden->records.begin() + options.cycles);
    rh_proc::TraverseSummary cut = out.golden->summary;
    cut.end = TraverseEnd::kBudget;
    cut.cycles = options.cycles;
    out.verdict = judge({&prefix, cut}, {&out.records, out.summary}, out.injections);
    return out;
  }
  out.verdict = judge({&out.golden->records, out.golden->summary}, {&out.records, out.summary},
                      out.injections);
  return out;
}

std::vector<ScheduledExecution> scheduleOf(const GoldenRun& golden) {
  std::vector<ScheduledExecution> s;
  for (const CycleRecord& rec : golden.records) {
    int stereo = 0, gestalt = 0;
    for (const rh_proc::JobRecord& j : rec.jobs) {
      const int index = j.kind == coproc::JobKind::kStereo ? stereo++ : gestalt++;
      for (std::size_t e = 0; e < j.decision.executions.size(); ++e) {
        const rh_proc::Execution& x = j.decision.executions[e];
        if (x.end <= x.start) continue;  // nothing ran for any time
        s.push_back({x.slot, rec.cycle, j.kind, index, static_cast<int>(e), x.start, x.end});
      }
    }
  }
  return s;
}

std::vector<DrawnFault> drawForRun(const ArchitectureParams& arch, const RunInputs& in,
                                   const Environment& env, double acceleration,
                                   std::uint64_t seed) {
  return drawFaults(drawInputFor(arch, in, env, acceleration, seed));
}

DrawInput drawInputFor(const ArchitectureParams& arch, const RunInputs& in, const Environment& env,
                       double acceleration, std::uint64_t seed) {
  const GoldenRun& g = goldenRun(arch, in);
  const std::string& dir = in.throughput.processors_dir;
  DrawInput d;
  d.master = loadSusceptibility(dir, arch.master);
  for (const std::string& c : arch.coprocessors)
    d.coprocessors.push_back(loadSusceptibility(dir, c));
  d.reference = loadReference(dir, env);
  d.schedule = scheduleOf(g);
  // The master's exposed state: its map and pose, and the largest job body
  // it holds before dispatch.
  if (!g.records.empty()) {
    std::size_t body = 0;
    for (const CycleRecord& r : g.records)
      for (const rh_proc::JobRecord& j : r.jobs) body = std::max(body, j.body_bytes);
    d.master_state.io_bytes = body;
  }
  {
    const nav::MapState map = nav::initMap(in.gestalt, vision::Pose{});
    d.master_state.map_bytes = coproc::encodeMap(map).size();
    d.master_state.pose_bytes = 6 * sizeof(double);
  }
  d.arrivals.env = env;
  d.arrivals.acceleration = acceleration;
  d.arrivals.seed = seed;
  d.arrivals.horizon = g.records.empty() ? timing::Tick() : g.records.back().end;
  return d;
}

}  // namespace ftsim::experiments
