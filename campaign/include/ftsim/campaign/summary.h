// What a campaign database says: per architecture, rates per outcome class
// with their intervals, extrapolated to the natural upset rate of the
// environment, beside the architecture's speed.
//
// Job-level trials give, per upset that hits a live job, the probability of
// each job outcome (Wilson interval; the exact bound for zero events). Times
// the natural rate of such upsets per navigation cycle (the golden run's
// busy time × each device's upset rate) and the cycles driven per sol or per
// km, they become wrong arcs, silent corruptions and DUEs per sol and per km.
// Traverse-level trials give, per accelerated traverse, the probability of a
// navigation event (a hazard entered that the golden run did not enter, a
// wrong arc, a traverse that stopped with no result); divided by the mean
// upsets drawn per traverse it is a probability per upset, times the natural
// upsets per sol a rate per sol. Both are valid while upsets act one at a
// time: the summary reports P(two upsets in one cycle) at the acceleration
// used (traverse-level) and at the natural rate.
//
// Pure functions of the stored rows; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "ftsim/base/json.h"
#include "ftsim/campaign/stats.h"
#include "ftsim/campaign/store.h"

namespace ftsim::campaign {

/// A rate extrapolated from a proportion: estimate and interval scaled alike.
struct Extrapolated {
  double estimate = 0, low = 0, high = 0;
};

struct ArchitectureSummary {
  std::string architecture;
  // Speed, from the golden runs (mean over scenarios).
  double compute_s = 0;  ///< [s] modelled compute per navigation cycle
  double cycle_s = 0;    ///< [s] modelled navigation cycle (imaging, compute, drive)
  double cycles_per_hour = 0, metres_per_hour = 0;
  double speedup = 0;  ///< baseline compute_s / compute_s
  /// Natural upsets per cycle that land on a live job, and all upsets per
  /// hour of the architecture's devices.
  double live_upsets_per_cycle = 0, upsets_per_hour = 0;

  // Job-level.
  std::uint64_t job_trials = 0;
  std::vector<std::pair<std::string, std::uint64_t>> job_outcomes;  ///< class → count
  Rate sdc, due, wrong_arc;                                         ///< per live upset
  double mean_recovery_s = 0;
  Extrapolated wrong_arcs_per_1000_sols, sdc_per_1000_sols, due_per_1000_sols;
  Extrapolated wrong_arcs_per_km;
  double lost_s_per_sol = 0;  ///< [s] modelled time lost to recovery per sol
  /// [sols] mean time between navigation errors (wrong arcs); inf when none estimated.
  double sols_between_wrong_arcs = 0;

  // Traverse-level.
  std::uint64_t traverse_trials = 0;
  double upsets_per_traverse = 0;  ///< mean drawn (accelerated), idle ones included
  Rate hazard_traverses, wrong_arc_traverses, due_traverses;  ///< per traverse
  Extrapolated hazards_per_1000_sols;
  /// False when no traverse drew an upset (no traverse-level estimate).
  bool hazards_measured = false;
  double mean_time_lost_s = 0;   ///< [s] per traverse
  double reconverged_share = 0;  ///< of traverses whose state left the golden one
  double p_two_per_cycle_accelerated = 0, p_two_per_cycle_natural = 0;
};

struct CampaignSummary {
  CampaignRow campaign;
  double acceleration = 0, drive_hours_per_sol = 0, confidence = 0.95;
  /// Job-level upsets were drawn with each part's natural category weights:
  /// only then do their outcome probabilities extrapolate to natural rates
  /// (with another `targets` mix the per-sol job-level figures are n/a).
  bool natural_targets = true;
  std::string baseline;
  std::vector<ArchitectureSummary> architectures;
};

/// Reads the database and computes every rate with the campaign's
/// parameters (from its stored configuration). `baseline` names the
/// architecture speed-ups are relative to (when it is not one of the
/// campaign's, the first); `order` the order of the rows (others follow,
/// by name).
CampaignSummary summarise(const Store& store, const struct CampaignParams& params,
                          const std::string& baseline, const std::vector<std::string>& order = {});

/// The main table, as Markdown and as CSV.
std::string summaryMarkdown(const CampaignSummary& s);
std::string summaryCsv(const CampaignSummary& s);
/// One JSON line per architecture.
std::vector<JsonLine> summaryJson(const CampaignSummary& s);

}  // namespace ftsim::campaign
