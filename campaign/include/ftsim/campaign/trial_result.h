// One campaign trial's result: what a runner process sends to the database
// owner (one text line, the wire form) and what the store keeps.
//
// A trial is either job-level (one fault in one job; judged against the
// golden job) or traverse-level (faults drawn from an environment over a
// whole traverse; judged by fault_injection::NavigationVerdict, flattened
// here). Enum-valued outcomes are kept as their names (the enums' enumNames
// spellings) so that the store and reports read without this build's enums.
//
// Value types; encode/decode are pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ftsim/base/params.h"

namespace ftsim::campaign {

enum class TrialLevel : std::uint8_t { kJob, kTraverse };
/// "job", "traverse".
std::span<const EnumName<TrialLevel>> enumNames(TrialLevel);

/// One fault of a trial (a job-level trial has exactly one).
struct FaultRow {
  std::string text;             ///< fault_injection::format(fault)
  std::string target;           ///< FaultTarget name: "data", "code", …
  int device = 0;               ///< 0 the master, 1+slot a co-processor
  int cycle = 0;                ///< navigation cycle (0-based)
  std::string job;              ///< JobKind name ("stereo", "gestalt"); "" for master state
  int job_index = 0;            ///< n-th job of that kind in the cycle
  int replica = 0;              ///< execution index within the job
  double time_s = 0;            ///< [s] mission time of arrival (0 when given by hand)
  std::string status;           ///< InjectionStatus name
  std::string detail;           ///< the injector's note (free text)
  std::string outcome;          ///< FaultOutcome name
  std::string replica_outcome;  ///< ReplicaOutcome name or ""
  std::string job_outcome;      ///< JobOutcome name or ""
  bool operator==(const FaultRow&) const = default;
};

struct TrialResult {
  std::uint64_t index = 0;  ///< trial number in the campaign plan (primary key)
  TrialLevel level = TrialLevel::kJob;
  std::string architecture;
  std::string scenario;
  std::uint64_t seed = 0;  ///< the trial's own seed (drawn from the campaign seed)

  // job-level
  std::string job_outcome;    ///< JobOutcome name of the job hit ("" for traverse)
  std::string job;            ///< "stereo" / "gestalt"
  int cycle = 0;              ///< the cycle of the job hit
  bool arc_as_golden = true;  ///< the accepted arc equals the golden run's
  double recovery_s = 0;      ///< [s] modelled time beyond the golden job's
  std::string decisions;      ///< the job's decision counts, e.g. "agree=1 retry=1"

  // traverse-level (fault_injection::NavigationVerdict, flattened)
  int cycles = 0;
  int golden_cycles = 0;
  int arcs_differing = 0;
  int first_arc_difference = -1;  ///< cycle, -1 for none
  int state_cycles_differing = 0;
  int reconverged_at = -1;  ///< cycle, -1 for never (or never differed)
  unsigned hazards = 0;
  unsigned golden_hazards = 0;
  std::string end;                   ///< TraverseEnd name
  std::string golden_end;            ///< TraverseEnd name
  double final_distance = 0;         ///< [m] to the goal at the end
  double golden_final_distance = 0;  ///< [m]
  double max_path_deviation = 0;     ///< [m] from the golden path
  double time_lost_s = 0;            ///< [s] mission time beyond the golden run's
  double mission_s = 0;              ///< [s]
  double golden_mission_s = 0;       ///< [s]
  double metres = 0;                 ///< [m] driven

  std::vector<FaultRow> faults;

  // Bookkeeping: not part of the results (left out of resultsLines).
  int runner = 0;      ///< which runner process / MPI rank ran it
  double host_ms = 0;  ///< [ms] host time the trial took

  bool operator==(const TrialResult&) const = default;
};

/// The wire form: one line (no '\n' inside, none at the end), every field
/// including bookkeeping, exact: decodeTrialResult(encode(r)) == r (doubles
/// as %.17g, so bit-exact except NaN payloads; strings escaped).
std::string encode(const TrialResult& r);
/// Parses encode()'s form. Throws ftsim::InputError naming the field and
/// what was expected on a malformed line.
TrialResult decodeTrialResult(std::string_view line);

/// The results of one trial as canonical text: a "trial …" line, then one
/// "fault …" line per fault, each ending in '\n'; bookkeeping (runner,
/// host_ms) left out, so equal results give equal text whichever runner
/// produced them and however long it took.
std::string resultsLines(const TrialResult& r);

}  // namespace ftsim::campaign
