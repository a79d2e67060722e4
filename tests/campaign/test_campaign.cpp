// Fault campaigns end to end: the plan, job-level trials (history
// independence, agreement with the faulty traverse), the summary's
// extrapolation, and a campaign killed with SIGKILL at random points that
// resumes to the same database as an uninterrupted one-process run.
//
// Uses tests/campaign/tiny.yaml (4-cycle traverses). Workers are
// ftsim-coproc-fi beside this binary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <random>
#include <set>
#include <thread>

#include "ftsim/app/config.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/random.h"
#include "ftsim/campaign/campaign.h"
#include "ftsim/campaign/job_trials.h"
#include "ftsim/campaign/stats.h"
#include "ftsim/campaign/store.h"
#include "ftsim/campaign/summary.h"
#include "ftsim/fault_injection/draw.h"
#include "ftsim/fault_injection/environment.h"

namespace ftsim::campaign {
namespace {

using fault_injection::Fault;

const std::string kTiny = FTSIM_SOURCE_DIR "/tests/campaign/tiny.yaml";

CampaignInputs tinyInputs(const std::vector<std::string>& sets = {}) {
  const app::Config c = app::loadConfig(kTiny, sets);
  CampaignInputs in;
  in.params = c.campaign;
  in.run = app::runInputs(c);
  in.inject = c.inject;
  app::Config canonical = c;
  canonical.campaign.jobs = 0;
  in.config_text = app::dumpConfig(canonical);
  return in;
}

std::string scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("ftsim_campaign_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path + ext);
  return path;
}

TEST(CampaignParams, SizesJobTrialsByMarginAndParsesTargetMixes) {
  CampaignParams p;
  p.job_trials = 0;
  p.margin = 0.03;
  EXPECT_EQ(p.jobTrialsEach(), 1067u);
  p.job_trials = 12;
  EXPECT_EQ(p.jobTrialsEach(), 12u);
  EXPECT_FALSE(p.targetMix());
  p.targets = "data=2, code=1";
  const auto mix = p.targetMix();
  ASSERT_TRUE(mix);
  EXPECT_EQ((*mix)[static_cast<std::size_t>(fault_injection::HitCategory::kWorkingData)], 2);
  EXPECT_EQ((*mix)[static_cast<std::size_t>(fault_injection::HitCategory::kCode)], 1);
  EXPECT_EQ((*mix)[static_cast<std::size_t>(fault_injection::HitCategory::kRegister)], 0);
}

TEST(CampaignParams, ABadKeyIsRejectedAtLoadNamingIt) {
  for (const std::string set :
       {"campaign.targets=cache=1", "campaign.targets=code=-1", "campaign.margin=1.5",
        "campaign.acceleration=0", "campaign.traverse-trials=-1"}) {
    try {
      tinyInputs({set});
      ADD_FAILURE() << set << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(set.substr(0, set.find('='))), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(campaignArchitectures(tinyInputs({"campaign.architectures=[nope]"})), ConfigError);
}

TEST(Plan, IsAPureFunctionOfTheConfig) {
  const CampaignInputs in = tinyInputs();
  const std::vector<TrialSpec> a = planTrials(in), b = planTrials(in);
  ASSERT_EQ(a.size(), 3u * (6 + 1));
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].index, i);
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].architecture, b[i].architecture);
    seeds.insert(a[i].seed);
  }
  EXPECT_EQ(seeds.size(), a.size());
  EXPECT_EQ(a[0].level, TrialLevel::kJob);
  EXPECT_EQ(a[6].level, TrialLevel::kTraverse);
  // Another campaign seed, other trial seeds.
  EXPECT_NE(planTrials(tinyInputs({"campaign.seed=4"}))[0].seed, a[0].seed);
}

// What a job-level trial decided, in comparable form.
std::string outcomeText(const JobTrial& t) {
  return std::string(fault_injection::toString(t.fault.outcome)) + " " +
         (t.fault.replica ? std::string(fault_injection::toString(t.fault.replica->outcome))
                          : "-") +
         " " + std::string(fault_injection::toString(t.job.outcome)) + " [" + t.job.decisions +
         "] arc=" + (t.arc_as_golden ? "golden" : "differs");
}

std::vector<Fault> drawn(const experiments::ArchitectureParams& arch,
                         const experiments::RunInputs& run, const std::string& targets, int n) {
  CampaignParams p;
  p.targets = targets;
  const auto env = fault_injection::loadEnvironment("mars-surface");
  const auto d = experiments::drawInputFor(arch, run, env, 1.0, 0);
  std::vector<Fault> out;
  for (int i = 0; i < n; ++i)
    out.push_back(fault_injection::drawLiveFault(d, mix64(77 + i), p.targetMix()).fault);
  return out;
}

TEST(JobTrials, OutcomesDoNotDependOnWhichTrialsRanBeforeOnTheWorker) {
  const CampaignInputs in = tinyInputs();
  const experiments::RunInputs run = inputsFor(in, in.run.throughput.scenario);
  for (const std::string name : {"simplex-g4", "dmr-temporal-g4"}) {
    const auto& arch = experiments::architectureNamed(run, name);
    // Every category, so that scrubbing (code flipped back, restarts after
    // persistent and register upsets, replaced workers) is exercised.
    const std::vector<Fault> faults =
        drawn(arch, run, "register=1,data=1,code=1,persistent=1,link=1,interrupt=1", 12);
    std::vector<std::string> forward(faults.size()), backward(faults.size());
    {
      JobReplayer r(arch, run, in.inject);
      for (std::size_t i = 0; i < faults.size(); ++i) forward[i] = outcomeText(r.run(faults[i]));
    }
    {
      JobReplayer r(arch, run, in.inject);
      for (std::size_t i = faults.size(); i-- > 0;) backward[i] = outcomeText(r.run(faults[i]));
    }
    for (std::size_t i = 0; i < faults.size(); ++i)
      EXPECT_EQ(forward[i], backward[i]) << name << ": " << fault_injection::format(faults[i]);
  }
}

TEST(JobTrials, AJobFaultDoesWhatItDoesInTheTraverse) {
  const CampaignInputs in = tinyInputs();
  const experiments::RunInputs run = inputsFor(in, in.run.throughput.scenario);
  int sdc = 0;
  for (const std::string name : {"simplex-g4", "dmr-temporal-g4", "master-only-rad750-133"}) {
    const auto& arch = experiments::architectureNamed(run, name);
    JobReplayer r(arch, run, in.inject);
    // Data upsets only (a fresh traverse's workers are cold; the replayer's
    // are warm, which changes what state kept between jobs is there).
    for (const Fault& f : drawn(arch, run, "data=1", 8)) {
      const JobTrial t = r.run(f);
      experiments::RunOptions cut;
      cut.cycles = f.cycle + 1;
      const experiments::FaultRunResult full =
          experiments::runWithFaults(arch, run, {f}, in.inject, {}, cut);
      ASSERT_EQ(full.verdict.faults.size(), 1u);
      const auto& fv = full.verdict.faults.front();
      EXPECT_EQ(t.fault.outcome, fv.outcome) << name << ": " << fault_injection::format(f);
      ASSERT_TRUE(fv.job);
      EXPECT_EQ(t.job.outcome, *fv.job) << name << ": " << fault_injection::format(f);
      // The arc of the cycle, judged directly, is the traverse's.
      const auto c = static_cast<std::size_t>(f.cycle);
      const auto& a = full.records.at(c);
      const auto& g = r.golden().records.at(c);
      const bool golden_arc = a.chosen == g.chosen && a.command == g.command && a.safe == g.safe;
      if (t.job.outcome != fault_injection::JobOutcome::kDue) {
        EXPECT_EQ(t.arc_as_golden, golden_arc) << name << ": " << fault_injection::format(f);
      }
      sdc += t.job.outcome == fault_injection::JobOutcome::kSdc;
    }
  }
  EXPECT_GE(sdc, 3) << "too few silent corruptions to compare the arcs they lead to";
}

TEST(Summary, ExtrapolatesWithTheGoldenRatesAndIntervals) {
  const std::string db = scratch("summary.sqlite");
  Store s = Store::open(db);
  CampaignRow c;
  c.name = "synthetic";
  c.config_digest = "x";
  c.planned = 120;
  s.begin(c);
  GoldenRow g;
  g.architecture = "a";
  g.scenario = "s";
  g.cycles = 10;
  g.mission_s = 400;  // 40 s per cycle
  g.metres = 4;       // 0.4 m per cycle
  g.compute_s = 2;
  g.live_upsets_per_cycle = 0.001;
  g.upsets_per_hour = 0.1;
  s.putGolden(g);
  for (std::uint64_t i = 0; i < 100; ++i) {
    TrialResult t;
    t.index = i;
    t.architecture = "a";
    t.scenario = "s";
    t.job_outcome = i < 5 ? "sdc" : "correct";
    t.arc_as_golden = i >= 2;  // 2 of the 5 SDCs changed the arc
    FaultRow f;
    f.text = "cycle=0,target=data";
    t.faults.push_back(f);
    s.insert(t);
  }
  for (std::uint64_t i = 100; i < 120; ++i) {
    TrialResult t;
    t.index = i;
    t.level = TrialLevel::kTraverse;
    t.architecture = "a";
    t.scenario = "s";
    t.end = t.golden_end = "budget";
    t.hazards = i == 100 ? 1u : 0u;  // one traverse of 20 entered a hazard
    for (int k = 0; k < 4; ++k) t.faults.push_back(FaultRow{});  // 4 upsets drawn each
    s.insert(t);
  }
  CampaignParams p;
  p.drive_hours_per_sol = 4;
  p.acceleration = 100;
  const CampaignSummary sum = summarise(s, p, "a");
  ASSERT_EQ(sum.architectures.size(), 1u);
  const ArchitectureSummary& a = sum.architectures[0];
  const double cycles_per_sol = 4 * 3600 / 40.0;  // 360
  const Rate wrong = rateOf(2, 100);
  EXPECT_DOUBLE_EQ(a.wrong_arc.ci.estimate, 0.02);
  EXPECT_NEAR(a.wrong_arcs_per_1000_sols.estimate, 0.02 * 0.001 * cycles_per_sol * 1000, 1e-12);
  EXPECT_NEAR(a.wrong_arcs_per_1000_sols.high, wrong.ci.high * 0.001 * cycles_per_sol * 1000,
              1e-12);
  EXPECT_NEAR(a.wrong_arcs_per_km.estimate, 0.02 * 0.001 * (1000 / 0.4), 1e-12);
  EXPECT_NEAR(a.sdc.ci.estimate, 0.05, 1e-15);
  // Traverse level: 1/20 per traverse over 4 upsets a traverse, at 0.4
  // natural upsets per sol.
  EXPECT_TRUE(a.hazards_measured);
  EXPECT_NEAR(a.hazards_per_1000_sols.estimate, (1.0 / 20) / 4 * 0.4 * 1000, 1e-12);
  EXPECT_NEAR(a.p_two_per_cycle_natural, probAtLeastTwo(0.1 * 40 / 3600), 1e-18);
  EXPECT_NEAR(a.p_two_per_cycle_accelerated, probAtLeastTwo(100 * 0.1 * 40 / 3600), 1e-15);
  EXPECT_DOUBLE_EQ(a.speedup, 1.0);

  // Upsets drawn with another mix than nature's: no job-level rates per sol.
  p.targets = "data=1";
  const CampaignSummary mixed = summarise(s, p, "a");
  EXPECT_FALSE(mixed.natural_targets);
  EXPECT_EQ(mixed.architectures[0].wrong_arcs_per_1000_sols.high, 0);
  EXPECT_NE(summaryMarkdown(mixed).find("n/a (targets not natural)"), std::string::npos);
  EXPECT_DOUBLE_EQ(mixed.architectures[0].wrong_arc.ci.estimate, 0.02);  // the proportions stay
}

// Runs the campaign in a child process (the coordinator and its forked
// runners, as `ftsim campaign` does); returns the child's pid.
pid_t startCampaign(const CampaignInputs& in, const std::string& db) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 0;
    try {
      CampaignRunOptions o;
      o.db_path = db;
      runCampaign(in, o);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "campaign child: %s\n", e.what());
      code = 1;
    }
    ::_exit(code);
  }
  return pid;
}

std::size_t storedTrials(const std::string& db) {
  try {
    return Store::openReadOnly(db).doneIndices().size();
  } catch (const InputError&) {
    return 0;  // not created yet
  }
}

TEST(Campaign, KilledAtRandomPointsItResumesToTheResultsOfAnUninterruptedRun) {
  const CampaignInputs one = tinyInputs({"campaign.jobs=1"});
  const CampaignInputs two = tinyInputs({"campaign.jobs=2"});
  const std::size_t planned = planTrials(one).size();
  // The golden runs once, here: every campaign child forked below inherits
  // them (as forked runners inherit the coordinator's).
  goldenRows(one);

  const std::string clean = scratch("clean.sqlite");
  {
    const pid_t pid = startCampaign(one, clean);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  ASSERT_EQ(storedTrials(clean), planned);

  const std::string killed = scratch("killed.sqlite");
  std::mt19937 rng(20261218);
  std::size_t before = 0;
  for (int k = 0; k < 3; ++k) {
    // Kill it once it has stored a few more trials, at a random moment.
    const std::size_t target =
        std::min(planned - 1, before + 1 + std::uniform_int_distribution<std::size_t>(0, 5)(rng));
    const pid_t pid = startCampaign(two, killed);
    int status = 0;
    bool exited = false;
    while (storedTrials(killed) < target) {
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!exited) {
      std::this_thread::sleep_for(
          std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 60)(rng)));
      ::kill(pid, SIGKILL);
      ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    }
    const std::size_t now = storedTrials(killed);
    EXPECT_GE(now, before) << "a resumed campaign lost trials";
    before = now;
    // Every stored trial is whole (trials() checks fault counts).
    EXPECT_NO_THROW(Store::openReadOnly(killed).trials());
  }
  {
    const pid_t pid = startCampaign(two, killed);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  ASSERT_EQ(storedTrials(killed), planned);
  EXPECT_EQ(Store::openReadOnly(killed).resultsText(), Store::openReadOnly(clean).resultsText());

  // The same database with another configuration is refused, untouched.
  const std::string results = Store::openReadOnly(killed).resultsText();
  CampaignRunOptions o;
  o.db_path = killed;
  EXPECT_THROW(runCampaign(tinyInputs({"campaign.seed=99"}), o), InputError);
  EXPECT_EQ(Store::openReadOnly(killed).resultsText(), results);
}

}  // namespace
}  // namespace ftsim::campaign
