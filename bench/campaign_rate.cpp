// How fast fault campaigns run on this machine (issue 13, "Scale"):
//
//   campaign_rate [--json] [--config FILE] [--architecture NAME]
//                 [--trials N] [--traverses N]
//
// Cases, measured in the same run, beside their fault-free peers:
//
//   job_campaign      job-level trials (one upset drawn from the
//                     environment's natural mix, replayed into one job of the
//                     golden traverse, judged and committed to SQLite) run by
//                     `runCampaign` with one runner per core: injected jobs
//                     per second, wall time. Target >= 200 /s on 2 cores.
//   job_one_process   the same trials in this process (TrialRunner), and
//   job_fault_free    the same jobs run for real under the policy without a
//                     fault (nothing served from the golden run): what the
//                     jobs themselves cost. ratio = injected / fault-free.
//   traverse          traverse-level trials (accelerated Poisson upsets over
//                     the whole closed loop, replayed from the golden run
//                     where nothing differs) in this process, per minute, and
//   traverse_fault_free  the same traverse run in full (rendering and every
//                     job) without faults, per minute.
//
// Golden runs are computed before timing (a campaign does that once).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>

#include "ftsim/app/config.h"
#include "ftsim/base/json.h"
#include "ftsim/base/random.h"
#include "ftsim/campaign/campaign.h"
#include "ftsim/campaign/job_trials.h"
#include "ftsim/campaign/store.h"

using namespace ftsim;            // NOLINT
using namespace ftsim::campaign;  // NOLINT

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Options {
  bool json = false;
  std::string config = std::string(FTSIM_SOURCE_DIR) + "/configs/campaigns/default.yaml";
  std::string architecture = "simplex-g4";
  int trials = 400;
  int traverses = 4;
};

int usage(const std::string& bad) {
  std::cerr << "campaign_rate: " << bad
            << "\nusage: campaign_rate [--json] [--config FILE] [--architecture NAME] "
               "[--trials N] [--traverses N]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--json") {
      o.json = true;
    } else if (a == "--config") {
      o.config = value();
    } else if (a == "--architecture") {
      o.architecture = value();
    } else if (a == "--trials" || a == "--traverses") {
      const std::string v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end || n < 1 || n > 1000000)
        return usage(a + " " + v + ": expected a count in [1, 1000000]");
      (a == "--trials" ? o.trials : o.traverses) = static_cast<int>(n);
    } else {
      return usage("unknown option '" + a + "'");
    }
  }
  // Logs (lost workers, …) go to stderr: stdout is the table or JSON Lines.
  spdlog::set_default_logger(spdlog::stderr_color_mt("campaign_rate"));
  // Paths in the configs are relative to the source tree.
  std::filesystem::current_path(FTSIM_SOURCE_DIR);
  try {
    const app::Config config = app::loadConfig(o.config);
    CampaignInputs in;
    in.params = config.campaign;
    in.params.architectures = {o.architecture};
    in.params.job_trials = o.trials;
    in.params.traverse_trials = 0;
    in.run = app::runInputs(config);
    in.inject = config.inject;
    in.config_text = app::dumpConfig(config) + "# campaign_rate " + o.architecture;
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

    auto t0 = std::chrono::steady_clock::now();
    goldenRows(in);
    const double golden_s = secondsSince(t0);

    // Campaign, one runner per core.
    const std::string db = (std::filesystem::temp_directory_path() /
                            ("campaign_rate_" + std::to_string(::getpid()) + ".sqlite"))
                               .string();
    CampaignRunOptions run;
    run.db_path = db;
    t0 = std::chrono::steady_clock::now();
    const std::uint64_t done = runCampaign(in, run);
    const double campaign_s = secondsSince(t0);
    for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db + ext);

    // One process: injected, then fault-free real runs of the same jobs.
    const std::vector<TrialSpec> plan = planTrials(in);
    TrialRunner runner(in);
    t0 = std::chrono::steady_clock::now();
    for (const TrialSpec& t : plan) runner.run(t);
    const double one_s = secondsSince(t0);

    const experiments::RunInputs inputs = inputsFor(in, in.run.throughput.scenario);
    const experiments::ArchitectureParams& arch =
        experiments::architectureNamed(inputs, o.architecture);
    JobReplayer replayer(arch, inputs, in.inject);
    const std::size_t jobs = replayer.jobs().size();
    t0 = std::chrono::steady_clock::now();
    int equal = 0;
    for (int k = 0; k < o.trials; ++k)
      equal += replayer.runFaultFree(static_cast<std::size_t>(k) % jobs);
    const double clean_s = secondsSince(t0);

    // Traverse level, one process.
    t0 = std::chrono::steady_clock::now();
    std::size_t upsets = 0;
    for (int k = 0; k < o.traverses; ++k) {
      TrialSpec t;
      t.index = static_cast<std::uint64_t>(k);
      t.level = TrialLevel::kTraverse;
      t.architecture = o.architecture;
      t.scenario = in.run.throughput.scenario;
      t.seed = mix64(1000 + static_cast<std::uint64_t>(k));
      upsets += runner.run(t).faults.size();
    }
    const double trav_s = secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    experiments::RunOptions full;
    full.fast_forward = false;
    for (int k = 0; k < o.traverses; ++k)
      experiments::runWithFaults(arch, inputs, {}, in.inject, {}, full);
    const double trav_clean_s = secondsSince(t0);

    const double job_rate = static_cast<double>(done) / campaign_s;
    const double one_rate = o.trials / one_s, clean_rate = o.trials / clean_s;
    const double trav_rate = 60.0 * o.traverses / trav_s;
    const double trav_clean_rate = 60.0 * o.traverses / trav_clean_s;
    if (o.json) {
      JsonLine j;
      j.add("bench", "campaign_rate")
          .add("architecture", o.architecture)
          .add("cores", cores)
          .add("golden_s", golden_s)
          .add("job_trials", static_cast<std::uint64_t>(done))
          .add("job_campaign_injected_per_s", job_rate)
          .add("job_campaign_target_per_s", 200)
          .add("job_campaign_meets_target", job_rate >= 200)
          .add("job_one_process_injected_per_s", one_rate)
          .add("job_one_process_fault_free_per_s", clean_rate)
          .add("job_injected_over_fault_free", one_rate / clean_rate)
          .add("job_fault_free_equal_golden", equal)
          .add("traverses", o.traverses)
          .add("traverse_upsets_drawn", static_cast<std::uint64_t>(upsets))
          .add("traverse_injected_per_min", trav_rate)
          .add("traverse_fault_free_full_per_min", trav_clean_rate)
          .add("traverse_injected_over_fault_free", trav_rate / trav_clean_rate);
      std::cout << j << "\n";
    } else {
      std::printf("campaign_rate: %s, %d cores, golden runs %.1f s (before timing)\n",
                  o.architecture.c_str(), cores, golden_s);
      std::printf("%-34s %12s %12s\n", "case", "rate", "unit");
      std::printf("%-34s %12.1f %12s  (target >= 200 /s: %s)\n", "job_campaign (all cores, SQLite)",
                  job_rate, "jobs/s", job_rate >= 200 ? "met" : "NOT met");
      std::printf("%-34s %12.1f %12s\n", "job_one_process injected", one_rate, "jobs/s");
      std::printf("%-34s %12.1f %12s  (%d of %d equal golden)\n", "job_one_process fault-free",
                  clean_rate, "jobs/s", equal, o.trials);
      std::printf("%-34s %12.2f %12s\n", "  injected / fault-free", one_rate / clean_rate, "");
      std::printf("%-34s %12.1f %12s  (%zu upsets drawn)\n", "traverse injected (replayed)",
                  trav_rate, "/min", upsets);
      std::printf("%-34s %12.1f %12s\n", "traverse fault-free (full run)", trav_clean_rate, "/min");
    }
  } catch (const std::exception& e) {
    std::cerr << "campaign_rate: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
