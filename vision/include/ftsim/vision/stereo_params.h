// Parameters of the JPL stereo pipeline (seed §2 steps 1–7): pyramid,
// rectification, DoG prefilter, SAD correlator, peak / left-right / blob
// filters, subpixel, triangulation. Defaults are the seed's (DoG, 7×7 window,
// L/R tolerance 1 px, no extra checks) with OpenCV StereoBM's usual
// companions (cap 31, speckle-like blob size 100 px, 1 px step) so the two
// can be compared like for like. The DoG boxes 1/5 scored best on the
// Middlebury scenes (JPL's code uses 1/9). Against StereoBM's bad-pixel rate
// the horizontal-gradient prefilter with max-cost 14 does better (README).
#pragma once

#include <array>

#include "ftsim/base/params.h"
#include "ftsim/vision/simd_level.h"

namespace ftsim::vision {

/// The prefilter in front of the correlator (seed §2 step 3).
enum class Prefilter {
  kDog,        ///< difference of box-approximated Gaussians, the seed's Laplacian approximation
  kXGradient,  ///< horizontal Sobel gradient (the prefilter of OpenCV StereoBM)
};
/// Config spellings: dog, x-gradient.
std::span<const EnumName<Prefilter>> enumNames(Prefilter);

struct StereoParams {
  int levels = 0;  ///< [count] pyramid levels, each a 2×2 box average halving the image; 0–8
  int ndisp = 64;  ///< [px] disparities searched at the output level; > 0 and < image width
  int min_disparity = 0;  ///< [px] smallest disparity searched at the output level; ≥ 0
  /// [m] nearest and farthest depth along the rectified camera axis to search.
  /// When both are > 0 they replace ndisp and min-disparity, converted through
  /// the rectified models at the output level (needs camera models).
  std::array<double, 2> depth_range = {0.0, 0.0};
  int window = 7;                         ///< [px] side of the square SAD window; odd, 3–31
  Prefilter prefilter = Prefilter::kDog;  ///< DoG (the seed's) or x-gradient
  int dog_inner = 1;  ///< [px] box side approximating the narrow Gaussian; odd, 1 = the pixel
  int dog_outer = 5;  ///< [px] box side approximating the wide Gaussian; odd, > dog-inner, ≤ 31
  int prefilter_cap = 31;   ///< [grey levels] prefilter responses are clamped to ±cap; 1–127
  bool peak_filter = true;  ///< reject minima at the ends of the search range and flat minima
  bool lr_check = true;     ///< left/right line-of-sight check with right-referenced winners
  int lr_tolerance = 1;     ///< [px] largest accepted |dL − dR(x − dL)|; ≥ 0
  /// [%] reject a minimum when a disparity at least 2 px away costs at most
  /// this much more (StereoBM's uniqueness ratio); 0 = off.
  int uniqueness = 0;
  /// [grey levels] reject a minimum whose SAD exceeds this times the window
  /// area (a poor match, e.g. an occlusion); 0 = off.
  int max_cost = 0;
  int blob_min_pixels = 100;  ///< [px] connected regions smaller than this vanish; 0 = off
  double blob_min_percent =
      0.0;                     ///< [%] of the image area, the same for regions; the larger applies
  double blob_max_step = 1.0;  ///< [px] 4-neighbours join a region when |Δd| ≤ this
  double cahvore_range = 1.0;  ///< [m] distance at which CAHVORE rays are sampled for rectification
  SimdLevel simd = SimdLevel::kAuto;  ///< vector instruction set (results are identical for all)

  template <class V>
  void visit(V& v) {
    v("levels", levels, "", "pyramid levels, each a 2x2 box average halving the image; 0-8");
    v("ndisp", ndisp, "px", "disparities searched at the output level; > 0 and < image width");
    v("min-disparity", min_disparity, "px", "smallest disparity searched; >= 0");
    v("depth-range", depth_range, "m",
      "nearest and farthest depth to search; when both > 0 they replace ndisp and "
      "min-disparity (needs camera models)");
    v("window", window, "px", "side of the square SAD window; odd, 3-31");
    v("prefilter", prefilter, "",
      "dog (the seed's Laplacian approximation) or x-gradient (horizontal Sobel, as StereoBM)");
    v("dog-inner", dog_inner, "px", "box side of the narrow Gaussian of the DoG; odd, 1 = none");
    v("dog-outer", dog_outer, "px", "box side of the wide Gaussian of the DoG; odd, > dog-inner");
    v("prefilter-cap", prefilter_cap, "", "prefilter responses are clamped to +-cap; 1-127");
    v("peak-filter", peak_filter, "", "reject minima at the search-range ends and flat minima");
    v("lr-check", lr_check, "", "left/right line-of-sight check");
    v("lr-tolerance", lr_tolerance, "px", "largest accepted |dL - dR(x - dL)|; >= 0");
    v("uniqueness", uniqueness, "%",
      "reject a minimum when a disparity >= 2 px away costs at most this much more; 0 = off");
    v("max-cost", max_cost, "",
      "reject a minimum whose SAD exceeds this times the window area; 0 = off");
    v("blob-min-pixels", blob_min_pixels, "px",
      "connected regions of similar disparity smaller than this vanish; 0 = off");
    v("blob-min-percent", blob_min_percent, "%",
      "the same as a percentage of the image area; the larger of the two applies");
    v("blob-max-step", blob_max_step, "px", "4-neighbours join a region when |dd| <= this");
    v("cahvore-range", cahvore_range, "m",
      "distance at which CAHVORE rays are sampled for rectification; > 0");
    v("simd", simd, "", "vector instruction set: auto, scalar, sse2, avx2, avx512");
  }

  ParamCheck validate() const;

  /// Whether the disparity range comes from depth-range.
  bool usesDepthRange() const { return depth_range[0] > 0 && depth_range[1] > 0; }
};

}  // namespace ftsim::vision
