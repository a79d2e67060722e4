#include "ftsim/world/map.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace ftsim::world {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

}  // namespace

cv::Mat drawMap(const Scene& scene, const MapOptions& o) {
  const double ppm = o.px_per_m;
  const int w = std::max(1, static_cast<int>(std::lround(scene.width() * ppm)));
  const int h = std::max(1, static_cast<int>(std::lround(scene.length() * ppm)));
  const double px = 1.0 / ppm;
  const Terrain& terrain = scene.terrain();
  const AlbedoMap& albedo = scene.albedo();
  const double sand = scene.params().albedo.sand;
  // Light from the north-west, 45° up (cartographic convention).
  const Vec3 light = Vec3(std::cos(135 * kDeg), std::sin(135 * kDeg), 1).normalized();
  cv::Mat img(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r) {
    auto* row = img.ptr<cv::Vec3b>(r);
    const double y = scene.length() - (r + 0.5) * px;
    for (int c = 0; c < w; ++c) {
      const double x = (c + 0.5) * px;
      const double gx = (terrain.height(x + px / 2, y) - terrain.height(x - px / 2, y)) / px;
      const double gy = (terrain.height(x, y + px / 2) - terrain.height(x, y - px / 2)) / px;
      const Vec3 n = Vec3(-gx, -gy, 1).normalized();
      const double shade = 0.3 + 0.7 * std::max(0.0, n.dot(light)) / light.z();
      const double a = albedo.sample(Vec3(x, y, terrain.height(x, y)), px) / sand;
      const double v = std::clamp(shade * (0.55 + 0.45 * a), 0.0, 1.4);
      row[c] = cv::Vec3b(cv::saturate_cast<uchar>(100 * v), cv::saturate_cast<uchar>(140 * v),
                         cv::saturate_cast<uchar>(185 * v));
    }
  }
  auto toPx = [&](double x, double y) {
    return cv::Point2d(x * ppm - 0.5, (scene.length() - y) * ppm - 0.5);
  };
  auto pt = [&](double x, double y) {
    const cv::Point2d p = toPx(x, y);
    return cv::Point(static_cast<int>(std::lround(p.x * 16)),
                     static_cast<int>(std::lround(p.y * 16)));
  };
  constexpr int kShift = 4;  // sub-pixel bits for cv drawing
  if (o.grid > 0) {
    const cv::Scalar line(255, 255, 255);
    cv::Mat overlay = img.clone();
    for (double x = 0; x <= scene.width() + 1e-9; x += o.grid)
      cv::line(overlay, pt(x, 0), pt(x, scene.length()), line, 1, cv::LINE_AA, kShift);
    for (double y = 0; y <= scene.length() + 1e-9; y += o.grid)
      cv::line(overlay, pt(0, y), pt(scene.width(), y), line, 1, cv::LINE_AA, kShift);
    cv::addWeighted(overlay, 0.18, img, 0.82, 0, img);
    for (double x = 0; x <= scene.width() + 1e-9; x += 5 * o.grid)
      cv::putText(img, std::to_string(static_cast<int>(std::lround(x))) + " m",
                  cv::Point(static_cast<int>(x * ppm) + 3, h - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    for (double y = 5 * o.grid; y <= scene.length() + 1e-9; y += 5 * o.grid)
      cv::putText(img, std::to_string(static_cast<int>(std::lround(y))) + " m",
                  cv::Point(3, static_cast<int>((scene.length() - y) * ppm) + 14),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  if (o.outline_rocks) {
    const int thin = std::max(1, static_cast<int>(std::lround(ppm / 50)));
    for (const Rock& r : scene.rocks()) {
      const bool hazard = r.height > o.obst_height;
      const cv::Size axes(static_cast<int>(std::lround(r.semi_major * ppm * 16)),
                          static_cast<int>(std::lround(r.semi_minor * ppm * 16)));
      cv::ellipse(img, pt(r.x, r.y), axes, -r.orientation / kDeg, 0, 360,
                  hazard ? cv::Scalar(230, 90, 30) : cv::Scalar(40, 60, 90),
                  hazard ? thin + 1 : thin, cv::LINE_AA, kShift);
    }
  }
  for (const KeepOut& k : scene.keepOuts())
    cv::circle(img, pt(k.x, k.y), static_cast<int>(std::lround(k.radius * ppm * 16)),
               cv::Scalar(200, 200, 200), 1, cv::LINE_AA, kShift);
  const int thick = std::max(2, static_cast<int>(std::lround(ppm / 25)));
  for (const MapPath& p : o.paths) {
    std::vector<cv::Point> poly;
    for (const Vec2& q : p.points) poly.push_back(pt(q.x(), q.y()));
    if (poly.size() >= 2) cv::polylines(img, poly, false, p.colour, thick, cv::LINE_AA, kShift);
    if (!poly.empty())
      cv::circle(img, poly.back(), 3 * 16, p.colour, cv::FILLED, cv::LINE_AA, kShift);
    for (std::size_t i = p.number_every; p.number_every > 0 && i < p.points.size();
         i += p.number_every) {
      const cv::Point2d q = toPx(p.points[i].x(), p.points[i].y());
      const cv::Point at(static_cast<int>(q.x) + 4, static_cast<int>(q.y) - 4);
      cv::putText(img, std::to_string(i), at, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0),
                  3, cv::LINE_AA);
      cv::putText(img, std::to_string(i), at, cv::FONT_HERSHEY_SIMPLEX, 0.35, p.colour, 1,
                  cv::LINE_AA);
    }
  }
  if (o.goal) {
    const cv::Scalar green(255, 255, 255);
    cv::circle(img, pt(o.goal->x(), o.goal->y()),
               static_cast<int>(std::lround(o.goal_tolerance * ppm * 16)), green, thick,
               cv::LINE_AA, kShift);
    const double a = 0.15;
    cv::line(img, pt(o.goal->x() - a, o.goal->y() - a), pt(o.goal->x() + a, o.goal->y() + a), green,
             thick, cv::LINE_AA, kShift);
    cv::line(img, pt(o.goal->x() - a, o.goal->y() + a), pt(o.goal->x() + a, o.goal->y() - a), green,
             thick, cv::LINE_AA, kShift);
  }
  if (o.start) {
    const auto& s = *o.start;
    const double c = std::cos(s[2]), sn = std::sin(s[2]);
    auto corner = [&](double bx, double by) {
      return pt(s[0] + bx * c - by * sn, s[1] + bx * sn + by * c);
    };
    const double hl = o.rover.length / 2, hw = o.rover.width / 2;
    const std::vector<cv::Point> box{corner(hl, hw), corner(-hl, hw), corner(-hl, -hw),
                                     corner(hl, -hw)};
    const cv::Scalar blue(0, 220, 255);
    cv::polylines(img, box, true, blue, thick, cv::LINE_AA, kShift);
    cv::arrowedLine(img, corner(0, 0), corner(hl + 0.35, 0), blue, thick, cv::LINE_AA, kShift, 0.3);
  }
  int ty = 18;
  if (!o.title.empty()) {
    cv::putText(img, o.title, cv::Point(8, ty), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0),
                3, cv::LINE_AA);
    cv::putText(img, o.title, cv::Point(8, ty), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    ty += 18;
  }
  for (const MapPath& p : o.paths) {
    cv::line(img, cv::Point(10, ty - 4), cv::Point(34, ty - 4), p.colour, thick, cv::LINE_AA);
    cv::putText(img, p.name, cv::Point(40, ty), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0),
                3, cv::LINE_AA);
    cv::putText(img, p.name, cv::Point(40, ty), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    ty += 18;
  }
  return img;
}

}  // namespace ftsim::world
