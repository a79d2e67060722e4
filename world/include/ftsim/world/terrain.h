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
  /// Whether the ground blocks origin + t·dir for 0 ≤ t ≤ t_max (early exit).
  bool occluded(const Vec3& origin, const Vec3& dir, double t_max) const;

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
               int start_level) const;
  double planeHit(const Vec3& o, const Vec3& d, double t_max) const;

  Heightfield hf_;
  GroundPlane plane_;
  std::vector<Level> levels_;
  // The march's view of the levels: block counts per level (0 = cells) and
  // each level's max (and min) blocks concatenated, offset per level.
  std::vector<int> lnx_, lny_;
  std::vector<std::size_t> loff_;
  std::vector<float> hi_all_, lo_all_;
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

}  // namespace ftsim::world
