// Image files of the simulated world: 8-bit PNG (images, maps) and PFM (true
// range, float). Writes are atomic (ftsim/base/file_io.h); a failure throws
// ftsim::InputError naming the path.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace ftsim::world {

/// `image` (CV_8UC1 or CV_8UC3, BGR) as PNG bytes.
std::string encodePng(const cv::Mat& image);
void writePng(const std::string& path, const cv::Mat& image);

/// `image` (CV_32FC1) as a little-endian grey PFM ("Pf", scale −1, rows
/// bottom-up as the format stores them).
std::string encodePfm(const cv::Mat& image);
void writePfm(const std::string& path, const cv::Mat& image);
/// Reads a grey PFM written by encodePfm (either endianness). Throws InputError.
cv::Mat decodePfm(const std::string& bytes, const std::string& source);

}  // namespace ftsim::world
