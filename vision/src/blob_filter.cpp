// Blob filter (seed §2 step 6): connected regions of similar disparity that
// are too small are thrown out. Regions are 4-connected; two neighbours join
// when their fixed-point disparities differ by at most max_step.
//
// Labelling works on runs: each row is cut into runs of horizontally joined
// pixels, runs of consecutive rows are united (union–find, the smaller label
// becomes the root) where some vertically adjacent pair joins, and a region's
// size is the sum of its runs' lengths. The regions — and so the result —
// are those of pixel-wise 4-connectivity; only the bookkeeping is cheaper.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "ftsim/base/errors.h"
#include "ftsim/vision/stereo_stages.h"

namespace ftsim::vision {
namespace {

struct Run {
  int x0, x1;  // [x0, x1)
};

}  // namespace

BlobFilterStats blobFilter(cv::Mat& disparity, cv::Mat& status, int min_pixels, int max_step) {
  if (disparity.empty() || disparity.type() != CV_16SC1)
    throw InputError("blobFilter: expected a CV_16S fixed-point disparity image");
  if (!status.empty() && (status.type() != CV_8UC1 || status.size() != disparity.size()))
    throw InputError("blobFilter: status must be CV_8U of the disparity's size");
  BlobFilterStats stats;
  if (min_pixels <= 1) return stats;  // every region has at least one pixel
  const int w = disparity.cols, h = disparity.rows;

  // Runs of each row; row y owns runs [first[y], first[y + 1]).
  std::vector<Run> runs;
  std::vector<int> first(h + 1, 0);
  for (int y = 0; y < h; ++y) {
    first[y] = static_cast<int>(runs.size());
    const std::int16_t* d = disparity.ptr<std::int16_t>(y);
    int x = 0;
    while (x < w) {
      while (x < w && d[x] == kInvalidDisparity) ++x;
      if (x == w) break;
      const int x0 = x++;
      while (x < w && d[x] != kInvalidDisparity && std::abs(d[x] - d[x - 1]) <= max_step) ++x;
      runs.push_back({x0, x});
    }
  }
  first[h] = static_cast<int>(runs.size());

  std::vector<int> parent(runs.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  };
  for (int y = 1; y < h; ++y) {
    const std::int16_t* up = disparity.ptr<std::int16_t>(y - 1);
    const std::int16_t* d = disparity.ptr<std::int16_t>(y);
    int a = first[y - 1];
    const int a_end = first[y];
    for (int b = first[y]; b < first[y + 1] && a < a_end; ++b) {
      // Runs of the row above that overlap run b, in order.
      while (a < a_end && runs[a].x1 <= runs[b].x0) ++a;
      for (int i = a; i < a_end && runs[i].x0 < runs[b].x1; ++i) {
        const int lo = std::max(runs[i].x0, runs[b].x0), hi = std::min(runs[i].x1, runs[b].x1);
        int ra = find(i), rb = find(b);
        if (ra == rb) continue;
        for (int x = lo; x < hi; ++x) {
          if (std::abs(d[x] - up[x]) <= max_step) {
            parent[std::max(ra, rb)] = std::min(ra, rb);
            break;
          }
        }
      }
    }
  }
  // Parents only ever point to smaller labels: one ascending pass flattens.
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = parent[parent[i]];
  std::vector<int> size(runs.size(), 0);
  for (std::size_t i = 0; i < runs.size(); ++i) size[parent[i]] += runs[i].x1 - runs[i].x0;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (parent[i] == static_cast<int>(i) && size[i] < min_pixels) ++stats.removed_regions;
  for (int y = 0; y < h; ++y) {
    std::int16_t* d = disparity.ptr<std::int16_t>(y);
    std::uint8_t* s = status.empty() ? nullptr : status.ptr<std::uint8_t>(y);
    for (int i = first[y]; i < first[y + 1]; ++i) {
      if (size[parent[i]] >= min_pixels) continue;
      for (int x = runs[i].x0; x < runs[i].x1; ++x) {
        d[x] = kInvalidDisparity;
        if (s) s[x] = static_cast<std::uint8_t>(DisparityStatus::kBlob);
      }
      stats.removed_pixels += runs[i].x1 - runs[i].x0;
    }
  }
  return stats;
}

int blobMinPixels(cv::Size size, const StereoParams& p) {
  const double area = static_cast<double>(size.width) * size.height;
  const double from_percent = std::ceil(p.blob_min_percent / 100.0 * area);
  return std::max(p.blob_min_pixels, static_cast<int>(from_percent));
}

}  // namespace ftsim::vision
