// Text inputs of the world commands.
//
// Motion lists (`ftsim world drive`): one motion per line, `#` starts a
// comment, blank lines are skipped:
//   arc <curvature 1/m> <length m>   e.g. "arc 0.5 0.35" (length < 0: backward)
//   straight <length m>              same as "arc 0 <length>"
//   turn <angle deg>                 point turn, + counter-clockwise
//
// Pose paths (`ftsim world map --path`): CSV with a header row; a pair of
// columns `x,y` is one path, `true_x,true_y` and `odo_x,odo_y` (as `ftsim
// world drive --csv` writes) are the true and the odometry path.
//
// Malformed input throws ftsim::InputError naming the source and line.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "ftsim/world/rover.h"

namespace ftsim::world {

std::vector<Motion> parseMotions(std::string_view text, std::string_view source);

struct PosePath {
  std::string name;  ///< "path", "true" or "odometry"
  std::vector<Vec2> points;
};
std::vector<PosePath> parsePathCsv(std::string_view text, std::string_view source);

}  // namespace ftsim::world
