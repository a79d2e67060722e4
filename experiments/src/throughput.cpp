#include "ftsim/experiments/throughput.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>

#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/coproc/worker.h"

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

void chargeModelledTime(ArchitectureResult& r, const std::vector<CycleRecord>& records,
                        const std::map<std::string, ProcessorModel>& processors,
                        const BusParams& bus, const ThroughputParams& params) {
  TimingSetup setup;
  setup.master = &processorNamed(processors, r.arch.master, r.arch.name + ".master");
  for (const auto& c : r.arch.coprocessors)
    setup.coprocessors.push_back(&processorNamed(processors, c, r.arch.name + ".coprocessors"));
  setup.bus = bus;
  setup.costs = params.master_costs;
  double compute = 0, overhead = 0, stereo = 0, gestalt = 0, acquisition = 0;
  for (const CycleRecord& rec : records) {
    EventQueue q;
    Tick t;
    for (const JobRecord& j : rec.jobs) {
      std::vector<WorkVector> work;
      for (const Execution& e : j.decision.executions) {
        WorkVector w = e.completed ? workOfResult(j.kind, e.result) : j.work;
        // Rover and grid initialization happens once, before the first
        // cycle; later cycles only pay its per-cell part (scrolling).
        if (rec.cycle > 0) w.n[static_cast<std::size_t>(Row::kInit)][0] = 0;
        work.push_back(w);
      }
      const JobTime jt = timeJob(q, t, setup, j.decision, work);
      t = jt.end;
      overhead += (jt.elapsed() - jt.compute_only).seconds();
      (j.kind == coproc::JobKind::kStereo ? stereo : gestalt) += jt.elapsed().seconds();
      if (j.kind == coproc::JobKind::kStereo) acquisition += params.acquisition_s;
    }
    compute += t.seconds();
  }
  const double n = std::max<std::size_t>(1, records.size());
  r.cycles = static_cast<int>(records.size());
  r.compute_s = compute / n;
  r.overhead_s = overhead / n;
  r.compute_only_s = r.compute_s - r.overhead_s;
  r.stereo_s = stereo / n;
  r.gestalt_s = gestalt / n;
  r.acquisition_s = acquisition / n;
  r.drive_s = params.drive_s;
  r.cycle_s = r.compute_s + r.acquisition_s + r.drive_s;
  r.metres = records.empty() ? 0 : records.back().path_length;
  r.cycles_per_hour = r.cycle_s > 0 ? 3600 / r.cycle_s : 0;
  r.metres_per_hour = r.cycle_s > 0 ? r.metres / (r.cycle_s * n) * 3600 : 0;
}

std::vector<ArchitectureResult> runThroughput(const ThroughputParams& params,
                                              const world::WorldParams& world,
                                              const nav::GestaltParams& gestalt,
                                              const TraverseParams& traverse,
                                              const SupervisionParams& supervision) {
  const world::ScenarioParams scenario = loadParams<world::ScenarioParams>(params.scenario);
  const auto processors = loadProcessors(params.processors_dir);
  // Check every name (and read every token) before running anything.
  std::vector<std::string> tokens(params.architectures.size());  // by architecture
  for (std::size_t k = 0; k < params.architectures.size(); ++k) {
    const ArchitectureParams& a = params.architectures[k];
    processorNamed(processors, a.master, a.name + ".master");
    for (const auto& c : a.coprocessors) processorNamed(processors, c, a.name + ".coprocessors");
    loadBus(params.buses_dir, a.bus);
    if (std::any_of(a.workers.begin(), a.workers.end(), [](auto& w) { return w != "local"; })) {
      try {
        tokens[k] = coproc::readTokenFile(a.token_file);
      } catch (const InputError& e) {
        throw ConfigError("throughput.architectures." + a.name + ".token-file: " + e.what());
      }
    }
  }
  TraverseParams tp = traverse;
  tp.max_cycles = params.cycles;
  tp.picture_every = 0;
  std::vector<ArchitectureResult> results;
  std::map<std::string, std::vector<std::string>> arcs;
  for (std::size_t k = 0; k < params.architectures.size(); ++k) {
    const ArchitectureParams& a = params.architectures[k];
    ArchitectureResult r;
    r.arch = a;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<CycleRecord> records;
    auto drive = [&](JobComputer& computer) {
      Traverse t(scenario, world, gestalt, tp, computer);
      r.end = t.run().end;
      records = t.records();
    };
    if (a.policy == Policy::kMasterOnly) {
      InProcessComputer computer(a.master);
      drive(computer);
    } else {
      WorkerPool pool(defaultCoprocPath(), a.coprocessors, supervision);
      for (std::size_t i = 0; i < a.workers.size(); ++i)
        if (a.workers[i] != "local") pool.setRemote(static_cast<int>(i), a.workers[i], tokens[k]);
      pool.start();
      PoolRunner runner(pool, a.master);
      PolicyComputer computer(a.redundancy(), runner);
      drive(computer);
      r.worker_losses = static_cast<int>(pool.losses().size());
      r.workers_spawned = pool.spawned();
    }
    r.host_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& rec : records)
      for (const auto& j : rec.jobs) r.decisions += j.decision.counts;
    chargeModelledTime(r, records, processors, loadBus(params.buses_dir, a.bus), params);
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

}  // namespace ftsim::experiments
