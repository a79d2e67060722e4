// The Table 2/3 fit and its leave-one-grid-out cross-validation on made-up
// work counts: a held-out grid's paper times never reach its fold, every
// fold holds out exactly one grid, the free parameters are the cost forms',
// and a cost law of the forms' shape is recovered and predicted exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ftsim/timing/calibration.h"

namespace ftsim::timing {
namespace {

// Work shaped like the reference scene's (stereo constant over the grids,
// GESTALT growing with the cells), without rendering it.
std::vector<ReferenceWork> syntheticWork() {
  std::vector<ReferenceWork> out;
  const double cells[] = {324, 2025, 8100}, useful[] = {81, 477, 1768},
               patch[] = {729, 11925, 143208}, analysed[] = {53, 269, 424},
               arcs[] = {322, 750, 1436};
  for (int i = 0; i < 3; ++i) {
    WorkVector w;
    w.add(Row::kInit, cells[i]);
    w.add(Row::kBoxFilter, 163840);
    for (const Row r : {Row::kDog, Row::kRectification, Row::kPreprocessing}) w.add(r, 32768);
    w.add(Row::kCorrelation, 228384);
    w.add(Row::kBlob, 16384);
    w.add(Row::kXyzMap, 10102);
    w.add(Row::kAddToGrid, 10102);
    w.add(Row::kFitPlanes, useful[i], patch[i]);
    w.add(Row::kTraversability, analysed[i], patch[i]);
    w.add(Row::kArcCreation, arcs[i]);
    w.add(Row::kPathVotes, arcs[i]);
    out.push_back({kTableGrids[i], w});
  }
  return out;
}

const FittedProcessor& fitOf(const std::vector<FittedProcessor>& fits, const std::string& name) {
  const auto it =
      std::find_if(fits.begin(), fits.end(), [&](const auto& f) { return f.name == name; });
  EXPECT_NE(it, fits.end()) << name;
  return *it;
}

TEST(CrossValidation, NeverSeesTheHeldOutGridsPaperTimes) {
  const auto work = syntheticWork();
  const auto plain = crossValidate(work);
  for (const int held : kTableGrids) {
    SCOPED_TRACE(std::to_string(held) + " cm held out");
    // Triple every paper time at the held-out grid and drop some.
    std::vector<PaperTime> times = paperTimes();
    int changed = 0;
    for (PaperTime& t : times)
      if (t.grid_cm == held && t.seconds) {
        t.seconds = ++changed % 5 == 0 ? std::nullopt : std::optional<double>(3 * *t.seconds + 1);
      }
    ASSERT_GT(changed, 20);
    const auto moved = crossValidate(work, times);
    for (std::size_t f = 0; f < moved.size(); ++f) {
      const bool this_fold = moved[f].held_out_grid_cm == held;
      bool same_costs = true;
      for (std::size_t p = 0; p < moved[f].fits.size(); ++p)
        same_costs = same_costs && moved[f].fits[p].costs.row == plain[f].fits[p].costs.row;
      // The fold that holds this grid out is blind to it; the others fit it.
      EXPECT_EQ(same_costs, this_fold) << "fold without " << moved[f].held_out_grid_cm << " cm";
      if (!this_fold) continue;
      // Its predictions stay (a dropped time drops only its own row).
      for (const CalibrationRow& r : moved[f].predicted) {
        const auto it = std::find_if(
            plain[f].predicted.begin(), plain[f].predicted.end(),
            [&](const auto& q) { return q.processor == r.processor && q.stage == r.stage; });
        ASSERT_NE(it, plain[f].predicted.end()) << r.processor << " " << r.stage;
        if (r.stage != "total") {
          EXPECT_EQ(r.model_s, it->model_s) << r.processor << " " << r.stage;
        }
      }
    }
  }
}

TEST(CrossValidation, EachFoldHoldsOutExactlyOneGrid) {
  const auto work = syntheticWork();
  const auto full = fitTables(work);
  const auto folds = crossValidate(work);
  ASSERT_EQ(folds.size(), 3u);
  for (std::size_t i = 0; i < folds.size(); ++i) {
    const CrossValidationFold& fold = folds[i];
    EXPECT_EQ(fold.held_out_grid_cm, kTableGrids[i]);
    for (const CalibrationRow& r : fold.predicted) EXPECT_EQ(r.grid_cm, fold.held_out_grid_cm);
    for (const char* p : {"rad6000-20", "sparc-300", "pentium3-500"}) {
      SCOPED_TRACE(std::string(p) + " without " + std::to_string(fold.held_out_grid_cm));
      // The fold lost exactly the held-out grid's usable times.
      int at_grid = 0;
      for (const PaperTime& t : paperTimes())
        if (t.processor == p && t.grid_cm == fold.held_out_grid_cm && t.seconds &&
            *t.seconds >= (std::string(p) == "rad6000-20" ? 1.0 / 60 : 1e-300))
          ++at_grid;
      EXPECT_EQ(fitOf(fold.fits, p).data_points, fitOf(full, p).data_points - at_grid);
      EXPECT_TRUE(std::any_of(fold.predicted.begin(), fold.predicted.end(), [&](const auto& r) {
        return r.processor == p && r.stage == "total";
      }));
    }
    // Table 2 has only 20 cm: nothing to predict it from, nor to predict.
    EXPECT_FALSE(std::any_of(fold.predicted.begin(), fold.predicted.end(),
                             [](const auto& r) { return r.processor == "r3000-12"; }));
  }
}

TEST(Calibration, FreeParametersAreTheCostForms) {
  const auto fits = fitTables(syntheticWork());
  for (const FittedProcessor& f : fits) {
    SCOPED_TRACE(f.name);
    int expected = 0;
    for (const Row r : allRows()) {
      const CostForm form = costForm(r);
      for (std::size_t k = 0; k < kMeasures; ++k)
        if (!form[k]) {
          EXPECT_EQ(f.costs[r][k], 0) << rowKey(r) << " measure " << k;
        }
      const bool borrowed = std::find(f.borrowed.begin(), f.borrowed.end(), r) != f.borrowed.end();
      int points = 0;
      for (const PaperTime& t : paperTimes())
        if (t.processor == f.name && t.row == r && t.seconds && *t.seconds > 0 &&
            (f.name != "rad6000-20" || *t.seconds >= 1.0 / 60))
          ++points;
      EXPECT_EQ(borrowed, points == 0) << rowKey(r);
      expected += std::min(formSize(r), points);
    }
    EXPECT_EQ(f.free_parameters, expected);
  }
  // The header's table: two coefficients where the work has two parts.
  EXPECT_EQ(formSize(Row::kFitPlanes), 2);
  EXPECT_EQ(formSize(Row::kCorrelation), 1);
  EXPECT_EQ(fitOf(fits, "pentium3-500").free_parameters, 14);
  EXPECT_EQ(fitOf(fits, "pentium3-500").data_points, 30);
  EXPECT_EQ(fitOf(fits, "rad6000-20").free_parameters, 11);
  EXPECT_EQ(fitOf(fits, "r3000-12").free_parameters, 11);
}

TEST(CrossValidation, PredictsACostLawOfTheFormsShapeExactly) {
  // Paper times made from costs in the forms (all above the RAD6000 tick):
  // every fold must find them.
  const auto work = syntheticWork();
  RowCosts law;
  for (const Row r : allRows()) {
    const CostForm form = costForm(r);
    for (std::size_t k = 0; k < kMeasures; ++k)
      law[r][k] = form[k] ? 1e-4 * (1 + static_cast<double>(r) + 3.0 * k) : 0;
  }
  std::vector<PaperTime> times;
  const ProcessorModel model{{}, law};
  for (const PaperTime& t : paperTimes()) {
    PaperTime u = t;
    if (u.seconds)
      u.seconds = model.rowSeconds(t.row, std::find_if(work.begin(), work.end(), [&](auto& w) {
                                            return w.grid_cm == t.grid_cm;
                                          })->work);
    times.push_back(u);
  }
  for (const auto& fold : crossValidate(work, times))
    for (const CalibrationRow& r : fold.predicted)
      if (r.stage != "total" && r.paper_s >= 1.0 / 60) {
        EXPECT_NEAR(r.model_s, r.paper_s, 1e-9 * r.paper_s)
            << r.processor << " " << r.stage << " " << r.grid_cm << " cm";
      }
}

}  // namespace
}  // namespace ftsim::timing
