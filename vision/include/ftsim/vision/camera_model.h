// JPL camera models: Yakimovsky–Cunningham CAHV and Gennery's CAHVOR and
// CAHVORE (Gennery 2006, "Generalized camera calibration including fish-eye
// lenses", IJCV 68(3)).
//
// A model maps a 3D point in its frame (metres) to a 2D image position
// (pixels; the centre of the first pixel is (0, 0), x right, y down) and back
// to a ray. CAHV is the linear (pinhole) core; CAHVOR adds radial distortion
// about the optical axis O; CAHVORE adds a moving entrance pupil (E) and a
// linearity L spanning fisheye (0) to perspective (1).
//
// Everything here is a pure function of a value type: thread-safe, no state.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

namespace ftsim::vision {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat23 = Eigen::Matrix<double, 2, 3>;
using Mat3 = Eigen::Matrix3d;

enum class CameraModelType { kCahv, kCahvor, kCahvore };

/// "CAHV", "CAHVOR" or "CAHVORE".
std::string_view toString(CameraModelType t);

/// A camera model in the JPL CAHV family. Vectors are in the model's frame
/// (for a mounted camera: the rover frame) and lengths in metres.
struct CameraModel {
  CameraModelType type = CameraModelType::kCahv;
  int width = 0;           ///< image width [px]
  int height = 0;          ///< image height [px]
  Vec3 c = Vec3::Zero();   ///< C: centre of projection (entrance pupil on axis) [m]
  Vec3 a = Vec3::UnitZ();  ///< A: unit pointing axis
  Vec3 h = Vec3::Zero();   ///< H: horizontal vector = hs·H' + hc·A [px]
  Vec3 v = Vec3::Zero();   ///< V: vertical vector = vs·V' + vc·A [px]
  Vec3 o = Vec3::UnitZ();  ///< O: unit optical axis (CAHVOR, CAHVORE)
  Vec3 r = Vec3::Zero();   ///< R: radial distortion r0, r1, r2 (CAHVOR, CAHVORE)
  Vec3 e = Vec3::Zero();   ///< E: entrance-pupil terms e0 [m], e1, e2 (CAHVORE)
  double linearity = 1.0;  ///< L (CAHVORE): 0 fisheye, 1 perspective, else general

  /// Equal in every field the model's type uses (a CAHV model ignores O, R, E).
  bool operator==(const CameraModel& other) const;
};

/// Outcome of a projection or unprojection. Points that cannot be imaged are a
/// status, never garbage coordinates.
enum class ProjectStatus {
  kOk,
  kBehindCamera,       ///< the point lies behind the camera (or on its plane)
  kOutsideValidField,  ///< beyond the model's valid field of view
  kNoConvergence,      ///< the iterative solution did not converge
};

std::string_view toString(ProjectStatus s);

struct Projection {
  ProjectStatus status = ProjectStatus::kOk;
  Vec2 pixel = Vec2::Zero();       ///< image position [px]
  Mat23 jacobian = Mat23::Zero();  ///< d pixel / d point [px/m] (when requested)
  bool ok() const { return status == ProjectStatus::kOk; }
};

struct Ray {
  ProjectStatus status = ProjectStatus::kOk;
  Vec3 origin = Vec3::Zero();      ///< [m]; for CAHVORE it moves along O with the angle
  Vec3 direction = Vec3::UnitZ();  ///< unit vector
  bool ok() const { return status == ProjectStatus::kOk; }
};

/// Projects a 3D point to the image; fills the 2×3 Jacobian when asked.
/// CAHVORE models are taken to describe lenses with under a 180° field: a
/// point 90° or more off the optical axis is kBehindCamera.
Projection project(const CameraModel& m, const Vec3& point, bool with_jacobian = false);

/// The ray of points imaged at `pixel`.
Ray unproject(const CameraModel& m, const Vec2& pixel);

/// The CAHV internal parameters: focal lengths hs, vs [px], image centre
/// hc, vc [px] and the angle θ between the H' and V' axes [rad].
struct CahvInternals {
  double hs = 0, hc = 0, vs = 0, vc = 0, theta = 0;
};
CahvInternals internals(const CameraModel& m);

/// Horizontal, vertical and diagonal field of view [rad], measured between the
/// rays through opposite image edges (centre row/column, corners).
struct FieldOfView {
  double horizontal = 0, vertical = 0, diagonal = 0;
};
FieldOfView fieldOfView(const CameraModel& m);

/// The model moved by the rigid transform p' = R·p + t (camera mounted on a
/// rover; rover pose in the world).
CameraModel transformed(const CameraModel& m, const Mat3& rotation, const Vec3& translation);

/// The model of the image resampled by `scale` about pixel offset `offset`:
/// x' = scale·(x + offset). Halving for a pyramid level with 2×2 box
/// averaging is scale 0.5, offset −0.5 (new pixel centres between old ones),
/// and the image size becomes floor(size·scale).
CameraModel scaled(const CameraModel& m, double scale, double offset);

/// One pyramid level down: `scaled(m, 0.5, -0.5)`.
CameraModel halved(const CameraModel& m);

/// A CAHV model with square pixels of focal length `focal` [px] and its image
/// centre in the middle, looking along the camera frame's +z (x right, y down).
/// `axes` holds the camera x, y, z axes as columns in the model frame and `c`
/// is the centre [m]. Make a CAHVOR/CAHVORE one by setting type, O, R (, E, L).
CameraModel makeCahv(int width, int height, double focal, const Mat3& axes, const Vec3& c);

/// The focal length [px] at which a centred image `width` pixels wide spans
/// `hfov` [rad] horizontally under linearity L (1 perspective, 0 fisheye),
/// ignoring radial terms.
double focalForFieldOfView(int width, double hfov, double linearity = 1.0);

/// Whether the model's vectors are usable: A and O unit length, H and V not
/// parallel to A, image size positive. Returns a reason, or "" when valid.
std::string checkModel(const CameraModel& m);

}  // namespace ftsim::vision
