// Modelled time: what the simulated rover experiences, as opposed to host
// time (how long the simulator takes), which never enters modelled results.
//
// A Tick is an integral count of nanoseconds since the start of a run
// (gem5's Tick): deterministic, exactly comparable and summable on any host.
// It is a strong type — never a bare double — with only the arithmetic that
// makes sense for times and durations. Value type; thread-safe.
#pragma once

#include <cmath>
#include <compare>
#include <cstdint>
#include <limits>

#include "ftsim/base/check.h"

namespace ftsim::timing {

class Tick {
 public:
  using Rep = std::int64_t;
  static constexpr Rep kPerSecond = 1'000'000'000;

  constexpr Tick() = default;
  static constexpr Tick fromNanoseconds(Rep ns) { return Tick(ns); }
  /// The nearest tick to `s` seconds (s finite, ≥ 0 and < ~292 years).
  static Tick fromSeconds(double s) {
    FTSIM_CHECK(std::isfinite(s) && s >= 0 && s < 9.2e9, "modelled time out of range");
    return Tick(static_cast<Rep>(std::llround(s * kPerSecond)));
  }
  static constexpr Tick max() { return Tick(std::numeric_limits<Rep>::max()); }

  constexpr Rep nanoseconds() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) / kPerSecond; }

  constexpr Tick operator+(Tick o) const { return Tick(ns_ + o.ns_); }
  constexpr Tick operator-(Tick o) const { return Tick(ns_ - o.ns_); }
  constexpr Tick& operator+=(Tick o) {
    ns_ += o.ns_;
    return *this;
  }
  constexpr Tick operator*(Rep k) const { return Tick(ns_ * k); }
  constexpr auto operator<=>(const Tick&) const = default;

 private:
  constexpr explicit Tick(Rep ns) : ns_(ns) {}
  Rep ns_ = 0;
};

constexpr Tick max(Tick a, Tick b) { return a < b ? b : a; }
constexpr Tick min(Tick a, Tick b) { return a < b ? a : b; }

}  // namespace ftsim::timing
