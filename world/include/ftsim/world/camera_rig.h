// Stereo camera pairs mounted on the rover, as JPL camera models in the
// rover frame, and the per-pixel ray tables the renderer casts.
//
// A mount places the pair's midpoint at (x, y, z) in the rover frame, yawed
// by `yaw-deg` (0 looks forward, 180 backward) and tilted down by
// `tilt-deg`; the left camera sits `baseline`/2 to the camera's left, the
// right one as far to its right (so the right camera is on the +H side of
// the left one, as rectification expects). Each camera is a model of type
// `model` with square pixels, its centre in the middle of the image, a focal
// length giving `hfov-deg` across the image width (for CAHVORE at linearity
// `linearity`), and distortion R (CAHVOR, CAHVORE) and E (CAHVORE) with the
// optical axis along the pointing axis.
//
// Default pairs: front hazard (CAHVORE 120°, 10 cm baseline, 0.5 m high, 45°
// down, like MER's), front navigation (CAHVOR 45°, 20 cm baseline on a 1.3 m
// mast, 30° down), rear hazard (the front one turned around) and a Rocky 7
// like body pair (CAHVOR 103°, 30 cm high, 45° down, 256 × 256).
//
// Ray tables are built once per rig (one unprojection per pixel) and shared
// by every render; immutable and thread-safe once built.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/vision/camera_model.h"
#include "ftsim/vision/rectify.h"
#include "ftsim/world/rover.h"

namespace ftsim::world {

enum class LensModel { kCahv, kCahvor, kCahvore };
std::span<const EnumName<LensModel>> enumNames(LensModel);
/// "cahv", "cahvor", "cahvore".
std::string_view toString(LensModel m);

struct CameraMountParams {
  LensModel model = LensModel::kCahvore;
  int width = 512;                          ///< [px]
  int height = 512;                         ///< [px]
  double hfov_deg = 120.0;                  ///< [deg] horizontal field of view
  double linearity = 0.6;                   ///< CAHVORE L (1 perspective, 0 fisheye)
  std::array<double, 3> radial{0, 0, 0};    ///< R = r0, r1, r2 (CAHVOR, CAHVORE)
  std::array<double, 3> entrance{0, 0, 0};  ///< E = e0 [m], e1, e2 (CAHVORE)
  double x = 0.55;                          ///< [m] pair midpoint, rover frame
  double y = 0.0;                           ///< [m]
  double z = 0.50;                          ///< [m] above the ground
  double yaw_deg = 0.0;                     ///< [deg] 0 forward, 180 backward
  double tilt_deg = 45.0;                   ///< [deg] down from horizontal
  double baseline = 0.10;                   ///< [m] between the two centres

  template <class V>
  void visit(V& v) {
    v("model", model, "", "camera model type: cahv, cahvor or cahvore");
    v("width", width, "px", "image width");
    v("height", height, "px", "image height");
    v("hfov-deg", hfov_deg, "deg", "horizontal field of view");
    v("linearity", linearity, "", "CAHVORE linearity L (1 perspective, 0 fisheye)");
    v("radial", radial, "", "radial distortion R = r0, r1, r2 (CAHVOR, CAHVORE)");
    v("entrance", entrance, "", "entrance-pupil terms E = e0 [m], e1, e2 (CAHVORE)");
    v("x", x, "m", "pair midpoint, rover frame (forward)");
    v("y", y, "m", "pair midpoint, rover frame (left)");
    v("z", z, "m", "pair midpoint height above the ground");
    v("yaw-deg", yaw_deg, "deg", "pointing azimuth, 0 forward, 180 backward");
    v("tilt-deg", tilt_deg, "deg", "pointing elevation below horizontal");
    v("baseline", baseline, "m", "distance between the two cameras");
  }
  ParamCheck validate() const;
};

CameraMountParams frontHazardMount();
CameraMountParams frontNavMount();
CameraMountParams rearHazardMount();
CameraMountParams bodyMount();

/// The four pairs a rover carries (the `world.cameras` config section).
struct CameraRigsParams {
  CameraMountParams front_haz = frontHazardMount();
  CameraMountParams front_nav = frontNavMount();
  CameraMountParams rear_haz = rearHazardMount();
  CameraMountParams body = bodyMount();

  template <class V>
  void visit(V& v) {
    v.section("front-haz", front_haz, "front hazard pair (CAHVORE, wide)");
    v.section("front-nav", front_nav, "front navigation pair on the mast (CAHVOR)");
    v.section("rear-haz", rear_haz, "rear hazard pair for backing up (CAHVORE)");
    v.section("body", body, "Rocky 7-like body pair (CAHVOR, 103 deg, 45 deg down)");
  }
  ParamCheck validate() const;

  /// The pair called `name` ("front_haz" or "front-haz", "front_nav", "rear_haz",
  /// "body"); nullptr if none.
  const CameraMountParams* find(std::string_view name) const;
  /// The names `find` accepts, underscore spelling.
  static std::vector<std::string> names();
};

/// The left and right models of a mount, in the rover frame.
vision::StereoModels stereoModels(const CameraMountParams& mount);

/// An axis-aligned box in the rover frame [m] (the body and mast).
struct BodyBox {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
};
/// The rover's body box (full length, belly width, from the belly up) and mast.
std::vector<BodyBox> roverBodyBoxes(const RoverParams& rover);
/// Entry distance of origin + t·dir into the box (∞ if missed or the origin is inside).
double boxEntry(const BodyBox& box, const Vec3& origin, const Vec3& dir, int* face = nullptr);

/// Per-pixel rays of one camera, in the rover frame.
struct CameraRays {
  struct Ray {
    float ox, oy, oz;  ///< origin [m]
    float dx, dy, dz;  ///< unit direction
    float ifov;        ///< [rad] angle to the neighbouring pixels' rays; < 0: pixel has no ray
    float body_t;      ///< [m] where the ray meets the rover's own body, or ∞
  };
  /// A cone holding the rays of one kBundle × kBundle tile of pixels: every
  /// ray o + t·d of the tile has |o − apex| ≤ radius [m] and |d − axis| ≤
  /// spread (so it stays within radius + spread·t of the axis), with margin
  /// for rounding; the renderer skips the ground such cones clear.
  struct Bundle {
    Vec3 apex = Vec3::Zero(), axis = Vec3::Zero();
    double radius = 0, spread = 0;
    bool empty = true;  ///< no pixel of the tile has a ray
  };
  static constexpr int kBundle = 4;  ///< [px] tile side of a bundle

  vision::CameraModel model;  ///< rover frame
  std::vector<Ray> rays;      ///< row-major, width × height
  /// Row-major, ⌈width/kBundle⌉ × ⌈height/kBundle⌉, from rayBundles(); must
  /// be recomputed whenever `rays` change (empty: the renderer computes them).
  std::vector<Bundle> bundles;
};

/// The ray table of `model` (rover frame), with its bundles.
CameraRays buildRays(const vision::CameraModel& model, std::span<const BodyBox> body);
/// The bundles of `rays` (CameraRays::bundles).
std::vector<CameraRays::Bundle> rayBundles(const CameraRays& rays);

class StereoRig {
 public:
  StereoRig(std::string name, const CameraMountParams& mount, const RoverParams& rover);
  const std::string& name() const { return name_; }
  const CameraMountParams& mount() const { return mount_; }
  const vision::StereoModels& models() const { return models_; }
  const CameraRays& left() const { return left_; }
  const CameraRays& right() const { return right_; }

 private:
  std::string name_;
  CameraMountParams mount_;
  vision::StereoModels models_;
  CameraRays left_, right_;
};

}  // namespace ftsim::world
