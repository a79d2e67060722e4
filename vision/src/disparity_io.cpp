#include "ftsim/vision/disparity_io.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/vision/stereo.h"

namespace ftsim::vision {
namespace {

void checkDisparity(const cv::Mat& d) {
  FTSIM_CHECK(!d.empty() && d.type() == CV_16SC1, "expected a CV_16S fixed-point disparity");
}

void appendLe(std::string& out, const void* p, std::size_t n) {
  // x86-64 and every platform ftsim builds on are little-endian.
  static_assert(std::endian::native == std::endian::little, "little-endian host expected");
  out.append(static_cast<const char*>(p), n);
}

}  // namespace

std::string encodeDisparityPfm(const cv::Mat& disparity) {
  checkDisparity(disparity);
  std::string out =
      "Pf\n" + std::to_string(disparity.cols) + " " + std::to_string(disparity.rows) + "\n-1.0\n";
  std::vector<float> row(disparity.cols);
  for (int y = disparity.rows - 1; y >= 0; --y) {
    const std::int16_t* d = disparity.ptr<std::int16_t>(y);
    for (int x = 0; x < disparity.cols; ++x)
      row[x] = d[x] == kInvalidDisparity ? std::numeric_limits<float>::infinity()
                                         : static_cast<float>(d[x]) / kDisparityScale;
    appendLe(out, row.data(), row.size() * sizeof(float));
  }
  return out;
}

cv::Mat decodeDisparityPfm(const std::string& bytes) {
  std::istringstream in(bytes);
  std::string magic;
  int w = 0, h = 0;
  double scale = 0;
  if (!(in >> magic >> w >> h >> scale) || magic != "Pf" || w <= 0 || h <= 0 || scale >= 0)
    throw InputError("PFM: expected a little-endian one-channel 'Pf' header");
  in.get();  // the single whitespace after the scale
  const std::size_t offset = static_cast<std::size_t>(in.tellg());
  const std::size_t need = static_cast<std::size_t>(w) * h * sizeof(float);
  if (bytes.size() < offset + need) throw InputError("PFM: truncated pixel data");
  cv::Mat out(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y)
    std::memcpy(out.ptr<float>(h - 1 - y), bytes.data() + offset + y * w * sizeof(float),
                w * sizeof(float));
  return out;
}

std::string encodeDisparityPng(const cv::Mat& disparity) {
  checkDisparity(disparity);
  cv::Mat u16(disparity.size(), CV_16UC1);
  for (int y = 0; y < disparity.rows; ++y) {
    const std::int16_t* d = disparity.ptr<std::int16_t>(y);
    std::uint16_t* o = u16.ptr<std::uint16_t>(y);
    for (int x = 0; x < disparity.cols; ++x)
      o[x] = d[x] == kInvalidDisparity || d[x] < 0 ? 0 : static_cast<std::uint16_t>(d[x]);
  }
  return encodePng(u16);
}

std::string encodePointsPly(const std::vector<cv::Point3f>& points,
                            const std::vector<unsigned char>& grey) {
  FTSIM_CHECK(grey.empty() || grey.size() == points.size(), "one grey value per point");
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment ftsim stereo points [m]\n"
      "element vertex " +
      std::to_string(points.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  out.reserve(out.size() + points.size() * 15);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const float xyz[3] = {points[i].x, points[i].y, points[i].z};
    appendLe(out, xyz, sizeof xyz);
    const unsigned char g = grey.empty() ? 255 : grey[i];
    const unsigned char rgb[3] = {g, g, g};
    appendLe(out, rgb, sizeof rgb);
  }
  return out;
}

cv::Mat disparityPicture(const cv::Mat& left, const cv::Mat& disparity, int min_disparity,
                         int max_disparity) {
  checkDisparity(disparity);
  FTSIM_CHECK(left.type() == CV_8UC1 && left.size() == disparity.size(),
              "picture needs the 8-bit left image of the disparity's size");
  const double lo = min_disparity * kDisparityScale;
  const double span = std::max(1, max_disparity - min_disparity) * kDisparityScale;
  cv::Mat level(disparity.size(), CV_8UC1);
  for (int y = 0; y < disparity.rows; ++y) {
    const std::int16_t* d = disparity.ptr<std::int16_t>(y);
    std::uint8_t* o = level.ptr<std::uint8_t>(y);
    for (int x = 0; x < disparity.cols; ++x)
      o[x] = d[x] == kInvalidDisparity
                 ? 0
                 : static_cast<std::uint8_t>(std::clamp((d[x] - lo) / span * 255.0, 0.0, 255.0));
  }
  cv::Mat colour;
  cv::applyColorMap(level, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar(0, 0, 0), disparity == kInvalidDisparity);
  cv::Mat grey3, out;
  cv::cvtColor(left, grey3, cv::COLOR_GRAY2BGR);
  cv::hconcat(grey3, colour, out);
  return out;
}

std::string encodePng(const cv::Mat& image) {
  std::vector<unsigned char> buf;
  if (!cv::imencode(".png", image, buf)) throw InputError("PNG encoding failed");
  return std::string(buf.begin(), buf.end());
}

}  // namespace ftsim::vision
