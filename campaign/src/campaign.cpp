#include "ftsim/campaign/campaign.h"

#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <opencv2/core/utility.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/base/random.h"
#include "ftsim/campaign/job_trials.h"
#include "ftsim/campaign/stats.h"
#include "ftsim/campaign/store.h"
#include "ftsim/fault_injection/draw.h"
#include "ftsim/fault_injection/environment.h"
#include "ftsim/voter/vote.h"
#include "mpi_link.h"
#include "runner_link.h"

namespace ftsim::campaign {

using experiments::ArchitectureParams;
using experiments::RunInputs;
using fault_injection::CategoryArray;
using fault_injection::HitCategory;

namespace {

// Salt of the trial seeds (the campaign seed's own stream).
constexpr std::uint64_t kTrialStream = 0x7E1A15EEDull;

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

}  // namespace

ParamCheck CampaignParams::validate() const {
  if (auto e = firstError({
          checkThat(!name.empty(), "name", name, "a non-empty label"),
          checkThat(!environment.empty(), "environment", environment, "an environment name"),
          checkThat(acceleration > 0 && std::isfinite(acceleration), "acceleration", acceleration,
                    "a factor > 0"),
          checkRange("job-trials", job_trials, 0, 10000000),
          checkThat(margin > 0 && margin < 1, "margin", margin, "a value in (0, 1)"),
          checkThat(confidence > 0 && confidence < 1, "confidence", confidence,
                    "a value in (0, 1)"),
          checkRange("traverse-trials", traverse_trials, 0, 1000000),
          checkRange("jobs", jobs, 0, 4096),
          checkThat(drive_hours_per_sol > 0 && drive_hours_per_sol <= 24.7, "drive-hours-per-sol",
                    drive_hours_per_sol, "hours in (0, 24.7]"),
      }))
    return e;
  try {
    targetMix();
  } catch (const InputError& e) {
    return ParamError{"targets", targets, e.what()};
  }
  return std::nullopt;
}

std::uint64_t CampaignParams::jobTrialsEach() const {
  if (job_trials > 0) return static_cast<std::uint64_t>(job_trials);
  return sampleSize(margin, confidence);
}

std::optional<CategoryArray> CampaignParams::targetMix() const {
  if (trim(targets) == "natural") return std::nullopt;
  CategoryArray w{};
  const auto names = fault_injection::enumNames(HitCategory{});
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + std::string(n.name);
  std::stringstream in(targets);
  std::string item;
  double total = 0;
  while (std::getline(in, item, ',')) {
    item = trim(item);
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError("'" + item + "': expected category=weight (categories: " + list +
                       "; 'data' for working-data), or natural");
    std::string key = trim(item.substr(0, eq));
    if (key == "data") key = "working-data";
    const std::string value = trim(item.substr(eq + 1));
    std::size_t at = names.size();
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i].name == key) at = i;
    if (at == names.size())
      throw InputError("'" + key + "': no such category; expected one of " + list);
    char* end = nullptr;
    const double x = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !(x >= 0) || !std::isfinite(x))
      throw InputError("'" + item + "': expected a weight >= 0");
    w[static_cast<std::size_t>(names[at].value)] = x;
    total += x;
  }
  if (!(total > 0)) throw InputError("the weights sum to 0; expected at least one > 0");
  return w;
}

std::vector<ArchitectureParams> campaignArchitectures(const CampaignInputs& in) {
  std::vector<ArchitectureParams> out;
  if (in.params.architectures.empty()) out = in.run.throughput.architectures;
  for (const std::string& name : in.params.architectures) {
    try {
      out.push_back(experiments::architectureNamed(in.run, name));
    } catch (const InputError& e) {
      throw ConfigError(std::string("campaign.architectures: ") + e.what());
    }
  }
  // Trials restart and scrub workers between faults: spawned ones only.
  for (const ArchitectureParams& a : out)
    for (const std::string& w : a.workers)
      if (w != "local")
        throw ConfigError("campaign.architectures: " + a.name + " has worker " + w +
                          "; campaigns run on spawned (local) workers only");
  return out;
}

std::vector<std::string> campaignScenarios(const CampaignInputs& in) {
  if (in.params.scenarios.empty()) return {in.run.throughput.scenario};
  return in.params.scenarios;
}

RunInputs inputsFor(const CampaignInputs& in, const std::string& scenario) {
  RunInputs r = in.run;
  r.throughput.scenario = scenario;
  return r;
}

std::vector<TrialSpec> planTrials(const CampaignInputs& in) {
  std::vector<TrialSpec> plan;
  const std::uint64_t jobs = in.params.jobTrialsEach();
  for (const std::string& scenario : campaignScenarios(in))
    for (const ArchitectureParams& a : campaignArchitectures(in)) {
      auto add = [&](TrialLevel level, std::uint64_t n) {
        for (std::uint64_t k = 0; k < n; ++k) {
          TrialSpec t;
          t.index = plan.size();
          t.level = level;
          t.architecture = a.name;
          t.scenario = scenario;
          t.seed = mix64(mix64(in.params.seed ^ kTrialStream) + mix64(t.index));
          plan.push_back(std::move(t));
        }
      };
      add(TrialLevel::kJob, jobs);
      add(TrialLevel::kTraverse, static_cast<std::uint64_t>(in.params.traverse_trials));
    }
  return plan;
}

std::vector<GoldenRow> goldenRows(const CampaignInputs& in) {
  std::vector<GoldenRow> rows;
  const fault_injection::Environment env = fault_injection::loadEnvironment(in.params.environment);
  for (const std::string& scenario : campaignScenarios(in)) {
    const RunInputs run = inputsFor(in, scenario);
    for (const ArchitectureParams& a : campaignArchitectures(in)) {
      const experiments::GoldenRun& g = experiments::goldenRun(a, run);
      if (in.params.jobTrialsEach() > 0) goldenJobs(a, run);
      GoldenRow r;
      r.architecture = a.name;
      r.scenario = scenario;
      r.seed = g.summary.seed;
      r.records_digest = voter::digestHex(experiments::modelledRecordText(g.records));
      r.cycles = static_cast<int>(g.records.size());
      r.end = std::string(rh_proc::toString(g.summary.end));
      r.mission_s = g.records.empty() ? 0 : g.records.back().end.seconds();
      r.metres = g.summary.path_length;
      experiments::ArchitectureResult speed;
      experiments::summariseModelledTime(speed, g.records);
      r.compute_s = speed.compute_s;
      const fault_injection::DrawInput d = experiments::drawInputFor(a, run, env, 1.0, 0);
      double live = 0, all = 0;
      for (const double x : fault_injection::liveExposure(d)) live += x;
      for (const double x : fault_injection::deviceRates(d)) all += x;
      r.live_upsets_per_cycle = r.cycles > 0 ? live / r.cycles : 0;
      r.upsets_per_hour = all * 3600;
      rows.push_back(std::move(r));
    }
  }
  return rows;
}

// ---------------------------------------------------------------------------
// Running trials.

struct TrialRunner::Impl {
  CampaignInputs in;
  fault_injection::Environment env;
  std::optional<CategoryArray> mix;
  std::map<std::string, std::unique_ptr<JobReplayer>> replayers;  // by arch + scenario
  std::map<std::string, fault_injection::DrawInput> draw_inputs;  // by arch + scenario

  const fault_injection::DrawInput& drawInput(const ArchitectureParams& a, const RunInputs& run,
                                              const std::string& scenario) {
    auto it = draw_inputs.find(a.name + "\n" + scenario);
    if (it == draw_inputs.end())
      it = draw_inputs
               .emplace(a.name + "\n" + scenario, experiments::drawInputFor(a, run, env, 1.0, 0))
               .first;
    return it->second;
  }

  JobReplayer& replayer(const ArchitectureParams& a, const std::string& scenario) {
    auto& r = replayers[a.name + "\n" + scenario];
    if (!r) r = std::make_unique<JobReplayer>(a, inputsFor(in, scenario), in.inject);
    return *r;
  }
};

TrialRunner::TrialRunner(const CampaignInputs& in) : impl_(std::make_unique<Impl>()) {
  impl_->in = in;
  impl_->env = fault_injection::loadEnvironment(in.params.environment);
  impl_->mix = in.params.targetMix();
}

TrialRunner::~TrialRunner() = default;

namespace {

FaultRow rowOf(const fault_injection::FaultVerdict& v, int device) {
  FaultRow r;
  const fault_injection::Fault& f = v.injection.fault;
  r.text = fault_injection::format(f);
  r.target = std::string(ftsim::detail::enumName(f.target));
  r.device = device;
  r.cycle = f.cycle;
  r.job = fault_injection::hitsMasterState(f.target) ? "" : std::string(coproc::toString(f.job));
  r.job_index = f.job_index;
  r.replica = f.replica;
  r.time_s = f.time.seconds();
  r.status = std::string(ftsim::detail::enumName(v.injection.status));
  r.detail = v.injection.detail;
  r.outcome = std::string(fault_injection::toString(v.outcome));
  r.replica_outcome = v.replica ? std::string(fault_injection::toString(v.replica->outcome)) : "";
  r.job_outcome = v.job ? std::string(fault_injection::toString(*v.job)) : "";
  return r;
}

void addNavigation(TrialResult& r, const fault_injection::NavigationVerdict& n) {
  r.cycles = n.cycles;
  r.golden_cycles = n.golden_cycles;
  r.arcs_differing = n.arcs_differing;
  r.first_arc_difference = n.first_arc_difference;
  r.state_cycles_differing = n.state_cycles_differing;
  r.reconverged_at = n.reconverged_at;
  r.hazards = n.hazards;
  r.golden_hazards = n.golden_hazards;
  r.end = std::string(rh_proc::toString(n.end));
  r.golden_end = std::string(rh_proc::toString(n.golden_end));
  r.final_distance = n.final_distance;
  r.golden_final_distance = n.golden_final_distance;
  r.max_path_deviation = n.max_path_deviation;
  r.time_lost_s = n.time_lost_s;
  r.mission_s = n.mission_s;
  r.golden_mission_s = n.golden_mission_s;
}

}  // namespace

TrialResult TrialRunner::run(const TrialSpec& spec) {
  Impl& s = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  const RunInputs run = inputsFor(s.in, spec.scenario);
  const ArchitectureParams& arch = experiments::architectureNamed(run, spec.architecture);
  TrialResult r;
  r.index = spec.index;
  r.level = spec.level;
  r.architecture = spec.architecture;
  r.scenario = spec.scenario;
  r.seed = spec.seed;
  if (spec.level == TrialLevel::kJob) {
    const fault_injection::DrawnFault drawn =
        fault_injection::drawLiveFault(s.drawInput(arch, run, spec.scenario), spec.seed, s.mix);
    const JobTrial t = s.replayer(arch, spec.scenario).run(drawn.fault);
    r.job = std::string(coproc::toString(t.job.kind));
    r.cycle = t.job.cycle;
    r.job_outcome = std::string(fault_injection::toString(t.job.outcome));
    r.arc_as_golden = t.arc_as_golden;
    r.recovery_s = t.job.recovery_s;
    r.decisions = t.job.decisions;
    FaultRow row = rowOf(t.fault, drawn.device);
    row.detail += row.detail.empty() ? drawn.why : "; " + drawn.why;
    r.faults.push_back(std::move(row));
  } else {
    const std::vector<fault_injection::DrawnFault> drawn =
        experiments::drawForRun(arch, run, s.env, s.in.params.acceleration, spec.seed);
    std::vector<fault_injection::Fault> faults;
    std::vector<bool> idle;
    for (const auto& d : drawn) {
      faults.push_back(d.fault);
      idle.push_back(d.idle);
    }
    const experiments::FaultRunResult fr =
        experiments::runWithFaults(arch, run, faults, s.in.inject, idle);
    addNavigation(r, fr.verdict.navigation);
    r.metres = fr.summary.path_length;
    for (std::size_t i = 0; i < fr.verdict.faults.size(); ++i)
      r.faults.push_back(rowOf(fr.verdict.faults[i], drawn[i].device));
  }
  r.host_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// ---------------------------------------------------------------------------
// The coordinator and its runners.

std::string buildVersion() { return FTSIM_VERSION; }

int mpiRank() {
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return 0;
}

bool underMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const char* s = std::getenv(v)) return std::atoi(s) > 1;
  return false;
}

namespace {

// Messages, one line each:
//   runner → coordinator  "H <golden digests>"  hello, once
//                         "R <trial result>"    a trial's result (encode())
//                         "E <message>"         the runner failed
//   coordinator → runner  "T <index>"           run trial index
//                         "Q"                   no more trials: exit
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n') c = ' ';
  return s;
}

std::string goldenDigestText(const std::vector<GoldenRow>& rows) {
  std::string s;
  for (const GoldenRow& g : rows)
    s += g.architecture + "@" + g.scenario + "=" + g.records_digest + ";";
  return s;
}

void runnerLoop(CoordinatorLink& link, const CampaignInputs& in, const std::vector<TrialSpec>& plan,
                const std::vector<GoldenRow>& golden) {
  try {
    TrialRunner runner(in);
    link.send("H " + goldenDigestText(golden));
    for (;;) {
      const std::string m = link.receive();
      if (m.empty() || m == "Q") return;
      FTSIM_CHECK(m.rfind("T ", 0) == 0, "a trial assignment");
      const std::uint64_t index = std::stoull(m.substr(2));
      FTSIM_CHECK(index < plan.size(), "a planned trial");
      link.send("R " + encode(runner.run(plan[index])));
    }
  } catch (const std::exception& e) {
    link.send("E " + oneLine(e.what()));
  }
}

std::uint64_t coordinate(RunnerLink& link, Store& store, const std::vector<TrialSpec>& plan,
                         const std::vector<GoldenRow>& golden, std::deque<std::uint64_t> todo,
                         const CampaignRunOptions& options, std::uint64_t done_before) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string expected_golden = goldenDigestText(golden);
  std::set<int> live;
  for (int r = 0; r < link.runners(); ++r) live.insert(r);
  std::map<int, std::uint64_t> busy;
  std::uint64_t done = 0;
  std::string failure;
  auto assign = [&](int r) {
    const bool stop = !failure.empty() || todo.empty() ||
                      (options.max_trials > 0 && done + busy.size() >= options.max_trials);
    if (stop) {
      link.send(r, "Q");
      live.erase(r);
      return;
    }
    busy[r] = todo.front();
    link.send(r, "T " + std::to_string(todo.front()));
    todo.pop_front();
  };
  while (!live.empty()) {
    auto [r, m] = link.receive();
    if (m.empty()) {                 // the runner is gone
      if (!live.count(r)) continue;  // as it was told to
      if (failure.empty())
        failure = "runner " + std::to_string(r) + " ended unexpectedly: " + link.goneWhy(r);
      live.erase(r);
      busy.erase(r);
      continue;
    }
    if (m.rfind("H ", 0) == 0) {
      if (m.substr(2) != expected_golden && failure.empty())
        failure = "runner " + std::to_string(r) +
                  " computed other golden runs than the coordinator (another build or "
                  "configuration on that host?)";
      assign(r);
    } else if (m.rfind("R ", 0) == 0) {
      TrialResult res = decodeTrialResult(m.substr(2));
      res.runner = r;
      FTSIM_CHECK(busy.count(r) && busy[r] == res.index, "a result of the trial assigned");
      busy.erase(r);
      store.insert(res);
      ++done;
      if (options.on_progress) {
        Progress p;
        p.planned = plan.size();
        p.done_before = done_before;
        p.done = done;
        p.host_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        options.on_progress(p);
      }
      assign(r);
    } else {
      // The runner has ended after saying why (it reads nothing more).
      if (failure.empty())
        failure = "runner " + std::to_string(r) + ": " + (m.size() > 2 ? m.substr(2) : m);
      busy.erase(r);
      live.erase(r);
    }
  }
  link.close();
  if (!failure.empty()) throw std::runtime_error("campaign stopped: " + failure);
  return done;
}

// Records the campaign (or checks it is the stored one) and returns the
// trials the database lacks, in plan order.
std::deque<std::uint64_t> beginCampaign(Store& store, const CampaignInputs& in,
                                        const std::vector<TrialSpec>& plan,
                                        std::uint64_t& done_before) {
  CampaignRow c;
  c.name = in.params.name;
  c.config_text = in.config_text;
  c.config_digest = voter::digestHex(in.config_text);
  c.version = buildVersion();
  c.seed = in.params.seed;
  c.planned = plan.size();
  std::map<std::pair<std::string, TrialLevel>, std::uint64_t> split;
  for (const TrialSpec& t : plan) ++split[{t.architecture, t.level}];
  std::vector<ArchitectureProgress> progress;
  for (const auto& [key, n] : split) progress.push_back({key.first, key.second, n, 0});
  store.begin(c, progress);
  const std::vector<std::uint64_t> done = store.doneIndices();
  done_before = done.size();
  const std::set<std::uint64_t> have(done.begin(), done.end());
  std::deque<std::uint64_t> todo;
  for (const TrialSpec& t : plan)
    if (!have.count(t.index)) todo.push_back(t.index);
  return todo;
}

}  // namespace

std::uint64_t runCampaign(const CampaignInputs& in, const CampaignRunOptions& options) {
  // The master is one processor: host threads only change host time, and
  // forked runners must not inherit a thread pool.
  cv::setNumThreads(1);
  const std::vector<TrialSpec> plan = planTrials(in);
  if (underMpi()) {
    MpiSession mpi;
    if (mpi.rank() != 0) {
      MpiCoordinatorLink link;
      std::vector<GoldenRow> golden;
      try {
        golden = goldenRows(in);
      } catch (const std::exception& e) {
        link.send("E " + oneLine(e.what()));  // rank 0 stops the others
        return 0;
      }
      runnerLoop(link, in, plan, golden);
      return 0;
    }
    // Rank 0 failing must not leave the other ranks waiting for it: say
    // why, then end the whole job (exit code 2 for bad input).
    try {
      Store store = Store::open(options.db_path);
      std::uint64_t done_before = 0;
      std::deque<std::uint64_t> todo = beginCampaign(store, in, plan, done_before);
      const std::vector<GoldenRow> golden = goldenRows(in);
      for (const GoldenRow& g : golden) store.putGolden(g);
      MpiRunnerLink link(mpi.size() - 1);
      return coordinate(link, store, plan, golden, std::move(todo), options, done_before);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ftsim: campaign stopped on rank 0: %s\n", e.what());
      std::fflush(stderr);
      mpi.abort(dynamic_cast<const InputError*>(&e) ? 2 : 1);
    }
  }

  Store store = Store::open(options.db_path);
  std::uint64_t done_before = 0;
  std::deque<std::uint64_t> todo = beginCampaign(store, in, plan, done_before);
  const std::vector<GoldenRow> golden = goldenRows(in);
  for (const GoldenRow& g : golden) store.putGolden(g);
  if (todo.empty()) return 0;
  int n = in.params.jobs > 0 ? in.params.jobs
                             : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::uint64_t want = todo.size();
  if (options.max_trials > 0) want = std::min<std::uint64_t>(want, options.max_trials);
  n = static_cast<int>(std::min<std::uint64_t>(static_cast<std::uint64_t>(n), want));
  ForkedRunners link(n, [&](CoordinatorLink& child) { runnerLoop(child, in, plan, golden); });
  return coordinate(link, store, plan, golden, std::move(todo), options, done_before);
}

}  // namespace ftsim::campaign
