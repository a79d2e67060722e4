// GESTALT parameters: every entry of the seed's Table 1 (Goldberg, Maimone &
// Matthies, §4) as a config key with its default and unit, plus the few
// constants the seed's formulas use without listing them (roughness
// fraction, step length).
//
// Units follow the project convention (metres, radians), so the seed's
// "max-pitch 25 degrees" is stored as 25·π/180 rad and "rover-length 104 cm"
// as 1.04 m. (goodness, certainty) pairs are two integers in [0, 255].
//
// Readings of Table 1 where the seed is terse (see gestalt.h for the rest):
//   * x0, y0, xN, yN: the grid's extent (xN − x0 by yN − y0) and the world
//     lattice its cell edges lie on; the grid itself is kept centred on the
//     rover and scrolled in whole cells, so at Table 1's (0, 0, 10, 10) a
//     rover at the origin sees ±5 m.
//   * unknown-rovers ("if no rover model"): cells too close to the grid edge
//     for the rover-sized patch to fit.
//   * step-obst, rough-obst, pitch-obst: the (goodness, certainty) of a
//     saturated hazard (the formula would give 0); the certainty also goes
//     with the formula's goodness below saturation.
//   * enabled-tests defaults to Table 1's step,rough,border: pitch is off.
//
// Value type; thread-safe to read.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include "ftsim/base/params.h"

namespace ftsim::nav {

/// One traversability test (`enabled-tests`).
enum class HazardTest { kStep, kRough, kPitch, kBorder };
std::span<const EnumName<HazardTest>> enumNames(HazardTest);

/// What the configuration-space patch covers (`patch-extent`).
enum class PatchExtent {
  kWidth,      ///< a rover-width square (the seed: obstacles grow by half the width)
  kFootprint,  ///< the square holding the rover's length × width footprint at any heading
};
std::span<const EnumName<PatchExtent>> enumNames(PatchExtent);

/// A (goodness, certainty) pair, each in [0, 255].
using HazardValue = std::array<int, 2>;

struct GestaltParams {
  // Arcs -------------------------------------------------------------------
  double max_curvature = 2.0;  ///< [1/m] largest |curvature| of an arc (close to a point turn)
  int num_forward_arcs = 23;   ///< forward arcs, evenly spaced in curvature over ±max-curvature
  int num_backward_arcs = 23;  ///< backward arcs, likewise (0: none)
  double point_turn_amount = std::numbers::pi / 2;  ///< [rad] rotation of a point turn

  // Waypoints --------------------------------------------------------------
  double tight_curve_fraction = 1.0;   ///< 0: broad waypoint curves … 1: tight
  double vote_index_variance = 225.0;  ///< [index²] variance of the waypoint Gaussian
  int waypoint_certainty = 192;        ///< certainty of every waypoint vote, [0, 255]

  // Grid -------------------------------------------------------------------
  double x0 = 0.0;                 ///< [m] grid bounds: cell edges lie on x0 + k·xstep …
  double y0 = 0.0;                 ///< [m] … and y0 + k·ystep (world frame)
  double xN = 10.0;                ///< [m] xN − x0 is the grid extent in x
  double yN = 10.0;                ///< [m] yN − y0 is the grid extent in y
  double xstep = 0.2;              ///< [m/cell] cell size in x
  double ystep = 0.2;              ///< [m/cell] cell size in y
  double plan_min_dist = 0.3;      ///< [m] arcs are evaluated from this distance …
  double plan_max_dist = 3.0;      ///< [m] … to min(distance to goal, this)
  int max_idles = 2000;            ///< [cycles] a cell without new points this long is zeroed
  double grid_dist_timeout = 3.0;  ///< [m] map data farther than this from the rover is dropped

  // Traversability tests ---------------------------------------------------
  std::vector<HazardTest> enabled_tests = {HazardTest::kStep, HazardTest::kRough,
                                           HazardTest::kBorder};
  int outliers_per_cell = 0;        ///< [cells] outlier cells dropped from each patch plane fit
  double eigen_ratio = 2.0;         ///< min λ_mid/λ_min of the scatter matrix for a valid plane
  double min_cell_coverage = 0.5;   ///< min covered fraction of the patch in each of x and y
  double roughness_fraction = 1.0;  ///< the seed's "roughness fraction" (not in Table 1)
  /// Step heights relative to the patch plane (not in Table 1; see gestalt.h):
  /// e = min(raw range, range above the plane); false: the raw range only.
  bool step_from_plane = true;
  /// What the configuration-space patch covers (not in Table 1; see gestalt.h).
  PatchExtent patch_extent = PatchExtent::kFootprint;

  // Hazard (goodness, certainty) pairs -------------------------------------
  HazardValue unknown = {11, 0};        ///< cell without enough data
  HazardValue unknown_rovers = {0, 0};  ///< cell whose rover-sized patch leaves the grid
  HazardValue border = {250, 128};      ///< known cell next to an unknown one
  HazardValue step_obst = {0, 255};     ///< step hazard at or beyond obst-height
  HazardValue pitch_obst = {0, 255};    ///< pitch hazard at or beyond max-pitch
  HazardValue rough_obst = {0, 255};    ///< roughness hazard at saturation
  int min_allowed_goodness = 10;        ///< an arc crossing a cell below this is vetoed
  int min_fwd_threshold = 180;          ///< best forward vote below this: image rearward too
  int min_vote_goodness = 26;           ///< votes below this merge by minimum

  // Rover ------------------------------------------------------------------
  double rover_length = 1.04;  ///< [m]
  double rover_width = 0.84;   ///< [m] (and the configuration-space patch, see patch-extent)
  double obst_height = 0.20;   ///< [m] tallest traversable obstacle h (clearance)
  double wheel_radius = 0.10;  ///< [m] carried for the rover model; no hazard formula uses it
  double max_pitch = 25.0 * std::numbers::pi / 180.0;  ///< [rad] maximum allowed slope
  double step_length = 0.35;  ///< [m] distance driven per step (and the tight-curve horizon)

  /// Cells in x and y, computed from the bounds and the resolution.
  int xelts() const { return static_cast<int>(std::lround((xN - x0) / xstep)); }
  int yelts() const { return static_cast<int>(std::lround((yN - y0) / ystep)); }
  /// Half-size of the configuration-space patch in cells: the patch is the
  /// (2r+1)² cells a square of side rover-width (patch-extent width) or
  /// √(length² + width²) (footprint) centred on the cell overlaps.
  int patchRadiusX() const { return patchRadius(xstep); }
  int patchRadiusY() const { return patchRadius(ystep); }
  bool testEnabled(HazardTest t) const;

  template <class V>
  void visit(V& v) {
    v("max-curvature", max_curvature, "1/m", "largest |curvature| of an arc; > 0");
    v("num-forward-arcs", num_forward_arcs, "", "forward arcs spanning +-max-curvature; >= 1");
    v("num-backward-arcs", num_backward_arcs, "", "backward arcs spanning +-max-curvature; >= 0");
    v("point-turn-amount", point_turn_amount, "rad", "rotation of a point turn; in (0, pi]");
    v("tight-curve-fraction", tight_curve_fraction, "",
      "waypoint curves: broad (0, circle through the goal) .. tight (1, face the goal in one "
      "step); in [0, 1]");
    v("vote-index-variance", vote_index_variance, "index^2",
      "variance of the waypoint-vote Gaussian over arc index; > 0");
    v("waypoint-certainty", waypoint_certainty, "", "certainty of waypoint votes; in [0, 255]");
    v("x0", x0, "m", "grid bounds: cell edges at x0 + k*xstep (world frame)");
    v("y0", y0, "m", "grid bounds: cell edges at y0 + k*ystep (world frame)");
    v("xN", xN, "m", "grid bounds: xN - x0 is the grid extent in x; > x0");
    v("yN", yN, "m", "grid bounds: yN - y0 is the grid extent in y; > y0");
    v("xstep", xstep, "m/cell", "grid resolution in x; > 0, divides xN - x0");
    v("ystep", ystep, "m/cell", "grid resolution in y; > 0, divides yN - y0");
    v("plan-min-dist", plan_min_dist, "m", "arcs are evaluated from this distance; > 0");
    v("plan-max-dist", plan_max_dist, "m",
      "arcs are evaluated up to min(distance to goal, this); <= half the grid extent");
    v("max-idles", max_idles, "cycles", "a cell without new points this many cycles is zeroed");
    v("grid-dist-timeout", grid_dist_timeout, "m",
      "map data farther than this from the rover is thrown out; > 0");
    v("enabled-tests", enabled_tests, "",
      "traversability tests to run: step, rough, pitch, border");
    v("outliers-per-cell", outliers_per_cell, "cells",
      "outlier cells rejected from each patch plane fit; >= 0");
    v("eigen-ratio", eigen_ratio, "",
      "min ratio of the two smallest scatter eigenvalues for a valid plane; >= 1");
    v("min-cell-coverage", min_cell_coverage, "",
      "min fraction of the patch covered by range data in each of x and y; in [0, 1]");
    v("roughness-fraction", roughness_fraction, "",
      "roughness fraction f: no hazard while residual < f*h/3; goodness 255(1-min(1,f*r/h))");
    v("step-from-plane", step_from_plane, "",
      "step e = smaller of the patch's raw elevation range and its range above the patch "
      "plane (a slope is not a step); false: the raw range only");
    v("patch-extent", patch_extent, "",
      "configuration-space patch: width (a rover-width square, the seed's half-width growth) or "
      "footprint (the square holding the rover footprint at any heading: side "
      "sqrt(length^2 + width^2))");
    v("unknown", unknown, "", "(goodness, certainty) of a cell without enough data");
    v("unknown-rovers", unknown_rovers, "",
      "(goodness, certainty) of a cell whose rover-sized patch leaves the grid");
    v("border", border, "", "(goodness, certainty) of a known cell next to an unknown cell");
    v("step-obst", step_obst, "", "(goodness, certainty) of a step >= obst-height");
    v("pitch-obst", pitch_obst, "", "(goodness, certainty) of a slope >= max-pitch");
    v("rough-obst", rough_obst, "", "(goodness, certainty) of saturated roughness");
    v("min-allowed-goodness", min_allowed_goodness, "",
      "every cell along an arc must be at least this or the arc is vetoed; in [0, 255]");
    v("min-fwd-threshold", min_fwd_threshold, "",
      "best forward vote below this: image with the rear cameras too; in [0, 255]");
    v("min-vote-goodness", min_vote_goodness, "",
      "hazard or waypoint vote below this: merge by minimum; in [0, 255]");
    v("rover-length", rover_length, "m", "rover length; >= rover-width");
    v("rover-width", rover_width, "m", "rover width (configuration-space patch); > 0");
    v("obst-height", obst_height, "m", "tallest traversable obstacle (clearance h); > 0");
    v("wheel-radius", wheel_radius, "m",
      "wheel radius (rover model; not used by the hazard formulas); > 0");
    v("max-pitch", max_pitch, "rad", "maximum allowed slope (25 degrees); in (0, pi/2)");
    v("step-length", step_length, "m", "distance driven per step; > 0");
  }
  /// The first violated constraint, naming its key.
  ParamCheck validate() const;

 private:
  int patchRadius(double step) const {
    const double side = patch_extent == PatchExtent::kWidth
                            ? rover_width
                            : std::sqrt(rover_length * rover_length + rover_width * rover_width);
    return std::max(0, static_cast<int>(std::ceil(side / (2.0 * step) - 0.5 - 1e-9)));
  }
};

}  // namespace ftsim::nav
