// The SAD correlator: band geometry, workspaces, the scalar reference, the
// dispatch to the SIMD kernels, and the per-pixel peak / left-right /
// subpixel logic shared by every level.
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "correlator_internal.h"
#include "ftsim/base/errors.h"

namespace ftsim::vision {
namespace detail {
namespace {

constexpr std::int16_t kMaxCost = 0x7FFF;

std::ptrdiff_t roundUp(std::ptrdiff_t n, std::ptrdiff_t m) { return (n + m - 1) / m * m; }

// The peak filter, left/right check and subpixel of one pixel; the single
// implementation behind RowFilter and filterWinners.
inline void filterPixel(int dl, int below, int at, int above, int dr, bool ambiguous, int dmin,
                        int dmax, const DisparityFilterOptions& o, std::int16_t& disparity,
                        std::uint8_t& status) {
  const bool at_end = dl == dmin || dl == dmax;
  disparity = kInvalidDisparity;
  if (o.peak_filter && at_end) {
    status = static_cast<std::uint8_t>(DisparityStatus::kRangeEnd);
    return;
  }
  if (o.lr_check && std::abs(dl - dr) > o.lr_tolerance) {
    status = static_cast<std::uint8_t>(DisparityStatus::kLeftRight);
    return;
  }
  int offset = 0;
  if (!at_end) {
    if (o.peak_filter && (below == at || above == at)) {
      status = static_cast<std::uint8_t>(DisparityStatus::kFlat);
      return;
    }
  }
  if (ambiguous) {
    status = static_cast<std::uint8_t>(DisparityStatus::kAmbiguous);
    return;
  }
  if (o.max_cost > 0 && at > o.max_cost) {
    status = static_cast<std::uint8_t>(DisparityStatus::kHighCost);
    return;
  }
  if (!at_end && below + above > 2 * at) offset = subpixelOffset(below, at, above);
  disparity = static_cast<std::int16_t>(dl * kDisparityScale + offset);
  status = static_cast<std::uint8_t>(DisparityStatus::kValid);
}

}  // namespace

KernelWorkspace::KernelWorkspace(const DisparitySearch& search, const CorrelationBand& band)
    : search_(search), nc_(band.x_end - band.x_begin) {
  constexpr int L = KernelArgs::kMaxLanes;
  const int r = search.window / 2;
  const int d = search.num_disparities;
  c_stride_ = roundUp(nc_, L) + L;
  v_stride_ = roundUp(c_stride_ + 2 * r, L) + L;
  v_ = AlignedI16(static_cast<std::size_t>(v_stride_) * d);
  c_ = AlignedI16(static_cast<std::size_t>(c_stride_) * d);
  lbest_ = AlignedI16(c_stride_);
  ld_ = AlignedI16(c_stride_);
  rbest_ = AlignedI16(c_stride_ + d + 2 * L);
  rd_ = AlignedI16(c_stride_ + d + 2 * L);
  if (search.uniqueness > 0) {
    threshold_ = AlignedI16(c_stride_);
    ambiguous_ = AlignedI16(c_stride_);
  }
}

KernelArgs KernelWorkspace::args(const cv::Mat& left, const cv::Mat& right) const {
  KernelArgs a;
  a.left = left.ptr<std::uint8_t>(0);
  a.right = right.ptr<std::uint8_t>(0);
  a.left_step = static_cast<std::ptrdiff_t>(left.step[0]);
  a.right_step = static_cast<std::ptrdiff_t>(right.step[0]);
  a.r = search_.window / 2;
  a.dmin = search_.min_disparity;
  a.dmax = search_.maxDisparity();
  a.nc = nc_;
  a.v = v_.get();
  a.v_stride = v_stride_;
  a.c = c_.get();
  a.c_stride = c_stride_;
  a.lbest = lbest_.get();
  a.ld = ld_.get();
  a.rbest = rbest_.get();
  a.rd = rd_.get();
  a.uniqueness = search_.uniqueness;
  a.threshold = threshold_.get();
  a.ambiguous = ambiguous_.get();
  return a;
}

void correlateRowsScalar(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  const int r = a.r, dmin = a.dmin, dmax = a.dmax, nd = dmax - dmin + 1, nc = a.nc;
  const int wv = nc + 2 * r;  // vertical sums for columns [x_begin − r, x_end + r)
  const int nr = nc + nd - 1;
  std::vector<int> vsum(static_cast<std::size_t>(nd) * wv);
  for (int y = y0; y < y1; ++y) {
    std::fill(a.lbest, a.lbest + nc, kMaxCost);
    std::fill(a.ld, a.ld + nc, static_cast<std::int16_t>(dmin));
    std::fill(a.rbest, a.rbest + nr, kMaxCost);
    std::fill(a.rd, a.rd + nr, static_cast<std::int16_t>(dmin));
    for (int d = dmin; d <= dmax; ++d) {
      int* v = &vsum[static_cast<std::size_t>(d - dmin) * wv];
      // Column j of the sums is image column dmax + j; the right image is
      // read d columns further left.
      auto lrow = [&](int yy) { return a.left + yy * a.left_step + dmax; };
      auto rrow = [&](int yy) { return a.right + yy * a.right_step + dmax - d; };
      if (y == y0) {
        std::fill(v, v + wv, 0);
        for (int yy = y - r; yy <= y + r; ++yy) {
          const std::uint8_t *l = lrow(yy), *rr = rrow(yy);
          for (int j = 0; j < wv; ++j) v[j] += std::abs(l[j] - rr[j]);
        }
      } else {
        const std::uint8_t *ln = lrow(y + r), *rn = rrow(y + r);
        const std::uint8_t *lo = lrow(y - r - 1), *ro = rrow(y - r - 1);
        for (int j = 0; j < wv; ++j) v[j] += std::abs(ln[j] - rn[j]) - std::abs(lo[j] - ro[j]);
      }
      std::int16_t* c = a.c + (d - dmin) * a.c_stride;
      int s = 0;
      for (int t = 0; t < 2 * r + 1; ++t) s += v[t];
      for (int k = 0; k < nc; ++k) {
        if (k > 0) s += v[k + 2 * r] - v[k - 1];
        c[k] = static_cast<std::int16_t>(s);
        if (s < a.lbest[k]) {
          a.lbest[k] = static_cast<std::int16_t>(s);
          a.ld[k] = static_cast<std::int16_t>(d);
        }
        const int q = k + dmax - d;
        if (s < a.rbest[q]) {
          a.rbest[q] = static_cast<std::int16_t>(s);
          a.rd[q] = static_cast<std::int16_t>(d);
        }
      }
    }
    if (a.uniqueness > 0) {
      for (int k = 0; k < nc; ++k) {
        const std::int16_t t = uniquenessThreshold(a.lbest[k], a.uniqueness);
        a.ambiguous[k] = 0;
        for (int d = dmin; d <= dmax; ++d)
          if (std::abs(d - a.ld[k]) >= 2 && a.c[(d - dmin) * a.c_stride + k] < t)
            a.ambiguous[k] = 1;
      }
    }
    sink.row(RowWinners{y, a.ld, a.lbest, a.c, a.c_stride, a.rd, a.rbest,
                        a.uniqueness > 0 ? a.ambiguous : nullptr});
  }
}

void correlateRows(const KernelArgs& args, SimdLevel level, int y0, int y1, RowSink& sink) {
  switch (level) {
    case SimdLevel::kScalar:
      return correlateRowsScalar(args, y0, y1, sink);
    case SimdLevel::kSse2:
      return correlateRowsSse2(args, y0, y1, sink);
    case SimdLevel::kAvx2:
      return correlateRowsAvx2(args, y0, y1, sink);
    case SimdLevel::kAvx512:
      return correlateRowsAvx512(args, y0, y1, sink);
    case SimdLevel::kAuto:
      break;
  }
  FTSIM_CHECK(false, "correlateRows needs a concrete SIMD level");
}

bool hasRightPadding(const cv::Mat& m, int pad) {
  cv::Size whole;
  cv::Point ofs;
  m.locateROI(whole, ofs);
  return whole.width - (ofs.x + m.cols) >= pad;
}

void RowFilter::apply(const RowWinners& w, std::int16_t* disparity, std::uint8_t* status,
                      StatusCounts& counts, unsigned char* scratch) const {
  // The vector versions clamp the winner into [dmin + 1, dmax − 1] to gather
  // its neighbours, which needs at least three disparities.
  if (dmax - dmin >= 2) {
    if (level == SimdLevel::kAvx512)
      return filterRowAvx512(w, *this, disparity, status, counts, scratch);
    if (level == SimdLevel::kAvx2)
      return filterRowAvx2(w, *this, disparity, status, counts, scratch);
  }
  applyScalar(w, disparity, status, counts);
}

void RowFilter::applyScalar(const RowWinners& w, std::int16_t* disparity, std::uint8_t* status,
                            StatusCounts& counts) const {
  for (int k = 0; k < nc; ++k) {
    const int dl = w.left_d[k];
    const int at = w.left_cost[k];
    const int below = dl > dmin ? w.costs[(dl - 1 - dmin) * w.cost_stride + k] : -1;
    const int above = dl < dmax ? w.costs[(dl + 1 - dmin) * w.cost_stride + k] : -1;
    const int dr = w.right_d[k + dmax - dl];
    const bool ambiguous = w.ambiguous && w.ambiguous[k] != 0;
    filterPixel(dl, below, at, above, dr, ambiguous, dmin, dmax, options, disparity[x_begin + k],
                status[x_begin + k]);
    ++counts[status[x_begin + k]];
  }
}

}  // namespace detail

std::string_view toString(DisparityStatus s) {
  switch (s) {
    case DisparityStatus::kValid:
      return "valid";
    case DisparityStatus::kOutsideBand:
      return "outside-band";
    case DisparityStatus::kRangeEnd:
      return "range-end";
    case DisparityStatus::kLeftRight:
      return "left-right";
    case DisparityStatus::kFlat:
      return "flat";
    case DisparityStatus::kBlob:
      return "blob";
    case DisparityStatus::kAmbiguous:
      return "ambiguous";
    case DisparityStatus::kHighCost:
      return "high-cost";
  }
  return "?";
}

CorrelationBand correlationBand(cv::Size size, const DisparitySearch& s) {
  const int r = s.window / 2;
  CorrelationBand b;
  b.x_begin = s.maxDisparity() + r;
  b.x_end = std::max(b.x_begin, size.width - r);
  b.y_begin = r;
  b.y_end = std::max(r, size.height - r);
  b.right_begin = b.x_begin - s.maxDisparity();
  b.right_end = b.x_end - s.min_disparity;
  return b;
}

int subpixelOffset(int below, int at, int above) {
  const int num = (below - above) * kDisparityScale;
  const int den = 2 * (below + above - 2 * at);
  FTSIM_CHECK(den > 0, "subpixelOffset needs a strict minimum");
  return (num >= 0 ? num + den / 2 : num - den / 2) / den;
}

namespace {

void checkSearch(cv::Size size, const DisparitySearch& s) {
  if (s.window < 1 || s.window % 2 == 0)
    throw InputError("correlator window " + std::to_string(s.window) +
                     " px: expected an odd size >= 1");
  if (s.min_disparity < 0 || s.num_disparities <= 0 || s.maxDisparity() > kMaxDisparity)
    throw InputError("disparity range [" + std::to_string(s.min_disparity) + ", " +
                     std::to_string(s.maxDisparity()) +
                     "] px: expected 0 <= min <= max <= " + std::to_string(kMaxDisparity));
  if (s.max_input < 0 || static_cast<long>(s.max_input) * s.window * s.window >= 32767)
    throw InputError("correlator input range 0-" + std::to_string(s.max_input) + " with a " +
                     std::to_string(s.window) +
                     " px window overflows 16-bit costs: expected max_input * window^2 < 32767");
  if (s.uniqueness < 0 || s.uniqueness > 100)
    throw InputError("uniqueness " + std::to_string(s.uniqueness) + " %: expected 0-100");
  if (correlationBand(size, s).empty())
    throw InputError("a " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                     " px image has no pixel where a " + std::to_string(s.window) +
                     " px window and disparities up to " + std::to_string(s.maxDisparity()) +
                     " px fit: expected maximum disparity + window < width and window <= height");
}

cv::Mat padded(const cv::Mat& m) {
  if (detail::hasRightPadding(m, kCorrelatorPadding)) return m;
  cv::Mat buf(m.rows, m.cols + kCorrelatorPadding, CV_8UC1, cv::Scalar(0));
  cv::Mat view = buf(cv::Rect(0, 0, m.cols, m.rows));
  m.copyTo(view);
  return view;
}

class WinnersSink : public detail::RowSink {
 public:
  WinnersSink(CorrelationWinners& out, int nc) : out_(out), nc_(nc) {}
  void row(const detail::RowWinners& w) override {
    const CorrelationBand& b = out_.band;
    const int dmin = out_.search.min_disparity, dmax = out_.search.maxDisparity();
    const int nd = dmax - dmin + 1;
    auto* ld = out_.left_disparity.ptr<std::int16_t>(w.y) + b.x_begin;
    auto* lc = out_.left_cost.ptr<std::int16_t>(w.y) + b.x_begin;
    auto* lb = out_.left_cost_below.ptr<std::int16_t>(w.y) + b.x_begin;
    auto* la = out_.left_cost_above.ptr<std::int16_t>(w.y) + b.x_begin;
    for (int k = 0; k < nc_; ++k) {
      const int d = w.left_d[k];
      ld[k] = w.left_d[k];
      lc[k] = w.left_cost[k];
      lb[k] =
          d > dmin ? w.costs[(d - 1 - dmin) * w.cost_stride + k] : CorrelationWinners::kNoWinner;
      la[k] =
          d < dmax ? w.costs[(d + 1 - dmin) * w.cost_stride + k] : CorrelationWinners::kNoWinner;
    }
    auto* am = out_.ambiguous.ptr<std::int16_t>(w.y) + b.x_begin;
    for (int k = 0; k < nc_; ++k) am[k] = w.ambiguous && w.ambiguous[k] ? 1 : 0;
    auto* rd = out_.right_disparity.ptr<std::int16_t>(w.y) + b.right_begin;
    auto* rc = out_.right_cost.ptr<std::int16_t>(w.y) + b.right_begin;
    for (int q = 0; q < b.right_end - b.right_begin; ++q) {
      rd[q] = w.right_d[q];
      rc[q] = w.right_cost[q];
    }
    if (!out_.costs.empty()) {
      for (int k = 0; k < nc_; ++k) {
        auto* dst = out_.costs.ptr<std::int16_t>(w.y - b.y_begin, k);
        for (int i = 0; i < nd; ++i) dst[i] = w.costs[i * w.cost_stride + k];
      }
    }
  }

 private:
  CorrelationWinners& out_;
  int nc_;
};

}  // namespace

CorrelationWinners correlate(const cv::Mat& left, const cv::Mat& right,
                             const DisparitySearch& search, SimdLevel simd, bool with_costs) {
  if (left.empty() || right.empty()) throw InputError("correlate: empty image");
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1)
    throw InputError("correlate: expected 8-bit one-channel images");
  if (left.size() != right.size()) throw InputError("correlate: images differ in size");
  checkSearch(left.size(), search);
  for (const cv::Mat* m : {&left, &right}) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(*m, &lo, &hi);
    if (hi > search.max_input)
      throw InputError("correlate: pixel value " + std::to_string(static_cast<int>(hi)) +
                       " above max_input " + std::to_string(search.max_input));
  }
  const SimdLevel level = resolveSimdLevel(simd);
  CorrelationWinners out;
  out.search = search;
  out.band = correlationBand(left.size(), search);
  const auto none = cv::Scalar(CorrelationWinners::kNoWinner);
  for (cv::Mat* m : {&out.left_disparity, &out.left_cost, &out.left_cost_below,
                     &out.left_cost_above, &out.right_disparity, &out.right_cost})
    *m = cv::Mat(left.size(), CV_16SC1, none);
  out.ambiguous = cv::Mat(left.size(), CV_16SC1, cv::Scalar(0));
  const CorrelationBand& b = out.band;
  const int nc = b.x_end - b.x_begin;
  if (with_costs) {
    const int sizes[] = {b.y_end - b.y_begin, nc, search.num_disparities};
    out.costs = cv::Mat(3, sizes, CV_16SC1, cv::Scalar(0));
  }
  const cv::Mat l = level == SimdLevel::kScalar ? left : padded(left);
  const cv::Mat r = level == SimdLevel::kScalar ? right : padded(right);
  const detail::KernelWorkspace ws(search, b);
  WinnersSink sink(out, nc);
  detail::correlateRows(ws.args(l, r), level, b.y_begin, b.y_end, sink);
  return out;
}

void filterWinners(const CorrelationWinners& w, const DisparityFilterOptions& options,
                   cv::Mat& disparity, cv::Mat& status) {
  const cv::Size size = w.left_disparity.size();
  disparity = cv::Mat(size, CV_16SC1, cv::Scalar(kInvalidDisparity));
  status = cv::Mat(size, CV_8UC1, cv::Scalar(static_cast<int>(DisparityStatus::kOutsideBand)));
  const int dmin = w.search.min_disparity, dmax = w.search.maxDisparity();
  for (int y = w.band.y_begin; y < w.band.y_end; ++y) {
    for (int x = w.band.x_begin; x < w.band.x_end; ++x) {
      const int dl = w.left_disparity.at<std::int16_t>(y, x);
      detail::filterPixel(
          dl, w.left_cost_below.at<std::int16_t>(y, x), w.left_cost.at<std::int16_t>(y, x),
          w.left_cost_above.at<std::int16_t>(y, x), w.right_disparity.at<std::int16_t>(y, x - dl),
          w.ambiguous.at<std::int16_t>(y, x) != 0, dmin, dmax, options,
          disparity.at<std::int16_t>(y, x), status.at<std::uint8_t>(y, x));
    }
  }
}

}  // namespace ftsim::vision
