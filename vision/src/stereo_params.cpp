#include <string>

#include "ftsim/vision/stereo.h"

namespace ftsim::vision {
namespace {
constexpr EnumName<Prefilter> kPrefilterNames[] = {{Prefilter::kDog, "dog"},
                                                   {Prefilter::kXGradient, "x-gradient"}};
}  // namespace

std::span<const EnumName<Prefilter>> enumNames(Prefilter) { return kPrefilterNames; }

ParamCheck StereoParams::validate() const {
  const bool depth_off = depth_range[0] == 0 && depth_range[1] == 0;
  const std::string depth_text = paramText(depth_range[0]) + ", " + paramText(depth_range[1]);
  const long largest_sad = 2L * prefilter_cap * window * window;
  return firstError({
      checkRange("levels", levels, 0, 8),
      checkPositive("ndisp", ndisp),
      checkRange("min-disparity", min_disparity, 0, kMaxDisparity),
      checkThat(min_disparity + ndisp - 1 <= kMaxDisparity, "ndisp", ndisp,
                "min-disparity + ndisp - 1 <= " + std::to_string(kMaxDisparity)),
      checkThat(depth_off || (depth_range[0] > 0 && depth_range[1] > depth_range[0]), "depth-range",
                depth_text, "[0, 0] (off) or [near, far] with 0 < near < far"),
      checkThat(window >= 3 && window <= 31 && window % 2 == 1, "window", window,
                "an odd size in [3, 31]"),
      checkThat(dog_inner >= 1 && dog_inner % 2 == 1, "dog-inner", dog_inner, "an odd size >= 1"),
      checkThat(dog_outer > dog_inner && dog_outer <= 31 && dog_outer % 2 == 1, "dog-outer",
                dog_outer, "an odd size > dog-inner and <= 31"),
      checkRange("prefilter-cap", prefilter_cap, 1, 127),
      checkThat(largest_sad < 32767, "window", window,
                "2 * prefilter-cap * window^2 < 32767 (16-bit SAD sums)"),
      checkRange("lr-tolerance", lr_tolerance, 0, kMaxDisparity),
      checkRange("uniqueness", uniqueness, 0, 100),
      checkRange("max-cost", max_cost, 0, 2 * prefilter_cap),
      checkThat(blob_min_pixels >= 0, "blob-min-pixels", blob_min_pixels, "a value >= 0"),
      checkRange("blob-min-percent", blob_min_percent, 0.0, 100.0),
      checkRange("blob-max-step", blob_max_step, 0.0, static_cast<double>(kMaxDisparity)),
      checkPositive("cahvore-range", cahvore_range),
  });
}

}  // namespace ftsim::vision
