// Plane fits and hazard formulas on hand-built cells (seed §4, step 3).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>

#include "ftsim/nav/gestalt.h"
#include "nav_test_util.h"

namespace ftsim::nav {
namespace {

using test::cellAt;
using test::centredParams;
using test::fillCell;
using test::fillDisc;

constexpr double kDeg = std::numbers::pi / 180.0;
// The cell under test: centre (1.5, 0.1) with 0.2 m cells anchored at -5.
constexpr double kTx = 1.5, kTy = 0.1;

GestaltParams only(HazardTest t) {
  GestaltParams p = centredParams();
  p.enabled_tests = {t};
  return p;
}

struct Result {
  int goodness, certainty, unknown;
  CellAnalysis analysis;
  std::size_t cell;
};

Result analyse(const GestaltParams& p, MapState m, GestaltWorkCounts* work = nullptr) {
  CellAnalysis a = analyseTraversability(p, m, work);
  const std::size_t i = cellAt(m, kTx, kTy);
  return {m.goodness[i], m.certainty[i], m.unknown[i], std::move(a), i};
}

auto flat = [](double, double) { return 0.0; };

// Flat ground around the test cell with one cell of its patch raised by e.
MapState stepScene(const GestaltParams& p, double e) {
  MapState m = initMap(p, {});
  fillDisc(m, kTx, kTy, 1.0, flat);
  const std::size_t raised = cellAt(m, kTx + 0.2, kTy + 0.2);
  m.moments[raised] = {};
  int ix = static_cast<int>(raised % m.xelts), iy = static_cast<int>(raised / m.xelts);
  fillCell(m, ix, iy, [e](double, double) { return e; });
  return m;
}

TEST(GestaltHazards, StepFormula) {
  // The seed's formula on raw cell elevations (step-from-plane off).
  GestaltParams p = only(HazardTest::kStep);  // h = 0.2 m
  p.step_from_plane = false;
  // e < h/3: no hazard.
  Result r = analyse(p, stepScene(p, 0.05));
  EXPECT_EQ(r.unknown, 0);
  EXPECT_NEAR(r.analysis.step[r.cell], 0.05, 1e-6);
  EXPECT_EQ(r.goodness, 255);
  // h/3 <= e < h: 127·(1 − e/h) with the step-obst certainty.
  r = analyse(p, stepScene(p, 0.08));
  EXPECT_EQ(r.goodness, 76);  // 127·0.6 = 76.2
  EXPECT_EQ(r.certainty, 255);
  r = analyse(p, stepScene(p, 0.15));
  EXPECT_EQ(r.goodness, 32);  // 127·0.25 = 31.75
  // e >= h: the step-obst pair.
  r = analyse(p, stepScene(p, 0.25));
  EXPECT_EQ(r.goodness, 0);
  EXPECT_EQ(r.certainty, 255);
  GestaltParams custom = p;
  custom.step_obst = {5, 99};
  r = analyse(custom, stepScene(custom, 0.25));
  EXPECT_EQ(r.goodness, 5);
  EXPECT_EQ(r.certainty, 99);
  r = analyse(custom, stepScene(custom, 0.15));
  EXPECT_EQ(r.goodness, 32);
  EXPECT_EQ(r.certainty, 99);
  // The raised cell grows by half the rover width (configuration space):
  // 2 cells away it still counts, 3 cells away it does not.
  MapState m = stepScene(p, 0.15);
  analyseTraversability(p, m);
  EXPECT_EQ(m.goodness[cellAt(m, kTx + 0.2 - 0.4, kTy + 0.2 + 0.4)], 32);
  EXPECT_EQ(m.goodness[cellAt(m, kTx + 0.2 - 0.6, kTy + 0.2)], 255);
}

MapState tiltedScene(const GestaltParams& p, double alpha, double nx, double ny);  // below

TEST(GestaltHazards, StepAboveThePatchPlaneIgnoresSlopesButNotRocks) {
  GestaltParams p = only(HazardTest::kStep);
  ASSERT_TRUE(p.step_from_plane);  // the default
  // A 10° slope: raw range 0.8·tan 10° = 0.141 m, a step hazard on raw
  // heights; above the patch plane the range is 0.
  Result r = analyse(p, tiltedScene(p, 10 * kDeg, 1, 0));
  EXPECT_NEAR(r.analysis.step[r.cell], 0.0, 1e-6);
  EXPECT_EQ(r.goodness, 255);
  // A raised cell at the patch centre: the plane stays nearly level, so the
  // step is still close to the full 0.15 m; e = min(raw, plane) never
  // exceeds the raw range.
  MapState m = stepScene(p, 0.15);
  const std::size_t centre = cellAt(m, kTx + 0.2, kTy + 0.2);
  CellAnalysis a = analyseTraversability(p, m);
  EXPECT_GT(a.step[centre], 0.14);
  EXPECT_LE(a.step[centre], 0.15 + 1e-6);
  EXPECT_LT(m.goodness[centre], 127);
  // In a patch corner the raised cell tilts the fit toward it, shrinking
  // the step a little (raw 0.15 m would give 32) but leaving it a hazard.
  const std::size_t corner = cellAt(m, kTx + 0.2 - 0.4, kTy + 0.2 + 0.4);
  EXPECT_LT(a.step[corner], 0.15);
  EXPECT_GT(a.step[corner], 0.12);
  EXPECT_GE(m.goodness[corner], 32);
  EXPECT_LT(m.goodness[corner], 60);
  // Switched off, the raw range is back.
  p.step_from_plane = false;
  r = analyse(p, tiltedScene(p, 10 * kDeg, 1, 0));
  EXPECT_NEAR(r.analysis.step[r.cell], 0.8 * std::tan(10 * kDeg), 1e-6);
}

// Every cell's 16 points alternate ±a in a checkerboard: each cell mean is 0
// (no step), the plane is z = 0 and the RMS residual is exactly a.
MapState roughScene(const GestaltParams& p, double a) {
  MapState m = initMap(p, {});
  for (int iy = 0; iy < m.yelts; ++iy)
    for (int ix = 0; ix < m.xelts; ++ix) {
      if (std::hypot(m.cellCenterX(ix) - kTx, m.cellCenterY(iy) - kTy) > 1.0) continue;
      CellMoments& c = m.moments[m.index(ix, iy)];
      for (int u = 0; u < 4; ++u)
        for (int v = 0; v < 4; ++v)
          c.add(((u + 0.5) / 4 - 0.5) * m.xstep, ((v + 0.5) / 4 - 0.5) * m.ystep,
                (u + v) % 2 ? a : -a);
    }
  return m;
}

TEST(GestaltHazards, RoughnessFormula) {
  GestaltParams p = only(HazardTest::kRough);  // f = 1, h = 0.2
  Result r = analyse(p, roughScene(p, 0.05));  // r < f·h/3 = 0.0667
  EXPECT_NEAR(r.analysis.roughness[r.cell], 0.05, 1e-9);
  EXPECT_EQ(r.goodness, 255);
  r = analyse(p, roughScene(p, 0.08));
  EXPECT_EQ(r.goodness, 153);  // 255·(1 − 0.4)
  EXPECT_EQ(r.certainty, 255);
  r = analyse(p, roughScene(p, 0.12));
  EXPECT_EQ(r.goodness, 102);  // 255·(1 − 0.6)
  r = analyse(p, roughScene(p, 0.15));
  EXPECT_EQ(r.goodness, 64);   // 255·0.25 = 63.75
  p.roughness_fraction = 0.5;  // threshold 0.0333, goodness 255·(1 − 0.5·r/h)
  r = analyse(p, roughScene(p, 0.05));
  EXPECT_EQ(r.goodness, 223);  // 255·0.875 = 223.1
  r = analyse(p, roughScene(p, 0.1));
  EXPECT_EQ(r.goodness, 191);  // 255·0.75 = 191.25
  // f = 2: no hazard below f·h/3 = 0.133, and beyond it f·r >= h, so the
  // formula saturates at once: rough-obst.
  p.roughness_fraction = 2.0;
  p.rough_obst = {4, 77};
  r = analyse(p, roughScene(p, 0.12));
  EXPECT_EQ(r.goodness, 255);
  r = analyse(p, roughScene(p, 0.15));
  EXPECT_EQ(r.goodness, 4);
  EXPECT_EQ(r.certainty, 77);
}

// Ground z = −tan(α)·(n · (x, y)) for a unit direction n.
MapState tiltedScene(const GestaltParams& p, double alpha, double nx, double ny) {
  MapState m = initMap(p, {});
  const double t = std::tan(alpha);
  fillDisc(m, kTx, kTy, 1.0, [=](double x, double y) { return -t * (nx * x + ny * y); });
  return m;
}

TEST(GestaltHazards, TiltedPlaneFitAndPitchFormula) {
  GestaltParams p = only(HazardTest::kPitch);  // max-pitch 25°
  Result r = analyse(p, tiltedScene(p, 10 * kDeg, 1, 0));
  EXPECT_EQ(r.unknown, 0);
  EXPECT_NEAR(r.analysis.slope[r.cell], 10 * kDeg, 1e-6);
  EXPECT_NEAR(r.analysis.roughness[r.cell], 0.0, 1e-6);
  EXPECT_EQ(r.goodness, 153);  // 255·(1 − 10/25)
  EXPECT_EQ(r.certainty, 255);
  r = analyse(p, tiltedScene(p, 20 * kDeg, std::sqrt(0.5), -std::sqrt(0.5)));
  EXPECT_NEAR(r.analysis.slope[r.cell], 20 * kDeg, 1e-6);
  EXPECT_EQ(r.goodness, 51);  // 255·(1 − 20/25)
  r = analyse(p, tiltedScene(p, 30 * kDeg, 0, 1));
  EXPECT_EQ(r.goodness, 0);  // beyond max-pitch: pitch-obst
  r = analyse(p, tiltedScene(p, 0, 1, 0));
  EXPECT_EQ(r.goodness, 255);
  // Pitch is not a default test (Table 1: step,rough,border), but the step
  // test, on raw cell elevations as the seed states, sees the slope: the
  // patch's cell centres span 0.8 m, e = 0.8·tan 10° = 0.141 m.
  GestaltParams raw = centredParams();
  raw.step_from_plane = false;
  Result d = analyse(raw, tiltedScene(p, 10 * kDeg, 1, 0));
  EXPECT_NEAR(d.analysis.step[d.cell], 0.8 * std::tan(10 * kDeg), 1e-6);
  EXPECT_EQ(d.goodness, 37);  // 127·(1 − 0.141/0.2) = 37.4
}

TEST(GestaltHazards, FittedSlopeComesThroughThePoseEstimate) {
  GestaltParams p = centredParams();
  p.enabled_tests = {HazardTest::kPitch};
  // Flat world seen by a rover pitched 12° nose down: level in the map.
  vision::Pose pitched;
  pitched.pitch = 12 * kDeg;
  pitched.yaw = 0.6;
  pitched.z = 0.3;
  GestaltOutput out =
      gestaltStep(p, initMap(p, pitched), test::scenePoints(pitched, {}, 1), pitched, {5, 0});
  std::size_t i = cellAt(out.map, 2.0 * std::cos(0.6), 2.0 * std::sin(0.6));
  ASSERT_EQ(out.map.unknown[i], 0);
  EXPECT_LT(out.analysis.slope[i], 1.5 * kDeg);  // only the 2 cm undulation remains
  // A 15° slope seen by a level rover.
  std::vector<Eigen::Vector3f> pts;
  const double t = std::tan(15 * kDeg);
  for (int a = 0; a < 200; ++a)
    for (int b = 0; b < 200; ++b) {
      const double x = 0.5 + 0.015 * a, y = -1.5 + 0.015 * b;
      pts.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(t * x));
    }
  out = gestaltStep(p, initMap(p, {}), pts, {}, {5, 0});
  i = cellAt(out.map, 2.0, 0.1);
  ASSERT_EQ(out.map.unknown[i], 0);
  EXPECT_NEAR(out.analysis.slope[i], 15 * kDeg, 1e-4);
  EXPECT_EQ(out.map.goodness[i], 102);  // 255·(1 − 15/25)
}

TEST(GestaltHazards, BorderOfUnknown) {
  const GestaltParams p = only(HazardTest::kBorder);
  MapState m = initMap(p, {});
  fillDisc(m, kTx, kTy, 1.0, flat);
  analyseTraversability(p, m);
  EXPECT_EQ(m.goodness[cellAt(m, kTx, kTy)], 255);
  int borders = 0;
  for (int iy = 1; iy + 1 < m.yelts; ++iy)
    for (int ix = 1; ix + 1 < m.xelts; ++ix) {
      const std::size_t i = m.index(ix, iy);
      if (m.unknown[i]) continue;
      bool next = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) next = next || m.unknown[m.index(ix + dx, iy + dy)];
      EXPECT_EQ(m.goodness[i], next ? 250 : 255);
      EXPECT_EQ(m.certainty[i], next ? 128 : 255);
      borders += next;
    }
  EXPECT_GT(borders, 8);
}

TEST(GestaltHazards, UnknownAndUnknownRovers) {
  const GestaltParams p = centredParams();
  MapState m = initMap(p, {});
  fillDisc(m, kTx, kTy, 1.0, flat);
  fillDisc(m, -4.9, 0.1, 0.5, flat);  // data at the grid's west edge
  analyseTraversability(p, m);
  const std::size_t empty = cellAt(m, -2, -2);
  EXPECT_EQ(m.unknown[empty], 1);
  EXPECT_EQ(m.goodness[empty], 11);
  EXPECT_EQ(m.certainty[empty], 0);
  // The rover-sized patch of an edge cell leaves the grid.
  const std::size_t edge = cellAt(m, -4.9, 0.1);
  EXPECT_EQ(m.unknown[edge], 1);
  EXPECT_EQ(m.goodness[edge], 0);
  EXPECT_EQ(m.certainty[edge], 0);
}

TEST(GestaltPlaneFit, PreliminaryTestsGateTheFit) {
  GestaltParams p = only(HazardTest::kStep);
  // Fewer than half the patch cells with more than one point.
  MapState sparse = initMap(p, {});
  for (int iy = 0; iy < sparse.yelts; iy += 2)
    for (int ix = 0; ix < sparse.xelts; ix += 2)
      if (std::hypot(sparse.cellCenterX(ix) - kTx, sparse.cellCenterY(iy) - kTy) < 1.0)
        fillCell(sparse, ix, iy, flat);
  EXPECT_EQ(analyse(p, sparse).unknown, 1);
  EXPECT_EQ(analyse(p, sparse).goodness, 11);
  // Data over the west 3 of the 5 patch columns: x coverage 0.6.
  MapState west = initMap(p, {});
  for (int iy = 0; iy < west.yelts; ++iy)
    for (int ix = 0; ix < west.xelts; ++ix) {
      const double x = west.cellCenterX(ix), y = west.cellCenterY(iy);
      if (x < kTx + 0.05 && x > kTx - 0.45 && std::abs(y - kTy) < 0.45)
        fillCell(west, ix, iy, flat);
    }
  p.min_cell_coverage = 0.5;
  EXPECT_EQ(analyse(p, west).unknown, 0);
  p.min_cell_coverage = 0.7;
  EXPECT_EQ(analyse(p, west).unknown, 1);
  // Eigen-ratio: a residual of 0.2 m against a 1 m patch gives λmid/λmin ≈ 2.07.
  GestaltParams q = only(HazardTest::kRough);
  EXPECT_EQ(analyse(q, roughScene(q, 0.2)).unknown, 0);
  q.eigen_ratio = 3;
  EXPECT_EQ(analyse(q, roughScene(q, 0.2)).unknown, 1);
  EXPECT_EQ(analyse(q, roughScene(q, 0.1)).unknown, 0);
}

TEST(GestaltPlaneFit, OutlierCellsAreRejected) {
  GestaltParams p = only(HazardTest::kRough);
  MapState m = initMap(p, {});
  fillDisc(m, kTx, kTy, 1.0, flat);
  const std::size_t spike = cellAt(m, kTx - 0.2, kTy);
  m.moments[spike] = {};
  fillCell(m, static_cast<int>(spike % m.xelts), static_cast<int>(spike / m.xelts),
           [](double, double) { return 0.6; });
  GestaltWorkCounts w0, w1;
  const Result with_spike = analyse(p, m, &w0);
  EXPECT_GT(with_spike.analysis.roughness[with_spike.cell], 0.1);
  EXPECT_LT(with_spike.goodness, 200);
  p.outliers_per_cell = 1;
  const Result cleaned = analyse(p, m, &w1);
  EXPECT_NEAR(cleaned.analysis.roughness[cleaned.cell], 0.0, 1e-6);
  EXPECT_EQ(cleaned.goodness, 255);
  EXPECT_EQ(w0.outlier_cells_tested, 0u);
  EXPECT_EQ(w1.outlier_cells_tested, w1.planes_fitted / 2 * 25);
  EXPECT_EQ(w1.planes_fitted, 2 * w0.planes_fitted);
}

// The summed-area-table merge against a direct cell-by-cell merge.
TEST(GestaltPlaneFit, SummedAreaMergeMatchesDirectMerge) {
  GestaltParams p = centredParams(0.1);  // 9 × 9 patches
  p.enabled_tests = {HazardTest::kRough, HazardTest::kPitch};
  MapState m = initMap(p, {});
  std::mt19937_64 rng(5);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (int iy = 0; iy < m.yelts; ++iy)
    for (int ix = 0; ix < m.xelts; ++ix) {
      if (u() < 0.3) continue;
      const int k = 1 + static_cast<int>(u() * 6);
      for (int q = 0; q < k; ++q) {
        const double dx = (u() - 0.5) * m.xstep, dy = (u() - 0.5) * m.ystep;
        const double x = m.cellCenterX(ix) + dx, y = m.cellCenterY(iy) + dy;
        m.moments[m.index(ix, iy)].add(dx, dy, 0.3 * std::sin(x) + 0.1 * y + 0.03 * u());
      }
    }
  const MapState before = m;
  const CellAnalysis a = analyseTraversability(p, m);
  int compared = 0;
  const int r = p.patchRadiusX();
  for (int iy = r; iy < m.yelts - r; ++iy)
    for (int ix = r; ix < m.xelts - r; ++ix) {
      const std::size_t i = m.index(ix, iy);
      if (m.unknown[i]) continue;
      // Direct merge in world coordinates.
      double n = 0;
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
      for (int jy = iy - r; jy <= iy + r; ++jy)
        for (int jx = ix - r; jx <= ix + r; ++jx) {
          const CellMoments& c = before.moments[before.index(jx, jy)];
          const double cx = before.cellCenterX(jx), cy = before.cellCenterY(jy);
          n += c.n;
          s += Eigen::Vector3d(c.sx + c.n * cx, c.sy + c.n * cy, c.sz);
          const double xx = c.sxx + 2 * cx * c.sx + c.n * cx * cx;
          const double yy = c.syy + 2 * cy * c.sy + c.n * cy * cy;
          const double xy = c.sxy + cx * c.sy + cy * c.sx + c.n * cx * cy;
          const double xz = c.sxz + cx * c.sz, yz = c.syz + cy * c.sz;
          ss += (Eigen::Matrix3d() << xx, xy, xz, xy, yy, yz, xz, yz, c.szz).finished();
        }
      const Eigen::Vector3d mean = s / n;
      const Eigen::Matrix3d cov = ss / n - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      EXPECT_NEAR(a.roughness[i], std::sqrt(std::max(0.0, es.eigenvalues()(0))), 1e-5);
      EXPECT_NEAR(a.slope[i], std::acos(std::abs(es.eigenvectors().col(0).z())), 1e-5);
      ++compared;
    }
  EXPECT_GT(compared, 1000);
}

}  // namespace
}  // namespace ftsim::nav
