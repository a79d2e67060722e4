// `ftsim stereo`: the JPL stereo pipeline on an image pair, writing the
// disparity (PFM or 16-bit PNG), the points (PLY) and a picture.
//
// Everything is read and checked before anything is written: a bad image,
// model or value gives one message and exit code 2 and leaves no file.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "ftsim/app/cli.h"
#include "ftsim/app/config.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/json.h"
#include "ftsim/vision/camera_model_io.h"
#include "ftsim/vision/disparity_io.h"
#include "ftsim/vision/stereo.h"

namespace ftsim::app {

using namespace rh_proc;      // NOLINT: the flight software this layer drives
using namespace timing;       // NOLINT: modelled time
using namespace experiments;  // NOLINT
namespace {

using namespace ftsim::vision;

void stereoOptions(po::options_description& d) {
  d.add_options()("left", po::value<std::string>()->required()->value_name("FILE"),
                  "left image (required); colour is converted to grey")(
      "right", po::value<std::string>()->required()->value_name("FILE"),
      "right image of the same size (required)")(
      "models-left", po::value<std::string>()->value_name("FILE"),
      "left camera model (JPL CAHV/CAHVOR/CAHVORE text, rover frame; default: none, the pair is "
      "already rectified)")("models-right", po::value<std::string>()->value_name("FILE"),
                            "right camera model (with --models-left; default: none)")(
      "ndisp", po::value<int>()->value_name("N"),
      "disparities searched at the output level (default: stereo.ndisp from the config, 64)")(
      "range", po::value<std::vector<double>>()->multitoken()->value_name("MIN MAX"),
      "depth range [m] to search instead of --ndisp, converted through the models (default: "
      "stereo.depth-range, off)")("window", po::value<int>()->value_name("W"),
                                  "odd SAD window side [px] (default: stereo.window, 7)")(
      "levels", po::value<int>()->value_name("K"),
      "pyramid levels, each halving the images (default: stereo.levels, 0)")(
      "prefilter", po::value<std::string>()->value_name("P"),
      "x-gradient (with max-cost 14, the measured best) or dog (the seed's, with max-cost 0) "
      "(default: stereo.prefilter and stereo.max-cost, x-gradient and 14)")(
      "max-cost", po::value<int>()->value_name("C"),
      "reject a match whose SAD exceeds C times the window area, 0 = off (default: the "
      "prefilter's, else stereo.max-cost)")(
      "out-disparity", po::value<std::string>()->value_name("FILE"),
      "write the disparity: .pfm float32 with +inf invalid, or .png 16-bit disparity x 16 with 0 "
      "invalid (default: none)")("out-points", po::value<std::string>()->value_name("FILE"),
                                 "write the points as binary .ply (needs models; default: none)")(
      "out-picture", po::value<std::string>()->value_name("FILE"),
      "write a .png of the left image beside the false-colour disparity (default: none)");
}

std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

/// An 8-bit grey image; colour is converted (with a log line).
cv::Mat readGrey(const std::string& path, const char* which) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(std::string("--") + which + " " + path + ": no such file (or not a file)");
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty())
    throw InputError(std::string("--") + which + " " + path +
                     ": cannot read the image (expected PNG, PPM/PGM, JPEG, ...)");
  if (m.depth() != CV_8U)
    throw InputError(std::string("--") + which + " " + path + ": expected 8-bit pixels, got " +
                     std::to_string(m.elemSize1() * 8) + "-bit");
  if (m.channels() == 3 || m.channels() == 4) {
    spdlog::info("{} image {} has {} channels: converted to grey", which, path, m.channels());
    cv::Mat g;
    cv::cvtColor(m, g, m.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    return g;
  }
  if (m.channels() != 1)
    throw InputError(std::string("--") + which + " " + path + ": expected grey or colour, got " +
                     std::to_string(m.channels()) + " channels");
  return m;
}

int runStereo(const CommandContext& ctx) {
  const po::variables_map& vm = ctx.vm;
  StereoParams p = ctx.config.stereo;

  // Options, checked before any file is read.
  if (vm.count("ndisp") && vm.count("range"))
    throw UsageError("--ndisp and --range are alternatives: give one");
  if (vm.count("models-left") != vm.count("models-right"))
    throw UsageError("--models-left and --models-right go together");
  const bool with_models = vm.count("models-left") > 0;
  if (vm.count("ndisp")) {
    const int n = vm["ndisp"].as<int>();
    if (n <= 0) throw InputError("--ndisp " + std::to_string(n) + ": expected a positive count");
    p.ndisp = n;
    p.depth_range = {0, 0};
  }
  if (vm.count("range")) {
    const auto r = vm["range"].as<std::vector<double>>();
    if (r.size() != 2 || !(r[0] > 0) || !(r[1] > r[0]))
      throw InputError("--range: expected two depths MIN MAX [m] with 0 < MIN < MAX");
    p.depth_range = {r[0], r[1]};
  }
  if (vm.count("window")) {
    const int w = vm["window"].as<int>();
    if (w < 3 || w > 31 || w % 2 == 0)
      throw InputError("--window " + std::to_string(w) + ": expected an odd size in [3, 31]");
    p.window = w;
  }
  if (vm.count("levels")) {
    const int k = vm["levels"].as<int>();
    if (k < 0 || k > 8) throw InputError("--levels " + std::to_string(k) + ": expected 0-8");
    p.levels = k;
  }
  if (vm.count("prefilter")) {
    // A prefilter comes with the max-cost it was measured with: SAD scales
    // differ between the two, so a cut tuned for one is wrong for the other.
    const std::string f = vm["prefilter"].as<std::string>();
    if (f == "x-gradient") {
      p.prefilter = Prefilter::kXGradient;
      p.max_cost = kStereoXGradientMaxCost;
    } else if (f == "dog") {
      p.prefilter = Prefilter::kDog;
      p.max_cost = StereoParams{}.max_cost;
    } else {
      throw InputError("--prefilter " + f + ": expected x-gradient or dog");
    }
  }
  if (vm.count("max-cost")) {
    const int c = vm["max-cost"].as<int>();
    if (c < 0) throw InputError("--max-cost " + std::to_string(c) + ": expected 0 (off) or more");
    p.max_cost = c;
  }
  if (const ParamCheck e = p.validate())
    throw InputError("stereo." + e->key + " = '" + e->value + "': expected " + e->expected);
  if (p.usesDepthRange() && !with_models)
    throw InputError("a depth range (--range or stereo.depth-range) needs --models-left/right");
  auto out = [&](const char* key) {
    return vm.count(key) ? vm[key].as<std::string>() : std::string();
  };
  const std::string out_disp = out("out-disparity"), out_points = out("out-points"),
                    out_picture = out("out-picture");
  if (!out_disp.empty() && extension(out_disp) != ".pfm" && extension(out_disp) != ".png")
    throw InputError("--out-disparity " + out_disp + ": expected a .pfm or .png file");
  if (!out_points.empty() && extension(out_points) != ".ply")
    throw InputError("--out-points " + out_points + ": expected a .ply file");
  if (!out_points.empty() && !with_models)
    throw InputError("--out-points needs camera models (--models-left/right) to triangulate");
  if (!out_picture.empty() && extension(out_picture) != ".png")
    throw InputError("--out-picture " + out_picture + ": expected a .png file");
  for (const std::string* o : {&out_disp, &out_points, &out_picture}) {
    if (o->empty()) continue;
    const std::filesystem::path dir = std::filesystem::path(*o).parent_path();
    std::error_code ec;
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
      throw InputError(*o + ": the directory " + dir.string() + " does not exist");
  }

  // Inputs.
  const cv::Mat left = readGrey(vm["left"].as<std::string>(), "left");
  const cv::Mat right = readGrey(vm["right"].as<std::string>(), "right");
  if (left.size() != right.size())
    throw InputError("the left image is " + std::to_string(left.cols) + "x" +
                     std::to_string(left.rows) + " px, the right " + std::to_string(right.cols) +
                     "x" + std::to_string(right.rows) + " px: expected equal sizes");
  std::optional<StereoModels> models;
  if (with_models)
    models = StereoModels{readCameraModel(vm["models-left"].as<std::string>()),
                          readCameraModel(vm["models-right"].as<std::string>())};
  if (!p.usesDepthRange() && p.ndisp >= (left.cols >> p.levels))
    throw InputError("--ndisp " + std::to_string(p.ndisp) +
                     ": expected fewer disparities than the image is wide (" +
                     std::to_string(left.cols >> p.levels) + " px at level " +
                     std::to_string(p.levels) + ")");

  const StereoResult r = StereoPipeline::create(p)->run(left, right, models);

  // Encode every output, then write them.
  std::vector<std::pair<std::string, std::string>> files;
  if (!out_disp.empty())
    files.emplace_back(out_disp, extension(out_disp) == ".pfm" ? encodeDisparityPfm(r.disparity)
                                                               : encodeDisparityPng(r.disparity));
  if (!out_points.empty()) {
    std::vector<unsigned char> grey;
    grey.reserve(r.points.size());
    for (int y = 0; y < r.mask.rows; ++y)
      for (int x = 0; x < r.mask.cols; ++x)
        if (r.mask.at<std::uint8_t>(y, x)) grey.push_back(r.left.at<std::uint8_t>(y, x));
    files.emplace_back(out_points, encodePointsPly(r.points, grey));
  }
  if (!out_picture.empty())
    files.emplace_back(out_picture,
                       encodePng(disparityPicture(r.left, r.disparity, r.min_disparity,
                                                  r.min_disparity + r.num_disparities - 1)));
  for (const auto& [path, bytes] : files) writeFileAtomically(path, bytes);

  const double band = static_cast<double>(r.size.area() - r.filters.outside_band);
  const double valid_pct = band > 0 ? 100.0 * r.filters.valid / band : 0.0;
  if (ctx.json) {
    JsonLine j;
    j.add("width_px", r.size.width)
        .add("height_px", r.size.height)
        .add("level", r.level)
        .add("min_disparity_px", r.min_disparity)
        .add("num_disparities", r.num_disparities)
        .add("prefilter", p.prefilter == Prefilter::kDog ? "dog" : "x-gradient")
        .add("max_cost", p.max_cost)
        .add("valid", r.filters.valid)
        .add("valid_pct_of_band", valid_pct)
        .add("rejected_range_end", r.filters.range_end)
        .add("rejected_left_right", r.filters.left_right)
        .add("rejected_flat", r.filters.flat)
        .add("rejected_ambiguous", r.filters.ambiguous)
        .add("rejected_high_cost", r.filters.high_cost)
        .add("rejected_blob", r.filters.blob)
        .add("points", static_cast<std::int64_t>(r.points.size()));
    r.work.forEach([&](const char* key, std::int64_t v, const char*) {
      std::string k = std::string("work_") + key;
      for (char& c : k)
        if (c == '-') c = '_';
      j.add(k, v);
    });
    r.host.forEach(
        [&](const char* key, double s) { j.add(std::string("host_ms_") + key, s * 1e3); });
    ctx.out << j << "\n";
    return kExitOk;
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "stereo         %d x %d px at level %d, disparities %d-%d, window %d, %s "
                "prefilter, max-cost %d\n"
                "valid          %lld px (%.1f %% of the searchable band)\n"
                "rejected       range end %lld, left/right %lld, flat %lld, ambiguous %lld, "
                "high cost %lld, blob %lld (%lld regions)\n"
                "points         %zu\n",
                r.size.width, r.size.height, r.level, r.min_disparity,
                r.min_disparity + r.num_disparities - 1, p.window,
                p.prefilter == Prefilter::kDog ? "DoG" : "x-gradient", p.max_cost,
                static_cast<long long>(r.filters.valid), valid_pct,
                static_cast<long long>(r.filters.range_end),
                static_cast<long long>(r.filters.left_right),
                static_cast<long long>(r.filters.flat), static_cast<long long>(r.filters.ambiguous),
                static_cast<long long>(r.filters.high_cost), static_cast<long long>(r.filters.blob),
                static_cast<long long>(r.filters.blob_regions), r.points.size());
  ctx.out << buf << "work           ";
  bool first = true;
  r.work.forEach([&](const char* key, std::int64_t v, const char*) {
    ctx.out << (first ? "" : ", ") << key << " " << v;
    first = false;
  });
  ctx.out << "\nhost ms        ";
  first = true;
  r.host.forEach([&](const char* key, double s) {
    char t[64];
    std::snprintf(t, sizeof t, "%s%s %.2f", first ? "" : ", ", key, s * 1e3);
    ctx.out << t;
    first = false;
  });
  ctx.out << "\n";
  for (const auto& f : files) ctx.out << "wrote          " << f.first << "\n";
  return kExitOk;
}

}  // namespace

std::vector<CommandSpec> stereoCommands() {
  return {
      {"stereo",
       "JPL stereo on an image pair: disparity (.pfm/.png), points (.ply), picture (.png)",
       "--left L --right R [--models-left ML --models-right MR] [--ndisp N | --range MIN MAX] "
       "[--window W] [--levels K] [--prefilter x-gradient|dog] [--max-cost C] [--out-disparity "
       "D.pfm|D.png] [--out-points P.ply] "
       "[--out-picture V.png] [--config FILE] [--json]",
       stereoOptions, runStereo, true, true},
  };
}

}  // namespace ftsim::app
