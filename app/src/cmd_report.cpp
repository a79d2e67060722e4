// `ftsim report`: the report a reviewer reads (see report_build.h), and its
// command.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <opencv2/core/utility.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "campaign_config.h"
#include "ftsim/app/cli.h"
#include "ftsim/app/report_document.h"
#include "ftsim/app/traverse_output.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/json.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/campaign/stats.h"
#include "ftsim/campaign/summary.h"
#include "ftsim/experiments/calibration_scene.h"
#include "ftsim/fault_injection/draw.h"
#include "ftsim/fault_injection/environment.h"
#include "ftsim/timing/calibration.h"
#include "ftsim/voter/vote.h"
#include "ftsim/world/scenario.h"
#include "report_build.h"
#include "report_script.h"

namespace ftsim::app {

namespace fs = std::filesystem;
using campaign::ArchitectureSummary;
using campaign::CampaignSummary;
using campaign::Rate;
using campaign::TrialLevel;
using campaign::TrialResult;
using experiments::ArchitectureParams;
using experiments::ArchitectureResult;
using experiments::RunInputs;

namespace {

// The single-fault assumption is taken to hold while, of the cycles that
// see an upset, fewer than this share see two or more.
constexpr double kMultiUpsetShare = 0.05;
constexpr const char* kMarker = ".ftsim-report";

std::string fmt(const char* f, auto... args) {
  const int n = std::snprintf(nullptr, 0, f, args...);
  std::string s(static_cast<std::size_t>(std::max(0, n)) + 1, '\0');
  std::snprintf(s.data(), s.size(), f, args...);
  s.pop_back();
  return s;
}

// A number for prose and tables: 3 significant digits, small ones in
// scientific notation.
std::string num(double x) {
  if (!std::isfinite(x)) return "n/a";
  if (x == 0) return "0";
  return fmt(std::abs(x) < 0.01 || std::abs(x) >= 1e5 ? "%.2e" : "%.3g", x);
}
std::string pct(double share) { return fmt("%.1f %%", 100 * share); }
std::string interval(double est, double lo, double hi) {
  return num(est) + " [" + num(lo) + ", " + num(hi) + "]";
}
std::string interval(const campaign::Extrapolated& e) {
  return interval(e.estimate, e.low, e.high);
}
std::string csvNum(double x) { return std::isfinite(x) ? fmt("%.9g", x) : ""; }

// CSV text: a header, then rows of already formatted cells.
struct Csv {
  std::string text;
  explicit Csv(const std::string& header) : text(header + "\n") {}
  void row(const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i) text += ",";
      const std::string& c = cells[i];
      if (c.find_first_of(",\"\n") == std::string::npos) {
        text += c;
        continue;
      }
      text += '"';
      for (const char ch : c) text += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      text += '"';
    }
    text += "\n";
  }
};

// ---------------------------------------------------------------------------
// The output directory: built beside its destination, renamed into place.

class Staging {
 public:
  explicit Staging(const fs::path& out) : out_(out) {
    std::error_code ec;
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    fs::create_directories(parent, ec);
    if (ec)
      throw InputError("--out-dir " + out.string() + ": cannot create " + parent.string() + ": " +
                       ec.message());
    tmp_ = parent / ("." + out.filename().string() + ".tmp" + std::to_string(::getpid()));
    fs::remove_all(tmp_, ec);
    for (const fs::path& d : {tmp_, tmp_ / "data", tmp_ / "figures"}) {
      fs::create_directory(d, ec);
      if (ec)
        throw InputError("--out-dir " + out.string() + ": cannot write beside it (" + d.string() +
                         "): " + ec.message());
    }
  }
  ~Staging() {
    std::error_code ec;
    if (!committed_) fs::remove_all(tmp_, ec);
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;

  const fs::path& dir() const { return tmp_; }
  void write(const std::string& relative, std::string_view bytes) const {
    writeFileAtomically((tmp_ / relative).string(), bytes);
  }
  /// Replaces out (an earlier report, an empty directory, or nothing).
  void commit() {
    std::error_code ec;
    fs::path old;
    if (fs::exists(out_)) {
      old = out_.parent_path() /
            ("." + out_.filename().string() + ".old" + std::to_string(::getpid()));
      fs::remove_all(old, ec);
      fs::rename(out_, old, ec);
      if (ec) throw std::runtime_error(out_.string() + ": cannot move it aside: " + ec.message());
    }
    fs::rename(tmp_, out_, ec);
    if (ec) {
      std::error_code ec2;
      if (!old.empty()) fs::rename(old, out_, ec2);
      throw std::runtime_error(out_.string() +
                               ": cannot move the report into place: " + ec.message());
    }
    committed_ = true;
    if (!old.empty()) fs::remove_all(old, ec);
  }

 private:
  fs::path out_, tmp_;
  bool committed_ = false;
};

void checkOutDir(const std::string& out) {
  if (out.empty()) throw InputError("--out-dir: expected a directory path");
  std::error_code ec;
  const fs::path p(out);
  if (!fs::exists(p, ec)) return;
  if (!fs::is_directory(p, ec))
    throw InputError("--out-dir " + out + ": exists and is not a directory");
  if (!fs::is_empty(p, ec) && !fs::exists(p / kMarker, ec))
    throw InputError("--out-dir " + out +
                     ": holds files that are not an ftsim report; expected a new or empty "
                     "directory, or an earlier report to replace");
}

// ---------------------------------------------------------------------------
// Inputs.

// A throughput run's CSV (throughput.csv of `ftsim throughput`), by column.
struct ThroughputTable {
  std::string path, text;
  std::vector<std::map<std::string, std::string>> rows;
  double number(std::size_t row, const std::string& key) const {
    return std::strtod(rows[row].at(key).c_str(), nullptr);
  }
};

ThroughputTable readThroughput(const std::string& dir_or_file) {
  std::error_code ec;
  const std::string path = fs::is_directory(dir_or_file, ec)
                               ? (fs::path(dir_or_file) / "throughput.csv").string()
                               : dir_or_file;
  if (!fs::exists(path, ec))
    throw InputError("--throughput " + dir_or_file + ": no " + path +
                     "; expected the --out-dir of `ftsim throughput` (or its throughput.csv)");
  ThroughputTable t;
  t.path = path;
  t.text = readFile(path);
  std::istringstream in(t.text);
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  if (std::getline(in, line)) header = split(line);
  for (const char* key : {"architecture", "compute_s", "compute_only_s", "overhead_s", "cycle_s",
                          "metres_per_hour", "baseline", "speedup_vs_baseline", "master_only"})
    if (std::find(header.begin(), header.end(), key) == header.end())
      throw InputError(path + ": no column " + key +
                       "; expected throughput.csv of ftsim throughput");
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split(line);
    if (cells.size() < header.size())
      throw InputError(path + ": a row with " + std::to_string(cells.size()) + " cells; expected " +
                       std::to_string(header.size()));
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = cells[i];
    t.rows.push_back(std::move(row));
  }
  if (t.rows.empty()) throw InputError(path + ": no architectures");
  return t;
}

// Everything a campaign database gives.
struct CampaignData {
  std::string path;
  campaign::CampaignRow row;
  Config config;
  campaign::CampaignInputs inputs;
  CampaignSummary summary;
  std::vector<TrialResult> trials;
  std::vector<campaign::GoldenRow> goldens;
  std::vector<campaign::ArchitectureProgress> progress;
};

CampaignData readCampaign(const std::string& db) {
  const campaign::Store store = campaign::Store::openReadOnly(db);
  CampaignData c;
  c.path = db;
  const auto row = store.campaign();
  if (!row)
    throw InputError(db + ": holds no campaign yet; run `ftsim campaign --config FILE --db " + db +
                     "` first");
  c.row = *row;
  c.config = storedConfig(store);
  c.inputs = campaignInputs(c.config);
  c.goldens = store.goldens();
  if (c.goldens.empty())
    throw InputError(db + ": campaign " + row->name +
                     " has no golden runs yet (it stopped before its first trial); resume it with "
                     "`ftsim campaign`");
  c.summary = campaign::summarise(store, c.config.campaign, c.config.throughput.baseline,
                                  architectureOrder(c.config));
  c.trials = store.trials();
  c.progress = store.progress();
  return c;
}

// ---------------------------------------------------------------------------
// Golden runs again: the speed split (compute vs overhead) the database does
// not keep, and the reference the re-run trials are judged against.

struct Speed {
  ArchitectureResult r;
  bool digest_matches = true;  ///< this build's golden run is the database's
};

std::map<std::string, Speed> goldenSpeeds(const CampaignData& c) {
  std::map<std::string, Speed> out;
  std::map<std::string, int> runs;
  for (const campaign::GoldenRow& g : c.goldens) {
    const RunInputs run = campaign::inputsFor(c.inputs, g.scenario);
    const ArchitectureParams& arch = experiments::architectureNamed(run, g.architecture);
    const experiments::GoldenRun& golden = experiments::goldenRun(arch, run);
    ArchitectureResult r;
    r.arch = arch;
    experiments::summariseModelledTime(r, golden.records);
    Speed& s = out[g.architecture];
    const int n = ++runs[g.architecture];
    // Means over scenarios, as the summary's.
    auto mean = [n](double& acc, double x) { acc += (x - acc) / n; };
    s.r.arch = arch;
    mean(s.r.compute_s, r.compute_s);
    mean(s.r.compute_only_s, r.compute_only_s);
    mean(s.r.overhead_s, r.overhead_s);
    mean(s.r.cycle_s, r.cycle_s);
    mean(s.r.acquisition_s, r.acquisition_s);
    mean(s.r.drive_s, r.drive_s);
    mean(s.r.metres_per_hour, r.metres_per_hour);
    s.r.cycles_per_hour = s.r.cycle_s > 0 ? 3600 / s.r.cycle_s : 0;
    s.digest_matches =
        s.digest_matches &&
        voter::digestHex(experiments::modelledRecordText(golden.records)) == g.records_digest;
  }
  return out;
}

// ---------------------------------------------------------------------------
// Part 1: throughput vs redundancy.

struct SpeedRow {
  std::string name;
  bool master_only = false;
  double compute_s = 0, compute_only_s = 0, overhead_s = 0, cycle_s = 0, metres_per_hour = 0,
         speedup = 0;
};

ReportSection throughputPart(const std::vector<SpeedRow>& rows, const std::string& baseline,
                             const std::string& source, const Staging& out) {
  Csv csv(
      "architecture,compute_s,compute_only_s,overhead_s,cycle_s,metres_per_hour,baseline,"
      "speedup_vs_baseline,master_only");
  for (const SpeedRow& r : rows)
    csv.row({r.name, csvNum(r.compute_s), csvNum(r.compute_only_s), csvNum(r.overhead_s),
             csvNum(r.cycle_s), csvNum(r.metres_per_hour), baseline, csvNum(r.speedup),
             r.master_only ? "true" : "false"});
  out.write("data/throughput.csv", csv.text);

  ReportSection s("throughput", "1. Throughput vs redundancy");
  s.figure(
      {"figures/throughput.png",
       "bars of modelled compute per navigation cycle per architecture, split into compute and "
       "redundancy overhead, with speed-ups; bars of metres per hour",
       "Modelled compute per cycle (log) split into the replicas' compute and what redundancy "
       "adds; metres per hour with imaging and driving. Source: " +
           source + "."});
  const auto base =
      std::find_if(rows.begin(), rows.end(), [&](const SpeedRow& r) { return r.name == baseline; });
  const auto fast = std::max_element(rows.begin(), rows.end(),
                                     [](auto& a, auto& b) { return a.speedup < b.speedup; });
  const auto heavy = std::max_element(rows.begin(), rows.end(),
                                      [](auto& a, auto& b) { return a.overhead_s < b.overhead_s; });
  const auto far = std::max_element(rows.begin(), rows.end(), [](auto& a, auto& b) {
    return a.metres_per_hour < b.metres_per_hour;
  });
  std::string p;
  if (base != rows.end()) {
    p = fmt("Against %s (%s s of modelled compute per navigation cycle), ", baseline.c_str(),
            num(base->compute_s).c_str());
    p +=
        fmt("%s is the fastest at %.2fx (%s s per cycle, of which %s s, %s, is redundancy "
            "overhead: dispatch, bus transfers, digests and votes). ",
            fast->name.c_str(), fast->speedup, num(fast->compute_s).c_str(),
            num(fast->overhead_s).c_str(),
            pct(fast->compute_s > 0 ? fast->overhead_s / fast->compute_s : 0).c_str());
    if (heavy->overhead_s > 0 && heavy->name != fast->name)
      p += fmt("%s pays the most overhead, %s s per cycle (%s of its compute). ",
               heavy->name.c_str(), num(heavy->overhead_s).c_str(),
               pct(heavy->compute_s > 0 ? heavy->overhead_s / heavy->compute_s : 0).c_str());
    const double rest = fast->cycle_s - fast->compute_s;
    p += fmt(
        "A cycle also spends %s s imaging and driving, so metres per hour rise only from %.1f "
        "(%s) to %.1f (%s), %+.0f %%, while compute is up to %.1fx faster.",
        num(rest).c_str(), base->metres_per_hour, baseline.c_str(), far->metres_per_hour,
        far->name.c_str(),
        base->metres_per_hour > 0 ? 100 * (far->metres_per_hour / base->metres_per_hour - 1) : 0.0,
        fast->speedup);
  }
  s.paragraph(p);
  ReportTable t;
  t.header = {"architecture", "compute s/cycle",   "of which overhead s", "cycle s",
              "m/h",          "speed-up (compute)"};
  t.numeric = {false, true, true, true, true, true};
  for (const SpeedRow& r : rows)
    t.rows.push_back({r.name, fmt("%.3f", r.compute_s), fmt("%.3f", r.overhead_s),
                      fmt("%.2f", r.cycle_s), fmt("%.1f", r.metres_per_hour),
                      fmt("%.2f", r.speedup)});
  s.table(std::move(t));
  s.links("Data:", {{"throughput.csv", "data/throughput.csv"}});
  return s;
}

std::vector<SpeedRow> speedRows(const ThroughputTable& t) {
  std::vector<SpeedRow> rows;
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    rows.push_back({t.rows[i].at("architecture"), t.rows[i].at("master_only") == "true",
                    t.number(i, "compute_s"), t.number(i, "compute_only_s"),
                    t.number(i, "overhead_s"), t.number(i, "cycle_s"),
                    t.number(i, "metres_per_hour"), t.number(i, "speedup_vs_baseline")});
  return rows;
}

std::vector<SpeedRow> speedRows(const CampaignData& c, const std::map<std::string, Speed>& speeds) {
  std::vector<SpeedRow> rows;
  for (const ArchitectureSummary& a : c.summary.architectures) {
    const auto it = speeds.find(a.architecture);
    if (it == speeds.end()) continue;
    const ArchitectureResult& r = it->second.r;
    rows.push_back({a.architecture, r.arch.policy == rh_proc::Policy::kMasterOnly, r.compute_s,
                    r.compute_only_s, r.overhead_s, r.cycle_s, r.metres_per_hour, a.speedup});
  }
  return rows;
}

// ---------------------------------------------------------------------------
// Part 2: the trade.

ReportSection tradePart(const CampaignData& c, const Staging& out) {
  const CampaignSummary& s = c.summary;
  Csv csv(
      "architecture,speedup,job_trials,traverse_trials,extrapolated,wrong_arcs,wrong_arcs_low,"
      "wrong_arcs_high,hazards_measured,hazards,hazards_low,hazards_high");
  for (const ArchitectureSummary& a : s.architectures)
    csv.row({a.architecture, csvNum(a.speedup), std::to_string(a.job_trials),
             std::to_string(a.traverse_trials), s.natural_targets ? "1" : "0",
             csvNum(a.wrong_arcs_per_1000_sols.estimate), csvNum(a.wrong_arcs_per_1000_sols.low),
             csvNum(a.wrong_arcs_per_1000_sols.high), a.hazards_measured ? "1" : "0",
             csvNum(a.hazards_per_1000_sols.estimate), csvNum(a.hazards_per_1000_sols.low),
             csvNum(a.hazards_per_1000_sols.high)});
  out.write("data/trade.csv", csv.text);

  ReportSection sec("trade", "2. The trade: speed-up against navigation errors");
  sec.figure({"figures/trade.png",
              "speed-up on the x axis against navigation errors per 1000 sols on a log y axis, one "
              "marker per architecture with its 95 % interval",
              fmt("Navigation errors per 1 000 sols of %.3g h driving at the natural upset rate "
                  "(%.0f %% Wilson intervals; a downward arrow is a zero estimate drawn at its "
                  "upper bound).",
                  s.drive_hours_per_sol, 100 * s.confidence)});
  // Navigation errors: wrong arcs accepted (job-level) and hazards entered
  // (traverse-level). "Zero observed" means neither happened.
  auto errorsSeen = [&](const ArchitectureSummary& a) {
    return a.wrong_arc.k > 0 || a.hazard_traverses.k > 0;
  };
  auto upper = [&](const ArchitectureSummary& a) {
    return std::max(s.natural_targets ? a.wrong_arcs_per_1000_sols.high : 0.0,
                    a.hazards_measured ? a.hazards_per_1000_sols.high : 0.0);
  };
  std::string p =
      "Navigation errors are wrong arcs accepted (job-level trials, extrapolated to the natural "
      "rate) and hazards entered that the golden run did not enter (traverse-level trials). ";
  if (!s.natural_targets)
    p += "This campaign drew job-level upsets with a chosen target mix, so wrong arcs are not "
         "extrapolated to natural rates and only hazards are drawn. ";
  const ArchitectureSummary* fast = nullptr;
  const ArchitectureSummary* clean = nullptr;
  for (const ArchitectureSummary& a : s.architectures) {
    if (!fast || a.speedup > fast->speedup) fast = &a;
    if (!errorsSeen(a) && (!clean || a.speedup > clean->speedup)) clean = &a;
  }
  if (fast) {
    p += fmt("The fastest, %s (%.2fx), has %s wrong arcs and %s hazards entered per 1 000 sols. ",
             fast->architecture.c_str(), fast->speedup,
             s.natural_targets ? interval(fast->wrong_arcs_per_1000_sols).c_str() : "n/a",
             fast->hazards_measured ? interval(fast->hazards_per_1000_sols).c_str()
                                    : "n/a (no upset drawn)");
    if (clean && clean != fast) {
      p +=
          fmt("The fastest with no navigation error observed is %s (%.2fx, %llu job-level and "
              "%llu traverse-level trials): at most %s per 1 000 sols at 95 %%. ",
              clean->architecture.c_str(), clean->speedup,
              static_cast<unsigned long long>(clean->job_trials),
              static_cast<unsigned long long>(clean->traverse_trials), num(upper(*clean)).c_str());
      const bool overlap =
          fast->hazards_measured && clean->hazards_measured
              ? fast->hazards_per_1000_sols.low <= clean->hazards_per_1000_sols.high
              : true;
      p += overlap ? "Their intervals overlap: these trials do not separate the two; more trials "
                     "narrow the upper bounds (as 1/n). "
                   : "Their intervals do not overlap: the campaign separates the two. ";
    } else if (clean == fast) {
      p += "No navigation error was observed under it: its upper bounds are what more trials "
           "would narrow. ";
    } else {
      p += "Every architecture saw a navigation error. ";
    }
  }
  const ArchitectureSummary* tight = nullptr;
  for (const ArchitectureSummary& a : s.architectures)
    if (s.natural_targets && a.job_trials > 0 &&
        (!tight || a.wrong_arcs_per_1000_sols.high < tight->wrong_arcs_per_1000_sols.high))
      tight = &a;
  if (tight)
    p +=
        fmt("The tightest bound on wrong arcs is %s's, %s per 1 000 sols: its parts are upset "
            "least often.",
            tight->architecture.c_str(), num(tight->wrong_arcs_per_1000_sols.high).c_str());
  sec.paragraph(p);
  ReportTable t;
  t.header = {"architecture", "speed-up", "wrong arcs /1000 sols", "hazards entered /1000 sols",
              "job trials",   "traverses"};
  t.numeric = {false, true, false, false, true, true};
  for (const ArchitectureSummary& a : s.architectures)
    t.rows.push_back({a.architecture, fmt("%.2f", a.speedup),
                      s.natural_targets ? interval(a.wrong_arcs_per_1000_sols) : "n/a",
                      a.hazards_measured ? interval(a.hazards_per_1000_sols) : "n/a (no upset)",
                      std::to_string(a.job_trials), std::to_string(a.traverse_trials)});
  sec.table(std::move(t));
  sec.links("Data:", {{"trade.csv", "data/trade.csv"}});
  return sec;
}

// ---------------------------------------------------------------------------
// Part 3: outcome classes.

constexpr const char* kClasses[] = {"masked", "corrected", "recovered", "crash",
                                    "hang",   "DUE",       "SDC",       "not applied"};

// One class per job-level fault: what the job ended as, with a replica that
// crashed or hung (and was then corrected or recovered) counted apart.
std::string outcomeClass(const campaign::FaultRow& f) {
  if (f.outcome == "sdc") return "SDC";
  if (f.outcome == "due") return "DUE";
  if (f.outcome == "corrected" || f.outcome == "recovered" || f.outcome == "masked") {
    if (f.replica_outcome == "crash") return "crash";
    if (f.replica_outcome == "hang") return "hang";
  }
  if (f.outcome == "recovered") return "recovered";
  if (f.outcome == "corrected") return "corrected";
  if (f.outcome == "masked" || f.outcome == "scrubbed") return "masked";
  return "not applied";
}

ReportSection outcomesPart(const CampaignData& c, const Staging& out) {
  using Counts = std::map<std::string, std::map<std::string, std::uint64_t>>;
  Counts by_arch, by_target;
  std::map<std::string, std::uint64_t> total;
  std::uint64_t n = 0;
  std::vector<std::string> targets;
  for (const TrialResult& t : c.trials) {
    if (t.level != TrialLevel::kJob || t.faults.empty()) continue;
    const campaign::FaultRow& f = t.faults.front();
    const std::string k = outcomeClass(f);
    ++by_arch[t.architecture][k];
    ++by_target[f.target][k];
    ++total[k];
    ++n;
    if (std::find(targets.begin(), targets.end(), f.target) == targets.end())
      targets.push_back(f.target);
  }
  std::sort(targets.begin(), targets.end());
  Csv csv("grouping,group,class,count");
  for (const ArchitectureSummary& a : c.summary.architectures)
    for (const char* k : kClasses)
      csv.row({"architecture", a.architecture, k, std::to_string(by_arch[a.architecture][k])});
  for (const std::string& target : targets)
    for (const char* k : kClasses)
      csv.row({"target", target, k, std::to_string(by_target[target][k])});
  out.write("data/outcomes.csv", csv.text);

  ReportSection sec("outcomes", "3. Outcome classes per architecture and fault target");
  sec.figure({"figures/outcomes.png",
              "stacked horizontal bars of the share of job-level upsets in each outcome class, per "
              "architecture and per fault target",
              "Job-level trials: one upset each, drawn where the architecture's parts are live. "
              "crash / hang: a replica crashed or hung and the job was still corrected or "
              "recovered."});
  auto share = [](std::uint64_t k, std::uint64_t m) {
    return m ? static_cast<double>(k) / static_cast<double>(m) : 0.0;
  };
  std::string p = fmt("Of the %llu job-level upsets, ", static_cast<unsigned long long>(n));
  {
    std::string list;
    for (const char* k : kClasses)
      if (total[k] > 0)
        list += (list.empty() ? "" : ", ") + std::string(k) + " " + pct(share(total[k], n));
    p += list + ". ";
  }
  for (const ArchitectureSummary& a : c.summary.architectures) {
    auto& m = by_arch[a.architecture];
    std::uint64_t na = 0;
    for (const auto& [k, v] : m) na += v;
    if (na == 0) continue;
    p += fmt(
        "%s: SDC %llu of %llu (%s), DUE %llu, corrected or recovered %llu. ",
        a.architecture.c_str(), static_cast<unsigned long long>(m["SDC"]),
        static_cast<unsigned long long>(na), pct(share(m["SDC"], na)).c_str(),
        static_cast<unsigned long long>(m["DUE"]),
        static_cast<unsigned long long>(m["corrected"] + m["recovered"] + m["crash"] + m["hang"]));
  }
  {
    std::string most, sdc_from;
    std::uint64_t most_n = 0;
    for (const std::string& target : targets) {
      std::uint64_t nt = 0;
      for (const auto& [k, v] : by_target[target]) nt += v;
      if (nt > most_n) most = target, most_n = nt;
      if (by_target[target]["SDC"] > 0)
        sdc_from += (sdc_from.empty() ? "" : ", ") + target + " " +
                    std::to_string(by_target[target]["SDC"]);
    }
    if (most_n > 0)
      p += fmt("The most frequent target is %s (%llu of %llu upsets); SDCs came from %s.",
               most.c_str(), static_cast<unsigned long long>(most_n),
               static_cast<unsigned long long>(n), sdc_from.empty() ? "none" : sdc_from.c_str());
  }
  sec.paragraph(p);
  ReportTable t;
  t.header = {"architecture"};
  for (const char* k : kClasses) t.header.push_back(k);
  t.numeric.assign(t.header.size(), true);
  t.numeric[0] = false;
  for (const ArchitectureSummary& a : c.summary.architectures) {
    std::vector<std::string> row = {a.architecture};
    for (const char* k : kClasses) row.push_back(std::to_string(by_arch[a.architecture][k]));
    t.rows.push_back(std::move(row));
  }
  sec.table(std::move(t));
  sec.links("Data:", {{"outcomes.csv", "data/outcomes.csv"}});
  return sec;
}

// ---------------------------------------------------------------------------
// Part 4: SDC / DUE rates against the SEU rate.

// The mean upsets per cycle λ at which, of the cycles that see an upset,
// the share `share` see two or more: P(N >= 2) / P(N >= 1) = share.
double lambdaAtMultiShare(double share) {
  double lo = 1e-9, hi = 50;
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    const double r = campaign::probAtLeastTwo(mid) / -std::expm1(-mid);
    (r < share ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

ReportSection seuRatePart(const CampaignData& c, const Staging& out) {
  const CampaignSummary& s = c.summary;
  const double accel = c.config.campaign.acceleration;
  const double lambda_star = lambdaAtMultiShare(kMultiUpsetShare);
  const double drive_h = s.drive_hours_per_sol;
  // Environments: each one's base rate on the architecture's parts (from its
  // file) at its peak factor, against the campaign's environment.
  struct Env {
    std::string name;
    double scale;  // × the campaign environment's base rate
  };
  std::map<std::string, std::vector<Env>> envs;
  std::vector<std::string> env_files;
  {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fault_injection::kEnvironmentsDir, ec))
      if (e.path().extension() == ".yaml") env_files.push_back(e.path().stem().string());
    std::sort(env_files.begin(), env_files.end());
  }
  const fault_injection::Environment campaign_env =
      fault_injection::loadEnvironment(c.config.campaign.environment);
  const std::string scenario0 = campaign::campaignScenarios(c.inputs).front();
  const RunInputs run0 = campaign::inputsFor(c.inputs, scenario0);
  for (const ArchitectureSummary& a : s.architectures) {
    const ArchitectureParams& arch = experiments::architectureNamed(run0, a.architecture);
    auto baseRate = [&](const fault_injection::Environment& env) {
      double r = 0;
      for (const double x :
           fault_injection::deviceRates(experiments::drawInputFor(arch, run0, env, 1.0, 0)))
        r += x;
      return r;
    };
    const double here = baseRate(campaign_env);
    for (const std::string& name : env_files) {
      const fault_injection::Environment env = fault_injection::loadEnvironment(name);
      envs[a.architecture].push_back(
          {name, here > 0 ? baseRate(env) / here * fault_injection::maxRateFactor(env) : 1});
    }
  }
  // Observed in the traverse-level trials: per upset drawn (idle ones
  // included), at the campaign's acceleration.
  struct Observed {
    std::uint64_t faults = 0, sdc = 0, due = 0;
  };
  std::map<std::string, Observed> observed;
  for (const TrialResult& t : c.trials)
    if (t.level == TrialLevel::kTraverse) {
      Observed& o = observed[t.architecture];
      for (const campaign::FaultRow& f : t.faults) {
        ++o.faults;
        o.sdc += f.outcome == "sdc";
        o.due += f.outcome == "due";
      }
    }

  Csv csv(
      "architecture,kind,label,scale,upsets_per_hour,sdc,sdc_low,sdc_high,due,due_low,due_high,"
      "p_two_per_cycle,single_fault");
  struct Limit {
    double scale = 0, upsets_per_hour = 0;
  };
  std::map<std::string, Limit> limits;
  for (const ArchitectureSummary& a : s.architectures) {
    if (a.upsets_per_hour <= 0 || a.cycle_s <= 0) continue;
    const double per_cycle = a.upsets_per_hour * a.cycle_s / 3600;
    Limit& lim = limits[a.architecture];
    lim.scale = lambda_star / per_cycle;
    lim.upsets_per_hour = lim.scale * a.upsets_per_hour;
    auto add = [&](const std::string& kind, const std::string& label, double f) {
      const double lambda = per_cycle * f;
      const bool ok = lambda <= lambda_star;
      const auto& sd = a.sdc_per_1000_sols;
      const auto& du = a.due_per_1000_sols;
      csv.row({a.architecture, kind, label, csvNum(f), csvNum(a.upsets_per_hour * f),
               s.natural_targets ? csvNum(sd.estimate * f) : "",
               s.natural_targets ? csvNum(sd.low * f) : "",
               s.natural_targets ? csvNum(sd.high * f) : "",
               s.natural_targets ? csvNum(du.estimate * f) : "",
               s.natural_targets ? csvNum(du.low * f) : "",
               s.natural_targets ? csvNum(du.high * f) : "",
               csvNum(campaign::probAtLeastTwo(lambda)), ok ? "1" : "0"});
    };
    double lo = 0.1, hi = std::max({10 * lim.scale, 3 * accel, 10.0});
    for (const Env& e : envs[a.architecture]) lo = std::min(lo, e.scale / 3);
    constexpr int kPoints = 80;
    for (int i = 0; i <= kPoints; ++i)
      add("curve", "", lo * std::pow(hi / lo, static_cast<double>(i) / kPoints));
    for (const Env& e : envs[a.architecture]) add("environment", e.name, e.scale);
    add("acceleration", fmt("x%g (traverse-level)", accel), accel);
    add("limit", "", lim.scale);
    const Observed& o = observed[a.architecture];
    if (o.faults > 0) {
      // Per sol at the accelerated rate: P(class | upset) × upsets per sol.
      const double per_sol = a.upsets_per_hour * accel * drive_h * 1000;
      const Rate sdc = campaign::rateOf(o.sdc, o.faults, s.confidence);
      const Rate due = campaign::rateOf(o.due, o.faults, s.confidence);
      csv.row({a.architecture, "observed", fmt("%llu upsets", (unsigned long long)o.faults),
               csvNum(accel), csvNum(a.upsets_per_hour * accel), csvNum(sdc.ci.estimate * per_sol),
               csvNum(sdc.ci.low * per_sol), csvNum(sdc.ci.high * per_sol),
               csvNum(due.ci.estimate * per_sol), csvNum(due.ci.low * per_sol),
               csvNum(due.ci.high * per_sol), csvNum(campaign::probAtLeastTwo(per_cycle * accel)),
               per_cycle * accel <= lambda_star ? "1" : "0"});
    }
  }
  out.write("data/seu_rates.csv", csv.text);

  ReportSection sec("seu-rate", "4. SDC and DUE rates against the SEU rate");
  sec.figure({"figures/seu_rates.png",
              "log-log lines of silent corruptions and DUEs per 1000 sols against upsets per hour, "
              "per architecture, with environments and the campaign acceleration marked, and the "
              "probability of two upsets in one cycle",
              fmt("Job-level rates extrapolated linearly in the upset rate (single-fault "
                  "assumption), solid while fewer than %.0f %% of the cycles that see an upset "
                  "see two or more (P(N>=2)/P(N>=1) < %.2f, i.e. lambda < %.3f upsets per "
                  "cycle), dashed beyond; squares: environments at their peak; diamonds: the "
                  "traverse-level trials observed at x%g.",
                  100 * kMultiUpsetShare, kMultiUpsetShare, lambda_star, accel)});
  std::string p =
      fmt("Under the single-fault assumption a rate of silent corruptions or DUEs is P(class | an "
          "upset hits a live job) times the rate of such upsets, so it is linear in the SEU rate. "
          "That holds while upsets act one at a time; here, while fewer than %.0f %% of the cycles "
          "with an upset have two or more (lambda < %.3f upsets per cycle). ",
          100 * kMultiUpsetShare, lambda_star);
  // Per architecture: the limit, the harshest environment, the accelerated
  // trials against it, and what they observed against the job-level line.
  ReportTable t;
  t.header = {"architecture",
              "upsets/h (natural)",
              "single-fault limit upsets/h (x natural)",
              "harshest environment (peak x)",
              fmt("P(2+ upsets/cycle) at x%g", accel),
              fmt("traverse-level at x%g: SDC, DUE observed / predicted in n upsets", accel)};
  t.numeric = {false, true, true, false, true, false};
  double min_margin = std::numeric_limits<double>::infinity();
  std::string min_margin_arch, beyond;
  for (const ArchitectureSummary& a : s.architectures) {
    const auto it = limits.find(a.architecture);
    if (it == limits.end()) continue;
    const Limit& lim = it->second;
    double worst_env = 0;
    std::string worst_name;
    for (const Env& e : envs[a.architecture])
      if (e.scale > worst_env) worst_env = e.scale, worst_name = e.name;
    if (worst_env > 0 && lim.scale / worst_env < min_margin)
      min_margin = lim.scale / worst_env, min_margin_arch = a.architecture;
    if (accel > lim.scale) beyond += (beyond.empty() ? "" : ", ") + a.architecture;
    const Observed& o = observed[a.architecture];
    std::string seen = "-";
    if (o.faults > 0) {
      // Predicted per upset drawn: the job-level rate per sol over the upsets per sol.
      const double per_upset = 1 / (1000 * a.upsets_per_hour * drive_h);
      const double n_up = static_cast<double>(o.faults);
      seen = fmt(
          "%llu / %s, %llu / %s in %llu", static_cast<unsigned long long>(o.sdc),
          s.natural_targets ? num(a.sdc_per_1000_sols.estimate * per_upset * n_up).c_str() : "n/a",
          static_cast<unsigned long long>(o.due),
          s.natural_targets ? num(a.due_per_1000_sols.estimate * per_upset * n_up).c_str() : "n/a",
          static_cast<unsigned long long>(o.faults));
    }
    t.rows.push_back({a.architecture, num(a.upsets_per_hour),
                      num(lim.upsets_per_hour) + " (x" + num(lim.scale) + ")",
                      worst_name.empty() ? "-" : worst_name + " (x" + num(worst_env) + ")",
                      num(a.p_two_per_cycle_accelerated), seen});
  }
  if (!min_margin_arch.empty())
    p += min_margin > 1
             ? fmt("At every environment's peak rate the extrapolation holds: the least room is "
                   "%s's, whose limit is %s times the harshest environment's peak. ",
                   min_margin_arch.c_str(), num(min_margin).c_str())
             : fmt("At the harshest environment's peak the extrapolation no longer holds for %s "
                   "(its limit is %s times that peak). ",
                   min_margin_arch.c_str(), num(min_margin).c_str());
  p += beyond.empty()
           ? fmt("The traverse-level trials at x%g stay within every architecture's limit.", accel)
           : fmt("The traverse-level trials at x%g lie beyond the limit of %s: there, two upsets "
                 "in one cycle are not rare enough for their per-upset rates to be read as "
                 "single-fault ones.",
                 accel, beyond.c_str());
  sec.paragraph(p);
  sec.table(std::move(t));
  sec.links("Data:", {{"seu_rates.csv", "data/seu_rates.csv"}});
  return sec;
}

// ---------------------------------------------------------------------------
// Part 5: Table 3, paper vs model.

ReportSection table3Part(const Config& config, const Staging& out) {
  const auto work = experiments::referenceWork(config.world, config.gestalt);
  const auto fits = timing::fitTables(work);
  const auto rows = timing::compareWithTables(fits, work);
  Csv csv("processor,grid_cm,stage,paper_s,model_s,err_pct");
  for (const auto& r : rows)
    csv.row({r.processor, std::to_string(r.grid_cm), r.stage, csvNum(r.paper_s), csvNum(r.model_s),
             csvNum(r.err_pct)});
  out.write("data/table3.csv", csv.text);

  ReportSection sec("table3", "5. Table 3 reproduced: paper vs model");
  sec.figure(
      {"figures/table3.png",
       "log-log scatter of modelled against paper time per stage, one panel per processor, "
       "markers by grid size",
       "Each stage of the seed's Table 3 at 50, 20 and 10 cm: the paper's time against the "
       "calibrated model's (the fit `ftsim calibrate --table3` makes); the band is +-20 %."});
  std::string p =
      "The processor models are a non-negative least-squares fit of per-stage cost forms to every "
      "time of the seed's Table 3 (fewer coefficients than times, so not exact). ";
  std::vector<std::string> processors;
  for (const auto& r : rows)
    if (std::find(processors.begin(), processors.end(), r.processor) == processors.end())
      processors.push_back(r.processor);
  for (const std::string& proc : processors) {
    const timing::ErrorSummary e = timing::summarizeErrors(rows, proc);
    const bool has_total = timing::paperTotal(proc, timing::kTableGrids[0]).has_value();
    p += proc + ": ";
    if (has_total) p += fmt("totals within %.1f %%, ", e.max_total_pct);
    p += fmt("worst major stage %s at %d cm, %.1f %% off. ", e.worst_stage.c_str(), e.worst_grid_cm,
             e.max_stage_pct);
  }
  sec.paragraph(p);
  // Per processor: a row per stage, a column per grid.
  ReportTable t;
  t.header = {"processor", "stage"};
  for (const int g : timing::kTableGrids) t.header.push_back(fmt("%d cm paper / model s", g));
  t.numeric = {false, false, true, true, true};
  for (const std::string& proc : processors) {
    std::vector<std::string> stages;
    for (const auto& r : rows)
      if (r.processor == proc && std::find(stages.begin(), stages.end(), r.stage) == stages.end())
        stages.push_back(r.stage);
    for (const std::string& stage : stages) {
      std::vector<std::string> row = {proc, stage};
      for (const int g : timing::kTableGrids) {
        std::string cell = "-";
        for (const auto& r : rows)
          if (r.processor == proc && r.stage == stage && r.grid_cm == g)
            cell = num(r.paper_s) + " / " + num(r.model_s) +
                   (std::isfinite(r.err_pct) ? fmt(" (%+.0f %%)", r.err_pct) : " (untimed)");
        row.push_back(cell);
      }
      t.rows.push_back(std::move(row));
    }
  }
  sec.table(std::move(t));
  sec.links("Data:", {{"table3.csv", "data/table3.csv"}});
  return sec;
}

// ---------------------------------------------------------------------------
// Part 6: the worst trials again.

struct CapturedCycle {
  rh_proc::CycleRecord record;
  nav::GestaltOutput gestalt;
};

struct Rerun {
  const TrialResult* trial = nullptr;
  experiments::FaultRunResult result;
  bool reproduced = false;
  std::optional<CapturedCycle> faulty_view, golden_view;
};

// How bad a traverse-level trial was, for ranking (larger is worse).
std::tuple<int, int, int, int, double> severity(const TrialResult& t) {
  return {(t.hazards & ~t.golden_hazards) != 0, t.end != t.golden_end, t.arcs_differing,
          t.state_cycles_differing, t.max_path_deviation};
}

bool differs(const TrialResult& t) {
  return t.arcs_differing > 0 || t.state_cycles_differing > 0 || t.max_path_deviation > 0 ||
         t.end != t.golden_end || (t.hazards & ~t.golden_hazards) != 0;
}

std::function<void(const rh_proc::CycleRecord&, const rh_proc::CycleView*)> captureAt(
    int cycle, std::optional<CapturedCycle>& into) {
  return [cycle, &into](const rh_proc::CycleRecord& r, const rh_proc::CycleView* v) {
    if (v && r.cycle == cycle) into = CapturedCycle{r, v->gestalt};
  };
}

// The golden run's view of `cycle` (replayed from the cached golden run).
std::optional<CapturedCycle> goldenView(const ArchitectureParams& arch, const RunInputs& run,
                                        const InjectParams& inject, int cycle) {
  std::optional<CapturedCycle> view;
  experiments::RunOptions opt;
  opt.cycles = cycle + 1;
  opt.on_cycle = captureAt(cycle, view);
  experiments::runWithFaults(arch, run, {}, inject, {}, opt);
  return view;
}

Rerun rerunTraverse(const CampaignData& c, const TrialResult& t, bool want_view) {
  Rerun r;
  r.trial = &t;
  const RunInputs run = campaign::inputsFor(c.inputs, t.scenario);
  const ArchitectureParams& arch = experiments::architectureNamed(run, t.architecture);
  const fault_injection::Environment env =
      fault_injection::loadEnvironment(c.config.campaign.environment);
  std::vector<fault_injection::Fault> faults;
  std::vector<bool> idle;
  for (const auto& d :
       experiments::drawForRun(arch, run, env, c.config.campaign.acceleration, t.seed)) {
    faults.push_back(d.fault);
    idle.push_back(d.idle);
  }
  experiments::RunOptions opt;
  if (want_view && t.first_arc_difference >= 0)
    opt.on_cycle = captureAt(t.first_arc_difference, r.faulty_view);
  r.result = experiments::runWithFaults(arch, run, faults, c.inputs.inject, idle, opt);
  const auto& n = r.result.verdict.navigation;
  r.reproduced = n.arcs_differing == t.arcs_differing &&
                 n.state_cycles_differing == t.state_cycles_differing &&
                 n.first_arc_difference == t.first_arc_difference && n.hazards == t.hazards &&
                 std::string(rh_proc::toString(n.end)) == t.end &&
                 std::abs(n.max_path_deviation - t.max_path_deviation) < 1e-9;
  if (r.faulty_view) r.golden_view = goldenView(arch, run, c.inputs.inject, t.first_arc_difference);
  return r;
}

// A job-level trial whose accepted wrong answer changed the arc, replayed as
// the traverse up to the end of that cycle with its one fault.
Rerun rerunJob(const CampaignData& c, const TrialResult& t) {
  Rerun r;
  r.trial = &t;
  const RunInputs run = campaign::inputsFor(c.inputs, t.scenario);
  const ArchitectureParams& arch = experiments::architectureNamed(run, t.architecture);
  const fault_injection::Fault fault = fault_injection::parseFault(t.faults.front().text);
  experiments::RunOptions opt;
  opt.cycles = t.cycle + 1;
  opt.on_cycle = captureAt(t.cycle, r.faulty_view);
  r.result = experiments::runWithFaults(arch, run, {fault}, c.inputs.inject, {}, opt);
  r.golden_view = goldenView(arch, run, c.inputs.inject, t.cycle);
  r.reproduced = r.faulty_view && r.golden_view &&
                 r.faulty_view->gestalt.chosen != r.golden_view->gestalt.chosen;
  return r;
}

std::string pointsJson(const std::vector<vision::Vec2>& pts) {
  std::string s = "[";
  for (std::size_t i = 0; i < pts.size(); ++i)
    s += (i ? "," : "") + ("[" + jsonNumber(pts[i].x()) + "," + jsonNumber(pts[i].y()) + "]");
  return s + "]";
}

std::string viewJson(const std::string& run, const CapturedCycle& v, const nav::GestaltParams& gp) {
  const nav::MapState& m = v.gestalt.map;
  const nav::GestaltOutput& g = v.gestalt;
  const vision::Pose& est = v.record.estimate_before;
  JsonLine j;
  std::vector<int> goodness(m.goodness.begin(), m.goodness.end()),
      unknown(m.unknown.begin(), m.unknown.end());
  j.add("run", run)
      .add("cycle", v.record.cycle)
      .add("xelts", m.xelts)
      .add("yelts", m.yelts)
      .add("x_min", m.x0 + static_cast<double>(m.origin_ix) * m.xstep)
      .add("y_min", m.y0 + static_cast<double>(m.origin_iy) * m.ystep)
      .add("xstep", m.xstep)
      .add("ystep", m.ystep)
      .add("goodness", goodness)
      .add("unknown", unknown)
      .add("pose", std::vector<double>{est.x, est.y, est.yaw})
      .add("chosen", g.chosen)
      .add("safe", g.safe)
      .add("eval_length", g.eval_length);
  std::vector<int> waypoint(g.waypoint.goodness.begin(), g.waypoint.goodness.end()),
      hazard(g.hazard.goodness.begin(), g.hazard.goodness.end()),
      merged(g.merged.goodness.begin(), g.merged.goodness.end()),
      vetoed(g.vetoed.begin(), g.vetoed.end());
  std::vector<std::string> kinds;
  j.add("waypoint", waypoint).add("hazard", hazard).add("merged", merged).add("vetoed", vetoed);
  std::string arcs = "[";
  for (std::size_t a = 0; a < g.arcs.size(); ++a) {
    const nav::Arc& arc = g.arcs[a];
    std::vector<vision::Vec2> pts;
    if (arc.kind != nav::ArcKind::kPointTurn)
      pts = arcPoints(est, arc.curvature,
                      (arc.kind == nav::ArcKind::kForward ? 1 : -1) * g.eval_length);
    arcs += (a ? "," : "") +
            fmt("{\"kind\":%s,\"curvature\":%s,\"turn_deg\":%s,\"points\":",
                jsonQuote(nav::toString(arc.kind)).c_str(), jsonNumber(arc.curvature).c_str(),
                jsonNumber(arc.turn * 180 / std::numbers::pi).c_str()) +
            pointsJson(pts) + "}";
  }
  j.raw("arcs", arcs + "]");
  // The rover's footprint at the estimate.
  const double c = std::cos(est.yaw), s = std::sin(est.yaw), hl = gp.rover_length / 2,
               hw = gp.rover_width / 2;
  std::vector<vision::Vec2> box;
  for (const auto& [dx, dy] : {std::pair{hl, hw}, {hl, -hw}, {-hl, -hw}, {-hl, hw}})
    box.emplace_back(est.x + c * dx - s * dy, est.y + s * dx + c * dy);
  j.raw("rover", pointsJson(box));
  return j.str();
}

ReportSection worstPart(const CampaignData& c, int worst, const Staging& out) {
  ReportSection sec("worst", "6. The worst trials: golden vs faulty traverses");
  std::vector<const TrialResult*> traverses;
  for (const TrialResult& t : c.trials)
    if (t.level == TrialLevel::kTraverse) traverses.push_back(&t);
  std::stable_sort(
      traverses.begin(), traverses.end(),
      [](const TrialResult* a, const TrialResult* b) { return severity(*a) > severity(*b); });
  std::vector<const TrialResult*> chosen;
  for (const TrialResult* t : traverses)
    if (static_cast<int>(chosen.size()) < worst && differs(*t)) chosen.push_back(t);
  const bool none_differ = chosen.empty();
  if (none_differ && !traverses.empty()) chosen.push_back(traverses.front());
  if (chosen.empty()) {
    sec.paragraph(
        "This campaign ran no traverse-level trials (traverse-trials: 0): there are no "
        "traverses to draw.");
    return sec;
  }
  std::vector<Rerun> reruns;
  bool view_done = false;
  for (const TrialResult* t : chosen) {
    const bool want = !view_done && t->first_arc_difference >= 0;
    spdlog::info("report: re-running traverse-level trial {} ({})", t->index, t->architecture);
    reruns.push_back(rerunTraverse(c, *t, want));
    view_done = view_done || reruns.back().faulty_view.has_value();
  }
  // No traverse changed an arc: a job-level trial whose wrong answer did.
  std::optional<Rerun> job_view;
  if (!view_done)
    for (const TrialResult& t : c.trials)
      if (t.level == TrialLevel::kJob && !t.arc_as_golden && t.job_outcome == "sdc" &&
          t.faults.size() == 1) {
        spdlog::info("report: re-running job-level trial {} ({}) as a traverse", t.index,
                     t.architecture);
        job_view = rerunJob(c, t);
        break;
      }

  // Paths, rocks, the scenario of each map.
  Csv paths("trial,run,cycle,x,y,hazards");
  Csv maps(
      "trial,architecture,scenario,start_x,start_y,goal_x,goal_y,goal_tolerance,"
      "first_arc_difference,label");
  Csv rocks("scenario,x,y,semi_major,semi_minor,orientation,height,hazard");
  std::set<std::string> scenarios_done;
  for (const Rerun& r : reruns) {
    const TrialResult& t = *r.trial;
    auto add = [&](const char* run, const std::vector<rh_proc::CycleRecord>& recs) {
      if (recs.empty()) return;
      paths.row({std::to_string(t.index), run, "-1", csvNum(recs[0].true_before.x),
                 csvNum(recs[0].true_before.y), "0"});
      for (const auto& rec : recs)
        paths.row({std::to_string(t.index), run, std::to_string(rec.cycle),
                   csvNum(rec.true_after.x), csvNum(rec.true_after.y),
                   std::to_string(rec.hazards)});
    };
    add("golden", r.result.golden->records);
    add("faulty", r.result.records);
    const world::ScenarioParams sc = loadParams<world::ScenarioParams>(t.scenario);
    maps.row({std::to_string(t.index), t.architecture, t.scenario, csvNum(sc.start[0]),
              csvNum(sc.start[1]), csvNum(sc.goal[0]), csvNum(sc.goal[1]),
              csvNum(sc.goal_tolerance), std::to_string(t.first_arc_difference),
              fmt("trial %llu, %s: %zu upsets, %d arcs differ, master state off for %d cycles, up "
                  "to %.2f m off the golden path",
                  static_cast<unsigned long long>(t.index), t.architecture.c_str(), t.faults.size(),
                  t.arcs_differing, t.state_cycles_differing, t.max_path_deviation)});
    if (scenarios_done.insert(t.scenario).second) {
      const world::Scene scene = world::makeScene(sc);
      const double obst = c.config.world.rover.obst_height;
      // The rocks near the paths (golden and faulty), with a margin.
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      for (const Rerun& q : reruns)
        for (const auto* recs : {&q.result.golden->records, &q.result.records})
          for (const auto& rec : *recs) {
            x0 = std::min({x0, rec.true_after.x, rec.true_before.x});
            y0 = std::min({y0, rec.true_after.y, rec.true_before.y});
            x1 = std::max({x1, rec.true_after.x, rec.true_before.x});
            y1 = std::max({y1, rec.true_after.y, rec.true_before.y});
          }
      x0 = std::min(x0, std::min(sc.start[0], sc.goal[0])) - 2;
      y0 = std::min(y0, std::min(sc.start[1], sc.goal[1])) - 2;
      x1 = std::max(x1, std::max(sc.start[0], sc.goal[0])) + 2;
      y1 = std::max(y1, std::max(sc.start[1], sc.goal[1])) + 2;
      for (const world::Rock& rock : scene.rocks())
        if (rock.x >= x0 && rock.x <= x1 && rock.y >= y0 && rock.y <= y1 && rock.height >= obst / 3)
          rocks.row({t.scenario, csvNum(rock.x), csvNum(rock.y), csvNum(rock.semi_major),
                     csvNum(rock.semi_minor), csvNum(rock.orientation), csvNum(rock.height),
                     rock.height > obst ? "1" : "0"});
    }
  }
  out.write("data/paths.csv", paths.text);
  out.write("data/maps.csv", maps.text);
  out.write("data/rocks.csv", rocks.text);
  sec.figure({"figures/traverse_maps.png",
              "maps of the yard with rocks, the golden path and the faulty path of each of the "
              "worst traverse-level trials",
              "True paths of the golden (fault-free) and faulty traverses of the worst "
              "traverse-level trials, re-run from their seeds; rocks taller than a third of "
              "obst-height drawn, hazards (taller than obst-height) filled."});

  ReportTable t;
  t.header = {"trial",          "architecture",    "upsets",           "SDC faults",
              "arcs differing", "first differing", "state cycles off", "re-converged",
              "new hazards",    "end (golden)",    "max off path m",   "re-run reproduced it"};
  t.numeric = {true, false, true, true, true, true, true, true, false, false, true, false};
  for (const Rerun& r : reruns) {
    const TrialResult& x = *r.trial;
    std::size_t sdc = 0;
    for (const auto& f : x.faults) sdc += f.outcome == "sdc";
    t.rows.push_back({std::to_string(x.index), x.architecture, std::to_string(x.faults.size()),
                      std::to_string(sdc), std::to_string(x.arcs_differing),
                      x.first_arc_difference >= 0 ? std::to_string(x.first_arc_difference) : "-",
                      std::to_string(x.state_cycles_differing),
                      x.reconverged_at >= 0 ? "cycle " + std::to_string(x.reconverged_at) : "-",
                      world::hazardText(x.hazards & ~x.golden_hazards),
                      x.end + " (" + x.golden_end + ")", fmt("%.3f", x.max_path_deviation),
                      r.reproduced ? "yes" : "no"});
  }
  std::size_t reproduced = 0;
  for (const Rerun& r : reruns) reproduced += r.reproduced;
  const TrialResult& w = *reruns.front().trial;
  std::string p;
  if (none_differ) {
    p = fmt(
        "None of the %zu traverse-level trials left the golden run: every arc, master state and "
        "position equals the fault-free traverse's. The map shows trial %llu (%s, %zu upsets "
        "drawn) to show it. ",
        traverses.size(), static_cast<unsigned long long>(w.index), w.architecture.c_str(),
        w.faults.size());
  } else {
    const auto differing = static_cast<std::size_t>(std::count_if(
        traverses.begin(), traverses.end(), [](const TrialResult* x) { return differs(*x); }));
    std::string what;
    std::map<std::string, int> by_outcome;
    for (const auto& f : w.faults) ++by_outcome[f.target + " " + f.outcome];
    for (const auto& [k, v] : by_outcome)
      what += (what.empty() ? "" : ", ") + std::to_string(v) + "x " + k;
    p =
        fmt("%zu of %zu traverse-level trials left their golden run; the worst, trial %llu "
            "(%s), drew %zu upsets (%s): %d arcs differed from the golden run's (first at cycle "
            "%d), its master state was off the golden one for %d cycles%s, it ended '%s' (golden "
            "run: '%s') and drove up to %.2f m off the golden path%s. ",
            differing, traverses.size(), static_cast<unsigned long long>(w.index),
            w.architecture.c_str(), w.faults.size(), what.c_str(), w.arcs_differing,
            w.first_arc_difference, w.state_cycles_differing,
            w.reconverged_at >= 0 ? fmt(" (re-converged at cycle %d)", w.reconverged_at).c_str()
                                  : " (never re-converged)",
            w.end.c_str(), w.golden_end.c_str(), w.max_path_deviation,
            (w.hazards & ~w.golden_hazards)
                ? (", entering a hazard (" + world::hazardText(w.hazards & ~w.golden_hazards) + ")")
                      .c_str()
                : "");
  }
  p += fmt("Re-run from their seeds with this build, %zu of %zu reproduced their stored verdict.",
           reproduced, reruns.size());
  sec.paragraph(p);
  sec.table(std::move(t));

  // The GESTALT picture of the cycle where a fault changed the arc.
  const Rerun* v = nullptr;
  for (const Rerun& r : reruns)
    if (r.faulty_view && r.golden_view) v = &r;
  if (!v && job_view && job_view->faulty_view && job_view->golden_view) v = &*job_view;
  if (v) {
    const TrialResult& x = *v->trial;
    const CapturedCycle& gv = *v->golden_view;
    const CapturedCycle& fv = *v->faulty_view;
    // The upsets that reached something up to that cycle: all of them in
    // the data file; in the prose, each when few, else counted by outcome.
    std::string faults, upsets_text;
    std::map<std::string, int> by_outcome;
    int reached = 0;
    for (const auto& f : x.faults)
      if (f.cycle <= fv.record.cycle && f.outcome != "idle") {
        faults += (faults.empty() ? "" : "; ") + f.text + " (" + f.outcome + ")";
        ++by_outcome[f.outcome];
        ++reached;
      }
    if (reached == 0) {
      upsets_text = "none reached a live job";
    } else if (reached <= 2) {
      upsets_text = faults;
    } else {
      upsets_text = std::to_string(reached) + " (";
      for (const auto& [k, n] : by_outcome)
        upsets_text += (upsets_text.ends_with("(") ? "" : ", ") + std::to_string(n) + " " + k;
      upsets_text += "; each in data/diagnostic.json)";
    }
    const std::string label = fmt(
        "trial %llu (%s, %s-level), cycle %d", static_cast<unsigned long long>(x.index),
        x.architecture.c_str(), x.level == TrialLevel::kJob ? "job" : "traverse", fv.record.cycle);
    std::string json = "{\"label\":" + jsonQuote(label) + ",\"faults\":" + jsonQuote(faults) +
                       ",\"runs\":[" + viewJson("golden", gv, c.config.gestalt) + "," +
                       viewJson("faulty", fv, c.config.gestalt) + "]}\n";
    out.write("data/diagnostic.json", json);
    sec.figure({"figures/gestalt_diagnostic.png",
                "GESTALT goodness maps with candidate arcs of the golden and the faulty run at the "
                "cycle where the accepted arc changed, and their merged votes per arc",
                "GESTALT at " + label +
                    ": local goodness map (grey: unknown) with the candidate arcs (red: vetoed) "
                    "and the chosen one, golden vs faulty; below, the merged vote of every arc."});
    const nav::GestaltOutput& g = gv.gestalt;
    const nav::GestaltOutput& f = fv.gestalt;
    auto vetoes = [](const nav::GestaltOutput& o) {
      return std::count(o.vetoed.begin(), o.vetoed.end(), 1);
    };
    int changed_votes = 0;
    for (std::size_t a = 0; a < std::min(g.merged.goodness.size(), f.merged.goodness.size()); ++a)
      changed_votes += g.merged.goodness[a] != f.merged.goodness[a];
    sec.paragraph(fmt(
        "At %s the golden run chose arc %u (merged vote %d, %ld arcs vetoed) and the faulty run "
        "arc %u (merged vote %d, %ld vetoed); %d of %zu merged votes differ. Upsets up to that "
        "cycle: %s.%s",
        label.c_str(), g.chosen, g.merged.goodness.empty() ? 0 : g.merged.goodness[g.chosen],
        static_cast<long>(vetoes(g)), f.chosen,
        f.merged.goodness.empty() ? 0 : f.merged.goodness[f.chosen], static_cast<long>(vetoes(f)),
        changed_votes, g.merged.goodness.size(), upsets_text.c_str(),
        v->reproduced ? "" : " (The re-run did not reproduce the stored verdict exactly.)"));
  } else {
    std::uint64_t job_wrong = 0;
    for (const TrialResult& x : c.trials)
      job_wrong += x.level == TrialLevel::kJob && !x.arc_as_golden;
    sec.paragraph(
        fmt("No trial of this campaign changed an accepted arc (no traverse-level "
            "trial's arcs differ, and %llu job-level trials accepted a wrong arc): "
            "there is no cycle to draw the GESTALT picture of.",
            static_cast<unsigned long long>(job_wrong)));
  }
  std::vector<std::pair<std::string, std::string>> data = {{"paths.csv", "data/paths.csv"},
                                                           {"maps.csv", "data/maps.csv"},
                                                           {"rocks.csv", "data/rocks.csv"}};
  if (v) data.emplace_back("diagnostic.json", "data/diagnostic.json");
  sec.links("Data:", std::move(data));
  return sec;
}

// ---------------------------------------------------------------------------
// Part 7: configuration.

ReportSection configurationPart(const CampaignData* c, const ThroughputTable* tp,
                                const Staging& out) {
  ReportSection sec("configuration", "7. Configuration, seed, version, sample sizes");
  ReportTable t;
  t.header = {"what", "value"};
  auto kv = [&](const std::string& k, const std::string& v) { t.rows.push_back({k, v}); };
  kv("report built by", "ftsim " + campaign::buildVersion());
  if (tp) kv("throughput run", tp->path);
  if (c) {
    const campaign::CampaignParams& p = c->config.campaign;
    kv("campaign database", c->path);
    kv("campaign", c->row.name);
    kv("seed", std::to_string(c->row.seed));
    kv("ftsim version that ran it", c->row.version);
    kv("configuration digest", c->row.config_digest);
    kv("environment", p.environment);
    kv("traverse-level acceleration", fmt("x%g", p.acceleration));
    kv("job-level upset targets", p.targets);
    std::string scen;
    for (const std::string& s : campaign::campaignScenarios(c->inputs))
      scen += (scen.empty() ? "" : ", ") + s;
    kv("scenarios", scen);
    kv("cycles per traverse", std::to_string(c->config.throughput.cycles));
    kv("job-level trials per architecture and scenario",
       std::to_string(p.jobTrialsEach()) +
           (p.job_trials > 0
                ? " (job-trials)"
                : fmt(" (sized for margin %g at %.0f %%)", p.margin, 100 * p.confidence)));
    kv("traverse-level trials per architecture and scenario", std::to_string(p.traverse_trials));
    kv("confidence of every interval", fmt("%.0f %%", 100 * p.confidence));
    kv("driving per sol", fmt("%g h", p.drive_hours_per_sol));
    std::uint64_t done = 0;
    for (const auto& g : c->progress) done += g.done;
    kv("trials done / planned", std::to_string(done) + " / " + std::to_string(c->row.planned));
  }
  sec.table(std::move(t));
  if (c) {
    // Achieved margins: the half-width at p = 1/2 of the normal interval for n.
    const double z = campaign::normalCritical(c->config.campaign.confidence);
    ReportTable m;
    m.header = {"architecture", "level", "done", "planned", "margin at p = 1/2"};
    m.numeric = {false, false, true, true, true};
    for (const auto& g : c->progress)
      m.rows.push_back({g.architecture, std::string(ftsim::detail::enumName(g.level)),
                        std::to_string(g.done), std::to_string(g.planned),
                        g.done > 0 ? fmt("+-%.1f %%", 100 * z * std::sqrt(0.25 / g.done)) : "-"});
    sec.paragraph(
        "Sample sizes per architecture and level, with the margin of error a proportion "
        "estimated from that many trials has at worst (p = 1/2, normal approximation; Leveugle et "
        "al. 2009).");
    sec.table(std::move(m));
    out.write("data/campaign.yaml", c->row.config_text);
    sec.preformatted(c->row.config_text,
                     "The campaign's configuration as stored in its database (every key, "
                     "defaults included)");
    sec.links("Data:", {{"campaign.yaml", "data/campaign.yaml"}});
  }
  return sec;
}

ReportSection unavailable(const std::string& id, const std::string& title) {
  ReportSection s(id, title);
  s.paragraph(
      "Needs a campaign database (ftsim report --db FILE): this report was made from a "
      "throughput run only.");
  return s;
}

}  // namespace

ReportResult buildReport(const ReportOptions& o) {
  if (o.db.empty() && o.throughput_dir.empty())
    throw InputError("expected --db FILE (a campaign database) and/or --throughput DIR");
  if (o.worst < 1 || o.worst > 6)
    throw InputError("--worst " + std::to_string(o.worst) + ": expected a count in 1..6");
  checkOutDir(o.out_dir);
  // "out/report/" and "out/report" are one directory; its staging sits beside it.
  fs::path out_path = fs::path(o.out_dir).lexically_normal();
  if (out_path.filename().empty()) out_path = out_path.parent_path();
  if (out_path.empty() || out_path == "." || out_path == "..")
    throw InputError("--out-dir " + o.out_dir +
                     ": expected a directory of its own, e.g. out/report");
  std::optional<CampaignData> c;
  if (!o.db.empty()) c = readCampaign(o.db);
  std::optional<ThroughputTable> tp;
  if (!o.throughput_dir.empty()) tp = readThroughput(o.throughput_dir);
  Staging out{out_path};
  cv::setNumThreads(1);

  ReportDocument doc;
  doc.title = c ? "ftsim report: campaign " + c->row.name : "ftsim report: throughput";
  if (c)
    doc.lead = fmt(
        "Fault campaign %s (seed %llu, %s, x%g traverse-level acceleration) from %s; "
        "%llu trials. Rates are per 1 000 sols of %g h driving at the natural upset "
        "rate with %.0f %% intervals. Speed-ups are modelled compute per navigation "
        "cycle against %s.",
        c->row.name.c_str(), static_cast<unsigned long long>(c->row.seed),
        c->config.campaign.environment.c_str(), c->config.campaign.acceleration, c->path.c_str(),
        static_cast<unsigned long long>(c->trials.size()), c->config.campaign.drive_hours_per_sol,
        100 * c->config.campaign.confidence, c->summary.baseline.c_str());
  else
    doc.lead = "Throughput vs redundancy from " + tp->path + ".";

  std::map<std::string, Speed> speeds;
  if (c) speeds = goldenSpeeds(*c);
  if (tp) {
    out.write("data/throughput_run.csv", tp->text);
    doc.sections.push_back(throughputPart(speedRows(*tp), tp->rows.front().at("baseline"),
                                          "the throughput run " + tp->path, out));
  } else {
    doc.sections.push_back(throughputPart(speedRows(*c, speeds), c->summary.baseline,
                                          "the campaign's golden runs, re-run", out));
  }
  if (c) {
    std::size_t mismatched = 0;
    for (const auto& [name, s] : speeds) mismatched += !s.digest_matches;
    if (mismatched > 0)
      doc.sections.back().paragraph(
          fmt("Note: %zu golden run(s) of this build differ from the ones stored in the database "
              "(another build): the speeds above are this build's; the rates below are the "
              "database's.",
              mismatched));
    doc.sections.push_back(tradePart(*c, out));
    doc.sections.push_back(outcomesPart(*c, out));
    doc.sections.push_back(seuRatePart(*c, out));
  } else {
    doc.sections.push_back(
        unavailable("trade", "2. The trade: speed-up against navigation errors"));
    doc.sections.push_back(
        unavailable("outcomes", "3. Outcome classes per architecture and fault target"));
    doc.sections.push_back(unavailable("seu-rate", "4. SDC and DUE rates against the SEU rate"));
  }
  doc.sections.push_back(table3Part(c ? c->config : Config{}, out));
  if (c)
    doc.sections.push_back(worstPart(*c, o.worst, out));
  else
    doc.sections.push_back(unavailable("worst", "6. The worst trials: golden vs faulty traverses"));
  doc.sections.push_back(configurationPart(c ? &*c : nullptr, tp ? &*tp : nullptr, out));

  // Python draws every figure from the data files.
  const std::string err = runReportScript(
      "report_figures.py", {(out.dir() / "data").string(), (out.dir() / "figures").string()});
  if (!err.empty()) throw std::runtime_error("report figures not drawn: " + err);
  for (const std::string& f : referencedFiles(doc))
    if (!fs::exists(out.dir() / f))
      throw std::runtime_error("report: " + f + " was not written (reports/report_figures.py)");
  out.write("report.md", reportMarkdown(doc));
  out.write("index.html", reportHtml(doc));
  out.write(kMarker, "ftsim " + campaign::buildVersion() + "\n");
  out.commit();

  ReportResult r;
  r.out_dir = o.out_dir;
  r.index = (fs::path(o.out_dir) / "index.html").string();
  r.markdown = (fs::path(o.out_dir) / "report.md").string();
  int number = 0;
  for (const ReportSection& s : doc.sections) {
    ReportPart p;
    p.number = ++number;
    p.id = s.id;
    p.title = s.title;
    for (const ReportBlock& b : s.blocks) {
      if (b.kind == ReportBlock::Kind::kFigure) p.figures.push_back(b.figure.file);
      if (b.kind == ReportBlock::Kind::kParagraph && p.reading.empty()) p.reading = b.text;
    }
    p.available = !p.reading.starts_with("Needs a campaign database");
    r.parts.push_back(std::move(p));
  }
  return r;
}

// ---------------------------------------------------------------------------
// The command.

namespace {

std::string figures(const ReportPart& p) {
  std::string s;
  for (const std::string& f : p.figures) s += (s.empty() ? "" : " ") + f;
  return s;
}

int runReport(const CommandContext& ctx) {
  ReportOptions o;
  if (ctx.vm.count("db")) o.db = ctx.vm["db"].as<std::string>();
  if (ctx.vm.count("throughput")) o.throughput_dir = ctx.vm["throughput"].as<std::string>();
  if (o.db.empty() && o.throughput_dir.empty())
    throw UsageError(
        "ftsim report needs --db FILE (a campaign database) and/or --throughput DIR (the "
        "--out-dir of ftsim throughput)");
  o.out_dir = ctx.vm["out-dir"].as<std::string>();
  o.worst = ctx.vm["worst"].as<int>();
  const ReportResult r = buildReport(o);
  if (ctx.json) {
    for (const ReportPart& p : r.parts)
      ctx.out << JsonLine()
                     .add("record", "part")
                     .add("part", p.number)
                     .add("id", p.id)
                     .add("title", p.title)
                     .add("available", p.available)
                     .add("figures", figures(p))
                     .add("reading", p.reading)
              << "\n";
    ctx.out << JsonLine()
                   .add("record", "report")
                   .add("out_dir", r.out_dir)
                   .add("index", r.index)
                   .add("markdown", r.markdown)
            << "\n";
  } else {
    for (const ReportPart& p : r.parts)
      ctx.out << p.title << (p.available ? "" : " (needs --db)") << "\n";
    ctx.out << "wrote " << r.index << " and " << r.markdown << "\n";
  }
  return kExitOk;
}

}  // namespace

std::vector<CommandSpec> reportCommands() {
  return {
      {"report",
       "the report a reviewer reads: index.html and report.md with figures (throughput, the "
       "speed vs navigation-error trade, outcome classes, rates vs SEU rate, Table 3, the worst "
       "trials, the configuration) from a campaign database and/or a throughput run",
       "(--db FILE | --throughput DIR | both) [--out-dir DIR] [--worst N] [--json]",
       [](po::options_description& d) {
         d.add_options()("db", po::value<std::string>()->value_name("FILE"),
                         "campaign database (SQLite) of ftsim campaign (default: none)")(
             "throughput", po::value<std::string>()->value_name("DIR"),
             "the --out-dir of ftsim throughput (its throughput.csv) for part 1 instead of the "
             "campaign's golden runs (default: none)")(
             "out-dir", po::value<std::string>()->default_value("out/report")->value_name("DIR"),
             "where index.html, report.md, figures/ and data/ go; replaced whole (a new or empty "
             "directory, or an earlier report)")(
             "worst", po::value<int>()->default_value(3)->value_name("N"),
             "traverse maps of the N worst traverse-level trials, 1..6");
       },
       runReport, false, true},
  };
}

}  // namespace ftsim::app
