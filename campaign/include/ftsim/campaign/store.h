// The campaign database: one SQLite file (embedded, no server) holding a
// campaign's identity, the golden reference of every architecture and every
// trial result with its faults. Each trial is written in one transaction
// (trial row + all its fault rows), in WAL mode with synchronous=NORMAL, so a
// campaign killed at any instant (kill -9, a crash, OOM) resumes where it
// stopped: every stored trial is whole and none is stored twice (power loss
// may lose the last commits, which the resumed campaign runs again).
//
// Schema (PRAGMA application_id = 0x6674736d "ftsm", PRAGMA user_version =
// kSchemaVersion = 1). Seeds are TEXT (decimal) because SQLite's INTEGER is
// signed and a 64-bit seed is not; REAL columns hold NULL for NaN (SQLite
// cannot store NaN) and read back as NaN.
//
//   campaign  one row (id = 1): name, config_text, config_digest, seed TEXT,
//             version (ftsim's), planned (trials in the plan)
//   plan      architecture, level ('job'|'traverse'), planned;
//             PRIMARY KEY (architecture, level) — optional split of `planned`
//   golden    architecture, scenario, seed TEXT, records_digest, cycles,
//             traverse_end, mission_s [s], metres [m], compute_s [s],
//             live_upsets_per_cycle, upsets_per_hour [1/h];
//             PRIMARY KEY (architecture, scenario)
//   trial     idx INTEGER PRIMARY KEY, level, architecture, scenario, seed TEXT,
//             job, cycle, job_outcome, arc_as_golden (0|1), recovery_s [s],
//             decisions, cycles, golden_cycles, arcs_differing,
//             first_arc_difference, state_cycles_differing, reconverged_at,
//             hazards, golden_hazards, traverse_end, golden_end,
//             final_distance [m], golden_final_distance [m],
//             max_path_deviation [m], time_lost_s [s], mission_s [s],
//             golden_mission_s [s], metres [m], fault_count, runner,
//             host_ms [ms]
//   fault     trial REFERENCES trial(idx), ordinal (0-based), text, target,
//             device, cycle, job, job_index, replica, time_s [s], status,
//             detail, outcome, replica_outcome, job_outcome;
//             PRIMARY KEY (trial, ordinal)
// `end` is an SQL keyword, hence traverse_end. trial.fault_count lets anyone
// check with SQL alone that a trial is whole:
//   SELECT idx FROM trial WHERE fault_count != (SELECT count(*) FROM fault WHERE trial = idx)
//
// Threading: a Store (one connection) is used by one thread at a time.
// Several processes may open the same file — SQLite locks it and waits up to
// kBusyTimeoutMs for a lock — but the campaign design has a single writer.
// Movable, not copyable.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ftsim/campaign/trial_result.h"

namespace ftsim::campaign {

namespace detail {
struct StoreConnection;  // the SQLite connection (store.cpp)
}

struct CampaignRow {
  std::string name;
  std::string config_text;    ///< the campaign config as given (for replay)
  std::string config_digest;  ///< identity: a resumed run must bring the same
  std::string version;        ///< ftsim version string of the first run
  std::uint64_t seed = 0;     ///< campaign seed (trial seeds are drawn from it)
  std::uint64_t planned = 0;  ///< trials in the plan
  bool operator==(const CampaignRow&) const = default;
};

/// The golden (fault-free) run an architecture's trials are judged against.
struct GoldenRow {
  std::string architecture;
  std::string scenario;
  std::uint64_t seed = 0;
  std::string records_digest;  ///< digest of the golden run's modelled records
  int cycles = 0;
  std::string end;       ///< TraverseEnd name (column traverse_end)
  double mission_s = 0;  ///< [s]
  double metres = 0;     ///< [m]
  double compute_s = 0;  ///< [s] modelled compute per navigation cycle (mean)
  /// Natural upsets per cycle that land on a live job (Σ device rate × busy time / cycles).
  double live_upsets_per_cycle = 0;
  double upsets_per_hour = 0;  ///< [1/h] natural upsets of all the architecture's devices
  bool operator==(const GoldenRow&) const = default;
};

struct ArchitectureProgress {
  std::string architecture;
  TrialLevel level = TrialLevel::kJob;
  std::uint64_t planned = 0;
  std::uint64_t done = 0;
  bool operator==(const ArchitectureProgress&) const = default;
};

class Store {
 public:
  static constexpr int kSchemaVersion = 1;
  static constexpr int kBusyTimeoutMs = 5000;

  /// Opens (creating when absent) the database at `path`. Throws InputError
  /// naming the path when the file is not a campaign database (another SQLite
  /// file, a text file) or has a newer schema, ConfigError when its directory
  /// does not exist.
  static Store open(const std::string& path);
  /// Opens an existing database read-only (status, summary); InputError when
  /// it is absent or not a campaign database.
  static Store openReadOnly(const std::string& path);

  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;
  ~Store();

  const std::string& path() const;

  /// First run: records the campaign (and, when given, how its planned
  /// trials split over architectures and levels). Later runs: the stored row
  /// must have the same config_digest, else InputError("<path> holds campaign
  /// NAME with another configuration (digest …); use another --db or the
  /// same config"); the stored row is kept as it is.
  void begin(const CampaignRow& c, const std::vector<ArchitectureProgress>& plan = {});
  std::optional<CampaignRow> campaign() const;

  /// Inserts the golden row, or checks that the stored one for its
  /// (architecture, scenario) is equal: InputError naming the fields that
  /// differ (the build or the scenario changed between runs).
  void putGolden(const GoldenRow& g);
  /// By (architecture, scenario).
  std::vector<GoldenRow> goldens() const;

  /// Stores one trial and its faults in one transaction. Storing an index
  /// twice is a bug (FTSIM_CHECK): the runner inserts only indices not in
  /// doneIndices(). A job-level trial has exactly one fault (checked).
  void insert(const TrialResult& r);
  /// Indices of the stored trials, ascending.
  std::vector<std::uint64_t> doneIndices() const;
  /// Every stored trial with its faults, by index.
  std::vector<TrialResult> trials() const;
  /// Per (architecture, level) of the plan given to begin() (planned from it)
  /// and of the stored trials (done), by architecture then level.
  std::vector<ArchitectureProgress> progress() const;

  /// Every result, one canonical line per golden run, trial and fault
  /// (resultsLines), bookkeeping (runner, host_ms) left out: equal for two
  /// databases holding the same results, whatever order, runners or
  /// interruptions produced them.
  std::string resultsText() const;

 private:
  explicit Store(std::unique_ptr<detail::StoreConnection> impl);
  std::unique_ptr<detail::StoreConnection> impl_;
};

}  // namespace ftsim::campaign
