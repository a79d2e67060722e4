// The two navigation jobs the master hands out, with their canonical
// encodings. Workers are stateless: everything a job needs travels in its
// body, and everything the master keeps comes back in the result.
//
//   StereoJob   images, raw camera models (rover frame), stereo params
//            →  StereoJobResult: disparity, range points, work counts
//   GestaltJob  map state, new points, pose estimate, goal, GESTALT params
//            →  GestaltJobResult: new map state, votes, chosen arc, work counts
//
// A result's encoding is canonical — the same job gives the same bytes on
// the same ISA — and is what the master digests and votes on, so it carries
// no host times. Decoders never trust a length (see codec.h) and throw
// DecodeError; the executors validate decoded parameters before running.
//
// Value types; encode/decode are pure functions. The executors keep the
// stereo pipeline of each parameter set (persistent_state.h) and are
// thread-safe.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "ftsim/coproc/codec.h"
#include "ftsim/nav/gestalt.h"
#include "ftsim/vision/stereo.h"

namespace ftsim::coproc {

struct StereoJob {
  vision::StereoParams params;
  cv::Mat left, right;                         ///< CV_8UC1, same size
  std::optional<vision::StereoModels> models;  ///< raw models in the rover frame
};

struct StereoJobResult {
  cv::Mat disparity;        ///< CV_16S fixed point, vision::kInvalidDisparity where none
  int level = 0;            ///< pyramid level of the output
  int min_disparity = 0;    ///< [px]
  int num_disparities = 0;  ///< [px]
  std::optional<vision::StereoModels> rectified;  ///< output-level rectified models
  std::vector<Eigen::Vector3f> points;            ///< rover frame [m]
  std::vector<std::uint32_t> pixels;              ///< row-major output pixel index of each point
  vision::StereoFilterCounts filters;
  vision::StereoWorkCounts work;
};

struct GestaltJob {
  nav::GestaltParams params;
  nav::MapState map;
  std::vector<Eigen::Vector3f> points;  ///< rover frame of `estimate` [m]
  vision::Pose estimate;
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
};

/// Everything deterministic of a GESTALT step (nav::GestaltOutput without host times).
using GestaltJobResult = nav::GestaltOutput;

Bytes encode(const StereoJob& job);
StereoJob decodeStereoJob(std::span<const std::uint8_t> body);
Bytes encode(const StereoJobResult& result);
StereoJobResult decodeStereoResult(std::span<const std::uint8_t> body);

Bytes encode(const GestaltJob& job);
GestaltJob decodeGestaltJob(std::span<const std::uint8_t> body);
Bytes encodeGestaltResult(const nav::GestaltOutput& result);
nav::GestaltOutput decodeGestaltResult(std::span<const std::uint8_t> body);
/// The canonical encoding of a map (as it travels inside jobs and results).
Bytes encodeMap(const nav::MapState& map);

/// The executors (used by executeJob and by the master for its own runs).
/// They throw DecodeError for a malformed body and ftsim::InputError /
/// ConfigError for one that decodes but is not a valid job. `probes` see the
/// stage boundaries of the stereo pipeline / of gestaltStep.
Bytes runStereoJob(std::span<const std::uint8_t> body,
                   const StageProbes& probes = StageProbes::none());
Bytes runGestaltJob(std::span<const std::uint8_t> body,
                    const StageProbes& probes = StageProbes::none());

}  // namespace ftsim::coproc
