// Small hand-built yards for the world tests (kept tiny: the suite also runs
// under ASan).
#pragma once

#include <cmath>
#include <numbers>

#include "ftsim/world/scene.h"

namespace ftsim::world::testing {

inline constexpr double kDeg = std::numbers::pi / 180;

/// A rock-free, relief-free yard: a plane of slope `slope_deg` rising towards
/// `azimuth_deg`, with a texture-free soil when `plain` is set.
inline YardParams flatYard(double size = 6.0, double slope_deg = 0, double azimuth_deg = 0,
                           bool plain = false) {
  YardParams p;
  p.terrain.width = p.terrain.length = size;
  p.terrain.undulation_amplitude = 0;
  p.terrain.slope_deg = slope_deg;
  p.terrain.slope_azimuth_deg = azimuth_deg;
  p.rocks.abundance = 0;
  if (plain) {
    p.albedo.contrast = 0;
    p.albedo.detail_contrast = 0;
  }
  return p;
}

/// A small rocky yard with relief.
inline YardParams rockyYard(double size = 3.0, double k = 0.3) {
  YardParams p;
  p.terrain.width = p.terrain.length = size;
  p.rocks.abundance = k;
  p.rocks.max_diameter = 0.8;
  return p;
}

/// A round rock of diameter d and height h centred at (x, y).
inline Rock roundRock(double x, double y, double d, double h) {
  Rock r;
  r.x = x;
  r.y = y;
  r.diameter = d;
  r.semi_major = r.semi_minor = d / 2;
  r.height = h;
  r.albedo = 0.12;
  return r;
}

}  // namespace ftsim::world::testing
