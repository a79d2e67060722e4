// Stage functions shared by the GESTALT sources (not part of the public API).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

#include "ftsim/nav/gestalt.h"

namespace ftsim::nav::detail {

/// Appends trivially copyable values as little-endian bytes (x86-64 and
/// AArch64 hosts are little-endian; the codec in coproc checks the same).
class ByteSink {
 public:
  explicit ByteSink(std::vector<std::uint8_t>& out) : out_(out) {}
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void put(const T& v) { raw(&v, sizeof v); }
  template <class T>
  void putVector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) raw(v.data(), v.size() * sizeof(T));
  }

 private:
  void raw(const void* p, std::size_t n) {
    const std::size_t at = out_.size();
    out_.resize(at + n);
    std::memcpy(out_.data() + at, p, n);
  }
  std::vector<std::uint8_t>& out_;
};

/// Measures host time into a GestaltHostTimes slot (if any).
class StageTimer {
 public:
  explicit StageTimer(GestaltHostTimes* times) : times_(times) {}
  void lap(GestaltStage s) {
    const auto now = std::chrono::steady_clock::now();
    if (times_)
      (*times_)[static_cast<std::size_t>(s)] +=
          std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
  }
  /// Starts the next lap now without charging the time since the last one.
  void restart() { last_ = std::chrono::steady_clock::now(); }

 private:
  GestaltHostTimes* times_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// Stage 1: scrolls `map` in whole cells so the rover's cell is the centre
/// cell, then drops data farther than grid-dist-timeout from the rover.
void recentreMap(const GestaltParams& p, MapState& map, double rover_x, double rover_y,
                 GestaltWorkCounts& work);

/// A range point in the map frame: x, y relative to the map's lower-left
/// corner, z relative to the rover's height [m]. Single precision, as the
/// seed's "float range XYZ map" (sub-micrometre over a grid of up to 4096
/// cells, and half the memory traffic of doubles). Left uninitialised on
/// construction: a buffer is always filled completely before it is read.
struct MapPoint {
  float x, y, z;
  MapPoint() {}  // NOLINT: deliberately no zero-fill
  MapPoint(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
};

/// Stage 2: rover-frame points to the map frame (of the map as it is when
/// constructed).
class MapFrame {
 public:
  MapFrame(const MapState& map, const vision::Pose& estimate);
  void transform(std::span<const Eigen::Vector3f> points, MapPoint* out) const;

 private:
  double r_[9];
  double tx_, ty_;
};

/// Stage 3a: accumulates points (world height = z + rover_z) into their
/// cells, marking each cell that received one in `touched`.
void accumulatePoints(MapState& map, std::span<const MapPoint> points, double rover_z,
                      std::vector<std::uint8_t>& touched, GestaltWorkCounts& work);

/// Stage 3b: ages the cells with data — idle reset where touched, else one
/// cycle more — and zeroes those idle for max-idles cycles.
void ageCells(const GestaltParams& p, MapState& map, const std::vector<std::uint8_t>& touched,
              GestaltWorkCounts& work);

/// Stages 6–7: arcs, votes and selection, filling the vote fields of `out`.
void voteArcs(const GestaltParams& p, const MapState& map, const vision::Pose& estimate,
              const Eigen::Vector2d& goal, GestaltOutput& out, StageTimer& timer);

}  // namespace ftsim::nav::detail
