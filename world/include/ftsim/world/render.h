// Stereo rendering of a Scene through the rover's camera models.
//
// Each pixel's ray (from the model's unprojection, rotated and moved by the
// rover pose) is cast into the terrain (heightfield + min/max structure, the
// plane beyond the yard). The surface radiance is Lambertian:
//   DN = exposure · albedo · (ambient + (1 − ambient) · max(0, n·s) · lit)
// with s the unit vector to the sun, n the smooth shading normal and lit = 0
// where the terrain (Terrain's ShadowMap for this sun, built once by the
// renderer) or the rover's body and mast (a ray towards the sun against
// their boxes) cast a shadow, each switchable. The albedo is the
// scene's world-fixed texture, filtered to the pixel's ground footprint, so
// both eyes see the same surface. Rays that meet the rover's own body show a
// grey box; rays that meet nothing within `max-range` see the sky. Gaussian
// noise (σ = noise-sigma DN, independent per pixel, from the scene seed and
// the frame number) is added before rounding to 8 bits.
//
// Each view also returns the true range: the distance [m] from the ray's
// origin (the model's C; for CAHVORE the entrance pupil, which moves along O)
// along the ray to the surface; +∞ where the ray sees the sky and NaN where
// the model has no ray for the pixel.
//
// The renderer holds a reference to the scene; render() is const and
// thread-safe.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/vision/pose.h"
#include "ftsim/world/camera_rig.h"
#include "ftsim/world/rover.h"
#include "ftsim/world/scene.h"

namespace ftsim::world {

struct SunParams {
  double elevation_deg = 45.0;  ///< [deg] above the horizon
  double azimuth_deg = 135.0;   ///< [deg] counter-clockwise from east (135 = north-west)

  template <class V>
  void visit(V& v) {
    v("elevation-deg", elevation_deg, "deg", "sun elevation above the horizon");
    v("azimuth-deg", azimuth_deg, "deg", "sun azimuth, counter-clockwise from east");
  }
  ParamCheck validate() const;
  /// Unit vector towards the sun, world frame.
  Vec3 direction() const;
};

struct RenderParams {
  bool shadows = true;         ///< terrain casts shadows
  bool rover_shadow = true;    ///< the rover's body and mast cast shadows (needs shadows)
  double ambient = 0.2;        ///< fraction of the irradiance that is diffuse skylight
  double exposure = 500.0;     ///< [DN] for albedo 1 in full sun at normal incidence
  double noise_sigma = 1.5;    ///< [DN] Gaussian sensor noise
  double sky = 150.0;          ///< [DN] sky brightness
  double body_albedo = 0.5;    ///< albedo of the rover's body
  double max_range = 100.0;    ///< [m] rays longer than this see the sky
  double shadow_bias = 0.002;  ///< [m] shadow rays start this far above the surface

  template <class V>
  void visit(V& v) {
    v("shadows", shadows, "", "terrain casts shadows");
    v("rover-shadow", rover_shadow, "", "the rover's body and mast cast shadows too");
    v("ambient", ambient, "", "fraction of the irradiance that is diffuse skylight");
    v("exposure", exposure, "DN", "image value of albedo 1 in full sun at normal incidence");
    v("noise-sigma", noise_sigma, "DN", "standard deviation of the Gaussian sensor noise");
    v("sky", sky, "DN", "image value of the sky");
    v("body-albedo", body_albedo, "", "albedo of the rover's own body");
    v("max-range", max_range, "m", "rays longer than this see the sky");
    v("shadow-bias", shadow_bias, "m", "shadow rays start this far above the surface");
  }
  ParamCheck validate() const;
};

/// One rendered camera image.
struct RenderedView {
  cv::Mat image;              ///< CV_8UC1
  cv::Mat range;              ///< CV_32FC1 [m]: +∞ sky, NaN no ray
  vision::CameraModel model;  ///< the camera, rover frame
};

/// A rendered stereo pair at one rover pose.
struct StereoFrame {
  RenderedView left, right;
  vision::Pose pose;  ///< the rover's true pose
};

class StereoRenderer {
 public:
  StereoRenderer(const Scene& scene, const RoverParams& rover, const RenderParams& params,
                 const SunParams& sun);

  /// One camera at rover pose `pose`; noise from `noise_seed`.
  RenderedView renderView(const CameraRays& rays, const vision::Pose& pose,
                          std::uint64_t noise_seed) const;
  /// Both eyes of `rig`; `frame` numbers the exposure (noise differs between
  /// frames; the same frame renders identically).
  StereoFrame render(const StereoRig& rig, const vision::Pose& pose, std::uint64_t frame = 0) const;

 private:
  struct Frame;
  /// Where the rays of one image tile are known to clear the ground.
  struct TileClearance {
    double t = 0;   ///< [m] every ray of the tile is clear of the ground before this
    int level = 0;  ///< block level for the rays' own march to start at
  };
  struct Cast;  // one pixel's ray, cast
  Frame frame(const vision::Pose& pose) const;
  /// One entry per kTile × kTile tile of `rays`, row-major.
  std::vector<TileClearance> tileClearances(const Frame& f, const CameraRays& rays) const;
  /// Image row `y` of one camera: every ray of the row cast first, then
  /// every pixel shaded (`casts` is scratch space).
  void renderRow(const Frame& f, const CameraRays& rays, const TileClearance* clear, int y,
                 std::uint64_t noise_seed, std::uint8_t* out, float* range,
                 std::vector<Cast>& casts) const;
  /// Shading passes over the `w` casts of one row (renderRow).
  void shadeShadows(const Frame& f, const CameraRays::Ray* row, Cast* casts, int w) const;
  void shadeAlbedo(const Frame& f, const CameraRays::Ray* row, Cast* casts, int w,
                   float* range) const;
  /// Whether the rover's body or mast shades `p_body` (rover frame) from
  /// the sun (`inv_sun`: componentwise inverse of the sun direction, rover frame).
  bool bodyShadow(const Vec3& p_body, const Vec3& sun_body, const Vec3& inv_sun) const;

  const Scene* scene_;
  RenderParams params_;
  SunParams sun_;
  Vec3 sun_dir_;
  std::vector<BodyBox> body_;
  double shadow_reach_ = 0;  // farther from the rover than this, no body shadow [m]
  ShadowMap shadow_map_;     // terrain shadows for this sun
};

}  // namespace ftsim::world
