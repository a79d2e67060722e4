// Calibration of processor cost models to the seed's timing tables.
//
// Table 3 times GESTALT and stereo on one real image pair with a 9 × 9 m grid
// at 50, 20 and 10 cm cells on a Pentium III 500, a Sparc 300 and a RAD6000
// 20 MHz; Table 2 times the same software on the Athena SDM's R3000 12 MHz
// at 20 cm cells on a 10 × 10 m grid. We run our own stereo and GESTALT on a
// reference scene with the same set-up, count the work per timing row, and
// fit each processor's [per-call, per-unit] cost of each row by non-negative
// least squares on relative error over the grid resolutions. Rows a table
// did not time (zero, N/A or absent) borrow the cost of a processor that
// timed them, scaled by the median speed ratio between the two processors
// over the rows both timed.
//
// Pure functions of the tables and the counts; the reference scene that
// produces the counts is experiments/calibration_scene.h.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ftsim/timing/processor_model.h"

namespace ftsim::timing {

/// One measured time of the seed: processor, grid cell size, row, seconds.
struct PaperTime {
  std::string processor;  ///< "rad6000-20", "sparc-300", "pentium3-500", "r3000-12"
  int grid_cm = 0;        ///< cell size [cm]
  Row row = Row::kInit;
  std::optional<double> seconds;  ///< nullopt where the table says N/A
};

/// Every row of Table 3 and of Table 2's stereo and map-processing blocks.
const std::vector<PaperTime>& paperTimes();
/// The "TOTAL TIME (average)" line of Table 3 per processor and grid.
std::optional<double> paperTotal(const std::string& processor, int grid_cm);

/// Our work on the reference scene at one grid resolution.
struct ReferenceWork {
  int grid_cm = 0;
  WorkVector work;
};

struct FittedProcessor {
  std::string name;
  RowCosts costs;
  std::vector<Row> borrowed;  ///< rows whose cost came from another processor
};

/// Fits the four table processors. `work` holds the reference work at the
/// grid sizes the tables use (10, 20, 50 cm; Table 2 is matched at 20 cm).
std::vector<FittedProcessor> fitTables(const std::vector<ReferenceWork>& work);

/// One line of the paper-vs-model comparison.
struct CalibrationRow {
  std::string processor;
  int grid_cm = 0;
  std::string stage;  ///< row key, or "total"
  double paper_s = 0;
  double model_s = 0;
  double err_pct = 0;  ///< 100·(model − paper)/paper; NaN where the paper says 0
};

/// The processor file of a fitted table processor (what --write writes).
std::string calibratedProcessorFile(const std::string& name, const FittedProcessor& fit);

/// Paper vs model for every timed row and total of the tables.
std::vector<CalibrationRow> compareWithTables(const std::vector<FittedProcessor>& fits,
                                              const std::vector<ReferenceWork>& work);

}  // namespace ftsim::timing
