// A top-down picture of a yard: hill-shaded relief tinted by the surface
// albedo, rock footprints outlined (rocks taller than the obstacle height
// thick and blue, like the seed's Figure 4), keep-out discs, a metre grid,
// the start pose (rover footprint and heading, yellow), the goal (its
// tolerance circle, white) and any number of paths, drawn in order (the CLI
// draws odometry red under the true path green, as Figure 4 does). North is
// up; one image pixel is 1/px-per-m metres.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ftsim/world/rover.h"
#include "ftsim/world/scene.h"

namespace ftsim::world {

struct MapPath {
  std::string name;          ///< legend text
  std::vector<Vec2> points;  ///< world x, y [m]
  cv::Scalar colour;         ///< BGR
  int number_every = 0;      ///< label every Nth point with its index (steps); 0 = none
};

struct MapOptions {
  double px_per_m = 50;       ///< image pixels per metre
  double obst_height = 0.20;  ///< [m] rocks taller are drawn red
  bool outline_rocks = true;
  double grid = 1.0;                           ///< [m] grid spacing; 0 = none
  std::optional<std::array<double, 3>> start;  ///< x [m], y [m], yaw [rad]
  std::optional<Vec2> goal;                    ///< [m]
  double goal_tolerance = 0.5;                 ///< [m]
  RoverParams rover;                           ///< footprint drawn at the start
  std::vector<MapPath> paths;
  std::string title;  ///< top-left caption
};

/// The map as an 8-bit BGR image.
cv::Mat drawMap(const Scene& scene, const MapOptions& options);

}  // namespace ftsim::world
