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

/// Points handled per binning / accumulation call (the buffers stay in
/// L1/L2 cache; each chunk's two halves are timed as their own stages).
inline constexpr std::size_t kPointChunk = 1024;

/// Cell index of a point off the map or not finite.
inline constexpr std::int32_t kOffGrid = -1;

/// One chunk of range points in the map frame, binned into cells: each
/// point's row-major cell index (or kOffGrid) and its offsets from that
/// cell's centre, z being the world height (map-frame z + rover z) [m].
/// Left uninitialised on construction: only the first `size` entries are
/// ever written and read.
struct PointBins {
  std::size_t size = 0;
  std::int32_t cell[kPointChunk];
  double x[kPointChunk], y[kPointChunk], z[kPointChunk];
};

/// Stage 2: rover-frame points to the map frame (of the map as it is when
/// constructed) in single precision — the seed's "float range XYZ map" —
/// and into their cells.
class MapFrame {
 public:
  MapFrame(const MapState& map, const vision::Pose& estimate);
  /// Bins up to kPointChunk points with the fastest kernel this build has
  /// (SSE2 on x86-64; otherwise the scalar reference).
  void bin(std::span<const Eigen::Vector3f> points, PointBins& out) const;
  /// The plain scalar reference.
  void binScalar(std::span<const Eigen::Vector3f> points, PointBins& out) const;
  /// Whether this build has a vector kernel, and that kernel (bit-identical
  /// to binScalar: the same float operations in the same order; binScalar
  /// itself where there is none).
  static bool hasVectorKernel();
  void binVector(std::span<const Eigen::Vector3f> points, PointBins& out) const;

 private:
  void binOne(const Eigen::Vector3f& p, std::size_t k, PointBins& out) const;

  float r_[9];
  float tx_, ty_;
  double rover_z_;
  int w_, h_;
  float xstep_, ystep_, inv_x_, inv_y_;
};

/// Stage 3a: accumulates binned points into their cells, marking each cell
/// that received one in `touched`.
void accumulatePoints(MapState& map, const PointBins& points, std::vector<std::uint8_t>& touched,
                      GestaltWorkCounts& work);

/// Stage 3b: ages the cells with data — idle reset where touched, else one
/// cycle more — and zeroes those idle for max-idles cycles.
void ageCells(const GestaltParams& p, MapState& map, const std::vector<std::uint8_t>& touched,
              GestaltWorkCounts& work);

/// Stages 6–7: arcs, votes and selection, filling the vote fields of `out`;
/// `probes` see the vote rows before the selection (path_votes).
void voteArcs(const GestaltParams& p, const MapState& map, const vision::Pose& estimate,
              const Eigen::Vector2d& goal, GestaltOutput& out, StageTimer& timer,
              const StageProbes& probes);

/// Shows the per-cell or per-arc vector `v` as buffer `buffer` of `stage`.
template <class T>
void probeVector(const StageProbes& probes, std::string_view stage, std::string_view buffer,
                 std::vector<T>& v) {
  probes(contiguousStageBuffer(stage, buffer, std::span(v)));
}

}  // namespace ftsim::nav::detail
