#include "ftsim/experiments/fault_run.h"

#include <filesystem>
#include <map>

#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/coproc/nav_jobs.h"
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
  const voter::Digest d = voter::digest(std::span<const std::uint8_t>(
      reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  return d.hex();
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
  ArchitectureSeams seams;
  seams.summary = &g.summary;
  g.records = runArchitecture(arch, in.throughput, in.world, in.gestalt, in.traverse,
                              in.supervision, nullptr, in.tolerance, seams);
  return cache.emplace(key, std::move(g)).first->second;
}

FaultRunResult runWithFaults(const ArchitectureParams& arch, const RunInputs& in,
                             const std::vector<Fault>& faults, const InjectParams& inject,
                             const std::vector<bool>& idle) {
  FaultRunResult out;
  out.golden = &goldenRun(arch, in);
  FaultPlan plan(faults, inject.edac);
  for (std::size_t i = 0; i < idle.size() && i < plan.injections().size(); ++i)
    if (idle[i]) {
      plan.injections()[i].status = InjectionStatus::kIdle;
      plan.injections()[i].detail = "nothing live on the part it hit";
    }
  FaultArmer armer;
  std::unique_ptr<PoolWorkerSide> worker;
  std::unique_ptr<FaultyRunner> runner;
  std::unique_ptr<FaultyComputer> computer;
  ArchitectureSeams seams;
  seams.coproc_path = faultyWorkerPath(inject);
  seams.channel_wrap = armer.channelWrap();
  seams.runner = [&](rh_proc::ReplicaRunner& real,
                     rh_proc::WorkerPool* pool) -> rh_proc::ReplicaRunner& {
    if (pool) worker = std::make_unique<PoolWorkerSide>(*pool, armer);
    runner = std::make_unique<FaultyRunner>(real, plan, worker.get());
    return *runner;
  };
  seams.computer = [&](rh_proc::JobComputer& real) -> rh_proc::JobComputer& {
    computer = std::make_unique<FaultyComputer>(real, runner.get(), plan);
    return *computer;
  };
  // Called by the traverse, after seams.computer made the computer.
  seams.state_hook = [&](int cycle, rh_proc::MasterState& state) {
    computer->beginCycle(cycle, state);
  };
  seams.summary = &out.summary;
  out.records = runArchitecture(arch, in.throughput, in.world, in.gestalt, in.traverse,
                                in.supervision, nullptr, in.tolerance, seams);
  out.injections = plan.injections();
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

DrawInput drawInputFor(const ArchitectureParams& arch, const RunInputs& in,
                       const Environment& env, double acceleration, std::uint64_t seed) {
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
