// `ftsim camera …`: project, unproject, info and check on a JPL model file.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <sstream>

#include "ftsim/app/cli.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/json.h"
#include "ftsim/vision/camera_model.h"
#include "ftsim/vision/camera_model_check.h"
#include "ftsim/vision/camera_model_io.h"

namespace ftsim::app {

using namespace rh_proc;      // NOLINT: the flight software this layer drives
using namespace timing;       // NOLINT: modelled time
using namespace experiments;  // NOLINT
namespace {

using vision::CameraModel;

void modelOption(po::options_description& d) {
  d.add_options()("model", po::value<std::string>()->required()->value_name("FILE"),
                  "camera model file, JPL CAHV/CAHVOR/CAHVORE text (required)");
}

// Reads every line of stdin as `n` numbers before anything is printed, so a
// malformed line fails the command without partial output.
std::vector<std::vector<double>> readRows(std::istream& in, std::size_t n, const char* what) {
  std::vector<std::vector<double>> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream s(line);
    std::vector<double> row;
    std::string tok;
    while (s >> tok) {
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (end != tok.c_str() + tok.size())
        throw InputError("stdin:" + std::to_string(lineno) + ": '" + tok +
                         "' is not a number (expected '" + what + "')");
      row.push_back(v);
    }
    if (row.empty()) continue;
    if (row.size() != n)
      throw InputError("stdin:" + std::to_string(lineno) + ": expected " + std::to_string(n) +
                       " numbers '" + what + "', got " + std::to_string(row.size()));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

int runProject(const CommandContext& ctx) {
  const CameraModel m = vision::readCameraModel(ctx.vm["model"].as<std::string>());
  const auto rows = readRows(std::cin, 3, "X Y Z");
  std::string out;
  for (const auto& r : rows) {
    const vision::Projection p = vision::project(m, vision::Vec3(r[0], r[1], r[2]));
    out += p.ok() ? num(p.pixel.x()) + " " + num(p.pixel.y()) + "\n" : "nan nan\n";
  }
  ctx.out << out;
  return kExitOk;
}

int runUnproject(const CommandContext& ctx) {
  const CameraModel m = vision::readCameraModel(ctx.vm["model"].as<std::string>());
  const auto rows = readRows(std::cin, 2, "x y");
  std::string out;
  for (const auto& r : rows) {
    const vision::Ray ray = vision::unproject(m, vision::Vec2(r[0], r[1]));
    if (!ray.ok()) {
      out += "nan nan nan nan nan nan\n";
      continue;
    }
    for (int k = 0; k < 3; ++k) out += num(ray.origin[k]) + " ";
    for (int k = 0; k < 3; ++k) out += num(ray.direction[k]) + (k < 2 ? " " : "\n");
  }
  ctx.out << out;
  return kExitOk;
}

double deg(double rad) { return rad * 180 / std::numbers::pi; }

int runInfo(const CommandContext& ctx) {
  const std::string path = ctx.vm["model"].as<std::string>();
  const CameraModel m = vision::readCameraModel(path);
  const vision::CahvInternals in = vision::internals(m);
  const vision::FieldOfView fov = vision::fieldOfView(m);
  if (ctx.json) {
    ctx.out << JsonLine()
                   .add("model", path)
                   .add("type", vision::toString(m.type))
                   .add("width_px", m.width)
                   .add("height_px", m.height)
                   .add("linearity",
                        m.type == vision::CameraModelType::kCahvore ? m.linearity : 1.0)
                   .add("hfov_deg", deg(fov.horizontal))
                   .add("vfov_deg", deg(fov.vertical))
                   .add("dfov_deg", deg(fov.diagonal))
                   .add("focal_h_px", in.hs)
                   .add("focal_v_px", in.vs)
                   .add("center_h_px", in.hc)
                   .add("center_v_px", in.vc)
            << "\n";
    return kExitOk;
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "model          %s\n"
                "type           %s%s\n"
                "image size     %d x %d px\n"
                "field of view  %.3f deg horizontal, %.3f deg vertical, %.3f deg diagonal\n"
                "focal length   %.4f px horizontal (hs), %.4f px vertical (vs)\n"
                "image centre   %.4f, %.4f px (hc, vc)\n",
                path.c_str(), std::string(vision::toString(m.type)).c_str(),
                m.type == vision::CameraModelType::kCahvore
                    ? (", linearity " + num(m.linearity)).c_str()
                    : "",
                m.width, m.height, deg(fov.horizontal), deg(fov.vertical), deg(fov.diagonal), in.hs,
                in.vs, in.hc, in.vc);
  ctx.out << buf;
  return kExitOk;
}

int runCheck(const CommandContext& ctx) {
  const CameraCheckParams& p = ctx.config.camera_check;
  const std::string path = ctx.vm.count("model") ? ctx.vm["model"].as<std::string>() : p.model;
  const CameraModel m = vision::readCameraModel(path);
  const vision::RoundTripStats rt = vision::roundTrip(m, p.grid_step);
  const vision::JacobianStats jc = vision::jacobianCheck(m);
  // A ground point straight ahead of the camera (along the horizontal part of
  // its axis, on the plane z = 0 of the model frame).
  vision::Vec3 ahead(m.a.x(), m.a.y(), 0);
  ahead.normalize();
  const vision::Vec3 probe = vision::Vec3(m.c.x(), m.c.y(), 0) + p.probe_ahead * ahead;
  const vision::Projection pr = vision::project(m, probe);
  const bool probe_inside = pr.ok() && pr.pixel.x() >= -0.5 && pr.pixel.y() >= -0.5 &&
                            pr.pixel.x() <= m.width - 0.5 && pr.pixel.y() <= m.height - 0.5;
  const bool rt_ok = rt.failed == 0 && rt.max_error <= p.max_roundtrip;
  const bool jc_ok = jc.points > 0 && jc.max_rel_error <= p.max_jacobian_rel;
  const bool pass = rt_ok && jc_ok && probe_inside;
  const vision::FieldOfView fov = vision::fieldOfView(m);
  if (ctx.json) {
    ctx.out << JsonLine()
                   .add("model", path)
                   .add("type", vision::toString(m.type))
                   .add("width_px", m.width)
                   .add("height_px", m.height)
                   .add("hfov_deg", deg(fov.horizontal))
                   .add("vfov_deg", deg(fov.vertical))
                   .add("roundtrip_pixels", rt.pixels)
                   .add("roundtrip_failed", rt.failed)
                   .add("roundtrip_max_px", rt.max_error)
                   .add("roundtrip_mean_px", rt.mean_error)
                   .add("jacobian_points", jc.points)
                   .add("jacobian_max_rel_err", jc.max_rel_error)
                   .add("probe_x_m", probe.x())
                   .add("probe_y_m", probe.y())
                   .add("probe_z_m", probe.z())
                   .add("probe_pixel_x", pr.ok() ? pr.pixel.x() : std::nan(""))
                   .add("probe_pixel_y", pr.ok() ? pr.pixel.y() : std::nan(""))
                   .add("probe_inside", probe_inside)
                   .add("pass", pass)
            << "\n";
    return pass ? kExitOk : kExitFailure;
  }
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "camera check   %s\n"
      "  model        %s, %d x %d px, field of view %.2f x %.2f deg\n"
      "  round trip   %ld pixels every %.3g px, %ld failed, max error %.3g px, mean %.3g px "
      "(limit %.3g)  %s\n"
      "  jacobian     %ld points, max relative error %.3g vs central differences (limit %.3g)  %s\n"
      "  probe        ground point %.3g m ahead (%.3f, %.3f, %.3f) m -> pixel (%.2f, %.2f)  %s\n"
      "result         %s\n",
      path.c_str(), std::string(vision::toString(m.type)).c_str(), m.width, m.height,
      deg(fov.horizontal), deg(fov.vertical), rt.pixels, p.grid_step, rt.failed, rt.max_error,
      rt.mean_error, p.max_roundtrip, rt_ok ? "PASS" : "FAIL", jc.points, jc.max_rel_error,
      p.max_jacobian_rel, jc_ok ? "PASS" : "FAIL", p.probe_ahead, probe.x(), probe.y(), probe.z(),
      pr.ok() ? pr.pixel.x() : std::nan(""), pr.ok() ? pr.pixel.y() : std::nan(""),
      probe_inside ? "inside the image  PASS" : "not imaged  FAIL", pass ? "PASS" : "FAIL");
  ctx.out << buf;
  return pass ? kExitOk : kExitFailure;
}

}  // namespace

std::vector<CommandSpec> cameraCommands() {
  return {
      {"camera project", "project 'X Y Z' lines on stdin to 'x y' pixels (nan nan if not imaged)",
       "--model FILE < points.txt", modelOption, runProject},
      {"camera unproject", "unproject 'x y' lines on stdin to 'ox oy oz dx dy dz' rays",
       "--model FILE < pixels.txt", modelOption, runUnproject},
      {"camera info", "print a model's type, image size, field of view and focal length",
       "--model FILE [--json]", modelOption, runInfo, false, true},
      {"camera check",
       "self-check a model: round trip, Jacobian, a ground point ahead (default: MSL Navcam)",
       "[--model FILE] [--config FILE] [--json]",
       [](po::options_description& d) {
         d.add_options()("model", po::value<std::string>()->value_name("FILE"),
                         "camera model file (default: camera-check.model from the config)");
       },
       runCheck, true, true},
  };
}

}  // namespace ftsim::app
