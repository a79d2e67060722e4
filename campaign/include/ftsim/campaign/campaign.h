// A fault campaign: many trials, each one fault (job-level) or one faulty
// traverse (traverse-level), judged against golden runs, written to a
// database one transaction per trial, on every core of this machine or on
// the ranks of an MPI job.
//
// The plan is a pure function of the configuration: trial i has its level,
// architecture, scenario and seed (drawn from the campaign seed and i), and
// its faults are drawn from that seed alone. So any process can run any
// trial, in any order, and get the same result: a campaign resumes by
// running the trials the database lacks, splits over processes by handing
// out indices, and ends with the same database however it was split or
// interrupted.
//
// Processes. The coordinator owns the database: it runs the golden runs,
// records them, then hands trial indices to runners and commits each
// result as it arrives. On one machine the runners are forked children
// (they share the golden runs the coordinator computed); under mpirun rank 0
// is the coordinator and every other rank a runner that computes the golden
// runs itself and checks they match the database's. A killed coordinator
// takes its forked runners with it (PR_SET_PDEATHSIG); their workers exit
// when their connection closes.
//
// Single-threaded per process.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/campaign/store.h"
#include "ftsim/campaign/trial_result.h"
#include "ftsim/experiments/fault_run.h"
#include "ftsim/fault_injection/susceptibility.h"

namespace ftsim::campaign {

struct CampaignParams {
  std::string name = "default";  ///< label stored with the results
  std::uint64_t seed = 1;        ///< every trial's seed is drawn from it (printed, stored)
  /// Radiation environment (configs/environments/NAME.yaml or a file).
  std::string environment = "mars-surface";
  /// Traverse-level upset rate multiplier: chosen so that two upsets in one
  /// navigation cycle stay rare (the summary reports that probability).
  double acceleration = 400;
  /// Architectures of throughput.architectures to compare; empty = all.
  std::vector<std::string> architectures;
  /// Scenarios traversed; empty = throughput.scenario.
  std::vector<std::string> scenarios;
  /// What job-level upsets hit on a co-processor: "natural" (each part's
  /// category weights, susceptibility.h) or weights per category,
  /// "register=1,data=2,code=1,persistent=0,link=0,interrupt=0".
  std::string targets = "natural";
  /// Job-level trials per architecture and scenario; 0 = sized by margin.
  int job_trials = 0;
  /// Wanted margin of error of a job-level outcome proportion (Leveugle et
  /// al. 2009 with p = 0.5, infinite population): 0.05 → 384 trials.
  double margin = 0.05;
  double confidence = 0.95;  ///< of the margin and of every interval reported
  int traverse_trials = 4;   ///< traverse-level trials per architecture and scenario; >= 0
  /// Runner processes on this machine; 0 = one per core. (Under mpirun:
  /// every rank but 0 is one runner.)
  int jobs = 0;
  /// [h] of driving per sol, for rates per sol (MER-class rovers drove a
  /// few hours a sol: an estimate).
  double drive_hours_per_sol = 4;

  template <class V>
  void visit(V& v) {
    v("name", name, "", "campaign label, stored with its results");
    v("seed", seed, "", "seed every trial's own seed is drawn from");
    v("environment", environment, "",
      "radiation environment (configs/environments/NAME.yaml or a file)");
    v("acceleration", acceleration, "",
      "traverse-level upset-rate multiplier (keep P(two upsets in a cycle) small); > 0");
    v("architectures", architectures, "",
      "names from throughput.architectures to compare; empty = all of them");
    v("scenarios", scenarios, "", "scenario files; empty = throughput.scenario");
    v("targets", targets, "",
      "job-level upset targets on co-processors: natural, or category=weight,... over register, "
      "data, code, persistent, link, interrupt");
    v("job-trials", job_trials, "",
      "job-level trials per architecture and scenario; 0 = sized by margin (Leveugle 2009)");
    v("margin", margin, "", "wanted margin of error of job-level proportions; in (0, 1)");
    v("confidence", confidence, "", "confidence of margin and intervals; in (0, 1)");
    v("traverse-trials", traverse_trials, "",
      "faulty traverses per architecture and scenario; >= 0");
    v("jobs", jobs, "", "runner processes on this machine; 0 = one per core");
    v("drive-hours-per-sol", drive_hours_per_sol, "h",
      "hours of driving per sol, for rates per sol; > 0");
  }
  ParamCheck validate() const;

  /// Job-level trials per architecture and scenario (job-trials, or the
  /// sample size for margin).
  std::uint64_t jobTrialsEach() const;
  /// The category weights of `targets`; nullopt for natural. Throws
  /// InputError naming the bad entry.
  std::optional<fault_injection::CategoryArray> targetMix() const;
};

/// One trial of the plan.
struct TrialSpec {
  std::uint64_t index = 0;
  TrialLevel level = TrialLevel::kJob;
  std::string architecture, scenario;
  std::uint64_t seed = 0;
};

/// What a campaign runs on: the configuration's inputs, with the campaign
/// section and the configuration's text (stored, and digested to recognise
/// the campaign when it resumes).
struct CampaignInputs {
  CampaignParams params;
  experiments::RunInputs run;  ///< throughput.scenario is replaced per trial
  experiments::InjectParams inject;
  std::string config_text;
};

/// Every trial in index order: per scenario, per architecture, its
/// job-level trials then its traverse-level ones.
std::vector<TrialSpec> planTrials(const CampaignInputs& in);

/// The architectures the campaign compares (CampaignParams::architectures
/// resolved against throughput.architectures; InputError for a bad name).
std::vector<experiments::ArchitectureParams> campaignArchitectures(const CampaignInputs& in);
/// The scenarios it traverses.
std::vector<std::string> campaignScenarios(const CampaignInputs& in);
/// The run inputs of one scenario.
experiments::RunInputs inputsFor(const CampaignInputs& in, const std::string& scenario);

/// Runs trials in this process (a runner), keeping job replayers (and their
/// workers) from trial to trial.
class TrialRunner {
 public:
  explicit TrialRunner(const CampaignInputs& in);
  ~TrialRunner();
  TrialResult run(const TrialSpec& spec);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The golden reference rows of the campaign (running the golden runs, and
/// the jobs job-level trials need, when this process has not yet).
std::vector<GoldenRow> goldenRows(const CampaignInputs& in);

struct Progress {
  std::uint64_t planned = 0, done_before = 0, done = 0;  ///< done: in this run
  double host_s = 0;                                     ///< since the trials started
};

struct CampaignRunOptions {
  std::string db_path;
  /// Called after each committed trial (progress lines).
  std::function<void(const Progress&)> on_progress;
  /// Stop after this many trials in this run (0 = all): for tests that
  /// interrupt a campaign.
  std::uint64_t max_trials = 0;
};

/// Runs the campaign to the end (or max_trials), resuming a database that
/// holds some of it. Under mpirun: rank 0 coordinates, other ranks run
/// trials (the function returns on every rank). Returns the trials done by
/// this run.
std::uint64_t runCampaign(const CampaignInputs& in, const CampaignRunOptions& options);

/// This build's version (project version and commit), stored with every
/// campaign it begins.
std::string buildVersion();

/// True when this process is a rank of an MPI job with more than one rank.
bool underMpi();
/// This process's rank in that job (Open MPI, PMIx or PMI variables); 0 otherwise.
int mpiRank();

}  // namespace ftsim::campaign
