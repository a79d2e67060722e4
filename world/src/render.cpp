#include "ftsim/world/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "ftsim/base/check.h"
#include "ftsim/base/random.h"

namespace ftsim::world {
namespace {

using vision::Mat3;
using vision::Pose;

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kTile = CameraRays::kBundle;  // [px] side of the tiles sharing a clearance
constexpr int kGroup = 4;                   // tiles per side of the coarser cones marched first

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
  if (s.x() != 0 && s.y() != 0 && s.z() != 0) {
    // The usual case, without branches: the ray meets the box iff the
    // latest slab entry is no later than the earliest slab exit (the same
    // slab distances as below).
    for (const BodyBox& b : body_) {
      const double ax = (b.lo.x() - p.x()) * inv.x(), bx = (b.hi.x() - p.x()) * inv.x();
      const double ay = (b.lo.y() - p.y()) * inv.y(), by = (b.hi.y() - p.y()) * inv.y();
      const double az = (b.lo.z() - p.z()) * inv.z(), bz = (b.hi.z() - p.z()) * inv.z();
      const double t0 =
          std::max(std::max(0.0, std::min(ax, bx)), std::max(std::min(ay, by), std::min(az, bz)));
      const double t1 = std::min(std::max(ax, bx), std::min(std::max(ay, by), std::max(az, bz)));
      if (t0 <= t1) return true;
    }
    return false;
  }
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
  // A sphere holding the body and mast (world frame), with margin: a point
  // whose ray to the sun misses it is not in the rover's shadow.
  Vec3 body_centre = Vec3::Zero();
  double body_r2 = 0;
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
  if (!body_.empty()) {
    Vec3 lo = body_[0].lo, hi = body_[0].hi;
    for (const BodyBox& b : body_) {
      lo = lo.cwiseMin(b.lo);
      hi = hi.cwiseMax(b.hi);
    }
    f.body_centre = f.rot * (0.5 * (lo + hi)) + f.pos;
    // The margin is far beyond the rounding of the rotations and the slab test.
    const double r = 0.5 * (hi - lo).norm() * (1 + 1e-6) + 1e-6;
    f.body_r2 = r * r;
  }
  return f;
}

// Each tile's rays lie in its bundle's cone (CameraRays::Bundle). The cones
// of kGroup × kGroup tiles are enclosed in one coarser cone (by the triangle
// inequality), marched first: each tile's own march starts where that one
// stopped.
std::vector<StereoRenderer::TileClearance> StereoRenderer::tileClearances(
    const Frame& f, const CameraRays& cr) const {
  using Cone = CameraRays::Bundle;
  static_assert(CameraRays::kBundle == kTile);
  const int w = cr.model.width, h = cr.model.height;
  const int tx = (w + kTile - 1) / kTile, ty = (h + kTile - 1) / kTile;
  std::vector<Cone> computed;
  if (cr.bundles.size() != static_cast<std::size_t>(tx) * static_cast<std::size_t>(ty))
    computed = rayBundles(cr);
  const std::vector<Cone>& cones = computed.empty() ? cr.bundles : computed;
  std::vector<TileClearance> out(cones.size());
  const Terrain& terrain = scene_->terrain();
  const double t_max = params_.max_range;
  for (int gy = 0; gy < ty; gy += kGroup)
    for (int gx = 0; gx < tx; gx += kGroup) {
      const int gx1 = std::min(gx + kGroup, tx), gy1 = std::min(gy + kGroup, ty);
      Vec3 sa = Vec3::Zero(), sd = Vec3::Zero();
      int n = 0;
      for (int by = gy; by < gy1; ++by)
        for (int bx = gx; bx < gx1; ++bx) {
          const Cone& c = cones[static_cast<std::size_t>(by) * static_cast<std::size_t>(tx) +
                                static_cast<std::size_t>(bx)];
          if (c.empty) continue;
          sa += c.apex;
          sd += c.axis;
          ++n;
        }
      Terrain::Clearance group{0, 1 << 30};  // nothing known yet: from the top
      if (n > 0 && sd.norm() > 0) {
        const Vec3 mean = sa / n, axis = sd.normalized();
        double radius = 0, spread = 0;
        for (int by = gy; by < gy1; ++by)
          for (int bx = gx; bx < gx1; ++bx) {
            const Cone& c = cones[static_cast<std::size_t>(by) * static_cast<std::size_t>(tx) +
                                  static_cast<std::size_t>(bx)];
            if (c.empty) continue;
            radius = std::max(radius, (c.apex - mean).norm() + c.radius);
            spread = std::max(spread, (c.axis - axis).norm() + c.spread);
          }
        group = terrain.coneClearance(f.rot * mean + f.pos, f.rot * axis, radius * (1 + 1e-9),
                                      spread * (1 + 1e-9), t_max);
      }
      for (int by = gy; by < gy1; ++by)
        for (int bx = gx; bx < gx1; ++bx) {
          const std::size_t k = static_cast<std::size_t>(by) * static_cast<std::size_t>(tx) +
                                static_cast<std::size_t>(bx);
          const Cone& c = cones[k];
          if (c.empty) continue;
          const Terrain::Clearance cl =
              group.t == kInf
                  ? group
                  : terrain.coneClearance(f.rot * c.apex + f.pos, f.rot * c.axis, c.radius,
                                          c.spread, t_max, group.t, group.level);
          out[k] = {cl.t, cl.level};
        }
    }
  return out;
}

// One pixel's ray in the world, where it meets the ground and what the
// shading passes have found there so far.
struct StereoRenderer::Cast {
  Vec3 d;          // direction, world frame
  RayHit hit;      // on the terrain, or none
  Vec3 n;          // shading normal at the hit
  double lit = 0;  // direct sunlight at the hit, shadows included
  double dn = 0;   // image value before the noise
};

// A row in passes over its pixels: the casts (branchy, each waiting on its
// own chain of block lookups), then the shading, split so that each pass is
// a short loop whose independent pixels overlap (the whole shading of one
// pixel is one long dependent chain). Each pixel is a pure function of the
// frame, its ray and its position, so the order does not change the image;
// the tile's clearance only lets the march skip ground its rays cannot hit.
void StereoRenderer::renderRow(const Frame& f, const CameraRays& cr, const TileClearance* clear,
                               int y, std::uint64_t noise_seed, std::uint8_t* out, float* range,
                               std::vector<Cast>& casts) const {
  const int w = cr.model.width;
  const CameraRays::Ray* row = &cr.rays[static_cast<std::size_t>(y) * static_cast<std::size_t>(w)];
  casts.resize(static_cast<std::size_t>(w));
  Cast* const cs = casts.data();
  const Terrain& terrain = scene_->terrain();
  const double max_range = params_.max_range;
  for (int x = 0; x < w; ++x) {
    const CameraRays::Ray& e = row[x];
    Cast& c = cs[x];
    if (!(e.ifov >= 0)) continue;
    const Vec3 o = f.rot * Vec3(e.ox, e.oy, e.oz) + f.pos;
    c.d = f.rot * Vec3(e.dx, e.dy, e.dz);
    const TileClearance& tc = clear[x / kTile];
    c.hit = terrain.castRay(o, c.d, std::min(static_cast<double>(e.body_t), max_range), tc.t, 0);
  }
  // Normals and the sun's incidence.
  for (int x = 0; x < w; ++x) {
    Cast& c = cs[x];
    if (!(row[x].ifov >= 0) || !c.hit.hit()) continue;
    c.n = terrain.shadingNormal(c.hit.point.x(), c.hit.point.y());
    c.lit = f.sun_up ? std::max(0.0, c.n.dot(f.sun)) : 0.0;
  }
  if (f.shadows) shadeShadows(f, row, cs, w);
  shadeAlbedo(f, row, cs, w, range);
  // Noise, then rounded to the nearest DN and clamped (truncation is the
  // floor for v > 0).
  const bool noise = params_.noise_sigma > 0;
  for (int x = 0; x < w; ++x) {
    if (!(row[x].ifov >= 0)) {
      out[x] = 0;
      continue;
    }
    double dn = cs[x].dn;
    if (noise) {
      const auto bits = static_cast<std::uint32_t>(hash2(noise_seed, x, y) >> 32);
      dn += params_.noise_sigma * normalFromBits(bits);
    }
    const double v = dn + 0.5;
    out[x] = v >= 255.0 ? std::uint8_t{255}
             : v > 0    ? static_cast<std::uint8_t>(v)
                        : std::uint8_t{0};
  }
}

// Cast shadows of the lit hits of a row: the terrain's (soft over one bias:
// in the sun up to one bias below the shadow), then the rover's.
void StereoRenderer::shadeShadows(const Frame& f, const CameraRays::Ray* row, Cast* cs,
                                  int w) const {
  const double bias = std::max(params_.shadow_bias, 1e-6);
  for (int x = 0; x < w; ++x) {
    Cast& c = cs[x];
    if (!(row[x].ifov >= 0) || !c.hit.hit() || !(c.lit > 0)) continue;
    const double depth = shadow_map_.depthAt(c.hit.point.x(), c.hit.point.y());
    c.lit *= std::clamp(2.0 - depth / bias, 0.0, 1.0);
  }
  if (!f.rover_shadow) return;
  for (int x = 0; x < w; ++x) {
    Cast& c = cs[x];
    if (!(row[x].ifov >= 0) || !c.hit.hit() || !(c.lit > 0)) continue;
    const Vec3& p = c.hit.point;
    const Vec3 q = p + bias * c.n;
    const Vec3 v = q - f.body_centre;
    const double vv = v.squaredNorm(), along = v.dot(f.sun);
    if (vv > f.body_r2 && (along >= 0 || vv - along * along > f.body_r2)) continue;
    const double dx = p.x() - f.pose.x, dy = p.y() - f.pose.y;
    if (dx * dx + dy * dy <= f.reach2 && bodyShadow(f.rot_t * (q - f.pos), f.sun_body, f.inv_sun))
      c.lit = 0;
  }
}

// The image value before the noise and the range of every pixel of a row:
// Lambertian ground, the rover's grey body, or the sky.
void StereoRenderer::shadeAlbedo(const Frame& f, const CameraRays::Ray* row, Cast* cs, int w,
                                 float* range) const {
  const double amb = params_.ambient, direct = 1 - params_.ambient;
  const double max_range = params_.max_range;
  const AlbedoMap& albedo = scene_->albedo();
  for (int x = 0; x < w; ++x) {
    const CameraRays::Ray& e = row[x];
    Cast& c = cs[x];
    if (!(e.ifov >= 0)) {
      range[x] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    const RayHit& hit = c.hit;
    if (hit.hit()) {
      // Mip level from the geometric mean of the footprint's two axes.
      const double footprint = hit.t * e.ifov / std::sqrt(std::max(0.05, std::abs(c.d.dot(c.n))));
      const double a = albedo.sample(hit.point, footprint);
      c.dn = params_.exposure * a * (amb + direct * c.lit);
      range[x] = static_cast<float>(hit.t);
    } else if (e.body_t < max_range) {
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
      c.dn = params_.exposure * params_.body_albedo * (amb + direct * lit);
      range[x] = static_cast<float>(e.body_t);
    } else {
      c.dn = params_.sky;
      range[x] = std::numeric_limits<float>::infinity();
    }
  }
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
  const std::vector<TileClearance> clear = tileClearances(f, cr);
  const std::size_t tiles_x = static_cast<std::size_t>((w + kTile - 1) / kTile);
  std::vector<Cast> casts;
  for (int y = 0; y < h; ++y) {
    auto* out = view.image.ptr<std::uint8_t>(y);
    auto* rng = view.range.ptr<float>(y);
    renderRow(f, cr, &clear[static_cast<std::size_t>(y / kTile) * tiles_x], y, noise_seed, out, rng,
              casts);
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
  // Both eyes row by row: they see nearly the same ground, so the second
  // eye's rays find the terrain they need already in the cache.
  const Frame f = frame(pose);
  const std::vector<TileClearance> clear[2] = {tileClearances(f, lr), tileClearances(f, rr)};
  const std::size_t tiles_x = static_cast<std::size_t>((w + kTile - 1) / kTile);
  std::vector<Cast> casts;
  for (int y = 0; y < h; ++y) {
    const std::size_t tile_row = static_cast<std::size_t>(y / kTile) * tiles_x;
    for (int k = 0; k < 2; ++k)
      renderRow(f, *rays[k], &clear[k][tile_row], y, seeds[k], views[k]->image.ptr<std::uint8_t>(y),
                views[k]->range.ptr<float>(y), casts);
  }
  return out;
}

}  // namespace ftsim::world
