// Deterministic randomness for the simulated world.
//
// Every random choice in world/ flows from one 64-bit seed. Sub-systems
// (terrain relief, albedo, rocks, slip, sensor noise) draw from independent
// streams derived with `subSeed`, so changing one (say, the slip model) never
// changes another (the rocks). Values are produced from the raw
// std::mt19937_64 output by the transforms below, never by the standard
// library's distributions, whose output differs between library versions:
// the same seed gives bit-identical worlds everywhere the engine and IEEE
// double arithmetic (and the C library's log/cos/sqrt) agree.
//
// `Rng` is a value type, not thread-safe (one per user); the hash functions
// are pure.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace ftsim {

/// The splitmix64 finaliser: a bijective 64-bit mix (Steele et al. 2014).
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Named random streams of one world seed.
enum class Stream : std::uint64_t {
  kRelief = 1,  ///< terrain undulation lattice
  kAlbedo = 2,  ///< surface albedo lattice and detail tile
  kRocks = 3,   ///< rock sizes, positions, shapes, albedos
  kSlip = 4,    ///< rover slip and yaw drift
  kNoise = 5,   ///< image sensor noise
};

/// The seed of stream `s` (and optional index, e.g. a frame number) of `seed`.
constexpr std::uint64_t subSeed(std::uint64_t seed, Stream s, std::uint64_t index = 0) {
  return mix64(mix64(seed ^ mix64(static_cast<std::uint64_t>(s))) +
               mix64(index ^ 0x5851F42D4C957F2Dull));
}

/// A hash of a lattice point (i, j) of a stream: pure, order independent.
constexpr std::uint64_t hash2(std::uint64_t seed, std::int64_t i, std::int64_t j) {
  return mix64(seed ^ mix64(static_cast<std::uint64_t>(i) * 0xD1B54A32D192ED03ull ^
                            static_cast<std::uint64_t>(j) * 0xABC98388FB8FAC03ull));
}

/// The top 53 bits of `bits` as a double in [0, 1).
constexpr double unitFromBits(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

/// Φ⁻¹(p) for p in (0, 1): Acklam's rational approximation refined by one
/// Halley step (about machine precision). Pure.
double inverseNormal(double p);

/// A seeded source of uniform and normal variates (std::mt19937_64 inside).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t bits() { return engine_(); }
  /// Uniform in [0, 1).
  double uniform() { return unitFromBits(engine_()); }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box–Muller; both values of each pair are used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  /// 1 with probability `p` (clamped to [0, 1]), else 0.
  bool bernoulli(double p) { return uniform() < p; }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

/// A standard normal variate from 32 random bits by table lookup of the
/// inverse normal CDF (4096 cells, linear interpolation; tails truncated at
/// ±3.9σ). Cheap enough for per-pixel sensor noise. Thread-safe.
float normalFromBits(std::uint32_t bits);

}  // namespace ftsim
