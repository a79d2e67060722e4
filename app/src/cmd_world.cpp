// `ftsim world …`: the simulated Mars yard — map, render, drive.
//
// Every command works on a scenario: the built-in default (a ~17 m traverse
// of a Pathfinder yard) or `--scenario FILE`, with --site, --seed, --k,
// --slope-deg and the sun overridable on the command line. The seed is
// printed: every random choice of the world flows from it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <numbers>
#include <sstream>

#include "ftsim/app/cli.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/json.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/vision/camera_model_io.h"
#include "ftsim/world/camera_rig.h"
#include "ftsim/world/image_io.h"
#include "ftsim/world/map.h"
#include "ftsim/world/render.h"
#include "ftsim/world/rover.h"
#include "ftsim/world/scenario.h"
#include "ftsim/world/scene.h"
#include "ftsim/world/text_io.h"

namespace ftsim::app {

using namespace rh_proc;      // NOLINT: the flight software this layer drives
using namespace timing;       // NOLINT: modelled time
using namespace experiments;  // NOLINT
namespace {

using vision::Pose;
using world::ScenarioParams;
using world::Scene;

constexpr double kDeg = std::numbers::pi / 180;

void sceneOptions(po::options_description& d) {
  d.add_options()("scenario", po::value<std::string>()->value_name("FILE"),
                  "scenario YAML (configs/scenarios/*.yaml; default: the built-in ~17 m "
                  "Pathfinder traverse)")(
      "site", po::value<std::string>()->value_name("NAME|FILE"),
      "pathfinder, gusev, insight or phoenix, or a yard YAML such as configs/sites/gusev.yaml "
      "(default: the scenario's)")("seed", po::value<std::uint64_t>()->value_name("N"),
                                   "world seed (default: the scenario's)")(
      "k", po::value<double>()->value_name("K"),
      "free Golombek rock abundance in [0.01, 0.5] (default: the site's)")(
      "slope-deg", po::value<double>()->value_name("DEG"),
      "regional slope (default: the scenario's)")(
      "slope-azimuth-deg", po::value<double>()->value_name("DEG"),
      "uphill direction, counter-clockwise from east (default: the scenario's)")(
      "sun-elevation", po::value<double>()->value_name("DEG"),
      "sun elevation (default: the scenario's)")(
      "sun-azimuth", po::value<double>()->value_name("DEG"),
      "sun azimuth, counter-clockwise from east (default: the scenario's)");
}

struct World {
  ScenarioParams scenario;
  world::YardParams yard;
  std::string site;  // as printed
};

std::vector<double> parseList(const std::string& text, std::size_t n, const std::string& option,
                              const char* form) {
  std::vector<double> v;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(x))
      throw UsageError(option + " '" + text + "': expected " + form);
    v.push_back(x);
  }
  if (v.size() != n) throw UsageError(option + " '" + text + "': expected " + form);
  return v;
}

World loadWorld(const po::variables_map& vm) {
  World w;
  if (vm.count("scenario"))
    w.scenario = loadParams<ScenarioParams>(vm["scenario"].as<std::string>());
  ScenarioParams& s = w.scenario;
  std::optional<world::YardParams> yard_file;
  if (vm.count("site")) {
    const std::string site = vm["site"].as<std::string>();
    bool named = false;
    for (const auto& n : enumNames(world::Site{}))
      if (site == n.name) {
        s.site = n.value;
        named = true;
      }
    if (!named) {
      if (site.find('/') == std::string::npos && site.find(".y") == std::string::npos) {
        std::vector<std::string> names;
        for (const auto& n : enumNames(world::Site{})) names.emplace_back(n.name);
        const std::string near = nearestSpelling(site, names);
        throw UsageError("--site '" + site +
                         "': expected pathfinder, gusev, insight, phoenix or a "
                         "yard YAML file" +
                         (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      }
      yard_file = loadParams<world::YardParams>(site);
      w.site = site;
    }
  }
  if (vm.count("seed")) s.seed = vm["seed"].as<std::uint64_t>();
  if (vm.count("k")) s.rock_abundance = vm["k"].as<double>();
  if (vm.count("slope-deg")) s.slope_deg = vm["slope-deg"].as<double>();
  if (vm.count("slope-azimuth-deg")) s.slope_azimuth_deg = vm["slope-azimuth-deg"].as<double>();
  if (vm.count("sun-elevation")) s.sun.elevation_deg = vm["sun-elevation"].as<double>();
  if (vm.count("sun-azimuth")) s.sun.azimuth_deg = vm["sun-azimuth"].as<double>();
  if (const auto err = s.validate())
    throw UsageError("scenario " + err->key + " = '" + err->value + "': expected " + err->expected);
  if (yard_file) {
    w.yard = *yard_file;
    if (s.rock_abundance > 0) w.yard.rocks.abundance = s.rock_abundance;
    if (vm.count("slope-deg")) w.yard.terrain.slope_deg = s.slope_deg;
    if (vm.count("slope-azimuth-deg")) w.yard.terrain.slope_azimuth_deg = s.slope_azimuth_deg;
    if (const auto err = w.yard.validate())
      throw UsageError("yard " + err->key + " = '" + err->value + "': expected " + err->expected);
  } else {
    w.yard = world::yardFor(s);
    w.site = std::string(world::toString(s.site));
  }
  return w;
}

Scene makeScene(const World& w) {
  return Scene::generate(w.yard, w.scenario.seed, world::keepOutsFor(w.scenario));
}

std::string num(double v, int prec = 3) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : (v < 0 ? "-inf" : "nan");
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string sceneLine(const World& w, const Scene& scene) {
  return "site " + w.site + ", k = " + num(w.yard.rocks.abundance, 3) + ", seed " +
         std::to_string(w.scenario.seed) + ", " + num(scene.width(), 1) + " m x " +
         num(scene.length(), 1) + " m at " + num(w.yard.terrain.cell * 100, 1) + " cm, " +
         std::to_string(scene.rocks().size()) + " rocks";
}

int countTaller(const Scene& scene, double h) {
  int n = 0;
  for (const auto& r : scene.rocks()) n += r.height > h ? 1 : 0;
  return n;
}

// ---------------------------------------------------------------- map
int runMap(const CommandContext& ctx) {
  const World w = loadWorld(ctx.vm);
  const std::string out = ctx.vm["out"].as<std::string>();
  const double ppm = ctx.vm["px-per-m"].as<double>();
  if (!(ppm > 0 && ppm <= 200)) throw UsageError("--px-per-m: expected a value in (0, 200]");
  std::vector<world::PosePath> paths;
  if (ctx.vm.count("path")) {
    const std::string p = ctx.vm["path"].as<std::string>();
    paths = world::parsePathCsv(readFile(p), p);
  }
  world::MapOptions o;
  o.px_per_m = ppm;
  o.rover = ctx.config.world.rover;
  o.obst_height = ctx.config.world.rover.obst_height;
  if (!ctx.vm["no-markers"].as<bool>()) {
    o.start = {w.scenario.start[0], w.scenario.start[1], w.scenario.startYaw()};
    o.goal = w.scenario.goalPoint();
    o.goal_tolerance = w.scenario.goal_tolerance;
  }
  const cv::Scalar colours[] = {cv::Scalar(40, 220, 255), cv::Scalar(60, 200, 60),
                                cv::Scalar(40, 40, 230)};
  // Odometry under the truth, as in the seed's Figure 4 (red estimate, green truth).
  std::stable_sort(paths.begin(), paths.end(), [](const auto& a, const auto& b) {
    return (a.name == "odometry") > (b.name == "odometry");
  });
  for (const auto& p : paths)
    o.paths.push_back({p.name, p.points,
                       p.name == "true"       ? colours[1]
                       : p.name == "odometry" ? colours[2]
                                              : colours[0]});
  const Scene scene = makeScene(w);
  o.title = w.site + "  k=" + num(w.yard.rocks.abundance, 2) + "  seed " +
            std::to_string(w.scenario.seed);
  const cv::Mat img = world::drawMap(scene, o);
  world::writePng(out, img);
  const double area = scene.rockArea();
  if (ctx.json) {
    ctx.out << JsonLine()
                   .add("site", w.site)
                   .add("k", w.yard.rocks.abundance)
                   .add("seed", w.scenario.seed)
                   .add("width_m", scene.width())
                   .add("length_m", scene.length())
                   .add("rocks", scene.rocks().size())
                   .add("rocks_taller_than_obst", countTaller(scene, o.obst_height))
                   .add("rock_area_fraction", world::rockAreaFraction(scene.rocks(), 0, area))
                   .add("model_area_fraction",
                        world::golombekArea(w.yard.rocks.abundance, w.yard.rocks.min_diameter))
                   .add("out", out)
                   .add("width_px", img.cols)
                   .add("height_px", img.rows)
            << "\n";
  } else {
    ctx.out << "yard   " << sceneLine(w, scene) << "\n"
            << "rocks  " << countTaller(scene, o.obst_height) << " taller than "
            << num(o.obst_height, 2) << " m; rock area fraction "
            << num(world::rockAreaFraction(scene.rocks(), 0, area), 4)
            << " (model F(D>=" << num(w.yard.rocks.min_diameter, 2) << " m) = "
            << num(world::golombekArea(w.yard.rocks.abundance, w.yard.rocks.min_diameter), 4)
            << ")\n"
            << "wrote  " << out << " (" << img.cols << " x " << img.rows << " px, " << num(ppm, 1)
            << " px/m)\n";
  }
  return kExitOk;
}

// ---------------------------------------------------------------- render
int runRender(const CommandContext& ctx) {
  const World w = loadWorld(ctx.vm);
  const std::string cam = ctx.vm["camera"].as<std::string>();
  const world::CameraMountParams* mount = ctx.config.world.cameras.find(cam);
  if (!mount) {
    const auto names = world::CameraRigsParams::names();
    const std::string near = nearestSpelling(cam, names);
    throw UsageError("--camera '" + cam + "': expected front_haz, front_nav, rear_haz or body" +
                     (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  }
  double x = w.scenario.start[0], y = w.scenario.start[1], yaw = w.scenario.startYaw();
  if (ctx.vm.count("pose")) {
    const auto v = parseList(ctx.vm["pose"].as<std::string>(), 3, "--pose", "x,y,yaw (m, m, deg)");
    x = v[0];
    y = v[1];
    yaw = v[2] * kDeg;
  }
  const std::string left = ctx.vm["out-left"].as<std::string>();
  const std::string right = ctx.vm["out-right"].as<std::string>();
  const std::uint64_t frame = ctx.vm["frame"].as<std::uint64_t>();
  world::RenderParams rp = ctx.config.world.render;
  if (ctx.vm["no-shadows"].as<bool>()) rp.shadows = false;
  const Scene scene = makeScene(w);
  if (!scene.terrain().heights().contains(x, y))
    throw UsageError("--pose " + num(x, 3) + "," + num(y, 3) + ": expected a point inside the " +
                     num(scene.width(), 1) + " m x " + num(scene.length(), 1) + " m yard");
  const world::RoverParams& rover = ctx.config.world.rover;
  const Pose pose = world::settle(scene.terrain(), rover, x, y, yaw);
  const world::StereoRig rig(cam, *mount, rover);
  const world::StereoRenderer renderer(scene, rover, rp, w.scenario.sun);
  const world::StereoFrame f = renderer.render(rig, pose, frame);
  world::writePng(left, f.left.image);
  world::writePng(right, f.right.image);
  if (ctx.vm.count("out-range"))
    world::writePfm(ctx.vm["out-range"].as<std::string>(), f.left.range);
  if (ctx.vm.count("out-range-right"))
    world::writePfm(ctx.vm["out-range-right"].as<std::string>(), f.right.range);
  if (ctx.vm.count("out-left-model"))
    vision::writeCameraModel(ctx.vm["out-left-model"].as<std::string>(), f.left.model);
  if (ctx.vm.count("out-right-model"))
    vision::writeCameraModel(ctx.vm["out-right-model"].as<std::string>(), f.right.model);
  long surface = 0, sky = 0, none = 0;
  double sum = 0, lo = std::numeric_limits<double>::infinity();
  for (int r = 0; r < f.left.range.rows; ++r)
    for (int c = 0; c < f.left.range.cols; ++c) {
      const float v = f.left.range.at<float>(r, c);
      if (std::isnan(v)) {
        ++none;
      } else if (std::isinf(v)) {
        ++sky;
      } else {
        ++surface;
        sum += v;
        lo = std::min(lo, static_cast<double>(v));
      }
    }
  const double pixels = static_cast<double>(f.left.range.total());
  if (ctx.json) {
    ctx.out << JsonLine()
                   .add("site", w.site)
                   .add("seed", w.scenario.seed)
                   .add("camera", cam)
                   .add("model", vision::toString(f.left.model.type))
                   .add("width_px", f.left.image.cols)
                   .add("height_px", f.left.image.rows)
                   .add("baseline_m", mount->baseline)
                   .add("x", pose.x)
                   .add("y", pose.y)
                   .add("z", pose.z)
                   .add("roll_deg", pose.roll / kDeg)
                   .add("pitch_deg", pose.pitch / kDeg)
                   .add("yaw_deg", pose.yaw / kDeg)
                   .add("frame", frame)
                   .add("surface_fraction", surface / pixels)
                   .add("sky_fraction", sky / pixels)
                   .add("no_ray_fraction", none / pixels)
                   .add("mean_range_m", surface ? sum / surface : std::nan(""))
                   .add("min_range_m", surface ? lo : std::nan(""))
                   .add("left", left)
                   .add("right", right)
            << "\n";
  } else {
    ctx.out << "yard    " << sceneLine(w, scene) << "\n"
            << "rover   x " << num(pose.x) << " y " << num(pose.y) << " z " << num(pose.z)
            << " m, roll " << num(pose.roll / kDeg, 2) << " pitch " << num(pose.pitch / kDeg, 2)
            << " yaw " << num(pose.yaw / kDeg, 2) << " deg (settled on the terrain)\n"
            << "camera  " << cam << ": " << vision::toString(f.left.model.type) << " "
            << f.left.image.cols << " x " << f.left.image.rows << " px, baseline "
            << num(mount->baseline, 3) << " m, frame " << frame << "\n"
            << "range   " << num(100 * surface / pixels, 1) << " % surface (mean "
            << num(surface ? sum / surface : std::nan(""), 2) << " m, min "
            << num(surface ? lo : std::nan(""), 2) << " m), " << num(100 * sky / pixels, 1)
            << " % sky\n"
            << "wrote   " << left << ", " << right;
    for (const char* k : {"out-range", "out-range-right", "out-left-model", "out-right-model"})
      if (ctx.vm.count(k)) ctx.out << ", " << ctx.vm[k].as<std::string>();
    ctx.out << "\n";
  }
  return kExitOk;
}

// ---------------------------------------------------------------- drive
int runDrive(const CommandContext& ctx) {
  const World w = loadWorld(ctx.vm);
  const std::string src = ctx.vm["motions"].as<std::string>();
  std::string text;
  if (src == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
  } else {
    text = readFile(src);
  }
  const std::vector<world::Motion> motions = world::parseMotions(text, src == "-" ? "stdin" : src);
  double x = w.scenario.start[0], y = w.scenario.start[1], yaw = w.scenario.startYaw();
  if (ctx.vm.count("start")) {
    const auto v =
        parseList(ctx.vm["start"].as<std::string>(), 3, "--start", "x,y,yaw (m, m, deg)");
    x = v[0];
    y = v[1];
    yaw = v[2] * kDeg;
  }
  const Scene scene = makeScene(w);
  if (!scene.terrain().heights().contains(x, y))
    throw UsageError("--start " + num(x, 3) + "," + num(y, 3) +
                     ": expected a point inside the yard");
  world::RoverSim sim(scene, ctx.config.world.rover, ctx.config.world.slip, x, y, yaw,
                      world::slipSeed(w.scenario), w.scenario.goalPoint());
  std::string csv =
      "motion,step,true_x,true_y,true_z,true_roll,true_pitch,true_yaw,odo_x,odo_y,odo_yaw\n";
  auto csvRow = [&](int m, int step, const Pose& t, const Pose& o) {
    csv += std::to_string(m) + "," + std::to_string(step);
    for (double v : {t.x, t.y, t.z, t.roll, t.pitch, t.yaw, o.x, o.y, o.yaw})
      csv += "," + num(v, 6);
    csv += "\n";
  };
  csvRow(0, 0, sim.truePose(), sim.odometryPose());
  if (!ctx.json) {
    ctx.out << "yard   " << sceneLine(w, scene) << "\n"
            << "start  x " << num(sim.truePose().x) << " y " << num(sim.truePose().y) << " yaw "
            << num(sim.truePose().yaw / kDeg, 1) << " deg; goal " << num(w.scenario.goal[0], 2)
            << ", " << num(w.scenario.goal[1], 2) << " m\n\n";
    char head[256];
    std::snprintf(head, sizeof head,
                  "%3s  %-16s %8s %8s %7s  %8s %8s %7s  %7s %6s  %-10s %7s %7s %7s\n", "#",
                  "motion", "true_x", "true_y", "yaw", "odo_x", "odo_y", "yaw", "err_m", "slip",
                  "hazard", "goal_m", "path_m", "near_m");
    ctx.out << head;
  }
  int hazardous = 0;
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const world::MotionOutcome r = sim.execute(motions[i]);
    hazardous += r.hazards ? 1 : 0;
    for (std::size_t k = 0; k < r.path.size(); ++k)
      csvRow(static_cast<int>(i) + 1, static_cast<int>(k) + 1, r.path[k], r.odometry_path[k]);
    const Pose& t = r.true_pose;
    const Pose& o = r.odometry_pose;
    if (ctx.json) {
      ctx.out << JsonLine()
                     .add("motion", static_cast<int>(i) + 1)
                     .add("command", r.motion.text())
                     .add("true_x", t.x)
                     .add("true_y", t.y)
                     .add("true_z", t.z)
                     .add("true_roll_deg", t.roll / kDeg)
                     .add("true_pitch_deg", t.pitch / kDeg)
                     .add("true_yaw_deg", t.yaw / kDeg)
                     .add("odo_x", o.x)
                     .add("odo_y", o.y)
                     .add("odo_yaw_deg", o.yaw / kDeg)
                     .add("odometry_error_m", r.odometry_error)
                     .add("slip", r.slip)
                     .add("hazard", world::hazardText(r.hazards))
                     .add("hazard_at_m", r.hazard_at)
                     .add("hazard_rock", r.hazard_rock)
                     .add("min_belly_gap_m", r.min_belly_gap)
                     .add("max_tilt_deg", r.max_tilt / kDeg)
                     .add("nearest_hazard_m", r.nearest_hazard)
                     .add("distance_to_goal_m", r.distance_to_goal)
                     .add("path_length_m", r.path_length)
              << "\n";
    } else {
      char line[320];
      std::snprintf(
          line, sizeof line,
          "%3zu  %-16s %8.3f %8.3f %7.2f  %8.3f %8.3f %7.2f  %7.3f %6.3f  %-10s %7.2f %7.2f %7s\n",
          i + 1, r.motion.text().c_str(), t.x, t.y, t.yaw / kDeg, o.x, o.y, o.yaw / kDeg,
          r.odometry_error, r.slip, world::hazardText(r.hazards).c_str(), r.distance_to_goal,
          r.path_length, num(r.nearest_hazard, 2).c_str());
      ctx.out << line;
    }
  }
  const double err =
      std::hypot(sim.truePose().x - sim.odometryPose().x, sim.truePose().y - sim.odometryPose().y);
  const bool reached = sim.distanceToGoal() <= w.scenario.goal_tolerance;
  if (ctx.json) {
    ctx.out << JsonLine()
                   .add("summary", true)
                   .add("seed", w.scenario.seed)
                   .add("motions", motions.size())
                   .add("path_length_m", sim.pathLength())
                   .add("odometry_error_m", err)
                   .add("odometry_error_percent",
                        sim.pathLength() > 0 ? 100 * err / sim.pathLength() : 0.0)
                   .add("motions_with_hazard", hazardous)
                   .add("distance_to_goal_m", sim.distanceToGoal())
                   .add("reached_goal", reached)
            << "\n";
  } else {
    ctx.out << "\n"
            << "path   " << num(sim.pathLength(), 2) << " m driven; odometry error " << num(err, 3)
            << " m (" << num(sim.pathLength() > 0 ? 100 * err / sim.pathLength() : 0.0, 2)
            << " % of distance)\n"
            << "truth  " << hazardous << " of " << motions.size()
            << " motions entered a hazard; goal " << num(sim.distanceToGoal(), 2) << " m away ("
            << (reached ? "reached" : "not reached") << ", tolerance "
            << num(w.scenario.goal_tolerance, 2) << " m)\n";
  }
  if (ctx.vm.count("csv")) writeFileAtomically(ctx.vm["csv"].as<std::string>(), csv);
  return kExitOk;
}

}  // namespace

std::vector<CommandSpec> worldCommands() {
  return {
      {"world map", "top-down hill-shade of a yard with rocks outlined, start, goal and paths",
       "[--scenario FILE | --site NAME --seed N] --out yard.png [--path poses.csv] [options]",
       [](po::options_description& d) {
         sceneOptions(d);
         d.add_options()("out", po::value<std::string>()->required()->value_name("PNG"),
                         "output image (required)")(
             "px-per-m", po::value<double>()->default_value(50)->value_name("N"),
             "image pixels per metre")(
             "path", po::value<std::string>()->value_name("CSV"),
             "overlay a path: CSV with columns x,y (or true_x,true_y and odo_x,odo_y, as "
             "'world drive --csv' writes) (default: none)")(
             "no-markers", po::bool_switch(), "do not draw the start pose and the goal");
       },
       runMap, true, true},
      {"world render", "render a stereo pair (and true range) at a rover pose in a yard",
       "[--scenario FILE | --site NAME --seed N] [--pose x,y,yaw] [--camera front_haz] "
       "--out-left L.png --out-right R.png [--out-range RANGE.pfm]",
       [](po::options_description& d) {
         sceneOptions(d);
         d.add_options()("pose", po::value<std::string>()->value_name("X,Y,YAW"),
                         "rover position [m] and heading [deg, counter-clockwise from east]; "
                         "settled on the terrain (default: the scenario's start)")(
             "camera", po::value<std::string>()->default_value("front_haz")->value_name("NAME"),
             "front_haz, front_nav, rear_haz or body (world.cameras in the config)")(
             "out-left", po::value<std::string>()->required()->value_name("PNG"),
             "left image (required)")("out-right",
                                      po::value<std::string>()->required()->value_name("PNG"),
                                      "right image (required)")(
             "out-range", po::value<std::string>()->value_name("PFM"),
             "true range of the left image [m], float PFM; inf = sky (default: none)")(
             "out-range-right", po::value<std::string>()->value_name("PFM"),
             "true range of the right image (default: none)")(
             "out-left-model", po::value<std::string>()->value_name("FILE"),
             "left camera model, JPL text, rover frame (default: none)")(
             "out-right-model", po::value<std::string>()->value_name("FILE"),
             "right camera model, JPL text, rover frame (default: none)")(
             "frame", po::value<std::uint64_t>()->default_value(0)->value_name("N"),
             "exposure number: selects the sensor noise")("no-shadows", po::bool_switch(),
                                                          "render without cast shadows");
       },
       runRender, true, true},
      {"world drive",
       "drive a list of motions with slip; print true vs odometry poses and ground truth",
       "[--scenario FILE] [--motions FILE|-] [--start x,y,yaw] [--csv poses.csv]",
       [](po::options_description& d) {
         sceneOptions(d);
         d.add_options()("motions",
                         po::value<std::string>()->default_value("-")->value_name("FILE"),
                         "motion list, one per line: 'arc <curvature 1/m> <length m>', "
                         "'straight <length m>', 'turn <deg>'; '-' reads stdin")(
             "start", po::value<std::string>()->value_name("X,Y,YAW"),
             "start position [m] and heading [deg] (default: the scenario's start)")(
             "csv", po::value<std::string>()->value_name("FILE"),
             "write every step's true and odometry pose as CSV (for 'world map --path')");
       },
       runDrive, true, true},
  };
}

}  // namespace ftsim::app
