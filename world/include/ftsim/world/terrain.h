// The ground of the simulated yard: a heightfield of samples on a regular
// grid, extended beyond its edges by a plane, and a hierarchical min/max
// height structure for fast ray casting (stereo rendering, sun shadows).
//
// Grid: sample (i, j) lies at world x = i·cell, y = j·cell (the yard's
// south-west corner is the world origin); between samples the surface is the
// bilinear patch of the four corners. Outside [0, width] × [0, length] the
// ground is the plane `outside` (the regional slope through the yard), so
// views across the yard edge and a rover near it see plausible ground.
//
// The structure keeps, for each level k ≥ 1, the min and max of the samples
// of every 2^k × 2^k block of cells (the bilinear surface of a block never
// leaves its corner samples' range). A ray skips every block it passes above
// (Tevs, Ihrke & Seidel 2008, "Maximum mipmaps for fast, accurate, and
// scalable dynamic height field rendering"); a shadow ray also stops early in
// any block it passes entirely below.
//
// Immutable after construction; all queries are const and thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "ftsim/vision/camera_model.h"

namespace ftsim::world {

using vision::Vec2;
using vision::Vec3;

/// Heights [m] at the samples of a regular grid; row-major, rows along x.
class Heightfield {
 public:
  Heightfield() = default;
  /// `nx` × `ny` samples (≥ 2 each) spaced `cell` [m], all at height 0.
  Heightfield(int nx, int ny, double cell);

  int nx() const { return nx_; }                       ///< samples along x
  int ny() const { return ny_; }                       ///< samples along y
  double cell() const { return cell_; }                ///< sample spacing [m/cell]
  double width() const { return (nx_ - 1) * cell_; }   ///< extent along x [m]
  double length() const { return (ny_ - 1) * cell_; }  ///< extent along y [m]
  bool contains(double x, double y) const {
    return x >= 0 && y >= 0 && x <= width() && y <= length();
  }

  float operator()(int i, int j) const { return h_[index(i, j)]; }
  float& operator()(int i, int j) { return h_[index(i, j)]; }
  std::span<const float> samples() const { return h_; }
  std::span<float> samples() { return h_; }

  /// Bilinear height [m] at (x, y), clamped into the grid.
  double heightAt(double x, double y) const;
  /// Gradient (dz/dx, dz/dy) of the bilinear surface at (x, y), clamped.
  Vec2 gradientAt(double x, double y) const;

 private:
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }
  int nx_ = 0, ny_ = 0;
  double cell_ = 1;
  std::vector<float> h_;
};

/// z = z0 + gx·x + gy·y [m].
struct GroundPlane {
  double z0 = 0, gx = 0, gy = 0;
  double at(double x, double y) const { return z0 + gx * x + gy * y; }
};

struct RayHit {
  double t = std::numeric_limits<double>::infinity();  ///< distance along the unit ray [m]
  Vec3 point = Vec3::Zero();                           ///< [m], world frame
  bool inside = false;  ///< on the heightfield (false: the plane outside it)
  bool hit() const { return t < std::numeric_limits<double>::infinity(); }
};

class Terrain {
 public:
  Terrain() = default;
  Terrain(Heightfield heights, GroundPlane outside);

  const Heightfield& heights() const { return hf_; }
  const GroundPlane& outside() const { return plane_; }
  double minHeight() const { return zmin_; }
  double maxHeight() const { return zmax_; }

  /// Ground height [m] at (x, y): bilinear inside the grid, the plane outside.
  double height(double x, double y) const;
  /// Upward unit normal of the ground at (x, y), from the bilinear surface's
  /// own gradient (faceted per cell).
  Vec3 normal(double x, double y) const;
  /// Upward unit normal for shading: the gradient by central differences at
  /// the samples, interpolated bilinearly (smooth across cells).
  Vec3 shadingNormal(double x, double y) const;

  /// The first point of the ground hit by origin + t·dir (dir a unit
  /// vector) for 0 ≤ t ≤ t_max [m]; a miss has t = ∞.
  RayHit castRay(const Vec3& origin, const Vec3& dir, double t_max) const;
  /// castRay for a ray already known to clear the ground for 0 ≤ t < t_clear
  /// [m] (from coneClearance of a cone holding it): the march starts at
  /// t_clear, in blocks of level `start_level`. Same hit as castRay.
  RayHit castRay(const Vec3& origin, const Vec3& dir, double t_max, double t_clear,
                 int start_level) const;
  /// Whether the ground blocks origin + t·dir for 0 ≤ t ≤ t_max (early exit).
  bool occluded(const Vec3& origin, const Vec3& dir, double t_max) const;

  /// Result of coneClearance.
  struct Clearance {
    double t = 0;   ///< [m] the cone is clear of the ground for t < this (∞: for good)
    int level = 1;  ///< the block level the walk ended at (a start level for its rays)
  };
  /// "Free up to here" for a bundle of rays (the pixels of an image tile):
  /// a distance T [m] such that every ray p(t) = o + t·d with
  /// |o − apex| ≤ `radius` [m] and |d − axis| ≤ `spread` (so |p(t) − (apex +
  /// t·axis)| ≤ radius + spread·t) stays above the heightfield for
  /// 0 ≤ t < min(T, t_max), given that it does for t < `t_known` (e.g. from an
  /// enclosing cone, whose end level is a good `start_level`). Found by
  /// marching the cone's axis through a dilated copy of the max levels (each
  /// block's max over its 3 × 3 neighbourhood, which holds the whole cone
  /// while its radius is at most one block) with the cone's lowest edge;
  /// conservative.
  Clearance coneClearance(const Vec3& apex, const Vec3& axis, double radius, double spread,
                          double t_max, double t_known = 0, int start_level = 1 << 30) const;

  /// The levels of the min/max structure above the cells (level k ≥ 1 keeps
  /// blocks of 2^k × 2^k cells): how many, and one block's range [m].
  int levels() const { return static_cast<int>(levels_.size()); }
  int blocksX(int level) const { return levels_[static_cast<std::size_t>(level - 1)].nx; }
  int blocksY(int level) const { return levels_[static_cast<std::size_t>(level - 1)].ny; }
  float blockMin(int level, int bi, int bj) const;
  float blockMax(int level, int bi, int bj) const;

 private:
  struct Level {
    int nx = 0, ny = 0;
    std::vector<float> lo, hi;
  };
  template <bool kShadow>
  double march(const Vec3& o, const Vec3& d, const Vec3& inv_d, double t_begin, double t_end,
               int start_level, int fine_cells = 0) const;
  double planeHit(const Vec3& o, const Vec3& d, double t_max) const;
  Vec3 shadingNormalAnywhere(double x, double y) const;

  Heightfield hf_;
  GroundPlane plane_;
  std::vector<Level> levels_;
  // The march's view of the levels: block counts per level (0 = cells) and
  // each level's max (and min) blocks concatenated, offset per level.
  std::vector<int> lnx_, lny_;
  std::vector<std::size_t> loff_;
  std::vector<float> hi_all_, lo_all_;
  // Per level ≥ 1 (offset loff_, like hi_all_): the max of the 3 × 3 blocks
  // around each block (coneClearance).
  std::vector<float> hi3_all_;
  float zmin_ = 0, zmax_ = 0;
  double inv_cell_ = 1;
};

/// Terrain shadows for one sun direction: at every heightfield sample, how
/// far [m] the sample lies below the shadow cast by the terrain upstream of
/// it (0 = in the sun). Computed by one sweep along the light (each sample's
/// shadow ceiling is the larger of its own height and the upstream
/// neighbour's ceiling lowered by the sun's slope, the upstream ceiling
/// interpolated between the two samples the light passes), so it costs a few
/// nanoseconds per sample; it agrees with Terrain::occluded up to the
/// interpolation of the ceiling within one cell. Outside the heightfield
/// there is no shadow; with the sun below the horizon everything is in
/// shadow (depth ∞). Immutable; thread-safe.
class ShadowMap {
 public:
  ShadowMap() = default;
  /// `sun` is the unit vector towards the sun (world frame).
  ShadowMap(const Terrain& terrain, const Vec3& sun);
  /// Depth [m] below the shadow at (x, y), bilinear; 0 in the sun or outside.
  double depthAt(double x, double y) const;
  /// Depth at sample (i, j).
  float depth(int i, int j) const {
    if (night_) return std::numeric_limits<float>::infinity();
    return depth_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                  static_cast<std::size_t>(i)];
  }

 private:
  int nx_ = 0, ny_ = 0;
  double cell_ = 1;
  bool night_ = false;  // the sun is below the horizon
  std::vector<float> depth_;
};

// Inline: called once per rendered pixel.

inline Vec3 Terrain::shadingNormal(double x, double y) const {
  const int nx = hf_.nx(), ny = hf_.ny();
  const double u = x * inv_cell_, v = y * inv_cell_;
  // Interior cells (one sample of margin): central differences from the
  // 4 × 4 samples around the cell, interpolated bilinearly.
  if (!(u >= 1 && v >= 1 && u < nx - 2 && v < ny - 2)) return shadingNormalAnywhere(x, y);
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  const double s = u - i, r = v - j;
  const std::size_t w = static_cast<std::size_t>(nx);
  const float* p =
      hf_.samples().data() + static_cast<std::size_t>(j) * w + static_cast<std::size_t>(i);
  const std::ptrdiff_t sw = static_cast<std::ptrdiff_t>(w);
  // ×2 cells, at corners (i, j), (i+1, j), (i, j+1), (i+1, j+1).
  const double gx0 = p[1] - p[-1], gx1 = p[2] - p[0];
  const double gx2 = p[w + 1] - p[w - 1], gx3 = p[w + 2] - p[w];
  const double gy0 = p[w] - p[-sw], gy1 = p[w + 1] - p[1 - sw];
  const double gy2 = p[2 * w] - p[0], gy3 = p[2 * w + 1] - p[1];
  const double w00 = (1 - s) * (1 - r), w10 = s * (1 - r), w01 = (1 - s) * r, w11 = s * r;
  const double half = 0.5 * inv_cell_;
  const double ggx = (w00 * gx0 + w10 * gx1 + w01 * gx2 + w11 * gx3) * half;
  const double ggy = (w00 * gy0 + w10 * gy1 + w01 * gy2 + w11 * gy3) * half;
  return Vec3(-ggx, -ggy, 1).normalized();
}

inline double ShadowMap::depthAt(double x, double y) const {
  if (night_) return std::numeric_limits<double>::infinity();
  if (depth_.empty()) return 0;
  const double u = x / cell_, v = y / cell_;
  if (!(u >= 0 && v >= 0 && u <= nx_ - 1 && v <= ny_ - 1)) return 0;
  const int i = std::min(static_cast<int>(u), nx_ - 2), j = std::min(static_cast<int>(v), ny_ - 2);
  const double s = u - i, r = v - j;
  const float* p = &depth_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                           static_cast<std::size_t>(i)];
  const std::size_t st = static_cast<std::size_t>(nx_);
  return (1 - r) * ((1 - s) * p[0] + s * p[1]) + r * ((1 - s) * p[st] + s * p[st + 1]);
}

}  // namespace ftsim::world
