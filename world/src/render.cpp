#include "ftsim/world/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "ftsim/base/check.h"
#include "ftsim/world/random.h"

namespace ftsim::world {
namespace {

using vision::Mat3;
using vision::Pose;

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3 faceNormal(int face) {
  Vec3 n = Vec3::Zero();
  n[face / 2] = face % 2 ? 1.0 : -1.0;
  return n;
}

}  // namespace

ParamCheck SunParams::validate() const {
  return firstError({
      checkRange("elevation-deg", elevation_deg, -90.0, 90.0),
      checkRange("azimuth-deg", azimuth_deg, -360.0, 360.0),
  });
}

Vec3 SunParams::direction() const {
  const double e = elevation_deg * kDeg, a = azimuth_deg * kDeg;
  return Vec3(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
}

ParamCheck RenderParams::validate() const {
  return firstError({
      checkRange("ambient", ambient, 0.0, 1.0),
      checkRange("exposure", exposure, 0.0, 1e5),
      checkRange("noise-sigma", noise_sigma, 0.0, 100.0),
      checkRange("sky", sky, 0.0, 255.0),
      checkRange("body-albedo", body_albedo, 0.0, 1.0),
      checkRange("max-range", max_range, 0.1, 1e5),
      checkRange("shadow-bias", shadow_bias, 0.0, 0.1),
  });
}

StereoRenderer::StereoRenderer(const Scene& scene, const RoverParams& rover,
                               const RenderParams& params, const SunParams& sun)
    : scene_(&scene),
      params_(params),
      sun_(sun),
      sun_dir_(sun.direction()),
      body_(roverBodyBoxes(rover)) {
  // How far from the rover's origin its shadow can fall.
  double reach = 0, top = 0;
  for (const BodyBox& b : body_) {
    for (int cx = 0; cx < 2; ++cx)
      for (int cy = 0; cy < 2; ++cy)
        reach = std::max(reach, std::hypot(cx ? b.hi.x() : b.lo.x(), cy ? b.hi.y() : b.lo.y()));
    top = std::max(top, b.hi.z());
  }
  const double elev = std::max(sun.elevation_deg, 1.0) * kDeg;
  shadow_reach_ = std::min(reach + (top + 0.5) / std::tan(elev), 200.0);
  if (params.shadows) shadow_map_ = ShadowMap(scene.terrain(), sun_dir_);
}

bool StereoRenderer::bodyShadow(const Vec3& p, const Vec3& s, const Vec3& inv) const {
  for (const BodyBox& b : body_) {
    // The ray p + t·s, t > 0, through the box: slabs along the three axes.
    double t0 = 0, t1 = kInf;
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      if (s[a] != 0) {
        const double ta = (b.lo[a] - p[a]) * inv[a], tb = (b.hi[a] - p[a]) * inv[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
        miss = t0 > t1;
      } else {
        miss = p[a] < b.lo[a] || p[a] > b.hi[a];
      }
    }
    if (!miss) return true;
  }
  return false;
}

// Everything a pixel needs that is fixed for one exposure at one pose.
struct StereoRenderer::Frame {
  Mat3 rot, rot_t;
  Vec3 pos, sun, sun_body, inv_sun;
  Pose pose;
  double reach2 = 0;
  bool sun_up = false, shadows = false, rover_shadow = false;
};

StereoRenderer::Frame StereoRenderer::frame(const Pose& pose) const {
  Frame f;
  f.pose = pose;
  f.rot = pose.rotation();
  f.rot_t = f.rot.transpose();
  f.pos = pose.position();
  f.sun = sun_dir_;
  f.sun_body = f.rot_t * f.sun;
  for (int a = 0; a < 3; ++a) f.inv_sun[a] = f.sun_body[a] != 0 ? 1 / f.sun_body[a] : 0;
  f.reach2 = shadow_reach_ * shadow_reach_;
  f.sun_up = f.sun.z() > 0;
  f.shadows = params_.shadows && f.sun_up;
  f.rover_shadow = f.shadows && params_.rover_shadow && !body_.empty();
  return f;
}

// One pixel: its ray cast, shaded, noised and quantised. A pure function of
// the frame, the ray and the pixel, so any rendering order gives the same image.
inline void StereoRenderer::pixel(const Frame& f, const CameraRays::Ray& e, int x, int y,
                                  std::uint64_t noise_seed, std::uint8_t* out, float* range) const {
  if (!(e.ifov >= 0)) {
    *out = 0;
    *range = std::numeric_limits<float>::quiet_NaN();
    return;
  }
  const Terrain& terrain = scene_->terrain();
  const double amb = params_.ambient, direct = 1 - params_.ambient;
  const double max_range = params_.max_range;
  const double bias = std::max(params_.shadow_bias, 1e-6);
  const Vec3 o = f.rot * Vec3(e.ox, e.oy, e.oz) + f.pos;
  const Vec3 d = f.rot * Vec3(e.dx, e.dy, e.dz);
  const double body_t = e.body_t;
  const RayHit hit = terrain.castRay(o, d, std::min(body_t, max_range));
  double dn;
  if (hit.hit()) {
    const Vec3 n = terrain.shadingNormal(hit.point.x(), hit.point.y());
    double lit = f.sun_up ? std::max(0.0, n.dot(f.sun)) : 0.0;
    if (lit > 0 && f.shadows) {
      // Soft over one bias: in the sun up to one bias below the shadow.
      const double depth = shadow_map_.depthAt(hit.point.x(), hit.point.y());
      lit *= std::clamp(2.0 - depth / bias, 0.0, 1.0);
      if (lit > 0 && f.rover_shadow) {
        const double dx = hit.point.x() - f.pose.x, dy = hit.point.y() - f.pose.y;
        if (dx * dx + dy * dy <= f.reach2 &&
            bodyShadow(f.rot_t * (hit.point + bias * n - f.pos), f.sun_body, f.inv_sun))
          lit = 0;
      }
    }
    // Mip level from the geometric mean of the footprint's two axes.
    const double footprint = hit.t * e.ifov / std::sqrt(std::max(0.05, std::abs(d.dot(n))));
    const double a = scene_->albedo().sample(hit.point, footprint);
    dn = params_.exposure * a * (amb + direct * lit);
    *range = static_cast<float>(hit.t);
  } else if (body_t < max_range) {
    int face = 0;
    double best = kInf;
    const Vec3 ob(e.ox, e.oy, e.oz), db(e.dx, e.dy, e.dz);
    for (const BodyBox& b : body_) {
      int fc = 0;
      const double t = boxEntry(b, ob, db, &fc);
      if (t < best) {
        best = t;
        face = fc;
      }
    }
    const double lit = f.sun_up ? std::max(0.0, (f.rot * faceNormal(face)).dot(f.sun)) : 0.0;
    dn = params_.exposure * params_.body_albedo * (amb + direct * lit);
    *range = static_cast<float>(body_t);
  } else {
    dn = params_.sky;
    *range = std::numeric_limits<float>::infinity();
  }
  if (params_.noise_sigma > 0) {
    const auto bits = static_cast<std::uint32_t>(hash2(noise_seed, x, y) >> 32);
    dn += params_.noise_sigma * normalFromBits(bits);
  }
  *out = static_cast<std::uint8_t>(std::clamp(std::floor(dn + 0.5), 0.0, 255.0));
}

RenderedView StereoRenderer::renderView(const CameraRays& cr, const Pose& pose,
                                        std::uint64_t noise_seed) const {
  const int w = cr.model.width, h = cr.model.height;
  FTSIM_CHECK(cr.rays.size() == static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
              "ray table does not match its model");
  RenderedView view;
  view.model = cr.model;
  view.image.create(h, w, CV_8UC1);
  view.range.create(h, w, CV_32FC1);
  const Frame f = frame(pose);
  for (int y = 0; y < h; ++y) {
    auto* out = view.image.ptr<std::uint8_t>(y);
    auto* rng = view.range.ptr<float>(y);
    const CameraRays::Ray* row =
        &cr.rays[static_cast<std::size_t>(y) * static_cast<std::size_t>(w)];
    for (int x = 0; x < w; ++x) pixel(f, row[x], x, y, noise_seed, out + x, rng + x);
  }
  return view;
}

StereoFrame StereoRenderer::render(const StereoRig& rig, const Pose& pose,
                                   std::uint64_t frame_no) const {
  const CameraRays& lr = rig.left();
  const CameraRays& rr = rig.right();
  const int w = lr.model.width, h = lr.model.height;
  FTSIM_CHECK(rr.model.width == w && rr.model.height == h, "a stereo rig's eyes differ in size");
  StereoFrame out;
  out.pose = pose;
  const std::uint64_t seeds[2] = {subSeed(scene_->seed(), Stream::kNoise, 2 * frame_no),
                                  subSeed(scene_->seed(), Stream::kNoise, 2 * frame_no + 1)};
  RenderedView* views[2] = {&out.left, &out.right};
  const CameraRays* rays[2] = {&lr, &rr};
  for (int k = 0; k < 2; ++k) {
    views[k]->model = rays[k]->model;
    views[k]->image.create(h, w, CV_8UC1);
    views[k]->range.create(h, w, CV_32FC1);
  }
  // Both eyes pixel by pixel: they see nearly the same ground, so the second
  // eye's ray finds the terrain it needs already in the cache.
  const Frame f = frame(pose);
  for (int y = 0; y < h; ++y) {
    std::uint8_t* img[2] = {out.left.image.ptr<std::uint8_t>(y),
                            out.right.image.ptr<std::uint8_t>(y)};
    float* rng[2] = {out.left.range.ptr<float>(y), out.right.range.ptr<float>(y)};
    const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 2; ++k)
        pixel(f, rays[k]->rays[base + static_cast<std::size_t>(x)], x, y, seeds[k], img[k] + x,
              rng[k] + x);
  }
  return out;
}

}  // namespace ftsim::world
