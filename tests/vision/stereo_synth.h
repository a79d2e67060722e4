// Synthetic stereo data for tests: deterministic random images, band-limited
// textures that can be sampled at any sub-pixel position, and shifted pairs.
// Randomness comes from std::mt19937_64 with explicit transforms (portable).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "ftsim/vision/rectify.h"
#include "synthetic_cameras.h"

namespace ftsim::vision::synth {

/// Uniform double in [0, 1) from the engine (53 bits, portable).
inline double unit(std::mt19937_64& e) { return static_cast<double>(e() >> 11) * 0x1.0p-53; }

/// CV_8U image of uniform random values in [0, max_value].
inline cv::Mat randomImage(int rows, int cols, int max_value, std::uint64_t seed) {
  std::mt19937_64 e(seed);
  cv::Mat m(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(e() % (max_value + 1));
  return m;
}

/// A sum of plane waves with periods in [min_period, max_period] [px or m]
/// and random directions and phases: smooth, textured everywhere, and exact
/// at any sub-pixel position.
class Texture {
 public:
  Texture(std::uint64_t seed, int waves, double min_period, double max_period) {
    std::mt19937_64 e(seed);
    for (int i = 0; i < waves; ++i) {
      const double period = min_period + (max_period - min_period) * unit(e);
      const double angle = 2 * std::numbers::pi * unit(e);
      const double k = 2 * std::numbers::pi / period;
      waves_.push_back({k * std::cos(angle), k * std::sin(angle), 2 * std::numbers::pi * unit(e)});
    }
  }
  /// Grey value in [0, 255] at (u, v).
  double operator()(double u, double v) const {
    double s = 0;
    for (const auto& w : waves_) s += std::sin(w[0] * u + w[1] * v + w[2]);
    return std::clamp(128.0 + 150.0 * s / std::sqrt(2.0 * waves_.size()), 0.0, 255.0);
  }

 private:
  std::vector<std::array<double, 3>> waves_;
};

/// An 8-bit image of `tex` sampled at (x + shift(x, y), y).
template <class Shift>
cv::Mat render(const Texture& tex, int rows, int cols, Shift shift) {
  cv::Mat m(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      m.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::lround(tex(x + shift(x, y), static_cast<double>(y))));
  return m;
}

/// A toed-in, rolled CAHVOR pair 1 m above the ground, 20 cm baseline,
/// 320×240 px, looking 20° down (rover frame).
inline StereoModels cahvorPair() {
  StereoModels p;
  const double f = focalForFieldOfView(320, 70 * kDeg);
  p.left = makeCahv(320, 240, f, lookAxes(1.0 * kDeg, 20 * kDeg, 0.5 * kDeg), Vec3(0, 0.1, 1.0));
  p.right =
      makeCahv(320, 240, f, lookAxes(-1.5 * kDeg, 21 * kDeg, -0.3 * kDeg), Vec3(0.01, -0.1, 1.01));
  for (CameraModel* m : {&p.left, &p.right}) {
    m->type = CameraModelType::kCahvor;
    m->o = (m->a + Vec3(0.005, -0.003, 0.002)).normalized();
    m->r = Vec3(0, -0.05, 0.004);
  }
  return p;
}

// The ground z = 0 textured in metres, seen by `m`, 2×2 samples per pixel.
inline cv::Mat renderGround(const CameraModel& m, const Texture& tex) {
  cv::Mat img(m.height, m.width, CV_8UC1);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      double sum = 0;
      for (const double dy : {-0.25, 0.25})
        for (const double dx : {-0.25, 0.25}) {
          const Ray ray = unproject(m, Vec2(x + dx, y + dy));
          if (!ray.ok() || ray.direction.z() > -1e-3) {
            sum += 60;  // sky
            continue;
          }
          const Vec3 p = ray.origin - ray.origin.z() / ray.direction.z() * ray.direction;
          sum += tex(p.x(), p.y());
        }
      img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(sum / 4));
    }
  return img;
}

}  // namespace ftsim::vision::synth
