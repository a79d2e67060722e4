// `ftsim traverse`: the closed navigation loop, in one process — one
// scenario with records and pictures, or a sweep over rock abundance.
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include "ftsim/app/cli.h"
#include "ftsim/app/traverse_output.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/json.h"
#include "ftsim/base/param_yaml.h"

namespace ftsim::app {

using namespace rh_proc;      // NOLINT: the flight software this layer drives
using namespace timing;       // NOLINT: modelled time
using namespace experiments;  // NOLINT
namespace {

world::ScenarioParams loadScenario(const po::variables_map& vm) {
  if (!vm.count("scenario")) return world::ScenarioParams{};
  return loadParams<world::ScenarioParams>(vm["scenario"].as<std::string>());
}

std::vector<double> parseList(const std::string& text, const char* option) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      throw UsageError(std::string("--") + option + " '" + text +
                       "': expected comma-separated numbers");
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(std::string("--") + option + ": expected at least one value");
  return out;
}

// The mission clock of `ftsim traverse`: the throughput baseline's master
// alone (by default the RAD750 at 133 MHz), with the throughput section's
// acquisition, drive and master costs.
MissionModels traverseModels(const Config& c) {
  MissionModels m = masterOnlyModels(c.throughput.baselineMaster(), c.throughput.processors_dir);
  m.costs = c.throughput.master_costs;
  m.acquisition_s = c.throughput.acquisition_s;
  m.drive_s = c.throughput.drive_s;
  return m;
}

int runSingle(const CommandContext& ctx, world::ScenarioParams scenario) {
  if (ctx.vm.count("seed")) scenario.seed = ctx.vm["seed"].as<std::uint64_t>();
  if (const auto e = scenario.validate())
    throw ConfigError("scenario: " + e->key + " = '" + e->value + "': expected " + e->expected);
  const std::string out_dir = ctx.vm.count("out-dir") ? ctx.vm["out-dir"].as<std::string>() : "";
  InProcessComputer computer(ctx.config.throughput.baselineMaster());
  YardTraverse traverse(scenario, ctx.config.world, ctx.config.gestalt, ctx.config.traverse,
                        computer, traverseModels(ctx.config));
  spdlog::info("traverse '{}' seed {}: start ({:.2f}, {:.2f}) goal ({:.2f}, {:.2f}), {} rocks",
               scenario.name, scenario.seed, scenario.start[0], scenario.start[1], scenario.goal[0],
               scenario.goal[1], traverse.scene().rocks().size());
  TraverseWriter writer(out_dir, scenario, ctx.config, &traverse.scene());
  const TraverseSummary sum = traverse.run([&](const CycleRecord& r, const CycleView* picture) {
    writer.cycle(r, picture);
    if (!ctx.json) ctx.out << formatCycleLine(r) << "\n";
  });
  writer.finish(traverse, sum);
  if (ctx.json) {
    ctx.out << summaryJson(scenario, sum) << "\n";
  } else {
    ctx.out << formatSummary(scenario, sum);
    if (!out_dir.empty())
      ctx.out << "wrote " << out_dir
              << "/{cycles.csv,cycles.jsonl,traverse.png,diagnostic_*.png}\n";
  }
  return kExitOk;
}

struct SweepCell {
  int traverses = 0, reached = 0, hazard = 0;
  double path_ratio_sum = 0, miss_sum = 0;
  int path_ratio_n = 0, arrived_off = 0;
  long cycles = 0;
};

int runSweep(const CommandContext& ctx, const world::ScenarioParams& base) {
  const std::vector<double> ks = parseList(
      ctx.vm.count("k") ? ctx.vm["k"].as<std::string>() : "0.02,0.05,0.10,0.15,0.19", "k");
  const int seeds = ctx.vm["seeds"].as<int>();
  if (seeds <= 0) throw UsageError("--seeds " + std::to_string(seeds) + ": expected a count > 0");
  for (const double k : ks)
    if (k < 0.01 || k > 0.5)
      throw UsageError("--k " + std::to_string(k) + ": expected abundances in [0.01, 0.5]");
  const std::uint64_t first_seed = ctx.vm.count("seed") ? ctx.vm["seed"].as<std::uint64_t>() : 1;
  int threads = ctx.vm["threads"].as<int>();
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Every (k, seed) traverse is independent: the same results on any number
  // of threads.
  std::vector<std::pair<std::size_t, std::uint64_t>> jobs;
  for (std::size_t i = 0; i < ks.size(); ++i)
    for (int s = 0; s < seeds; ++s) jobs.push_back({i, first_seed + static_cast<std::uint64_t>(s)});
  std::vector<TraverseSummary> results(jobs.size());
  std::atomic<std::size_t> next{0};
  std::mutex log_mutex;
  auto worker = [&] {
    for (std::size_t j; (j = next++) < jobs.size();) {
      world::ScenarioParams sc = base;
      sc.rock_abundance = ks[jobs[j].first];
      sc.seed = jobs[j].second;
      TraverseParams tp = ctx.config.traverse;
      tp.picture_every = 0;
      InProcessComputer computer(ctx.config.throughput.baselineMaster());
      YardTraverse t(sc, ctx.config.world, ctx.config.gestalt, tp, computer,
                     traverseModels(ctx.config));
      results[j] = t.run();
      std::lock_guard lock(log_mutex);
      spdlog::info("k {:.2f} seed {}: {} after {} cycles", sc.rock_abundance, sc.seed,
                   toString(results[j].end), results[j].cycles);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  std::vector<SweepCell> cells(ks.size());
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    SweepCell& c = cells[jobs[j].first];
    const TraverseSummary& r = results[j];
    ++c.traverses;
    c.reached += r.end == TraverseEnd::kReachedGoal;
    c.hazard += r.hazards != 0;
    c.cycles += r.cycles;
    if (r.end == TraverseEnd::kReachedGoal && r.straight_distance > 0) {
      c.path_ratio_sum += r.path_length / r.straight_distance;
      ++c.path_ratio_n;
    }
    if (r.end == TraverseEnd::kArrivedOffGoal) {
      ++c.arrived_off;
      c.miss_sum += r.final_distance;
    }
  }
  if (!ctx.json)
    ctx.out << "scenario " << base.name << ", seeds " << first_seed << ".."
            << first_seed + seeds - 1 << "\n"
            << "     k  traverses  reached %  hazard %  path/straight  cycles  arrived off goal %  "
               "miss m\n";
  for (std::size_t i = 0; i < ks.size(); ++i) {
    const SweepCell& c = cells[i];
    const double reached = 100.0 * c.reached / c.traverses, hazard = 100.0 * c.hazard / c.traverses;
    const double ratio = c.path_ratio_n ? c.path_ratio_sum / c.path_ratio_n : std::nan("");
    const double off = 100.0 * c.arrived_off / c.traverses;
    const double miss = c.arrived_off ? c.miss_sum / c.arrived_off : std::nan("");
    const double cycles = static_cast<double>(c.cycles) / c.traverses;
    if (ctx.json) {
      ctx.out << JsonLine()
                     .add("k", ks[i])
                     .add("traverses", c.traverses)
                     .add("reached_pct", reached)
                     .add("hazard_pct", hazard)
                     .add("path_ratio", ratio)
                     .add("cycles", cycles)
                     .add("arrived_off_goal_pct", off)
                     .add("arrived_off_goal_miss_m", miss)
              << "\n";
    } else {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%6.2f  %9d  %9.1f  %8.1f  %13.3f  %6.1f  %18.1f  %6.2f\n",
                    ks[i], c.traverses, reached, hazard, ratio, cycles, off, miss);
      ctx.out << buf;
    }
  }
  if (!ctx.json)
    ctx.out << "reached = true position within goal-tolerance; path/straight is over those; "
               "hazard = entered (ground truth); arrived off goal = stopped where the odometry "
               "estimate said the goal was, miss = its true distance to the goal\n";
  return kExitOk;
}

int runTraverse(const CommandContext& ctx) {
  const world::ScenarioParams scenario = loadScenario(ctx.vm);
  if (ctx.vm["sweep"].as<bool>()) return runSweep(ctx, scenario);
  for (const char* o : {"k", "seeds"})
    if (ctx.vm.count(o) && !ctx.vm[o].defaulted())
      throw UsageError(std::string("--") + o + " only applies with --sweep");
  return runSingle(ctx, scenario);
}

}  // namespace

std::vector<CommandSpec> traverseCommands() {
  return {
      {"traverse",
       "drive a scenario closed-loop: render, stereo, GESTALT, drive with slip (in one process)",
       "[--scenario FILE] [--seed S] [--out-dir DIR] | --sweep [--k LIST] [--seeds N]",
       [](po::options_description& d) {
         d.add_options()("scenario", po::value<std::string>()->value_name("FILE"),
                         "scenario YAML (configs/scenarios/*.yaml; default: the built-in "
                         "Pathfinder-like scenario)")(
             "seed", po::value<std::uint64_t>()->value_name("S"),
             "override the scenario's seed (with --sweep: the first seed; default: the scenario's "
             "/ 1)")("out-dir", po::value<std::string>()->value_name("DIR"),
                     "write cycles.csv, cycles.jsonl, traverse.png and diagnostic pictures here "
                     "(default: none)")("sweep", po::bool_switch(),
                                        "run many traverses over rock abundance and seeds instead")(
             "k", po::value<std::string>()->value_name("LIST"),
             "with --sweep: rock abundances (default: 0.02,0.05,0.10,0.15,0.19)")(
             "seeds", po::value<int>()->default_value(20), "with --sweep: seeds per abundance")(
             "threads", po::value<int>()->default_value(0),
             "with --sweep: traverses in parallel (0 = one per core)");
       },
       runTraverse, true, true},
  };
}

}  // namespace ftsim::app
