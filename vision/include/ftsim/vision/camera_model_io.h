// Reading and writing camera models in the JPL text format:
//
//   Dimensions = 1024 1024
//   C = 0.953083 0.737269 -1.83989
//   A = …   H = …   V = …   (CAHV)
//   O = …   R = …          (CAHVOR)
//   E = …                  (CAHVORE)
//   T = 1|2|3   P = L      (CAHVORE: perspective, fisheye, general with linearity L)
//
// mrcal's spelling of the CAHVORE type, `Model = CAHVORE3,0.4 = general`, is
// read too. Informational keys (`Model`, `Hs`, `Hc`, `Vs`, `Vc`, `Theta`, `S`, …,
// including their continuation lines of numbers) and `#` comments are accepted.
// Any problem — a missing required vector, a malformed number, an E without O
// and R — throws ftsim::InputError naming the file and line.
//
// Writing uses enough digits that read(write(m)) == m exactly, and replaces the
// file atomically (written beside it, then renamed): never half-written.
#pragma once

#include <string>
#include <string_view>

#include "ftsim/vision/camera_model.h"

namespace ftsim::vision {

/// Parses model text; `source` names it in error messages (a path, "stdin").
CameraModel parseCameraModel(std::string_view text, std::string_view source);

/// Reads a model file. Throws ftsim::InputError if unreadable or malformed.
CameraModel readCameraModel(const std::string& path);

/// The model in the JPL text format.
std::string formatCameraModel(const CameraModel& m);

/// Writes the model file atomically. Throws ftsim::InputError on failure.
void writeCameraModel(const std::string& path, const CameraModel& m);

}  // namespace ftsim::vision
