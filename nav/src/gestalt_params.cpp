#include "ftsim/nav/gestalt_params.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace ftsim::nav {

namespace {

constexpr std::array<EnumName<HazardTest>, 4> kHazardTestNames{{
    {HazardTest::kStep, "step"},
    {HazardTest::kRough, "rough"},
    {HazardTest::kPitch, "pitch"},
    {HazardTest::kBorder, "border"},
}};

constexpr std::array<EnumName<PatchExtent>, 2> kPatchExtentNames{{
    {PatchExtent::kWidth, "width"},
    {PatchExtent::kFootprint, "footprint"},
}};

constexpr int kMaxCellsPerAxis = 4096;
constexpr int kMaxArcsPerDirection = 1001;

ParamCheck checkByte(const char* key, int v) { return checkRange(key, v, 0, 255); }

ParamCheck checkPair(const char* key, const HazardValue& v) {
  if (v[0] >= 0 && v[0] <= 255 && v[1] >= 0 && v[1] <= 255) return std::nullopt;
  return ParamError{key, "[" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + "]",
                    "a (goodness, certainty) pair, each in [0, 255]"};
}

bool finite(double v) { return std::isfinite(v); }

// The grid extent along one axis divided into whole cells.
ParamCheck checkAxis(const char* lo_key, double lo, const char* hi_key, double hi,
                     const char* step_key, double step) {
  if (!finite(lo)) return ParamError{lo_key, paramText(lo), "a finite number"};
  if (!(finite(hi) && hi > lo))
    return ParamError{hi_key, paramText(hi),
                      std::string("a value > ") + lo_key + " = " + paramText(lo)};
  if (!(finite(step) && step > 0)) return ParamError{step_key, paramText(step), "a value > 0"};
  const double cells = (hi - lo) / step;
  if (cells > kMaxCellsPerAxis || cells < 3)
    return ParamError{step_key, paramText(step),
                      "a cell size giving 3 to " + std::to_string(kMaxCellsPerAxis) +
                          " cells over " + paramText(hi - lo) + " m"};
  if (std::abs(cells - std::round(cells)) > 1e-6)
    return ParamError{step_key, paramText(step),
                      "a cell size that divides the grid extent " + paramText(hi - lo) + " m"};
  return std::nullopt;
}

// Adjacent arcs must end at least half a cell apart at plan-max-dist
// (lateral offset of a gentle arc: κ·L²/2), else they vote on the same cells.
int maxUsefulArcs(const GestaltParams& p) {
  const double cell = std::min(p.xstep, p.ystep);
  const double n =
      1.0 + std::floor(2.0 * p.max_curvature * p.plan_max_dist * p.plan_max_dist / cell);
  return static_cast<int>(std::min<double>(kMaxArcsPerDirection, n));
}

ParamCheck checkArcCount(const char* key, int n, int lo, const GestaltParams& p) {
  const int hi = maxUsefulArcs(p);
  if (n >= lo && n <= hi) return std::nullopt;
  return ParamError{key, std::to_string(n),
                    "a count in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                        "] (more arcs would end less than half a cell apart at plan-max-dist)"};
}

}  // namespace

std::span<const EnumName<HazardTest>> enumNames(HazardTest) { return kHazardTestNames; }
std::span<const EnumName<PatchExtent>> enumNames(PatchExtent) { return kPatchExtentNames; }

bool GestaltParams::testEnabled(HazardTest t) const {
  return std::find(enabled_tests.begin(), enabled_tests.end(), t) != enabled_tests.end();
}

ParamCheck GestaltParams::validate() const {
  // Grid first: everything else is measured against it.
  if (auto e = checkAxis("x0", x0, "xN", xN, "xstep", xstep)) return e;
  if (auto e = checkAxis("y0", y0, "yN", yN, "ystep", ystep)) return e;

  // Rover.
  if (auto e = firstError({
          checkThat(finite(rover_width) && rover_width > 0, "rover-width", rover_width,
                    "a value > 0"),
          checkThat(finite(rover_length) && rover_length >= rover_width, "rover-length",
                    rover_length, "a value >= rover-width"),
          checkThat(finite(obst_height) && obst_height > 0, "obst-height", obst_height,
                    "a value > 0"),
          checkThat(finite(wheel_radius) && wheel_radius > 0, "wheel-radius", wheel_radius,
                    "a value > 0"),
          checkThat(max_pitch > 0 && max_pitch < std::numbers::pi / 2, "max-pitch", max_pitch,
                    "an angle in (0, pi/2) rad"),
          checkThat(finite(step_length) && step_length > 0, "step-length", step_length,
                    "a value > 0"),
      }))
    return e;
  const int patch_x = 2 * patchRadiusX() + 1;
  const int patch_y = 2 * patchRadiusY() + 1;
  if (patch_x > xelts() || patch_y > yelts())
    return ParamError{"rover-width", paramText(rover_width),
                      "a rover whose patch (patch-extent) fits in the grid (" +
                          std::to_string(xelts()) + " x " + std::to_string(yelts()) + " cells)"};

  // Planning distances. (Messages are built only on failure: validate()
  // runs on every gestaltStep.)
  const double half_extent = 0.5 * std::min(xN - x0, yN - y0);
  if (!(finite(plan_max_dist) && plan_max_dist > 0 && plan_max_dist <= half_extent))
    return ParamError{"plan-max-dist", paramText(plan_max_dist),
                      "a value in (0, " + paramText(half_extent) + "] (half the grid extent)"};
  if (!(finite(plan_min_dist) && plan_min_dist > 0 && plan_min_dist < plan_max_dist))
    return ParamError{"plan-min-dist", paramText(plan_min_dist),
                      "a value in (0, plan-max-dist = " + paramText(plan_max_dist) + ")"};
  if (auto e = firstError({
          checkThat(max_idles >= 1, "max-idles", max_idles, "a cycle count >= 1"),
          checkThat(finite(grid_dist_timeout) && grid_dist_timeout > 0, "grid-dist-timeout",
                    grid_dist_timeout, "a value > 0"),
      }))
    return e;

  // Arcs and waypoints.
  if (auto e = firstError({
          checkThat(finite(max_curvature) && max_curvature > 0 && max_curvature <= 100,
                    "max-curvature", max_curvature, "a value in (0, 100] 1/m"),
      }))
    return e;
  if (auto e = firstError({
          checkArcCount("num-forward-arcs", num_forward_arcs, 1, *this),
          checkArcCount("num-backward-arcs", num_backward_arcs, 0, *this),
          checkThat(point_turn_amount > 0 && point_turn_amount <= std::numbers::pi,
                    "point-turn-amount", point_turn_amount, "an angle in (0, pi] rad"),
          checkRange("tight-curve-fraction", tight_curve_fraction, 0.0, 1.0),
          checkThat(finite(vote_index_variance) && vote_index_variance > 0, "vote-index-variance",
                    vote_index_variance, "a value > 0"),
          checkByte("waypoint-certainty", waypoint_certainty),
      }))
    return e;

  // Traversability tests.
  for (std::size_t i = 0; i < enabled_tests.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (enabled_tests[i] == enabled_tests[j]) {
        std::string list;
        for (const auto t : enabled_tests)
          for (const auto& n : kHazardTestNames)
            if (n.value == t) list += (list.empty() ? "" : ",") + std::string(n.name);
        return ParamError{"enabled-tests", list, "each test at most once"};
      }
  const int max_outliers = (patch_x * patch_y) / 2;
  return firstError({
      checkRange("outliers-per-cell", outliers_per_cell, 0, max_outliers),
      checkThat(finite(eigen_ratio) && eigen_ratio >= 1, "eigen-ratio", eigen_ratio,
                "a value >= 1"),
      checkRange("min-cell-coverage", min_cell_coverage, 0.0, 1.0),
      checkThat(finite(roughness_fraction) && roughness_fraction > 0, "roughness-fraction",
                roughness_fraction, "a value > 0"),
      checkPair("unknown", unknown),
      checkPair("unknown-rovers", unknown_rovers),
      checkPair("border", border),
      checkPair("step-obst", step_obst),
      checkPair("pitch-obst", pitch_obst),
      checkPair("rough-obst", rough_obst),
      checkByte("min-allowed-goodness", min_allowed_goodness),
      checkByte("min-fwd-threshold", min_fwd_threshold),
      checkByte("min-vote-goodness", min_vote_goodness),
  });
}

}  // namespace ftsim::nav
