#include "ftsim/campaign/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "ftsim/campaign/campaign.h"

namespace ftsim::campaign {
namespace {

std::string fmt(const char* f, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

Extrapolated scaled(const Rate& r, double factor) {
  return {r.ci.estimate * factor, r.ci.low * factor, r.ci.high * factor};
}

// A number of events with its interval, e.g. "0.31 [0.12, 0.74]".
std::string withInterval(const Extrapolated& e) {
  auto g = [](double x) { return fmt(x != 0 && std::abs(x) < 0.01 ? "%.2e" : "%.3g", x); };
  return g(e.estimate) + " [" + g(e.low) + ", " + g(e.high) + "]";
}

void addInterval(JsonLine& j, const std::string& key, const Extrapolated& e) {
  j.add(key, e.estimate).add(key + "_low", e.low).add(key + "_high", e.high);
}

void addRate(JsonLine& j, const std::string& key, const Rate& r) {
  j.add(key + "_events", r.k)
      .add(key + "_trials", r.n)
      .add(key, r.ci.estimate)
      .add(key + "_low", r.ci.low)
      .add(key + "_high", r.ci.high)
      .add(key + "_exact_zero_bound", r.exact_zero);
}

}  // namespace

CampaignSummary summarise(const Store& store, const CampaignParams& params,
                          const std::string& baseline,
                          const std::vector<std::string>& order_given) {
  CampaignSummary s;
  if (auto c = store.campaign()) s.campaign = *c;
  s.acceleration = params.acceleration;
  s.drive_hours_per_sol = params.drive_hours_per_sol;
  s.confidence = params.confidence;
  s.natural_targets = !params.targetMix();
  const double conf = params.confidence;

  // Golden runs, by architecture (means over scenarios).
  std::vector<std::string> order;
  std::map<std::string, ArchitectureSummary> by;
  std::map<std::string, int> scenarios;
  for (const GoldenRow& g : store.goldens()) {
    if (!by.count(g.architecture)) order.push_back(g.architecture);
    ArchitectureSummary& a = by[g.architecture];
    a.architecture = g.architecture;
    const double cycles = std::max(1, g.cycles);
    a.compute_s += g.compute_s;
    a.cycle_s += g.mission_s / cycles;
    a.metres_per_hour += g.mission_s > 0 ? g.metres / g.mission_s * 3600 : 0;
    a.live_upsets_per_cycle += g.live_upsets_per_cycle;
    a.upsets_per_hour += g.upsets_per_hour;
    ++scenarios[g.architecture];
  }
  {
    std::vector<std::string> sorted;
    for (const std::string& n : order_given)
      if (by.count(n)) sorted.push_back(n);
    for (const std::string& n : order)
      if (std::find(sorted.begin(), sorted.end(), n) == sorted.end()) sorted.push_back(n);
    order = std::move(sorted);
  }
  for (auto& [name, a] : by) {
    const double n = scenarios[name];
    a.compute_s /= n;
    a.cycle_s /= n;
    a.metres_per_hour /= n;
    a.live_upsets_per_cycle /= n;
    a.upsets_per_hour /= n;
    a.cycles_per_hour = a.cycle_s > 0 ? 3600 / a.cycle_s : 0;
  }
  s.baseline = by.count(baseline) ? baseline : (order.empty() ? "" : order.front());
  for (auto& [name, a] : by)
    a.speedup =
        a.compute_s > 0 && by.count(s.baseline) ? by[s.baseline].compute_s / a.compute_s : 0;

  // Trials.
  struct Counts {
    std::uint64_t jobs = 0, sdc = 0, due = 0, wrong = 0;
    double recovery = 0;
    std::map<std::string, std::uint64_t> outcomes;
    std::uint64_t traverses = 0, hazard = 0, wrong_trav = 0, due_trav = 0, upsets = 0;
    std::uint64_t left = 0, reconverged = 0;
    double time_lost = 0;
  };
  std::map<std::string, Counts> counts;
  for (const TrialResult& t : store.trials()) {
    Counts& c = counts[t.architecture];
    if (t.level == TrialLevel::kJob) {
      ++c.jobs;
      ++c.outcomes[t.job_outcome];
      c.sdc += t.job_outcome == "sdc";
      c.due += t.job_outcome == "due";
      c.wrong += t.job_outcome == "sdc" && !t.arc_as_golden;
      c.recovery += t.recovery_s;
    } else {
      ++c.traverses;
      c.upsets += t.faults.size();
      c.hazard += (t.hazards & ~t.golden_hazards) != 0;
      c.wrong_trav += t.arcs_differing > 0;
      c.due_trav += t.end == "no-result" && t.golden_end != "no-result";
      c.time_lost += t.time_lost_s;
      if (t.state_cycles_differing > 0) {
        ++c.left;
        c.reconverged += t.reconverged_at >= 0;
      }
    }
  }

  for (const std::string& name : order) {
    ArchitectureSummary a = by[name];
    const Counts& c = counts[name];
    const double cycles_per_sol = a.cycle_s > 0 ? params.drive_hours_per_sol * 3600 / a.cycle_s : 0;
    const double metres_per_cycle = a.metres_per_hour / std::max(1e-12, a.cycles_per_hour);
    a.job_trials = c.jobs;
    for (const auto& [k, v] : c.outcomes) a.job_outcomes.emplace_back(k, v);
    if (c.jobs > 0) {
      a.sdc = rateOf(c.sdc, c.jobs, conf);
      a.due = rateOf(c.due, c.jobs, conf);
      a.wrong_arc = rateOf(c.wrong, c.jobs, conf);
      a.mean_recovery_s = c.recovery / static_cast<double>(c.jobs);
      // Per sol: live upsets per cycle × cycles per sol × P(outcome | upset),
      // when the upsets were drawn as nature draws them.
      const double per_sol = s.natural_targets ? a.live_upsets_per_cycle * cycles_per_sol : 0.0;
      a.wrong_arcs_per_1000_sols = scaled(a.wrong_arc, 1000 * per_sol);
      a.sdc_per_1000_sols = scaled(a.sdc, 1000 * per_sol);
      a.due_per_1000_sols = scaled(a.due, 1000 * per_sol);
      a.wrong_arcs_per_km =
          scaled(a.wrong_arc, s.natural_targets && metres_per_cycle > 0
                                  ? a.live_upsets_per_cycle * 1000 / metres_per_cycle
                                  : 0);
      a.lost_s_per_sol = per_sol * a.mean_recovery_s;
      const double wrong_per_sol = a.wrong_arc.ci.estimate * per_sol;
      a.sols_between_wrong_arcs =
          wrong_per_sol > 0 ? 1 / wrong_per_sol : std::numeric_limits<double>::infinity();
    }
    a.traverse_trials = c.traverses;
    if (c.traverses > 0) {
      a.upsets_per_traverse = static_cast<double>(c.upsets) / static_cast<double>(c.traverses);
      a.hazard_traverses = rateOf(c.hazard, c.traverses, conf);
      a.wrong_arc_traverses = rateOf(c.wrong_trav, c.traverses, conf);
      a.due_traverses = rateOf(c.due_trav, c.traverses, conf);
      a.mean_time_lost_s = c.time_lost / static_cast<double>(c.traverses);
      a.reconverged_share = c.left > 0 ? static_cast<double>(c.reconverged) / c.left : 0;
      // Per upset, then per sol at the natural rate.
      const double upsets_per_sol = a.upsets_per_hour * params.drive_hours_per_sol;
      a.hazards_measured = a.upsets_per_traverse > 0;
      if (a.hazards_measured)
        a.hazards_per_1000_sols =
            scaled(a.hazard_traverses, 1000 * upsets_per_sol / a.upsets_per_traverse);
    }
    const double per_cycle_natural = a.upsets_per_hour * a.cycle_s / 3600;
    a.p_two_per_cycle_natural = probAtLeastTwo(per_cycle_natural);
    a.p_two_per_cycle_accelerated = probAtLeastTwo(per_cycle_natural * params.acceleration);
    s.architectures.push_back(std::move(a));
  }
  return s;
}

std::string summaryMarkdown(const CampaignSummary& s) {
  std::string md =
      fmt("Campaign **%s** (seed %llu), %.0f%% intervals; per 1 000 sols of %.3g h driving at the "
          "natural upset rate. Speed-up: modelled compute per cycle against %s.\n\n",
          s.campaign.name.c_str(), static_cast<unsigned long long>(s.campaign.seed),
          100 * s.confidence, s.drive_hours_per_sol, s.baseline.c_str());
  md +=
      "| architecture | speed-up | cycles/h | m/h | job trials | wrong arcs /1000 sols | "
      "hazards entered /1000 sols | DUEs /1000 sols | traverses | P(2 upsets/cycle) x accel |\n"
      "|---|---:|---:|---:|---:|---|---|---|---:|---:|\n";
  const std::string na = "n/a (targets not natural)";
  for (const ArchitectureSummary& a : s.architectures)
    md += fmt(
        "| %s | %.2f | %.1f | %.1f | %llu | %s | %s | %s | %llu | %.2e |\n", a.architecture.c_str(),
        a.speedup, a.cycles_per_hour, a.metres_per_hour,
        static_cast<unsigned long long>(a.job_trials),
        s.natural_targets ? withInterval(a.wrong_arcs_per_1000_sols).c_str() : na.c_str(),
        a.hazards_measured ? withInterval(a.hazards_per_1000_sols).c_str() : "n/a (no upset drawn)",
        s.natural_targets ? withInterval(a.due_per_1000_sols).c_str() : na.c_str(),
        static_cast<unsigned long long>(a.traverse_trials), a.p_two_per_cycle_accelerated);
  md +=
      "\nPer upset that hits a live job (job-level trials):\n\n"
      "| architecture | outcomes | P(sdc) | P(wrong arc) | P(due) | lost s/sol |\n"
      "|---|---|---|---|---|---:|\n";
  for (const ArchitectureSummary& a : s.architectures) {
    std::string oc;
    for (const auto& [k, v] : a.job_outcomes)
      oc += (oc.empty() ? "" : " ") + k + "=" + std::to_string(v);
    auto p = [](const Rate& r) {
      return fmt("%.3g [%.3g, %.3g]%s", r.ci.estimate, r.ci.low, r.ci.high,
                 r.exact_zero ? " (0 events: exact bound)" : "");
    };
    md += fmt("| %s | %s | %s | %s | %s | %.3g |\n", a.architecture.c_str(), oc.c_str(),
              p(a.sdc).c_str(), p(a.wrong_arc).c_str(), p(a.due).c_str(), a.lost_s_per_sol);
  }
  return md;
}

std::string summaryCsv(const CampaignSummary& s) {
  std::string csv =
      "architecture,speedup,cycles_per_hour,metres_per_hour,job_trials,traverse_trials,"
      "wrong_arcs_per_1000_sols,wrong_arcs_per_1000_sols_low,wrong_arcs_per_1000_sols_high,"
      "hazards_per_1000_sols,hazards_per_1000_sols_low,hazards_per_1000_sols_high,"
      "due_per_1000_sols,due_per_1000_sols_low,due_per_1000_sols_high,"
      "p_two_upsets_per_cycle_accelerated\n";
  for (const ArchitectureSummary& a : s.architectures)
    csv +=
        fmt("%s,%.6g,%.6g,%.6g,%llu,%llu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
            a.architecture.c_str(), a.speedup, a.cycles_per_hour, a.metres_per_hour,
            static_cast<unsigned long long>(a.job_trials),
            static_cast<unsigned long long>(a.traverse_trials), a.wrong_arcs_per_1000_sols.estimate,
            a.wrong_arcs_per_1000_sols.low, a.wrong_arcs_per_1000_sols.high,
            a.hazards_per_1000_sols.estimate, a.hazards_per_1000_sols.low,
            a.hazards_per_1000_sols.high, a.due_per_1000_sols.estimate, a.due_per_1000_sols.low,
            a.due_per_1000_sols.high, a.p_two_per_cycle_accelerated);
  return csv;
}

std::vector<JsonLine> summaryJson(const CampaignSummary& s) {
  std::vector<JsonLine> out;
  for (const ArchitectureSummary& a : s.architectures) {
    JsonLine j;
    j.add("record", "architecture")
        .add("campaign", s.campaign.name)
        .add("architecture", a.architecture)
        .add("baseline", s.baseline)
        .add("speedup_vs_baseline", a.speedup)
        .add("compute_s_per_cycle", a.compute_s)
        .add("cycle_s", a.cycle_s)
        .add("cycles_per_hour", a.cycles_per_hour)
        .add("metres_per_hour", a.metres_per_hour)
        .add("live_upsets_per_cycle", a.live_upsets_per_cycle)
        .add("upsets_per_hour", a.upsets_per_hour)
        .add("confidence", s.confidence)
        .add("drive_hours_per_sol", s.drive_hours_per_sol)
        .add("job_level_extrapolated", s.natural_targets)
        .add("job_trials", a.job_trials);
    for (const auto& [k, v] : a.job_outcomes) j.add("job_outcome_" + k, v);
    addRate(j, "p_sdc_per_live_upset", a.sdc);
    addRate(j, "p_wrong_arc_per_live_upset", a.wrong_arc);
    addRate(j, "p_due_per_live_upset", a.due);
    addInterval(j, "wrong_arcs_per_1000_sols", a.wrong_arcs_per_1000_sols);
    addInterval(j, "sdc_per_1000_sols", a.sdc_per_1000_sols);
    addInterval(j, "due_per_1000_sols", a.due_per_1000_sols);
    addInterval(j, "wrong_arcs_per_km", a.wrong_arcs_per_km);
    j.add("lost_s_per_sol", a.lost_s_per_sol)
        .add("sols_between_wrong_arcs",
             std::isfinite(a.sols_between_wrong_arcs) ? a.sols_between_wrong_arcs : -1.0)
        .add("traverse_trials", a.traverse_trials)
        .add("upsets_per_traverse", a.upsets_per_traverse);
    addRate(j, "p_hazard_per_traverse", a.hazard_traverses);
    addRate(j, "p_wrong_arc_per_traverse", a.wrong_arc_traverses);
    addRate(j, "p_due_per_traverse", a.due_traverses);
    addInterval(j, "hazards_per_1000_sols", a.hazards_per_1000_sols);
    j.add("hazards_measured", a.hazards_measured);
    j.add("mean_time_lost_s_per_traverse", a.mean_time_lost_s)
        .add("reconverged_share", a.reconverged_share)
        .add("p_two_upsets_per_cycle_accelerated", a.p_two_per_cycle_accelerated)
        .add("p_two_upsets_per_cycle_natural", a.p_two_per_cycle_natural)
        .add("acceleration", s.acceleration);
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace ftsim::campaign
