// `ftsim report`: the report a reviewer reads, from a campaign database
// (and/or a throughput run's output): index.html, report.md, the figures
// (PNG, drawn by reports/report_figures.py from the data files this writes)
// and those data files.
//
// Seven parts: throughput vs redundancy; the trade (speed-up against
// navigation errors); outcome classes per architecture and fault target;
// SDC / DUE rates against the SEU rate; Table 3 paper vs model; golden vs
// faulty traverses of the worst trials with the GESTALT picture of a cycle
// whose arc a fault changed; the campaign's configuration. Every number in
// the prose is computed from the data. The worst traverse-level trials are
// re-run from their seeds (they are deterministic) for their paths and
// pictures; the report says whether each reproduced its stored verdict.
//
// Single-threaded; spawns worker processes (golden runs, re-runs) and
// python3.
#pragma once

#include <string>
#include <vector>

namespace ftsim::app {

struct ReportOptions {
  std::string db;              ///< campaign database; "" = none
  std::string throughput_dir;  ///< a `ftsim throughput --out-dir` directory; "" = none
  std::string out_dir;         ///< where the report goes (replaced whole)
  int worst = 3;               ///< traverse maps of this many worst trials, 1..6
};

struct ReportPart {
  int number = 0;
  std::string id, title;
  std::string reading;               ///< the paragraph that reads the figure
  std::vector<std::string> figures;  ///< relative to the report's directory
  bool available = true;             ///< false: the inputs given cannot make it
};

struct ReportResult {
  std::string out_dir, index, markdown;
  std::vector<ReportPart> parts;
};

/// Checks every input first (InputError naming what was wrong: a missing or
/// invalid database, one without a campaign, an unreadable throughput
/// output, an out-dir that cannot be made or holds something other than an
/// earlier report), then builds the report in a temporary directory beside
/// out_dir and renames it into place: nothing half-written is left behind.
/// Throws std::runtime_error when a figure was not drawn.
ReportResult buildReport(const ReportOptions& options);

}  // namespace ftsim::app
