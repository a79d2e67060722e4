// `ftsim campaign`: fault campaigns (run, status, summary) over a SQLite
// database; see campaign/include/ftsim/campaign/campaign.h.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "campaign_config.h"
#include "ftsim/app/cli.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/json.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/campaign/campaign.h"
#include "ftsim/campaign/store.h"
#include "ftsim/campaign/summary.h"
#include "report_script.h"

namespace ftsim::app {

// campaign_config.h (shared with ftsim report).
campaign::CampaignInputs campaignInputs(const Config& c) {
  campaign::CampaignInputs in;
  in.params = c.campaign;
  in.run = runInputs(c);
  in.inject = c.inject;
  Config canonical = c;
  canonical.campaign.jobs = 0;
  in.config_text = dumpConfig(canonical);
  return in;
}

Config storedConfig(const campaign::Store& store) {
  const auto row = store.campaign();
  if (!row) throw InputError(store.path() + ": holds no campaign yet");
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() /
      ("ftsim-campaign-config-" + std::to_string(::getpid()) + ".yaml");
  writeFileAtomically(tmp.string(), row->config_text);
  struct Remove {
    std::filesystem::path p;
    ~Remove() {
      std::error_code ec;
      std::filesystem::remove(p, ec);
    }
  } remove{tmp};
  return loadConfig(tmp.string());
}

std::vector<std::string> architectureOrder(const Config& c) {
  std::vector<std::string> order = c.campaign.architectures;
  if (order.empty())
    for (const auto& a : c.throughput.architectures) order.push_back(a.name);
  return order;
}

using namespace campaign;  // NOLINT: this file drives it
namespace {

std::string fmt(const char* f, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

std::string outDirOf(const po::variables_map& vm, const std::string& name) {
  const std::string dir =
      vm.count("out-dir") ? vm["out-dir"].as<std::string>() : "out/campaign/" + name;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("--out-dir " + dir + ": cannot create it: " + ec.message());
  return dir;
}

int printSummary(const CommandContext& ctx, const Store& store, bool write_files) {
  const Config config = storedConfig(store);
  const CampaignSummary s =
      summarise(store, config.campaign, config.throughput.baseline, architectureOrder(config));
  if (ctx.json) {
    for (const JsonLine& j : summaryJson(s)) ctx.out << j << "\n";
  } else {
    ctx.out << summaryMarkdown(s);
  }
  if (!write_files) return kExitOk;
  const std::string dir = outDirOf(ctx.vm, s.campaign.name);
  const std::string csv = dir + "/campaign.csv", md = dir + "/campaign.md",
                    png = dir + "/campaign.png";
  writeFileAtomically(csv, summaryCsv(s));
  writeFileAtomically(md, summaryMarkdown(s));
  const std::string err = runReportScript("campaign_figure.py", {csv, png, s.campaign.name});
  if (!err.empty()) {
    spdlog::error("campaign picture not drawn: {}", err);
    return kExitFailure;
  }
  if (!ctx.json) ctx.out << "\nwrote " << csv << ", " << md << ", " << png << "\n";
  return kExitOk;
}

int runCampaignCmd(const CommandContext& ctx) {
  if (!ctx.vm.count("config"))
    throw UsageError("ftsim campaign needs --config configs/campaigns/NAME.yaml");
  const std::string db = ctx.vm["db"].as<std::string>();
  const CampaignInputs in = campaignInputs(ctx.config);
  const bool rank0 = !underMpi() || mpiRank() == 0;
  const bool tty = ::isatty(2) && !ctx.json;
  if (rank0 && !ctx.json)
    spdlog::info(
        "campaign {}: seed {}, {} trials planned ({} job-level and {} traverse-level "
        "per architecture and scenario), database {}",
        in.params.name, in.params.seed, planTrials(in).size(), in.params.jobTrialsEach(),
        in.params.traverse_trials, db);
  CampaignRunOptions opt;
  opt.db_path = db;
  if (ctx.vm.count("max-trials")) opt.max_trials = ctx.vm["max-trials"].as<std::uint64_t>();
  if (tty)
    opt.on_progress = [](const Progress& p) {
      const double rate = p.host_s > 0 ? static_cast<double>(p.done) / p.host_s : 0;
      const double left = static_cast<double>(p.planned - p.done_before - p.done);
      std::fprintf(stderr, "\rcampaign: %llu/%llu trials, %.1f/s, ETA %.0f s   ",
                   static_cast<unsigned long long>(p.done_before + p.done),
                   static_cast<unsigned long long>(p.planned), rate, rate > 0 ? left / rate : 0.0);
      std::fflush(stderr);
    };
  const std::uint64_t done = runCampaign(in, opt);
  if (tty) std::fprintf(stderr, "\n");
  if (!rank0) return kExitOk;
  if (!ctx.json) spdlog::info("campaign {}: {} trials run now", in.params.name, done);
  return printSummary(ctx, Store::openReadOnly(db), true);
}

int runStatus(const CommandContext& ctx) {
  const Store store = Store::openReadOnly(ctx.vm["db"].as<std::string>());
  const auto row = store.campaign();
  if (!row) throw InputError(store.path() + ": holds no campaign yet");
  std::uint64_t done = 0;
  for (const ArchitectureProgress& p : store.progress()) done += p.done;
  if (ctx.json) {
    for (const ArchitectureProgress& p : store.progress()) {
      JsonLine j;
      j.add("record", "progress")
          .add("campaign", row->name)
          .add("architecture", p.architecture)
          .add("level", ftsim::detail::enumName(p.level))
          .add("planned", p.planned)
          .add("done", p.done);
      ctx.out << j << "\n";
    }
    JsonLine j;
    j.add("record", "campaign")
        .add("campaign", row->name)
        .add("seed", row->seed)
        .add("version", row->version)
        .add("planned", row->planned)
        .add("done", done)
        .add("complete", done == row->planned);
    ctx.out << j << "\n";
    return kExitOk;
  }
  ctx.out << fmt("campaign %s (seed %llu, ftsim %s): %llu of %llu trials done%s\n",
                 row->name.c_str(), static_cast<unsigned long long>(row->seed),
                 row->version.c_str(), static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(row->planned),
                 done == row->planned ? " (complete)" : "");
  ctx.out << fmt("%-36s %-9s %9s %9s\n", "architecture", "level", "done", "planned");
  for (const ArchitectureProgress& p : store.progress())
    ctx.out << fmt("%-36s %-9s %9llu %9llu\n", p.architecture.c_str(),
                   std::string(ftsim::detail::enumName(p.level)).c_str(),
                   static_cast<unsigned long long>(p.done),
                   static_cast<unsigned long long>(p.planned));
  return kExitOk;
}

int runSummary(const CommandContext& ctx) {
  const Store store = Store::openReadOnly(ctx.vm["db"].as<std::string>());
  return printSummary(ctx, store, ctx.vm.count("out-dir") > 0);
}

int runResults(const CommandContext& ctx) {
  const Store store = Store::openReadOnly(ctx.vm["db"].as<std::string>());
  ctx.out << store.resultsText();
  return kExitOk;
}

}  // namespace

std::vector<CommandSpec> campaignCommands() {
  auto db = [](po::options_description& d, bool with_default) {
    if (with_default)
      d.add_options()("db", po::value<std::string>()->default_value("results.sqlite"),
                      "campaign database (SQLite); created, or resumed when it holds the same "
                      "campaign");
    else
      d.add_options()("db", po::value<std::string>()->required()->value_name("FILE"),
                      "campaign database (SQLite)");
  };
  return {
      {"campaign",
       "run a fault campaign (job-level and traverse-level trials) into a SQLite database, "
       "resuming it when interrupted; prints the summary",
       "--config configs/campaigns/NAME.yaml [--db FILE] [--out-dir DIR] [--json]",
       [db](po::options_description& d) {
         db(d, true);
         d.add_options()("out-dir", po::value<std::string>()->value_name("DIR"),
                         "where campaign.csv, campaign.md and campaign.png go (default "
                         "out/campaign/NAME)")(
             "max-trials", po::value<std::uint64_t>()->value_name("N"),
             "stop after N trials in this run (resume later with the same command)");
       },
       runCampaignCmd, true, true},
      {"campaign status", "progress of a campaign database, per architecture and level",
       "--db FILE [--json]", [db](po::options_description& d) { db(d, false); }, runStatus, false,
       true},
      {"campaign summary",
       "rates per outcome class with intervals, extrapolated to the environment's natural rate "
       "(per sol, per km), beside each architecture's speed-up",
       "--db FILE [--out-dir DIR] [--json]",
       [db](po::options_description& d) {
         db(d, false);
         d.add_options()("out-dir", po::value<std::string>()->value_name("DIR"),
                         "also write campaign.csv, campaign.md and campaign.png there");
       },
       runSummary, false, true},
      {"campaign results",
       "every stored result as canonical text, one line per golden run, trial and fault (which "
       "runner ran it and host times left out): diff two databases of the same campaign",
       "--db FILE", [db](po::options_description& d) { db(d, false); }, runResults, false, false},
  };
}

}  // namespace ftsim::app
