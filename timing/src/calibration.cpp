#include "ftsim/timing/calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <span>

#include "ftsim/base/check.h"

namespace ftsim::timing {
namespace {

// RAD6000 timings come in ticks of 1/60 s: anything below one tick is below
// the table's resolution and is not used for fitting.
constexpr double kRad6000Tick = 1.0 / 60;

struct TableLine {
  Row row;
  double t50, t20, t10;  // < 0: N/A
};

// Seed Table 3 ("Simulation Timings, Running GESTALT 10 times on a Single
// Real Image Pair using a 9 meter x 9 meter Grid at Differing Resolutions").
const TableLine kPentium3[] = {
    {Row::kInit, 0.00218, 0.00611, 0.021},
    {Row::kDog, 0.285, 0.283, 0.27},
    {Row::kRectification, 0.000104, 0.000105, 0.000104},
    {Row::kPreprocessing, 3.98e-05, 4.14e-05, 4.02e-05},
    {Row::kCorrelation, 0.0729, 0.0813, 0.0742},
    {Row::kBlob, 0.00311, 0.0031, 0.00307},
    {Row::kFitPlanes, 0.0294, 0.14, 1},
    {Row::kTraversability, 0.00171, 0.0192, 0.144},
    {Row::kPathVotes, 0.022, 0.0454, 0.0838},
    {Row::kXyzMap, 0.00436, 0.00659, 0.00649},
};
const TableLine kSparc[] = {
    {Row::kInit, 0.022, 0.0258, 0.0789},
    {Row::kDog, 1.06, 1.11, 1.06},
    {Row::kRectification, 0.000241, 0.00301, 0.00025},
    {Row::kPreprocessing, 0.000104, 0.000113, 0.000108},
    {Row::kCorrelation, 0.218, 0.246, 0.271},
    {Row::kBlob, 0.0177, 0.0165, 0.0154},
    {Row::kFitPlanes, 0.0761, 0.404, 2.72},
    {Row::kTraversability, 0.00351, 0.0579, 0.45},
    {Row::kPathVotes, 0.0637, 0.126, 0.214},
    {Row::kXyzMap, 0.0156, 0.0131, 0.0154},
};
const TableLine kRad6000[] = {
    {Row::kInit, 2.42, 2.37, 2.02},        {Row::kDog, 4.65, 4.63, 4.76},
    {Row::kRectification, 0, 0, 0},        {Row::kPreprocessing, 0, 0.00167, 0},
    {Row::kCorrelation, 1.69, 1.69, 1.71}, {Row::kBlob, 0.0967, 0.095, 0.0967},
    {Row::kFitPlanes, 1.4, 4.21, 25.1},    {Row::kTraversability, 0.0567, 0.685, 5.49},
    {Row::kPathVotes, 1.15, 1.69, 3.06},   {Row::kXyzMap, -1, -1, -1},
};
// Seed Table 2 (Athena SDM R3000 12 MHz, 10 × 10 m grid, 20 cm cells,
// 512×512 down to 128×128): the stereo and map-processing blocks.
const TableLine kR3000[] = {
    {Row::kBoxFilter, -1, 0.277, -1},     {Row::kDog, -1, 0.83, -1},
    {Row::kRectification, -1, 0.013, -1}, {Row::kPreprocessing, -1, 0.013, -1},
    {Row::kCorrelation, -1, 3.34, -1},    {Row::kBlob, -1, 0.161, -1},
    {Row::kAddToGrid, -1, 2.6, -1},       {Row::kFitPlanes, -1, 5.2, -1},
    {Row::kTraversability, -1, 2.34, -1}, {Row::kArcCreation, -1, 0.014, -1},
    {Row::kPathVotes, -1, 3.0, -1},
};

struct ProcTable {
  const char* name;
  std::span<const TableLine> lines;
  double resolution;  // [s] times below this are not usable
};
const ProcTable kTables[] = {
    {"rad6000-20", kRad6000, kRad6000Tick},
    {"sparc-300", kSparc, 0},
    {"pentium3-500", kPentium3, 0},
    {"r3000-12", kR3000, 0},
};

const std::map<std::pair<std::string, int>, double> kTotals = {
    {{"pentium3-500", 50}, 0.421}, {{"pentium3-500", 20}, 0.584}, {{"pentium3-500", 10}, 1.61},
    {{"sparc-300", 50}, 1.48},     {{"sparc-300", 20}, 2.0},      {{"sparc-300", 10}, 4.82},
    {{"rad6000-20", 50}, 11.5},    {{"rad6000-20", 20}, 15.4},    {{"rad6000-20", 10}, 42.2},
};

// The forms of the header's table, in Row order: [per call, per unit, per
// second unit].
constexpr CostForm kForms[kRowCount] = {
    {true, true, false},   // init: call + grid cell
    {false, true, false},  // box-filter: pixel
    {false, true, false},  // dog: pixel
    {false, true, false},  // rectification: pixel
    {false, true, false},  // preprocessing: pixel
    {false, true, false},  // correlation: pixel × disparity
    {false, true, false},  // blob: pixel
    {false, true, false},  // xyz-map: point
    {false, true, false},  // add-to-grid: point
    {false, true, true},   // fit-planes: useful cell + patch cell
    {false, true, true},   // traversability: analysed cell + patch cell
    {false, true, false},  // arc-creation: arc cell
    {true, true, false},   // path-votes: call + arc cell voted
};

const WorkVector& workAt(const std::vector<ReferenceWork>& work, int grid_cm) {
  for (const auto& w : work)
    if (w.grid_cm == grid_cm) return w.work;
  FTSIM_CHECK(false, "calibration needs reference work at 10, 20 and 50 cm");
  return work.front().work;
}

struct Point {
  std::array<double, kMeasures> x;  // calls, units, units2
  double t;
};

// Solves the normal equations of min Σ((x·c − t)/t)² over the measures in
// `use` (others fixed at 0); false if singular.
bool solveSubset(const std::vector<Point>& pts, const std::array<bool, kMeasures>& use,
                 RowCost* out) {
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < kMeasures; ++k)
    if (use[k]) idx.push_back(k);
  const std::size_t m = idx.size();
  double a[kMeasures][kMeasures + 1] = {};
  for (const auto& p : pts)
    for (std::size_t i = 0; i < m; ++i) {
      const double xi = p.x[idx[i]] / p.t;
      for (std::size_t j = 0; j < m; ++j) a[i][j] += xi * p.x[idx[j]] / p.t;
      a[i][m] += xi;  // the target t/t = 1
    }
  // Gaussian elimination with partial pivoting.
  for (std::size_t c = 0; c < m; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < m; ++r)
      if (std::abs(a[r][c]) > std::abs(a[piv][c])) piv = r;
    if (std::abs(a[piv][c]) < 1e-300) return false;
    for (std::size_t k = 0; k <= m; ++k) std::swap(a[c][k], a[piv][k]);
    for (std::size_t r = 0; r < m; ++r) {
      if (r == c) continue;
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k <= m; ++k) a[r][k] -= f * a[c][k];
    }
  }
  *out = RowCost{};
  for (std::size_t i = 0; i < m; ++i) (*out)[idx[i]] = a[i][m] / a[i][i];
  return true;
}

double relError(const std::vector<Point>& pts, const RowCost& c) {
  double e = 0;
  for (const auto& p : pts) {
    double model = 0;
    for (std::size_t k = 0; k < kMeasures; ++k) model += c[k] * p.x[k];
    e += (model - p.t) * (model - p.t) / (p.t * p.t);
  }
  return e;
}

// The measures of `form` that the work at `pts` has (a row may count none
// of its second unit on some scene).
CostForm usableMeasures(const std::vector<Point>& pts, const CostForm& form) {
  CostForm usable = form;
  for (std::size_t k = 0; k < kMeasures; ++k)
    usable[k] = usable[k] &&
                std::any_of(pts.begin(), pts.end(), [&](const Point& p) { return p.x[k] != 0; });
  return usable;
}

// Non-negative least squares on relative error over the measures of `form`,
// by trying every subset of them (at most 3): the optimum is the best
// feasible unconstrained fit on some subset. A subset needs as many points
// as coefficients; at equal error (a smaller subset already exact) the
// smaller subset wins.
RowCost fitRow(const std::vector<Point>& pts, const CostForm& form) {
  const CostForm usable = usableMeasures(pts, form);
  RowCost best{};
  double best_err = std::numeric_limits<double>::infinity();
  // Subsets in order of size, the per-unit measures first.
  const std::array<std::array<bool, kMeasures>, 7> subsets = {{{false, true, false},
                                                               {false, false, true},
                                                               {true, false, false},
                                                               {false, true, true},
                                                               {true, true, false},
                                                               {true, false, true},
                                                               {true, true, true}}};
  for (const auto& use : subsets) {
    std::size_t size = 0;
    bool ok = true;
    for (std::size_t k = 0; k < kMeasures; ++k) {
      ok = ok && (!use[k] || usable[k]);
      size += use[k];
    }
    if (!ok || size > pts.size()) continue;
    RowCost c;
    if (!solveSubset(pts, use, &c)) continue;
    if (std::any_of(c.begin(), c.end(), [](double v) { return v < 0; })) continue;
    const double e = relError(pts, c);
    if (std::isinf(best_err) || e < best_err - 1e-12 * (1 + best_err)) {
      best = c;
      best_err = e;
    }
  }
  return best;
}

// Coefficients a fit of `form` to `pts` chooses: its usable measures, or the
// number of points if fewer.
int freeParameters(const std::vector<Point>& pts, const CostForm& form) {
  const CostForm usable = usableMeasures(pts, form);
  return std::min(static_cast<int>(std::count(usable.begin(), usable.end(), true)),
                  static_cast<int>(pts.size()));
}

}  // namespace

const std::vector<PaperTime>& paperTimes() {
  static const std::vector<PaperTime> times = [] {
    std::vector<PaperTime> v;
    for (const auto& t : kTables)
      for (const auto& l : t.lines) {
        const double ts[3] = {l.t50, l.t20, l.t10};
        const int gs[3] = {50, 20, 10};
        for (int i = 0; i < 3; ++i) {
          if (std::string(t.name) == "r3000-12" && gs[i] != 20) continue;
          v.push_back(
              {t.name, gs[i], l.row, ts[i] < 0 ? std::nullopt : std::optional<double>(ts[i])});
        }
      }
    return v;
  }();
  return times;
}

std::optional<double> paperTotal(const std::string& processor, int grid_cm) {
  const auto it = kTotals.find({processor, grid_cm});
  if (it == kTotals.end()) return std::nullopt;
  return it->second;
}

CostForm costForm(Row r) { return kForms[static_cast<std::size_t>(r)]; }

int formSize(Row r) {
  const CostForm f = costForm(r);
  return static_cast<int>(std::count(f.begin(), f.end(), true));
}

std::vector<FittedProcessor> fitTables(const std::vector<ReferenceWork>& work,
                                       const std::vector<PaperTime>& times,
                                       std::optional<int> held_out_grid_cm) {
  std::vector<FittedProcessor> fits;
  std::vector<std::array<bool, kRowCount>> timed;
  for (const auto& table : kTables) {
    FittedProcessor f{table.name, {}, {}};
    std::array<bool, kRowCount> has{};
    for (const Row row : allRows()) {
      std::vector<Point> pts;
      for (const PaperTime& t : times) {
        if (t.processor != table.name || t.row != row || t.grid_cm == held_out_grid_cm) continue;
        if (!t.seconds || *t.seconds == 0 || *t.seconds < table.resolution) continue;
        pts.push_back({workAt(work, t.grid_cm)[row], *t.seconds});
      }
      if (pts.empty()) continue;
      f.costs[row] = fitRow(pts, costForm(row));
      f.data_points += static_cast<int>(pts.size());
      f.free_parameters += freeParameters(pts, costForm(row));
      has[static_cast<std::size_t>(row)] = true;
    }
    fits.push_back(f);
    timed.push_back(has);
  }
  // Borrow untimed rows: from the Table 3 peers first, then from the R3000.
  const WorkVector& w20 = workAt(work, 20);
  auto rowTime = [&](const FittedProcessor& f, std::size_t r) {
    return ProcessorModel{{}, f.costs}.rowSeconds(static_cast<Row>(r), w20);
  };
  for (std::size_t p = 0; p < fits.size(); ++p) {
    for (std::size_t r = 0; r < kRowCount; ++r) {
      if (timed[p][r]) continue;
      for (std::size_t q = 0; q < fits.size(); ++q) {
        if (q == p || !timed[q][r]) continue;
        std::vector<double> ratios;
        for (std::size_t k = 0; k < kRowCount; ++k)
          if (timed[p][k] && timed[q][k] && rowTime(fits[q], k) > 0)
            ratios.push_back(rowTime(fits[p], k) / rowTime(fits[q], k));
        if (ratios.empty()) continue;
        std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
        const double ratio = ratios[ratios.size() / 2];
        for (std::size_t k = 0; k < kMeasures; ++k)
          fits[p].costs.row[r][k] = fits[q].costs.row[r][k] * ratio;
        fits[p].borrowed.push_back(static_cast<Row>(r));
        break;
      }
    }
  }
  return fits;
}

std::vector<CalibrationRow> compareWithTables(const std::vector<FittedProcessor>& fits,
                                              const std::vector<ReferenceWork>& work,
                                              const std::vector<PaperTime>& times) {
  std::vector<CalibrationRow> out;
  auto fitOf = [&](const std::string& name) -> const FittedProcessor& {
    for (const auto& f : fits)
      if (f.name == name) return f;
    FTSIM_CHECK(false, "no fit for a table processor");
    return fits.front();
  };
  std::map<std::pair<std::string, int>, std::pair<double, double>> totals;
  for (const PaperTime& p : times) {
    if (!p.seconds) continue;
    const FittedProcessor& f = fitOf(p.processor);
    ProcessorModel m{{}, f.costs};
    const double model = m.rowSeconds(p.row, workAt(work, p.grid_cm));
    const double paper = *p.seconds;
    out.push_back({p.processor, p.grid_cm, std::string(rowKey(p.row)), paper, model,
                   paper > 0 ? 100 * (model - paper) / paper : std::nan("")});
    auto& t = totals[{p.processor, p.grid_cm}];
    t.first += paper;
    t.second += model;
  }
  for (const auto& [key, pm] : totals) {
    const auto total = paperTotal(key.first, key.second);
    if (!total) continue;
    out.push_back(
        {key.first, key.second, "total", *total, pm.second, 100 * (pm.second - *total) / *total});
  }
  return out;
}

ErrorSummary summarizeErrors(const std::vector<CalibrationRow>& rows,
                             const std::string& processor) {
  ErrorSummary s;
  for (const CalibrationRow& r : rows)
    if (r.processor == processor && r.stage == "total")
      s.max_total_pct = std::max(s.max_total_pct, std::abs(r.err_pct));
  for (const CalibrationRow& r : rows) {
    if (r.processor != processor || r.stage == "total" || !std::isfinite(r.err_pct)) continue;
    const auto total = paperTotal(processor, r.grid_cm);
    // Table 2 has no total: its stages all count.
    if (total && r.paper_s < kMajorStageShare * *total) continue;
    if (std::abs(r.err_pct) > s.max_stage_pct) {
      s.max_stage_pct = std::abs(r.err_pct);
      s.worst_stage = r.stage;
      s.worst_grid_cm = r.grid_cm;
    }
  }
  return s;
}

std::vector<CrossValidationFold> crossValidate(const std::vector<ReferenceWork>& work,
                                               const std::vector<PaperTime>& times) {
  std::vector<CrossValidationFold> folds;
  for (const int grid : kTableGrids) {
    CrossValidationFold fold{grid, fitTables(work, times, grid), {}};
    for (CalibrationRow& r : compareWithTables(fold.fits, work, times)) {
      if (r.grid_cm != grid) continue;
      // A processor timed at the held-out grid only has nothing to predict from.
      const bool fitted = std::any_of(fold.fits.begin(), fold.fits.end(), [&](const auto& f) {
        return f.name == r.processor && f.data_points > 0;
      });
      if (fitted) fold.predicted.push_back(std::move(r));
    }
    folds.push_back(std::move(fold));
  }
  return folds;
}

}  // namespace ftsim::timing
