#include "ftsim/world/image_io.h"

#include <bit>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <vector>

#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"

namespace ftsim::world {

std::string encodePng(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw InputError("encodePng: expected an 8-bit image with 1 or 3 channels");
  std::vector<unsigned char> buf;
  if (!cv::imencode(".png", image, buf)) throw InputError("encodePng: PNG encoding failed");
  return std::string(buf.begin(), buf.end());
}

void writePng(const std::string& path, const cv::Mat& image) {
  writeFileAtomically(path, encodePng(image));
}

std::string encodePfm(const cv::Mat& image) {
  if (image.empty() || image.type() != CV_32FC1)
    throw InputError("encodePfm: expected a one-channel float image");
  std::string out = "Pf\n" + std::to_string(image.cols) + " " + std::to_string(image.rows) + "\n" +
                    (std::endian::native == std::endian::little ? "-1.0" : "1.0") + "\n";
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * sizeof(float);
  for (int y = image.rows - 1; y >= 0; --y)
    out.append(reinterpret_cast<const char*>(image.ptr<float>(y)), row_bytes);
  return out;
}

void writePfm(const std::string& path, const cv::Mat& image) {
  writeFileAtomically(path, encodePfm(image));
}

cv::Mat decodePfm(const std::string& bytes, const std::string& source) {
  std::istringstream in(bytes);
  std::string magic;
  int w = 0, h = 0;
  double scale = 0;
  in >> magic >> w >> h >> scale;
  if (!in || magic != "Pf" || w <= 0 || h <= 0 || scale == 0)
    throw InputError(source + ": not a grey PFM file (expected 'Pf', width, height, scale)");
  in.get();  // the single whitespace before the data
  const std::size_t offset = static_cast<std::size_t>(in.tellg());
  const std::size_t row_bytes = static_cast<std::size_t>(w) * sizeof(float);
  if (bytes.size() < offset + row_bytes * static_cast<std::size_t>(h))
    throw InputError(source + ": PFM data shorter than " + std::to_string(w) + " x " +
                     std::to_string(h) + " floats");
  const bool swap = (scale < 0) != (std::endian::native == std::endian::little);
  cv::Mat m(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y) {
    const char* src = bytes.data() + offset + row_bytes * static_cast<std::size_t>(h - 1 - y);
    std::memcpy(m.ptr<float>(y), src, row_bytes);
    if (swap)
      for (int x = 0; x < w; ++x) {
        std::uint32_t v;
        std::memcpy(&v, m.ptr<float>(y) + x, 4);
        v = __builtin_bswap32(v);
        std::memcpy(m.ptr<float>(y) + x, &v, 4);
      }
  }
  return m;
}

}  // namespace ftsim::world
