// Pyramid reduction (seed §2 step 1), DoG prefilter (step 3) and the
// correlator's 8-bit input (pre-processing). Plain integer loops, written once
// and compiled per instruction set by target-attributed wrappers so the
// compiler vectorises them for the CPU chosen at run time; the integer
// results are the same for every level.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/vision/stereo_stages.h"

namespace ftsim::vision {
namespace {

// --- Pyramid -------------------------------------------------------------------

[[gnu::always_inline]] inline void pyramidBody(const cv::Mat& in, cv::Mat& out) {
  const int w = out.cols;
  for (int y = 0; y < out.rows; ++y) {
    const std::uint8_t* a = in.ptr<std::uint8_t>(2 * y);
    const std::uint8_t* b = in.ptr<std::uint8_t>(2 * y + 1);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x)
      o[x] =
          static_cast<std::uint8_t>((a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1] + 2) >> 2);
  }
}

void pyramidScalar(const cv::Mat& in, cv::Mat& out) { pyramidBody(in, out); }
#if defined(__x86_64__)
__attribute__((target("avx2"))) void pyramidAvx2(const cv::Mat& in, cv::Mat& out) {
  pyramidBody(in, out);
}
__attribute__((target("avx512f,avx512bw"))) void pyramidAvx512(const cv::Mat& in, cv::Mat& out) {
  pyramidBody(in, out);
}
#endif

// --- DoG -------------------------------------------------------------------------

struct DogGeometry {
  int ri = 0, ro = 0;    // half sides
  int na = 1, nb = 1;    // box areas
  std::int32_t mul = 0;  // ≈ 2^kShift / (na · nb)
  static constexpr int kShift = 22;
};

// Response = (Si·nb − So·na) / (na·nb) ≈ mean_inner − mean_outer, computed as a
// multiply by a fixed-point reciprocal and an arithmetic shift with rounding.
// |Si·nb − So·na| ≤ 255·na·nb, so the product stays below 2^31.
[[gnu::always_inline]] inline void dogBody(const cv::Mat& img, const DogGeometry& g, cv::Mat& out) {
  const int w = img.cols, h = img.rows, ri = g.ri, ro = g.ro;
  // Column sums, padded by ro on both sides for the horizontal boxes.
  std::vector<std::int32_t> ca(w + 2 * ro), cb(w + 2 * ro), sa(w), sb(w);
  std::int32_t* col_a = ca.data() + ro;
  std::int32_t* col_b = cb.data() + ro;
  auto row = [&](int y) { return img.ptr<std::uint8_t>(std::clamp(y, 0, h - 1)); };
  for (int y = 0; y < h; ++y) {
    if (y == 0) {
      std::fill(ca.begin(), ca.end(), 0);
      std::fill(cb.begin(), cb.end(), 0);
      for (int i = -ro; i <= ro; ++i) {
        const std::uint8_t* p = row(i);
        for (int x = 0; x < w; ++x) col_b[x] += p[x];
      }
      for (int i = -ri; i <= ri; ++i) {
        const std::uint8_t* p = row(i);
        for (int x = 0; x < w; ++x) col_a[x] += p[x];
      }
    } else {
      const std::uint8_t *ai = row(y + ri), *ao = row(y - ri - 1);
      const std::uint8_t *bi = row(y + ro), *bo = row(y - ro - 1);
      for (int x = 0; x < w; ++x) {
        col_a[x] += ai[x] - ao[x];
        col_b[x] += bi[x] - bo[x];
      }
    }
    for (int t = 1; t <= ro; ++t) {  // replicate the border columns
      col_a[-t] = col_a[0];
      col_b[-t] = col_b[0];
      col_a[w - 1 + t] = col_a[w - 1];
      col_b[w - 1 + t] = col_b[w - 1];
    }
    std::fill(sa.begin(), sa.end(), 0);
    std::fill(sb.begin(), sb.end(), 0);
    for (int t = -ri; t <= ri; ++t) {
      const std::int32_t* c = col_a + t;
      for (int x = 0; x < w; ++x) sa[x] += c[x];
    }
    for (int t = -ro; t <= ro; ++t) {
      const std::int32_t* c = col_b + t;
      for (int x = 0; x < w; ++x) sb[x] += c[x];
    }
    std::int16_t* o = out.ptr<std::int16_t>(y);
    const std::int32_t round = 1 << (DogGeometry::kShift - 1);
    for (int x = 0; x < w; ++x) {
      const std::int32_t diff = sa[x] * g.nb - sb[x] * g.na;
      o[x] = static_cast<std::int16_t>((diff * g.mul + round) >> DogGeometry::kShift);
    }
  }
}

void dogScalar(const cv::Mat& img, const DogGeometry& g, cv::Mat& out) { dogBody(img, g, out); }
#if defined(__x86_64__)
__attribute__((target("avx2"))) void dogAvx2(const cv::Mat& img, const DogGeometry& g,
                                             cv::Mat& out) {
  dogBody(img, g, out);
}
__attribute__((target("avx512f,avx512bw"))) void dogAvx512(const cv::Mat& img, const DogGeometry& g,
                                                           cv::Mat& out) {
  dogBody(img, g, out);
}
#endif

// --- x-gradient ----------------------------------------------------------------

[[gnu::always_inline]] inline void xGradientBody(const cv::Mat& img, cv::Mat& out) {
  const int w = img.cols, h = img.rows;
  std::vector<std::int16_t> col(w + 2);  // [1 2 1] column sums, one replicated column each side
  std::int16_t* v = col.data() + 1;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* a = img.ptr<std::uint8_t>(std::max(y - 1, 0));
    const std::uint8_t* b = img.ptr<std::uint8_t>(y);
    const std::uint8_t* c = img.ptr<std::uint8_t>(std::min(y + 1, h - 1));
    for (int x = 0; x < w; ++x) v[x] = static_cast<std::int16_t>(a[x] + 2 * b[x] + c[x]);
    v[-1] = v[0];
    v[w] = v[w - 1];
    std::int16_t* o = out.ptr<std::int16_t>(y);
    for (int x = 0; x < w; ++x) o[x] = static_cast<std::int16_t>(v[x + 1] - v[x - 1]);
  }
}

void xGradientScalar(const cv::Mat& img, cv::Mat& out) { xGradientBody(img, out); }
#if defined(__x86_64__)
__attribute__((target("avx2"))) void xGradientAvx2(const cv::Mat& img, cv::Mat& out) {
  xGradientBody(img, out);
}
__attribute__((target("avx512f,avx512bw"))) void xGradientAvx512(const cv::Mat& img, cv::Mat& out) {
  xGradientBody(img, out);
}
#endif

// --- Pre-processing ----------------------------------------------------------------

[[gnu::always_inline]] inline void clampBody(const cv::Mat& in, int cap, cv::Mat& out) {
  const int w = in.cols;
  const std::int16_t lo = static_cast<std::int16_t>(-cap), hi = static_cast<std::int16_t>(cap);
  for (int y = 0; y < in.rows; ++y) {
    const std::int16_t* s = in.ptr<std::int16_t>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const std::int16_t v = s[x] < lo ? lo : (s[x] > hi ? hi : s[x]);
      o[x] = static_cast<std::uint8_t>(v + hi);
    }
    for (int x = w; x < w + kCorrelatorPadding; ++x) o[x] = 0;
  }
}

void clampScalar(const cv::Mat& in, int cap, cv::Mat& out) { clampBody(in, cap, out); }
#if defined(__x86_64__)
__attribute__((target("avx2"))) void clampAvx2(const cv::Mat& in, int cap, cv::Mat& out) {
  clampBody(in, cap, out);
}
__attribute__((target("avx512f,avx512bw"))) void clampAvx512(const cv::Mat& in, int cap,
                                                             cv::Mat& out) {
  clampBody(in, cap, out);
}
#endif

void checkGrey(const cv::Mat& m, const char* what) {
  if (m.empty()) throw InputError(std::string(what) + ": empty image");
  if (m.type() != CV_8UC1)
    throw InputError(std::string(what) + ": expected an 8-bit one-channel image");
}

}  // namespace

cv::Mat pyramidDown(const cv::Mat& image, SimdLevel simd) {
  checkGrey(image, "pyramidDown");
  if (image.cols < 2 || image.rows < 2)
    throw InputError("pyramidDown: a " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) + " image is too small to halve");
  cv::Mat out(image.rows / 2, image.cols / 2, CV_8UC1);
  switch (resolveSimdLevel(simd)) {
#if defined(__x86_64__)
    case SimdLevel::kAvx512:
      pyramidAvx512(image, out);
      break;
    case SimdLevel::kAvx2:
      pyramidAvx2(image, out);
      break;
#endif
    default:
      pyramidScalar(image, out);
  }
  return out;
}

cv::Mat dogFilter(const cv::Mat& image, int inner, int outer, SimdLevel simd) {
  checkGrey(image, "dogFilter");
  if (inner < 1 || inner % 2 == 0 || outer <= inner || outer % 2 == 0 || outer > 31)
    throw InputError("dogFilter: boxes " + std::to_string(inner) + " and " + std::to_string(outer) +
                     " px: expected odd sides, inner < outer <= 31");
  DogGeometry g;
  g.ri = inner / 2;
  g.ro = outer / 2;
  g.na = inner * inner;
  g.nb = outer * outer;
  const long area = static_cast<long>(g.na) * g.nb;
  g.mul = static_cast<std::int32_t>(((1L << DogGeometry::kShift) + area / 2) / area);
  FTSIM_CHECK(g.mul > 0, "DoG reciprocal underflow");
  cv::Mat out(image.size(), CV_16SC1);
  switch (resolveSimdLevel(simd)) {
#if defined(__x86_64__)
    case SimdLevel::kAvx512:
      dogAvx512(image, g, out);
      break;
    case SimdLevel::kAvx2:
      dogAvx2(image, g, out);
      break;
#endif
    default:
      dogScalar(image, g, out);
  }
  return out;
}

cv::Mat xGradientFilter(const cv::Mat& image, SimdLevel simd) {
  checkGrey(image, "xGradientFilter");
  cv::Mat out(image.size(), CV_16SC1);
  switch (resolveSimdLevel(simd)) {
#if defined(__x86_64__)
    case SimdLevel::kAvx512:
      xGradientAvx512(image, out);
      break;
    case SimdLevel::kAvx2:
      xGradientAvx2(image, out);
      break;
#endif
    default:
      xGradientScalar(image, out);
  }
  return out;
}

cv::Mat correlatorInput(const cv::Mat& response, int cap, SimdLevel simd) {
  if (response.empty() || response.type() != CV_16SC1)
    throw InputError("correlatorInput: expected a CV_16S prefilter response");
  if (cap < 1 || cap > 127)
    throw InputError("correlatorInput: cap " + std::to_string(cap) + ": expected 1-127");
  cv::Mat buf(response.rows, response.cols + kCorrelatorPadding, CV_8UC1);
  switch (resolveSimdLevel(simd)) {
#if defined(__x86_64__)
    case SimdLevel::kAvx512:
      clampAvx512(response, cap, buf);
      break;
    case SimdLevel::kAvx2:
      clampAvx2(response, cap, buf);
      break;
#endif
    default:
      clampScalar(response, cap, buf);
  }
  return buf(cv::Rect(0, 0, response.cols, response.rows));
}

}  // namespace ftsim::vision
