// A simulated Mars yard: terrain relief, a Golombek & Rapp rock field merged
// into the heightfield, and a world-fixed surface albedo — everything the
// renderer draws and the rover drives on, with the ground truth (the rock
// list) that experiments score against.
//
// Rock model (Golombek & Rapp 1997, "Size-frequency distributions of rocks on
// Mars and Earth analog sites", JGR 102(E2)): the cumulative fractional area
// covered by rocks of diameter ≥ D is F_k(D) = k·exp(−q(k)·D) with
// q(k) = 1.79 + 0.152/k [1/m], for rock abundance k (valid ≈ 0.02–0.4).
// Diameters from `min-diameter` to `max-diameter` are split into bins of
// `bin-width`; a bin [D_lo, D_hi) gets N = A·(F(D_lo) − F(D_hi)) / (π·E[D²]/4)
// rocks (stochastically rounded, D uniform in the bin), A being the yard area
// outside the keep-out discs. A rock is a half-ellipsoid whose footprint is
// an ellipse of area π·D²/4 (axis ratio uniform in [axis-ratio-min, 1],
// random orientation) and whose height above the ground at its centre is
// D·(height-ratio + height-ratio-spread·N(0, 1)), clamped to [0.2, 0.9]·D.
// Rocks are merged into the heightfield by taking the maximum; a rock whose
// footprint would touch a keep-out disc is placed elsewhere.
//
// Named sites are presets (`sitePreset`), restated in configs/sites/*.yaml.
//
// A Scene is immutable once generated; all accessors are const and
// thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/world/terrain.h"

namespace ftsim::world {

/// q(k) = 1.79 + 0.152/k [1/m] of the Golombek & Rapp model.
double golombekQ(double k);
/// F_k(D) = k·exp(−q(k)·D): fraction of the area covered by rocks of diameter ≥ D [m].
double golombekArea(double k, double diameter);

struct TerrainParams {
  double width = 20.0;                  ///< [m] yard extent along x (east), > 0
  double length = 20.0;                 ///< [m] yard extent along y (north), > 0
  double cell = 0.01;                   ///< [m/cell] heightfield spacing
  double undulation_amplitude = 0.06;   ///< [m] amplitude of the longest relief octave
  double undulation_wavelength = 4.0;   ///< [m] wavelength of the longest relief octave
  int undulation_octaves = 8;           ///< relief octaves, each half the wavelength
  double undulation_persistence = 0.5;  ///< amplitude ratio of successive octaves
  double slope_deg = 0.0;               ///< [deg] regional slope
  double slope_azimuth_deg = 0.0;       ///< [deg] uphill direction, counter-clockwise from east
  double edge_taper = 0.5;  ///< [m] relief fades into the regional plane this close to the edge

  template <class V>
  void visit(V& v) {
    v("width", width, "m", "yard extent along x (east)");
    v("length", length, "m", "yard extent along y (north)");
    v("cell", cell, "m/cell", "heightfield sample spacing");
    v("undulation-amplitude", undulation_amplitude, "m",
      "amplitude of the longest-wavelength relief octave");
    v("undulation-wavelength", undulation_wavelength, "m", "wavelength of the longest octave");
    v("undulation-octaves", undulation_octaves, "", "relief octaves, each half the wavelength");
    v("undulation-persistence", undulation_persistence, "",
      "amplitude ratio of successive octaves (fractal roughness)");
    v("slope-deg", slope_deg, "deg", "regional slope of the yard");
    v("slope-azimuth-deg", slope_azimuth_deg, "deg",
      "uphill direction, counter-clockwise from east");
    v("edge-taper", edge_taper, "m",
      "the relief fades into the regional plane within this distance of the yard edge");
  }
  ParamCheck validate() const;
};

struct AlbedoParams {
  double sand = 0.28;             ///< mean albedo of the soil
  double contrast = 0.30;         ///< relative amplitude of the multi-octave soil texture
  double wavelength = 2.0;        ///< [m] longest texture octave
  int octaves = 7;                ///< texture octaves, each half the wavelength
  double persistence = 0.75;      ///< amplitude ratio of successive octaves
  double detail_contrast = 0.25;  ///< relative amplitude of the sub-centimetre grain
  double detail_scale = 0.004;    ///< [m] grain size of the sub-centimetre texture

  template <class V>
  void visit(V& v) {
    v("sand", sand, "", "mean albedo of the soil");
    v("contrast", contrast, "", "relative amplitude of the multi-octave soil texture");
    v("wavelength", wavelength, "m", "longest texture octave");
    v("octaves", octaves, "", "texture octaves, each half the wavelength");
    v("persistence", persistence, "", "amplitude ratio of successive texture octaves");
    v("detail-contrast", detail_contrast, "",
      "relative amplitude of the sub-centimetre grain (seen only close up)");
    v("detail-scale", detail_scale, "m", "grain size of the sub-centimetre texture");
  }
  ParamCheck validate() const;
};

struct RockParams {
  double abundance = 0.19;           ///< Golombek rock abundance k (0 = no rocks)
  double min_diameter = 0.1;         ///< [m] smallest rock drawn
  double max_diameter = 2.0;         ///< [m] largest rock drawn
  double bin_width = 0.01;           ///< [m] diameter bin width of the count
  double height_ratio = 0.5;         ///< mean height / diameter
  double height_ratio_spread = 0.1;  ///< standard deviation of height / diameter
  double axis_ratio_min = 0.6;       ///< smallest minor/major axis ratio of a footprint
  double albedo = 0.16;              ///< mean rock albedo (darker than the soil)
  double albedo_spread = 0.03;       ///< standard deviation of the rock albedo

  template <class V>
  void visit(V& v) {
    v("abundance", abundance, "",
      "Golombek rock abundance k: area fraction of rocks of any size (0 = none; model valid "
      "0.02-0.4)");
    v("min-diameter", min_diameter, "m", "smallest rock drawn");
    v("max-diameter", max_diameter, "m", "largest rock drawn");
    v("bin-width", bin_width, "m", "diameter bin width of the count");
    v("height-ratio", height_ratio, "", "mean rock height / diameter");
    v("height-ratio-spread", height_ratio_spread, "", "standard deviation of height / diameter");
    v("axis-ratio-min", axis_ratio_min, "", "smallest minor/major axis ratio of a footprint");
    v("albedo", albedo, "", "mean rock albedo");
    v("albedo-spread", albedo_spread, "", "standard deviation of the rock albedo");
  }
  ParamCheck validate() const;
};

/// Everything that shapes a yard (one file in configs/sites/).
struct YardParams {
  TerrainParams terrain;
  AlbedoParams albedo;
  RockParams rocks;

  template <class V>
  void visit(V& v) {
    v.section("terrain", terrain, "heightfield extent, resolution, relief and regional slope");
    v.section("albedo", albedo, "world-fixed soil texture");
    v.section("rocks", rocks, "Golombek & Rapp rock field");
  }
  ParamCheck validate() const;
};

/// The named landing sites (rock abundance after Golombek et al.).
enum class Site { kPathfinder, kGusev, kInsight, kPhoenix };
std::span<const EnumName<Site>> enumNames(Site);
/// "pathfinder", "gusev", "insight", "phoenix".
std::string_view toString(Site s);

/// The yard of a named site: Pathfinder (k = 0.19), Spirit at Gusev (0.05),
/// InSight (0.03), Phoenix (0.02), each with its own relief.
YardParams sitePreset(Site site);

/// One rock of the field (ground truth).
struct Rock {
  double x = 0, y = 0;     ///< [m] footprint centre, world frame
  double base = 0;         ///< [m] ground height at the centre
  double diameter = 0;     ///< [m] diameter of the circle of the footprint's area
  double semi_major = 0;   ///< [m] footprint semi-axes
  double semi_minor = 0;   ///< [m]
  double orientation = 0;  ///< [rad] major axis, counter-clockwise from east
  double height = 0;       ///< [m] above `base`
  double albedo = 0;

  double top() const { return base + height; }
  /// (x, y) in the footprint's axes, scaled so the footprint is the unit disc.
  Vec2 normalized(double px, double py) const;
  /// Height [m] of the rock's surface at (px, py), or −∞ outside the footprint.
  double surfaceAt(double px, double py) const;
};

/// A rock-free disc (around the start pose and the goal).
struct KeepOut {
  double x = 0, y = 0;  ///< [m]
  double radius = 0;    ///< [m]
};

/// Draws a rock field over [0, width] × [0, length] outside the keep-outs,
/// with bases at 0 (Scene::generate sets them). Deterministic in `seed`.
std::vector<Rock> drawRocks(const RockParams& p, double width, double length,
                            std::span<const KeepOut> keep_outs, std::uint64_t seed);

/// Cumulative area fraction of `rocks` of diameter ≥ d over `area` [m²].
double rockAreaFraction(std::span<const Rock> rocks, double d, double area);

namespace detail {
/// One octave of lattice noise (a random value in [−1, 1] at each lattice
/// point, smoothly interpolated): its lattice seed, wavelength [m], amplitude
/// and lattice offset.
struct NoiseOctave {
  std::uint64_t seed = 0;
  double wavelength = 1, amplitude = 1, off_x = 0, off_y = 0;
};
}  // namespace detail

/// The surface albedo: a mip-mapped raster at the heightfield's samples (soil
/// texture, with the rocks painted in at their own albedo modulated by the
/// same texture) plus a fine grain seen close up. The soil texture continues
/// procedurally outside the yard.
class AlbedoMap {
 public:
  AlbedoMap() = default;
  /// Albedo at surface point p as seen with a footprint of `footprint` [m]
  /// per pixel: the raster's mip level for the footprint times the grain,
  /// which fades out above ~4 grains and is sheared by height so that steep
  /// rock faces are not streaked.
  float sample(const Vec3& p, double footprint) const;
  /// The finest raster (one value per heightfield sample).
  std::span<const float> raster() const {
    return levels_.empty() ? std::span<const float>() : std::span<const float>(levels_[0]);
  }

 private:
  friend class Scene;
  float soil(double x, double y, double footprint) const;
  float grain(const Vec3& p, double footprint) const;
  AlbedoParams params_;
  std::vector<detail::NoiseOctave> octaves_;
  double cell_ = 1;
  std::vector<int> nx_, ny_;
  std::vector<std::vector<float>> levels_;
  std::vector<float> tile_;  // 256 x 256 grain tile in [-1, 1]
};

class Scene {
 public:
  /// Generates a yard. Every random choice flows from `seed`; the same
  /// params, seed and keep-outs give a bit-identical scene.
  static Scene generate(const YardParams& params, std::uint64_t seed,
                        std::vector<KeepOut> keep_outs = {});
  /// The yard of `params` (relief and albedo from `seed`) with exactly these
  /// rocks instead of a drawn field (their `base` is set from the relief):
  /// hand-built scenes for tests and set-piece scenarios.
  static Scene withRocks(const YardParams& params, std::uint64_t seed, std::vector<Rock> rocks);

  const YardParams& params() const { return params_; }
  std::uint64_t seed() const { return seed_; }
  const Terrain& terrain() const { return terrain_; }
  const AlbedoMap& albedo() const { return albedo_; }
  const std::vector<Rock>& rocks() const { return rocks_; }
  const std::vector<KeepOut>& keepOuts() const { return keep_outs_; }
  double width() const { return terrain_.heights().width(); }
  double length() const { return terrain_.heights().length(); }
  /// Yard area outside the keep-out discs [m²] (the A of the rock count).
  double rockArea() const;

 private:
  static Scene build(const YardParams& params, std::uint64_t seed, std::vector<KeepOut> keep_outs,
                     const std::vector<Rock>* rocks);
  YardParams params_;
  std::uint64_t seed_ = 0;
  Terrain terrain_;
  AlbedoMap albedo_;
  std::vector<Rock> rocks_;
  std::vector<KeepOut> keep_outs_;
};

}  // namespace ftsim::world
