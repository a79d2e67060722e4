// File encodings of stereo results, as bytes (write them with
// ftsim::writeFileAtomically):
//   * PFM (Middlebury 2014): little-endian float32 disparity [px], bottom row
//     first, +inf where there is none;
//   * 16-bit PNG: disparity × 16, 0 where there is none (a valid disparity
//     of exactly 0, which has no depth, also reads as 0);
//   * binary PLY: the point list with the grey value of each point's pixel;
//   * a picture: the left image beside its false-colour disparity.
// Pure functions; thread-safe.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace ftsim::vision {

/// PFM bytes of a fixed-point disparity (CV_16S, kInvalidDisparity = none).
std::string encodeDisparityPfm(const cv::Mat& disparity);

/// The PFM bytes read back: CV_32F disparity [px], +inf where none. Throws
/// ftsim::InputError for anything but a one-channel PFM.
cv::Mat decodeDisparityPfm(const std::string& bytes);

/// 16-bit PNG bytes of a fixed-point disparity.
std::string encodeDisparityPng(const cv::Mat& disparity);

/// Binary little-endian PLY of `points` [m] with one grey value each (`grey`
/// may be empty: then every point is white).
std::string encodePointsPly(const std::vector<cv::Point3f>& points,
                            const std::vector<unsigned char>& grey);

/// The picture: `left` (8-bit grey, the disparity's geometry) beside the
/// disparity coloured from blue (min_disparity) to red (max_disparity), black
/// where there is none; CV_8UC3.
cv::Mat disparityPicture(const cv::Mat& left, const cv::Mat& disparity, int min_disparity,
                         int max_disparity);

/// PNG bytes of an 8-bit image (one or three channels).
std::string encodePng(const cv::Mat& image);

}  // namespace ftsim::vision
