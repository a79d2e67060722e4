#include "ftsim/experiments/throughput.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>

#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/coproc/worker.h"
#include "ftsim/experiments/simulated_rover.h"

namespace ftsim::experiments {

using namespace rh_proc;  // NOLINT: the flight software this layer drives
using namespace timing;   // NOLINT: modelled time

ParamCheck ArchitectureParams::validate() const {
  if (name.empty()) return ParamError{"name", name, "an architecture name"};
  if (master.empty()) return ParamError{"master", master, "a processor name"};
  const auto need = static_cast<std::size_t>(coprocessorsOf(policy));
  if (coprocessors.size() != need)
    return ParamError{"coprocessors", std::to_string(coprocessors.size()) + " processors",
                      std::to_string(need) + " for policy " +
                          std::string(enumNames(policy)[static_cast<int>(policy)].name)};
  if (!workers.empty()) {
    if (workers.size() != coprocessors.size())
      return ParamError{"workers", std::to_string(workers.size()) + " entries",
                        "one per co-processor (" + std::to_string(coprocessors.size()) + ")"};
    bool remote = false;
    for (const std::string& w : workers) {
      if (w == "local") continue;
      const auto ep = coproc::parseTcpEndpoint(w);
      if (!ep || ep->port == 0)
        return ParamError{"workers", w, "local or tcp://HOST:PORT with PORT 1..65535"};
      remote = true;
    }
    if (remote && token_file.empty())
      return ParamError{"token-file", token_file, "the token file of the tcp:// workers"};
  }
  return checkRange("max-retries", max_retries, 0, 10);
}

RedundancyParams ArchitectureParams::redundancy() const {
  RedundancyParams r;
  r.policy = policy;
  r.on_mismatch = on_mismatch;
  r.on_lost = on_lost;
  r.max_retries = max_retries;
  r.tolerant = tolerant;
  r.restart_on_mismatch = restart_on_mismatch;
  return r;
}

std::vector<ArchitectureParams> defaultArchitectures() {
  auto arch = [](std::string name, Policy p, std::string master, std::vector<std::string> co,
                 std::string bus = "cpci-32-33") {
    ArchitectureParams a;
    a.name = std::move(name);
    a.policy = p;
    a.master = std::move(master);
    a.coprocessors = std::move(co);
    a.bus = std::move(bus);
    return a;
  };
  const std::string g4 = "g4-7400-500", p3 = "pentium3-500";
  return {
      arch("master-only-rad6000-20", Policy::kMasterOnly, "rad6000-20", {}),
      arch("master-only-rad750-133", Policy::kMasterOnly, "rad750-133", {}),
      arch("master-only-rad750-200", Policy::kMasterOnly, "rad750-200", {}),
      arch("simplex-g4", Policy::kSimplex, "rad750-133", {g4}),
      arch("dmr-temporal-g4", Policy::kDmrTemporal, "rad750-133", {g4}),
      arch("dmr-spatial-2xg4", Policy::kDmrSpatial, "rad750-133", {g4, g4}),
      arch("tmr-3xg4", Policy::kTmr, "rad750-133", {g4, g4, g4}),
      arch("dmr-spatial-2xpentium3", Policy::kDmrSpatial, "rad750-133", {p3, p3}),
      arch("dmr-spatial-2xg4-7455-spacewire", Policy::kDmrSpatial, "rad750-133",
           {"g4-7455-1000", "g4-7455-1000"}, "spacewire-100"),
  };
}

ParamCheck ThroughputParams::validate() const {
  if (auto e =
          firstError({checkThat(!scenario.empty(), "scenario", scenario, "a scenario file"),
                      checkRange("cycles", cycles, 1, 100000),
                      checkThat(acquisition_s >= 0, "acquisition-s", acquisition_s, "a value >= 0"),
                      checkThat(drive_s >= 0, "drive-s", drive_s, "a value >= 0")}))
    return e;
  if (auto e = master_costs.validate()) return e->within("master-costs");
  if (architectures.empty())
    return ParamError{"architectures", "none", "at least one architecture"};
  bool has_baseline = false;
  for (std::size_t i = 0; i < architectures.size(); ++i) {
    if (auto e = architectures[i].validate())
      return e->within("architectures[" + std::to_string(i) + "]");
    has_baseline = has_baseline || architectures[i].name == baseline;
  }
  if (!has_baseline)
    return ParamError{"baseline", baseline, "the name of one of the architectures"};
  return std::nullopt;
}

std::string ThroughputParams::baselineMaster() const {
  for (const ArchitectureParams& a : architectures)
    if (a.name == baseline) return a.master;
  return "rad750-133";
}

namespace {

const ProcessorModel& processorNamed(const std::map<std::string, ProcessorModel>& procs,
                                     const std::string& name, const std::string& where) {
  const auto it = procs.find(name);
  if (it != procs.end()) return it->second;
  std::vector<std::string> names;
  for (const auto& kv : procs) names.push_back(kv.first);
  const std::string near = nearestSpelling(name, names);
  throw ConfigError(where + " = '" + name + "': expected a processor in configs/processors" +
                    (near.empty() ? "" : " (did you mean '" + near + "'?)"));
}

BusParams loadBus(const std::string& dir, const std::string& name) {
  const std::string path = dir + "/" + name + ".yaml";
  if (!std::filesystem::exists(path)) {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      names.push_back(e.path().stem().string());
    const std::string near = nearestSpelling(name, names);
    throw ConfigError("bus = '" + name + "': expected a bus file in " + dir +
                      (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  }
  return loadParams<BusParams>(path);
}

// The token of an architecture's tcp:// workers ("" when all are local).
std::string tokenOf(const ArchitectureParams& a) {
  if (std::none_of(a.workers.begin(), a.workers.end(), [](auto& w) { return w != "local"; }))
    return {};
  try {
    return coproc::readTokenFile(a.token_file);
  } catch (const InputError& e) {
    throw ConfigError("throughput.architectures." + a.name + ".token-file: " + e.what());
  }
}

// The accepted decisions of a traverse, one string per cycle.
std::vector<std::string> arcsOf(const std::vector<CycleRecord>& records) {
  std::vector<std::string> arcs;
  for (const auto& r : records) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "#%u %d %.17g %.17g %.17g", r.chosen,
                  static_cast<int>(r.command.kind), r.command.curvature, r.command.length,
                  r.command.turn);
    arcs.emplace_back(buf);
  }
  return arcs;
}

}  // namespace

void summariseModelledTime(ArchitectureResult& r, const std::vector<CycleRecord>& records) {
  double compute = 0, overhead = 0, stereo = 0, gestalt = 0, acquisition = 0, drive = 0, cycle = 0;
  for (const CycleRecord& rec : records) {
    for (const JobRecord& j : rec.jobs) {
      const Tick elapsed = j.decision.time.elapsed();
      compute += elapsed.seconds();
      overhead += (elapsed - j.decision.time.compute_only).seconds();
      (j.kind == coproc::JobKind::kStereo ? stereo : gestalt) += elapsed.seconds();
      acquisition += j.acquisition.seconds();
    }
    drive += rec.drive.seconds();
    cycle += (rec.end - rec.start).seconds();
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, records.size()));
  r.cycles = static_cast<int>(records.size());
  r.compute_s = compute / n;
  r.overhead_s = overhead / n;
  r.compute_only_s = r.compute_s - r.overhead_s;
  r.stereo_s = stereo / n;
  r.gestalt_s = gestalt / n;
  r.acquisition_s = acquisition / n;
  r.drive_s = drive / n;
  r.cycle_s = cycle / n;
  r.mission_s = records.empty() ? 0 : records.back().end.seconds();
  r.metres = records.empty() ? 0 : records.back().path_length;
  r.cycles_per_hour = r.cycle_s > 0 ? 3600 / r.cycle_s : 0;
  r.metres_per_hour = r.cycle_s > 0 ? r.metres / (r.cycle_s * n) * 3600 : 0;
}

MissionModels missionModels(const ArchitectureParams& a,
                            const std::map<std::string, ProcessorModel>& processors,
                            const BusParams& bus, const ThroughputParams& params) {
  MissionModels m;
  m.master = &processorNamed(processors, a.master, a.name + ".master");
  for (const auto& c : a.coprocessors)
    m.coprocessors.push_back(&processorNamed(processors, c, a.name + ".coprocessors"));
  m.bus = bus;
  m.costs = params.master_costs;
  m.acquisition_s = params.acquisition_s;
  m.drive_s = params.drive_s;
  return m;
}

MissionModels missionModelsFor(const ArchitectureParams& a, const ThroughputParams& params) {
  return missionModels(a, processorsIn(params.processors_dir), loadBus(params.buses_dir, a.bus),
                       params);
}

std::vector<CycleRecord> runArchitecture(
    const ArchitectureParams& a, const ThroughputParams& params, const world::WorldParams& world,
    const nav::GestaltParams& gestalt, const TraverseParams& traverse,
    const SupervisionParams& supervision, ArchitectureResult* result,
    const coproc::ToleranceParams& tolerance, const ArchitectureSeams& seams) {
  const world::ScenarioParams scenario = loadParams<world::ScenarioParams>(params.scenario);
  const auto& processors = processorsIn(params.processors_dir);
  const BusParams bus = loadBus(params.buses_dir, a.bus);
  const std::string token = tokenOf(a);
  TraverseParams tp = traverse;
  tp.max_cycles = params.cycles;
  tp.picture_every = seams.on_cycle ? 1 : 0;
  const MissionModels models = missionModels(a, processors, bus, params);
  std::vector<CycleRecord> records;
  auto drive = [&](ReplicaRunner& real, WorkerPool* pool) {
    ReplicaRunner& runner = seams.runner ? seams.runner(real, pool) : real;
    PolicyComputer policy(a.redundancy(), runner, tolerance);
    JobComputer& computer = seams.computer ? seams.computer(policy) : policy;
    YardTraverse t(scenario, world, gestalt, tp, computer, models, seams.camera);
    if (seams.state_hook) t.flight().setStateHook(seams.state_hook);
    const TraverseSummary sum = t.run(seams.on_cycle);
    if (result) result->end = sum.end;
    if (seams.summary) *seams.summary = sum;
    records = t.records();
  };
  if (a.policy == Policy::kMasterOnly) {
    MasterRunner runner(a.master);
    drive(runner, nullptr);
  } else {
    WorkerPool pool(seams.coproc_path.empty() ? defaultCoprocPath() : seams.coproc_path,
                    a.coprocessors, supervision, seams.channel_wrap);
    for (std::size_t i = 0; i < a.workers.size(); ++i)
      if (a.workers[i] != "local") pool.setRemote(static_cast<int>(i), a.workers[i], token);
    pool.start();
    PoolRunner runner(pool, a.master);
    drive(runner, &pool);
    if (result) {
      result->worker_losses = static_cast<int>(pool.losses().size());
      result->workers_spawned = pool.spawned();
    }
  }
  return records;
}

std::vector<ArchitectureResult> runThroughput(const ThroughputParams& params,
                                              const world::WorldParams& world,
                                              const nav::GestaltParams& gestalt,
                                              const TraverseParams& traverse,
                                              const SupervisionParams& supervision,
                                              const coproc::ToleranceParams& tolerance) {
  loadParams<world::ScenarioParams>(params.scenario);
  const auto& processors = processorsIn(params.processors_dir);
  // Check every name (and read every token) before running anything.
  for (const ArchitectureParams& a : params.architectures) {
    processorNamed(processors, a.master, a.name + ".master");
    for (const auto& c : a.coprocessors) processorNamed(processors, c, a.name + ".coprocessors");
    loadBus(params.buses_dir, a.bus);
    tokenOf(a);
  }
  std::vector<ArchitectureResult> results;
  std::map<std::string, std::vector<std::string>> arcs;
  for (const ArchitectureParams& a : params.architectures) {
    ArchitectureResult r;
    r.arch = a;
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<CycleRecord> records =
        runArchitecture(a, params, world, gestalt, traverse, supervision, &r, tolerance);
    r.host_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& rec : records)
      for (const auto& j : rec.jobs) r.decisions += j.decision.counts;
    summariseModelledTime(r, records);
    arcs[a.name] = arcsOf(records);
    spdlog::info("{}: {} cycles, {:.3f} s modelled compute per cycle, host {:.1f} s", a.name,
                 r.cycles, r.compute_s, r.host_s);
    results.push_back(std::move(r));
  }
  // Compare with the baseline: speed-ups and the accepted arcs.
  const auto base = std::find_if(results.begin(), results.end(), [&](const ArchitectureResult& r) {
    return r.arch.name == params.baseline;
  });
  FTSIM_CHECK(base != results.end(), "validated baseline missing");
  const auto& golden = arcs[base->arch.name];
  for (auto& r : results) {
    r.speedup = r.compute_s > 0 ? base->compute_s / r.compute_s : 0;
    r.cycle_speedup = r.cycle_s > 0 ? base->cycle_s / r.cycle_s : 0;
    const auto& mine = arcs[r.arch.name];
    for (std::size_t i = 0; i < std::max(mine.size(), golden.size()); ++i) {
      const std::string a = i < mine.size() ? mine[i] : "(none)",
                        b = i < golden.size() ? golden[i] : "(none)";
      if (a != b) {
        r.arcs_match = false;
        r.first_difference = "cycle " + std::to_string(i) + ": " + a + " vs " + b;
        break;
      }
    }
  }
  return results;
}

std::string modelledRecordText(const std::vector<CycleRecord>& records) {
  std::string out;
  char buf[512];
  for (const CycleRecord& r : records) {
    std::snprintf(buf, sizeof buf,
                  "cycle %d start %lld end %lld drive %lld chosen %u safe %d rear %d state %s "
                  "true %.17g %.17g %.17g est %.17g %.17g %.17g points %zu %zu\n",
                  r.cycle, static_cast<long long>(r.start.nanoseconds()),
                  static_cast<long long>(r.end.nanoseconds()),
                  static_cast<long long>(r.drive.nanoseconds()), r.chosen, r.safe ? 1 : 0,
                  r.rear_imaged ? 1 : 0, r.state_digest.hex().c_str(), r.true_after.x,
                  r.true_after.y, r.true_after.yaw, r.estimate_after.x, r.estimate_after.y,
                  r.estimate_after.yaw, r.stereo_points, r.gestalt_points);
    out += buf;
    for (const JobRecord& j : r.jobs) {
      const JobTime& t = j.decision.time;
      std::snprintf(buf, sizeof buf,
                    "  job %d start %lld end %lld compute-only %lld accepted-from %d counts",
                    static_cast<int>(j.kind), static_cast<long long>(t.start.nanoseconds()),
                    static_cast<long long>(t.end.nanoseconds()),
                    static_cast<long long>(t.compute_only.nanoseconds()), j.decision.accepted_from);
      out += buf;
      for (const int n : j.decision.counts.n) out += " " + std::to_string(n);
      for (const Execution& e : j.decision.executions) {
        std::snprintf(buf, sizeof buf, " | slot %d replica %d round %d ok %d %lld-%lld %s", e.slot,
                      e.replica, e.round, e.completed ? 1 : 0,
                      static_cast<long long>(e.start.nanoseconds()),
                      static_cast<long long>(e.end.nanoseconds()), e.digest.hex().c_str());
        out += buf;
      }
      out += "\n";
    }
  }
  return out;
}

}  // namespace ftsim::experiments
