#include "ftsim/app/traverse_output.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/json.h"
#include "ftsim/world/map.h"

namespace ftsim::app {

using namespace rh_proc;      // NOLINT: the flight software this layer drives
using namespace timing;       // NOLINT: modelled time
using namespace experiments;  // NOLINT
namespace {

constexpr double kDeg = 180 / std::numbers::pi;

std::string fmt(const char* f, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

std::string commandText(const nav::DriveCommand& c) {
  if (c.kind == nav::ArcKind::kPointTurn) return fmt("turn %+.0f deg", c.turn * kDeg);
  return fmt("%s arc k=%+.2f/m s=%+.2fm", c.kind == nav::ArcKind::kForward ? "fwd" : "back",
             c.curvature, c.length);
}

std::string kindKey(nav::ArcKind k) { return std::string(nav::toString(k)); }

std::string joinBytes(const std::vector<std::uint8_t>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + std::to_string(v[i]);
  return s;
}

template <class F>
void forEachStereo(const vision::StereoWorkCounts& w, F&& f) {
  w.forEach([&](const char* key, std::int64_t n, const char*) { f(std::string(key), n); });
}
template <class F>
void forEachGestalt(const nav::GestaltWorkCounts& w, F&& f) {
  w.visit([&](nav::GestaltStage, const char* key, std::uint64_t n) { f(std::string(key), n); });
}

void writePng(const std::string& path, const cv::Mat& img) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", img, buf)) throw std::runtime_error(path + ": PNG encoding failed");
  writeFileAtomically(path,
                      std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

// Goodness 0 (red) … 255 (green), as BGR.
cv::Scalar goodnessColour(int g) {
  const double t = std::clamp(g / 255.0, 0.0, 1.0);
  return cv::Scalar(40, 60 + 180 * t, 230 * (1 - t) + 20);
}

void title(cv::Mat& img, const std::string& text) {
  cv::rectangle(img, cv::Rect(0, 0, img.cols, 18), cv::Scalar(30, 30, 30), cv::FILLED);
  cv::putText(img, text, cv::Point(4, 13), cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

constexpr int kPanel = 420;

cv::Mat leftWithGrid(const CycleView& v) {
  cv::Mat bgr;
  cv::cvtColor(v.left_image, bgr, cv::COLOR_GRAY2BGR);
  const double sx = static_cast<double>(kPanel) / bgr.cols,
               sy = static_cast<double>(kPanel) / bgr.rows;
  cv::resize(bgr, bgr, cv::Size(kPanel, kPanel), 0, 0, cv::INTER_AREA);
  const nav::MapState& m = v.gestalt.map;
  const vision::Pose& est = v.record.estimate_before;
  const vision::CameraModel& cam = v.raw_models.left;
  // Outline every cell that has an elevation, coloured by its goodness, at
  // its elevation, as the rover believes it (estimated pose).
  for (int iy = 0; iy < m.yelts; ++iy)
    for (int ix = 0; ix < m.xelts; ++ix) {
      const std::size_t i = m.index(ix, iy);
      const float z = v.gestalt.analysis.elevation.empty() ? NAN : v.gestalt.analysis.elevation[i];
      if (!std::isfinite(z) || m.unknown[i]) continue;
      const double cx = m.cellCenterX(ix), cy = m.cellCenterY(iy), hx = m.xstep / 2,
                   hy = m.ystep / 2;
      std::vector<cv::Point> poly;
      for (const auto& [dx, dy] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}) {
        const vision::Projection p =
            vision::project(cam, est.toBody(vision::Vec3(cx + dx, cy + dy, z)));
        if (!p.ok()) break;
        poly.emplace_back(static_cast<int>(p.pixel.x() * sx), static_cast<int>(p.pixel.y() * sy));
      }
      if (poly.size() == 4)
        cv::polylines(bgr, poly, true, goodnessColour(m.goodness[i]), 1, cv::LINE_AA);
    }
  title(bgr, "1 left image, map cells (goodness)");
  return bgr;
}

cv::Mat elevationImage(const CycleView& v) {
  const cv::Mat& d = v.stereo.disparity;
  cv::Mat z8(d.rows, d.cols, CV_8UC1, cv::Scalar(0)), valid(d.rows, d.cols, CV_8UC1, cv::Scalar(0));
  // Height above the rover's ground plane, −0.3 … +0.5 m.
  for (std::size_t k = 0; k < v.stereo.points.size(); ++k) {
    const int px = static_cast<int>(v.stereo.pixels[k]);
    const double t = std::clamp((v.stereo.points[k].z() + 0.3) / 0.8, 0.0, 1.0);
    z8.at<std::uint8_t>(px / d.cols, px % d.cols) = static_cast<std::uint8_t>(1 + 254 * t);
    valid.at<std::uint8_t>(px / d.cols, px % d.cols) = 255;
  }
  cv::Mat colour;
  cv::applyColorMap(z8, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar(0, 0, 0), valid == 0);
  cv::resize(colour, colour, cv::Size(kPanel, kPanel), 0, 0, cv::INTER_NEAREST);
  title(colour, "2 elevation, rover frame (-0.3 m blue .. +0.5 m red)");
  return colour;
}

cv::Mat goodnessMap(const CycleView& v, const nav::GestaltParams& gp, const world::Scene* scene) {
  const nav::MapState& m = v.gestalt.map;
  const int cell = std::max(1, kPanel / std::max(m.xelts, m.yelts));
  cv::Mat img(kPanel, kPanel, CV_8UC3, cv::Scalar(20, 20, 20));
  auto toPx = [&](double x, double y) {
    const double fx = (x - (m.x0 + m.origin_ix * m.xstep)) / m.xstep * cell;
    const double fy = (y - (m.y0 + m.origin_iy * m.ystep)) / m.ystep * cell;
    return cv::Point(static_cast<int>(fx), m.yelts * cell - 1 - static_cast<int>(fy));
  };
  for (int iy = 0; iy < m.yelts; ++iy)
    for (int ix = 0; ix < m.xelts; ++ix) {
      const std::size_t i = m.index(ix, iy);
      const cv::Scalar c = m.unknown[i] ? cv::Scalar(90, 90, 90) : goodnessColour(m.goodness[i]);
      const int row = (m.yelts - 1 - iy) * cell;
      cv::rectangle(img, cv::Rect(ix * cell, row, cell, cell), c, cv::FILLED);
    }
  const vision::Pose& est = v.record.estimate_before;
  const nav::GestaltOutput& g = v.gestalt;
  if (scene) {
    // Ground truth: the rocks as they really lie around the rover (their
    // position relative to the true pose, placed at the estimated pose, so
    // odometry drift does not shift them against the rover): blue, taller
    // than obst-height; dark, taller than obst-height / 3.
    const vision::Pose& tru = v.record.true_before;
    const double dyaw = est.yaw - tru.yaw;
    const double c = std::cos(dyaw), sn = std::sin(dyaw);
    const double reach = 0.75 * std::max(m.xelts * m.xstep, m.yelts * m.ystep);
    for (const world::Rock& r : scene->rocks()) {
      if (r.height < gp.obst_height / 3) continue;
      const double dx = r.x - tru.x, dy = r.y - tru.y;
      if (std::hypot(dx, dy) > reach) continue;
      const cv::Point centre = toPx(est.x + c * dx - sn * dy, est.y + sn * dx + c * dy);
      const bool hazard = r.height > gp.obst_height;
      const cv::Size axes(
          std::max(1, static_cast<int>(std::lround(r.semi_major / m.xstep * cell))),
          std::max(1, static_cast<int>(std::lround(r.semi_minor / m.ystep * cell))));
      cv::ellipse(img, centre, axes, -(r.orientation + dyaw) * kDeg, 0, 360,
                  hazard ? cv::Scalar(255, 120, 40) : cv::Scalar(40, 40, 40), hazard ? 2 : 1,
                  cv::LINE_AA);
    }
  }
  for (std::size_t a = 0; a < g.arcs.size(); ++a) {
    if (g.arcs[a].kind == nav::ArcKind::kPointTurn) continue;
    const double len = (g.arcs[a].kind == nav::ArcKind::kForward ? 1 : -1) * g.eval_length;
    std::vector<cv::Point> pts;
    for (const auto& p : arcPoints(est, g.arcs[a].curvature, len))
      pts.push_back(toPx(p.x(), p.y()));
    const int vote = g.merged.goodness[a];
    const cv::Scalar c = g.vetoed[a] ? cv::Scalar(0, 0, 160) : cv::Scalar(vote, vote, vote);
    cv::polylines(img, pts, false, c, 1, cv::LINE_AA);
  }
  const nav::Arc& chosen = g.arcs[g.chosen];
  if (chosen.kind != nav::ArcKind::kPointTurn) {
    std::vector<cv::Point> pts;
    for (const auto& p : arcPoints(est, chosen.curvature, g.command.length))
      pts.push_back(toPx(p.x(), p.y()));
    cv::polylines(img, pts, false, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
  }
  // Rover footprint at the estimate.
  const double c = std::cos(est.yaw), s = std::sin(est.yaw), hl = gp.rover_length / 2,
               hw = gp.rover_width / 2;
  std::vector<cv::Point> box;
  for (const auto& [dx, dy] : {std::pair{hl, hw}, {hl, -hw}, {-hl, -hw}, {-hl, hw}})
    box.push_back(toPx(est.x + c * dx - s * dy, est.y + s * dx + c * dy));
  cv::polylines(img, box, true, cv::Scalar(255, 200, 0), 2, cv::LINE_AA);
  title(img, scene ? "3 goodness (grey unknown), arcs by vote, true rocks (blue > h)"
                   : "3 local goodness map (grey unknown), arcs by merged vote");
  return img;
}

cv::Mat voteRows(const CycleView& v) {
  cv::Mat img(kPanel, kPanel, CV_8UC3, cv::Scalar(245, 245, 245));
  const nav::GestaltOutput& g = v.gestalt;
  const int n = static_cast<int>(g.arcs.size());
  const int col = std::max(1, (kPanel - 80) / std::max(1, n)), x0 = 70, h = 36;
  const nav::VoteRow* rows[3] = {&g.waypoint, &g.hazard, &g.merged};
  const char* names[3] = {"waypoint", "hazard", "merged"};
  const int y0s[3] = {40, 90, 140};
  const int best = n ? *std::max_element(g.merged.goodness.begin(), g.merged.goodness.end()) : 0;
  for (int r = 0; r < 3; ++r) {
    cv::putText(img, names[r], cv::Point(4, y0s[r] + h / 2 + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (int a = 0; a < n; ++a) {
      const int gv = rows[r]->goodness[a];
      cv::rectangle(img, cv::Rect(x0 + a * col, y0s[r], col, h), cv::Scalar(gv, gv, gv),
                    cv::FILLED);
      if (g.arcs[a].kind != (a ? g.arcs[a - 1].kind : g.arcs[a].kind))
        cv::line(img, cv::Point(x0 + a * col, y0s[r] - 3), cv::Point(x0 + a * col, y0s[r] + h + 3),
                 cv::Scalar(200, 80, 0), 1);
    }
  }
  for (int a = 0; a < n; ++a)
    if (g.merged.goodness[a] == best)
      cv::line(img, cv::Point(x0 + a * col, y0s[2] + h + 4),
               cv::Point(x0 + (a + 1) * col - 1, y0s[2] + h + 4), cv::Scalar(0, 170, 0), 3);
  cv::rectangle(img,
                cv::Rect(x0 + static_cast<int>(g.chosen) * col - 1, y0s[2] - 2, col + 2, h + 4),
                cv::Scalar(0, 170, 0), 2);
  const CycleRecord& rec = v.record;
  const std::string lines[] = {
      fmt("cycle %d   arcs: forward | backward | turns", rec.cycle),
      fmt("estimate  x %.2f  y %.2f  yaw %.0f deg", rec.estimate_before.x, rec.estimate_before.y,
          rec.estimate_before.yaw * kDeg),
      fmt("true      x %.2f  y %.2f  yaw %.0f deg", rec.true_before.x, rec.true_before.y,
          rec.true_before.yaw * kDeg),
      fmt("chosen #%u: %s", g.chosen, commandText(g.command).c_str()),
      fmt("best forward vote %d%s; %zu range points", g.best_forward,
          rec.rear_imaged ? " (rear imaged)" : "", rec.stereo_points),
      fmt("goal distance (estimate) %.2f m; arcs evaluated to %.2f m", g.goal_distance,
          g.eval_length),
  };
  int y = 220;
  for (const auto& l : lines) {
    cv::putText(img, l, cv::Point(6, y), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    y += 22;
  }
  title(img, "4 votes: waypoint, hazard, merged (chosen boxed)");
  return img;
}

}  // namespace

std::vector<vision::Vec2> arcPoints(const vision::Pose& pose, double curvature, double length) {
  std::vector<vision::Vec2> pts;
  const int n = std::max(2, static_cast<int>(std::abs(length) / 0.02));
  for (int i = 0; i <= n; ++i) {
    const double s = length * i / n;
    const double th = pose.yaw + curvature * s;
    if (std::abs(curvature) < 1e-9)
      pts.emplace_back(pose.x + s * std::cos(pose.yaw), pose.y + s * std::sin(pose.yaw));
    else
      pts.emplace_back(pose.x + (std::sin(th) - std::sin(pose.yaw)) / curvature,
                       pose.y - (std::cos(th) - std::cos(pose.yaw)) / curvature);
  }
  return pts;
}

std::string formatCycleLine(const CycleRecord& r) {
  return fmt(
      "cycle %3d  true (%6.2f, %6.2f, %4.0f deg)  est (%6.2f, %6.2f)  %-26s  %5zu pts  goal %5.2f "
      "m%s%s",
      r.cycle, r.true_after.x, r.true_after.y, r.true_after.yaw * kDeg, r.estimate_after.x,
      r.estimate_after.y, commandText(r.command).c_str(), r.stereo_points, r.distance_to_goal,
      r.rear_imaged ? "  rear" : "",
      r.hazards ? ("  HAZARD " + world::hazardText(r.hazards)).c_str() : "");
}

std::string formatSummary(const world::ScenarioParams& s, const TraverseSummary& sum) {
  return fmt(
      "traverse %s (seed %llu): %s after %d cycles; path %.2f m for %.2f m straight (ratio %.2f); "
      "%.2f m from the goal (%.2f m by the rover's estimate); hazards: %s\n",
      s.name.c_str(), static_cast<unsigned long long>(sum.seed),
      std::string(toString(sum.end)).c_str(), sum.cycles, sum.path_length, sum.straight_distance,
      sum.straight_distance > 0 ? sum.path_length / sum.straight_distance : 0.0, sum.final_distance,
      sum.final_estimated_distance, world::hazardText(sum.hazards).c_str());
}

std::string summaryJson(const world::ScenarioParams& s, const TraverseSummary& sum) {
  return JsonLine()
      .add("scenario", s.name)
      .add("seed", sum.seed)
      .add("end", toString(sum.end))
      .add("reached_goal", sum.end == TraverseEnd::kReachedGoal)
      .add("cycles", sum.cycles)
      .add("path_length_m", sum.path_length)
      .add("straight_distance_m", sum.straight_distance)
      .add("final_distance_m", sum.final_distance)
      .add("final_estimated_distance_m", sum.final_estimated_distance)
      .add("hazards", world::hazardText(sum.hazards))
      .str();
}

std::string cycleJson(const CycleRecord& r) {
  JsonLine j;
  j.add("cycle", r.cycle)
      .add("mission_start_s", r.start.seconds())
      .add("mission_end_s", r.end.seconds())
      .add("master_state_digest", r.state_digest.hex())
      .add("true_x", r.true_before.x)
      .add("true_y", r.true_before.y)
      .add("true_yaw", r.true_before.yaw)
      .add("est_x", r.estimate_before.x)
      .add("est_y", r.estimate_before.y)
      .add("est_yaw", r.estimate_before.yaw)
      .add("true_x_after", r.true_after.x)
      .add("true_y_after", r.true_after.y)
      .add("true_yaw_after", r.true_after.yaw)
      .add("est_x_after", r.estimate_after.x)
      .add("est_y_after", r.estimate_after.y)
      .add("est_yaw_after", r.estimate_after.yaw)
      .add("chosen_arc", r.chosen)
      .add("command", kindKey(r.command.kind))
      .add("curvature", r.command.curvature)
      .add("length", r.command.length)
      .add("turn", r.command.turn)
      .add("waypoint_votes", r.waypoint.goodness)
      .add("hazard_votes", r.hazard.goodness)
      .add("merged_votes", r.merged.goodness)
      .add("rear_imaged", r.rear_imaged)
      .add("safe", r.safe)
      .add("hazards", world::hazardText(r.hazards))
      .add("distance_to_goal", r.distance_to_goal)
      .add("path_length", r.path_length)
      .add("odometry_error", r.odometry_error)
      .add("stereo_points", r.stereo_points)
      .add("points_self_masked", r.points_self_masked)
      .add("points_out_of_range", r.points_out_of_range)
      .add("gestalt_points", r.gestalt_points);
  JsonLine sw, gw;
  forEachStereo(r.stereo_work, [&](const std::string& k, std::int64_t n) { sw.add(k, n); });
  forEachGestalt(r.gestalt_work, [&](const std::string& k, std::uint64_t n) { gw.add(k, n); });
  j.raw("stereo_work", sw.str()).raw("gestalt_work", gw.str());
  j.add("host_render_ms", r.host_render_ms)
      .add("host_stereo_ms", r.host_stereo_ms)
      .add("host_gestalt_ms", r.host_gestalt_ms)
      .add("host_drive_ms", r.host_drive_ms);
  return j.str();
}

std::string cycleCsvHeader() {
  std::string h =
      "cycle,mission_start_s,mission_end_s,master_state_digest,true_x,true_y,true_yaw,est_x,est_y,"
      "est_yaw,true_x_after,true_y_after,true_yaw_after,"
      "est_x_after,"
      "est_y_after,est_yaw_after,chosen_arc,command,curvature,length,turn,rear_imaged,safe,hazards,"
      "distance_to_goal,"
      "path_length,odometry_error,stereo_points,points_self_masked,points_out_of_range,"
      "gestalt_points";
  forEachStereo({}, [&](const std::string& k, std::int64_t) { h += ",stereo." + k; });
  forEachGestalt({}, [&](const std::string& k, std::uint64_t) { h += ",gestalt." + k; });
  return h +
         ",waypoint_votes,hazard_votes,merged_votes,host_render_ms,host_stereo_ms,host_gestalt_ms,"
         "host_drive_ms\n";
}

std::string cycleCsvRow(const CycleRecord& r) {
  std::string s = fmt(
      "%d,%.9f,%.9f,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%u,%s,%.6f,"
      "%.6f,%.6f,%d,%d,%s,%.6f,%.6f,%.6f,%zu,%zu,%zu,%zu",
      r.cycle, r.start.seconds(), r.end.seconds(), r.state_digest.hex().c_str(), r.true_before.x,
      r.true_before.y, r.true_before.yaw, r.estimate_before.x, r.estimate_before.y,
      r.estimate_before.yaw, r.true_after.x, r.true_after.y, r.true_after.yaw, r.estimate_after.x,
      r.estimate_after.y, r.estimate_after.yaw, r.chosen, kindKey(r.command.kind).c_str(),
      r.command.curvature, r.command.length, r.command.turn, r.rear_imaged ? 1 : 0, r.safe ? 1 : 0,
      world::hazardText(r.hazards).c_str(), r.distance_to_goal, r.path_length, r.odometry_error,
      r.stereo_points, r.points_self_masked, r.points_out_of_range, r.gestalt_points);
  forEachStereo(r.stereo_work,
                [&](const std::string&, std::int64_t n) { s += "," + std::to_string(n); });
  forEachGestalt(r.gestalt_work,
                 [&](const std::string&, std::uint64_t n) { s += "," + std::to_string(n); });
  s += ",\"" + joinBytes(r.waypoint.goodness) + "\",\"" + joinBytes(r.hazard.goodness) + "\",\"" +
       joinBytes(r.merged.goodness) + "\"";
  s += fmt(",%.3f,%.3f,%.3f,%.3f\n", r.host_render_ms, r.host_stereo_ms, r.host_gestalt_ms,
           r.host_drive_ms);
  return s;
}

cv::Mat diagnosticPicture(const CycleView& view, const nav::GestaltParams& gestalt,
                          const world::Scene* scene) {
  cv::Mat top, bottom, all;
  cv::hconcat(leftWithGrid(view), elevationImage(view), top);
  cv::hconcat(goodnessMap(view, gestalt, scene), voteRows(view), bottom);
  cv::vconcat(top, bottom, all);
  return all;
}

cv::Mat traverseMap(const world::Scene& scene, const world::ScenarioParams& s,
                    const world::RoverParams& rover, const std::vector<CycleRecord>& records,
                    const TraverseSummary& sum) {
  world::MapOptions o;
  o.px_per_m = std::clamp(1000.0 / std::max(scene.width(), scene.length()), 10.0, 80.0);
  o.obst_height = rover.obst_height;
  o.start = std::array<double, 3>{s.start[0], s.start[1], s.startYaw()};
  o.goal = s.goalPoint();
  o.goal_tolerance = s.goal_tolerance;
  o.rover = rover;
  world::MapPath truth{"true path", {}, cv::Scalar(60, 200, 60)};
  world::MapPath estimate{"estimated path (numbered steps)", {}, cv::Scalar(60, 60, 230)};
  truth.points.emplace_back(s.start[0], s.start[1]);
  estimate.points.emplace_back(s.start[0], s.start[1]);
  for (const auto& r : records) {
    truth.points.emplace_back(r.true_after.x, r.true_after.y);
    estimate.points.emplace_back(r.estimate_after.x, r.estimate_after.y);
  }
  estimate.number_every = static_cast<int>(std::max<std::size_t>(1, records.size() / 40));
  o.paths = {estimate, truth};
  o.title = fmt("%s seed %llu: %s after %d cycles, path %.1f m", s.name.c_str(),
                static_cast<unsigned long long>(sum.seed), std::string(toString(sum.end)).c_str(),
                sum.cycles, sum.path_length);
  return world::drawMap(scene, o);
}

TraverseWriter::TraverseWriter(std::string dir, const world::ScenarioParams& scenario,
                               const Config& config, const world::Scene* scene)
    : dir_(std::move(dir)), scenario_(scenario), config_(config), scene_(scene) {
  if (dir_.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw InputError(dir_ + ": cannot create output directory: " + ec.message());
  csv_ = cycleCsvHeader();
}

void TraverseWriter::cycle(const CycleRecord& r, const CycleView* picture) {
  if (dir_.empty()) return;
  csv_ += cycleCsvRow(r);
  jsonl_ += cycleJson(r) + "\n";
  if (picture)
    writePng(fmt("%s/diagnostic_%03d.png", dir_.c_str(), r.cycle),
             diagnosticPicture(*picture, config_.gestalt, scene_));
}

void TraverseWriter::finish(const YardTraverse& t, const TraverseSummary& sum) {
  if (dir_.empty()) return;
  writeFileAtomically(dir_ + "/cycles.csv", csv_);
  writeFileAtomically(dir_ + "/cycles.jsonl", jsonl_);
  writePng(dir_ + "/traverse.png",
           traverseMap(t.scene(), scenario_, config_.world.rover, t.records(), sum));
}

}  // namespace ftsim::app
