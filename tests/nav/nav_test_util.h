// Helpers for the GESTALT tests: hand-built cells and small synthetic scenes.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "ftsim/nav/gestalt.h"

namespace ftsim::nav::test {

/// Defaults with a 10 × 10 m grid anchored so the rover at the origin sits in
/// the centre cell.
inline GestaltParams centredParams(double cell = 0.2) {
  GestaltParams p;
  p.x0 = -5.0;
  p.y0 = -5.0;
  p.xN = 5.0;
  p.yN = 5.0;
  p.xstep = cell;
  p.ystep = cell;
  // The hand-built scenes are laid out for the seed's rover-width patch
  // (obstacles grow by half the width); the footprint patch has its own
  // checks in test_gestalt_params.cpp and the traverse tests.
  p.patch_extent = PatchExtent::kWidth;
  return p;
}

/// Puts k×k points spread evenly over cell (ix, iy), at world height
/// z(x, y) (world x, y of each point).
inline void fillCell(MapState& m, int ix, int iy, const std::function<double(double, double)>& z,
                     int k = 4) {
  CellMoments& c = m.moments[m.index(ix, iy)];
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b) {
      const double dx = ((a + 0.5) / k - 0.5) * m.xstep;
      const double dy = ((b + 0.5) / k - 0.5) * m.ystep;
      c.add(dx, dy, z(m.cellCenterX(ix) + dx, m.cellCenterY(iy) + dy));
    }
}

/// Fills every cell whose centre is within `radius` of (cx, cy).
inline void fillDisc(MapState& m, double cx, double cy, double radius,
                     const std::function<double(double, double)>& z, int k = 4) {
  for (int iy = 0; iy < m.yelts; ++iy)
    for (int ix = 0; ix < m.xelts; ++ix) {
      const double ex = m.cellCenterX(ix) - cx, ey = m.cellCenterY(iy) - cy;
      if (ex * ex + ey * ey <= radius * radius) fillCell(m, ix, iy, z, k);
    }
}

/// The map cell holding world point (x, y); aborts the test if off the map.
inline std::size_t cellAt(const MapState& m, double x, double y) {
  int ix = 0, iy = 0;
  if (!m.cellOf(x, y, &ix, &iy)) std::abort();
  return m.index(ix, iy);
}

/// A rock on flat ground: a spherical cap of `height` and base `radius`.
struct Rock {
  double x, y, radius, height;
};

/// Terrain height at world (x, y): gentle undulation plus rocks.
inline double terrainHeight(double x, double y, const std::vector<Rock>& rocks) {
  double z = 0.02 * std::sin(0.9 * x) * std::cos(0.7 * y);
  for (const Rock& r : rocks) {
    const double d2 = (x - r.x) * (x - r.x) + (y - r.y) * (y - r.y);
    if (d2 < r.radius * r.radius) {
      const double t = 1.0 - d2 / (r.radius * r.radius);
      z = std::max(z, r.height * std::sqrt(t));
    }
  }
  return z;
}

/// Range points a forward camera would return, in the rover frame of
/// `pose`: the terrain surface sampled on a polar grid ahead (±45°, 0.6 to
/// 5 m, no occlusion), with range-dependent noise from `seed`.
inline std::vector<Eigen::Vector3f> scenePoints(const vision::Pose& pose,
                                                const std::vector<Rock>& rocks, std::uint64_t seed,
                                                int n_range = 120, int n_bearing = 160) {
  std::mt19937_64 rng(seed);
  auto uniform = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(static_cast<std::size_t>(n_range * n_bearing));
  for (int i = 0; i < n_range; ++i) {
    const double range = 0.6 + 4.4 * (i + 0.5) / n_range;
    for (int j = 0; j < n_bearing; ++j) {
      const double bearing = (-0.25 + 0.5 * (j + 0.5) / n_bearing) * std::numbers::pi;
      const double bx = range * std::cos(bearing), by = range * std::sin(bearing);
      const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
      const double wx = pose.x + c * bx - s * by, wy = pose.y + s * bx + c * by;
      const double wz = terrainHeight(wx, wy, rocks) + 0.002 * range * (uniform() - 0.5);
      const vision::Vec3 body = pose.toBody({wx, wy, wz});
      pts.emplace_back(static_cast<float>(body.x()), static_cast<float>(body.y()),
                       static_cast<float>(body.z()));
    }
  }
  return pts;
}

}  // namespace ftsim::nav::test
