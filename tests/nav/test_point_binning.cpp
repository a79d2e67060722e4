// Stage 2's binning kernels: the vector kernel agrees with the scalar
// reference bit for bit, on random points and on hostile ones (NaN, ±inf,
// huge, on cell edges, on the grid's border), at every chunk length.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "ftsim/nav/gestalt.h"
#include "internal.h"

namespace ftsim::nav {
namespace {

using detail::kOffGrid;
using detail::kPointChunk;
using detail::MapFrame;
using detail::PointBins;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// An odd grid (w ≠ h, a step that is not a power of two) around an odd pose.
struct OddGrid {
  GestaltParams params;
  vision::Pose pose;
  MapState map;
};

OddGrid oddGrid() {
  OddGrid s;
  s.params.x0 = -2.6;
  s.params.xN = 2.6;
  s.params.y0 = -1.3;
  s.params.yN = 1.3;
  s.params.xstep = s.params.ystep = 0.13;
  s.pose.x = 0.37;
  s.pose.y = -0.21;
  s.pose.z = 0.05;
  s.pose.roll = 0.03;
  s.pose.pitch = -0.07;
  s.pose.yaw = 0.9;
  s.map = initMap(s.params, s.pose);
  return s;
}

std::vector<Eigen::Vector3f> hostilePoints(std::mt19937_64& rng, const MapState& map) {
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  std::vector<Eigen::Vector3f> pts;
  for (int k = 0; k < 3000; ++k) pts.emplace_back(u(rng), u(rng), 0.25f * u(rng));
  const float specials[] = {kNaN, kInf, -kInf, 1e30f, -1e30f, 0.0f, -0.0f};
  for (const float v : specials)
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3f p(0.5f, -0.25f, 0.1f);
      p[c] = v;
      pts.push_back(p);
    }
  // Rover-frame points landing near cell edges and on the border: walk
  // lines across the map in fine steps.
  for (int k = -200; k <= 200; ++k) {
    const float t = static_cast<float>(k) * static_cast<float>(map.xstep) / 7.0f;
    pts.emplace_back(t, 0.0f, 0.0f);
    pts.emplace_back(0.0f, t, 0.0f);
  }
  return pts;
}

void expectSameBits(const PointBins& a, const PointBins& b) {
  ASSERT_EQ(a.size, b.size);
  for (std::size_t k = 0; k < a.size; ++k) {
    EXPECT_EQ(a.cell[k], b.cell[k]) << "point " << k;
    // Offsets of points off the grid are never read (and may hold NaNs
    // whose payload bits depend on operand order).
    if (a.cell[k] == kOffGrid) continue;
    EXPECT_EQ(std::memcmp(&a.x[k], &b.x[k], sizeof(double)), 0) << "x of point " << k;
    EXPECT_EQ(std::memcmp(&a.y[k], &b.y[k], sizeof(double)), 0) << "y of point " << k;
    EXPECT_EQ(std::memcmp(&a.z[k], &b.z[k], sizeof(double)), 0) << "z of point " << k;
  }
}

TEST(GestaltPointBinning, VectorKernelMatchesScalarBitForBit) {
  if (!MapFrame::hasVectorKernel()) GTEST_SKIP() << "this build has only the scalar kernel";
  const OddGrid s = oddGrid();
  const MapFrame frame(s.map, s.pose);
  std::mt19937_64 rng(4242);
  const std::vector<Eigen::Vector3f> pts = hostilePoints(rng, s.map);
  auto scalar = std::make_unique<PointBins>(), vec = std::make_unique<PointBins>();
  int on_grid = 0, off_grid = 0;
  for (const std::size_t len : {std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{17},
                                kPointChunk - 1, kPointChunk}) {
    for (std::size_t at = 0; at + len <= pts.size(); at += len) {
      const std::span<const Eigen::Vector3f> chunk(pts.data() + at, len);
      frame.binScalar(chunk, *scalar);
      frame.binVector(chunk, *vec);
      expectSameBits(*scalar, *vec);
      if (len == kPointChunk)
        for (std::size_t k = 0; k < len; ++k) (scalar->cell[k] == kOffGrid ? off_grid : on_grid)++;
      if (HasFailure()) return;
    }
  }
  // The inputs exercise both outcomes.
  EXPECT_GT(on_grid, 500);
  EXPECT_GT(off_grid, 500);
}

TEST(GestaltPointBinning, ScalarReferencePlacesPointsInTheirCells) {
  const OddGrid s = oddGrid();
  const MapFrame frame(s.map, s.pose);
  std::mt19937_64 rng(7);
  const std::vector<Eigen::Vector3f> pts = hostilePoints(rng, s.map);
  const std::span<const Eigen::Vector3f> chunk(pts.data(), kPointChunk);
  auto bins = std::make_unique<PointBins>();
  frame.binScalar(chunk, *bins);
  const vision::Mat3 r = s.pose.rotation();
  for (std::size_t k = 0; k < chunk.size(); ++k) {
    const Eigen::Vector3d w = r * chunk[k].cast<double>() + s.pose.position();
    int ix = 0, iy = 0;
    if (!s.map.cellOf(w.x(), w.y(), &ix, &iy)) {
      // Off the map, unless float rounding may carry it across the border.
      bool near_border = false;
      for (const double d : {-1e-5, 1e-5})
        near_border = near_border || s.map.cellOf(w.x() + d, w.y(), &ix, &iy) ||
                      s.map.cellOf(w.x(), w.y() + d, &ix, &iy);
      if (!near_border) {
        EXPECT_EQ(bins->cell[k], kOffGrid) << "point " << k;
      }
      continue;
    }
    // Float rounding of the map-frame point may move a point sitting on an
    // edge by one cell; then its offset is half a cell from the centre.
    const int cell = bins->cell[k];
    ASSERT_NE(cell, kOffGrid) << "point " << k;
    EXPECT_LE(std::abs(cell % s.map.xelts - ix), 1) << "point " << k;
    EXPECT_LE(std::abs(cell / s.map.xelts - iy), 1) << "point " << k;
    EXPECT_LE(std::abs(bins->x[k]), 0.5 * s.map.xstep + 1e-5);
    EXPECT_LE(std::abs(bins->y[k]), 0.5 * s.map.ystep + 1e-5);
    EXPECT_NEAR(bins->z[k], w.z(), 1e-5);
  }
}

}  // namespace
}  // namespace ftsim::nav
