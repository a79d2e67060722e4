// `ftsim stereo` on real Middlebury pairs: the outputs it writes, and bad
// input that must end in one message, exit code 2 and no file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "ftsim/app/cli.h"
#include "ftsim/app/config.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/vision/camera_model_io.h"
#include "ftsim/vision/disparity_io.h"
#include "stereo_synth.h"

namespace ftsim::app {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kData = FTSIM_SOURCE_DIR "/data/";
const std::string kLeft = kData + "middlebury/tsukuba/scene1.row3.col3.ppm";
const std::string kRight = kData + "middlebury/tsukuba/scene1.row3.col4.ppm";

struct Result {
  int code;
  std::string out, err;
};

Result run(std::vector<std::string> args) {
  std::ostringstream out, err;
  args.insert(args.begin(), "stereo");
  const int code = runCli(args, out, err);
  return {code, out.str(), err.str()};
}

class StereoCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ftsim_stereo_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  bool empty() const { return fs::is_empty(dir_); }
  fs::path dir_;
};

TEST_F(StereoCli, WritesTheDisparityThePictureAndASummary) {
  const Result r = run({"--left", kLeft, "--right", kRight, "--ndisp", "16", "--out-disparity",
                        path("d.pfm"), "--out-picture", path("v.png")});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("384 x 288 px at level 0, disparities 0-15"));
  const cv::Mat d = vision::decodeDisparityPfm(readFile(path("d.pfm")));
  EXPECT_EQ(d.size(), cv::Size(384, 288));
  EXPECT_TRUE(std::isinf(d.at<float>(0, 0)));  // the border has no disparity
  // Mostly within a pixel of Middlebury's truth (disparity × 16, 0 unknown).
  const cv::Mat truth =
      cv::imread(kData + "middlebury/tsukuba/truedisp.row3.col3.pgm", cv::IMREAD_GRAYSCALE);
  long valid = 0, good = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const float t = truth.at<std::uint8_t>(y, x) / 16.0f;
      if (t == 0 || std::isinf(d.at<float>(y, x))) continue;
      ++valid;
      good += std::abs(d.at<float>(y, x) - t) <= 1.0f;
    }
  EXPECT_GT(valid, 384 * 288 / 2);
  EXPECT_GT(good, valid * 9 / 10);
  const cv::Mat v = cv::imread(path("v.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(v.size(), cv::Size(2 * 384, 288));
  EXPECT_EQ(v.channels(), 3);

  const Result p = run({"--left", kLeft, "--right", kRight, "--ndisp", "16", "--levels", "1",
                        "--out-disparity", path("d.png"), "--json"});
  ASSERT_EQ(p.code, kExitOk) << p.err;
  EXPECT_THAT(p.out, HasSubstr("\"width_px\":192"));
  EXPECT_THAT(p.out, HasSubstr("\"work_correlations\":"));
  const cv::Mat u = cv::imread(path("d.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(u.type(), CV_16UC1);
  EXPECT_EQ(u.size(), cv::Size(192, 144));
  EXPECT_EQ(u.at<std::uint16_t>(0, 0), 0);
}

struct Score {
  double density_pct, bad_pct;
};

/// The project's scoring (data/README.md) of a Tsukuba disparity: density =
/// valid / known-truth pixels right of the band that cannot be fully
/// searched; bad = more than 1 px off, among the valid.
Score scoreTsukuba(const cv::Mat& d, int ndisp, int window) {
  const cv::Mat truth =
      cv::imread(kData + "middlebury/tsukuba/truedisp.row3.col3.pgm", cv::IMREAD_GRAYSCALE);
  long known = 0, valid = 0, bad = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = ndisp - 1 + window / 2; x < truth.cols; ++x) {
      const float t = truth.at<std::uint8_t>(y, x) / 16.0f;
      if (t == 0) continue;
      ++known;
      if (std::isinf(d.at<float>(y, x))) continue;
      ++valid;
      bad += std::abs(d.at<float>(y, x) - t) > 1.0f;
    }
  return {100.0 * valid / known, 100.0 * bad / valid};
}

TEST(StereoDefaults, TheCommandDefaultsToXGradientMaxCost14AndOthersKeepTheirs) {
  const vision::StereoParams cmd = Config{}.stereo;
  EXPECT_EQ(cmd.prefilter, vision::Prefilter::kXGradient);
  EXPECT_EQ(cmd.max_cost, 14);
  // Only those two differ from the library's (the seed's) defaults.
  vision::StereoParams seed;
  seed.prefilter = cmd.prefilter;
  seed.max_cost = cmd.max_cost;
  EXPECT_EQ(dumpParams(seed), dumpParams(cmd));
  EXPECT_EQ(vision::StereoParams{}.prefilter, vision::Prefilter::kDog);
  EXPECT_EQ(vision::StereoParams{}.max_cost, 0);
  // The traverse keeps its own section.
  const vision::StereoParams trav = TraverseParams{}.stereo;
  EXPECT_EQ(trav.prefilter, vision::Prefilter::kXGradient);
  EXPECT_EQ(trav.max_cost, 0);
  EXPECT_EQ(trav.window, 9);
  EXPECT_EQ(trav.uniqueness, 15);
  EXPECT_EQ(trav.levels, 1);
}

TEST_F(StereoCli, DefaultBeatsTheSeedsDogWhichIsOneOptionAway) {
  const Result x = run({"--left", kLeft, "--right", kRight, "--ndisp", "16", "--out-disparity",
                        path("x.pfm"), "--json"});
  ASSERT_EQ(x.code, kExitOk) << x.err;
  EXPECT_THAT(x.out, HasSubstr("\"prefilter\":\"x-gradient\",\"max_cost\":14"));
  const Result g = run({"--left", kLeft, "--right", kRight, "--ndisp", "16", "--prefilter", "dog",
                        "--out-disparity", path("g.pfm"), "--json"});
  ASSERT_EQ(g.code, kExitOk) << g.err;
  EXPECT_THAT(g.out, HasSubstr("\"prefilter\":\"dog\",\"max_cost\":0"));
  const Score sx = scoreTsukuba(vision::decodeDisparityPfm(readFile(path("x.pfm"))), 16, 7);
  const Score sg = scoreTsukuba(vision::decodeDisparityPfm(readFile(path("g.pfm"))), 16, 7);
  // README: x-gradient + max-cost 14 86.5 % / 4.56 %, DoG 80.5 % / 7.02 %,
  // StereoBM 85.8 % / 4.92 %.
  EXPECT_GT(sx.density_pct, sg.density_pct);
  EXPECT_LT(sx.bad_pct, sg.bad_pct);
  EXPECT_LT(sx.bad_pct, 4.92);
  EXPECT_GT(sx.density_pct, 85.8);

  // The same as asking for it; --max-cost overrides the prefilter's.
  const Result e = run({"--left", kLeft, "--right", kRight, "--ndisp", "16", "--prefilter",
                        "x-gradient", "--out-disparity", path("e.pfm")});
  ASSERT_EQ(e.code, kExitOk) << e.err;
  EXPECT_EQ(readFile(path("e.pfm")), readFile(path("x.pfm")));
  const Result c = run({"--left", kLeft, "--right", kRight, "--ndisp", "16", "--prefilter", "dog",
                        "--max-cost", "20", "--json"});
  ASSERT_EQ(c.code, kExitOk) << c.err;
  EXPECT_THAT(c.out, HasSubstr("\"prefilter\":\"dog\",\"max_cost\":20"));
}

TEST_F(StereoCli, ModelsAndADepthRangeGivePointsAsPly) {
  // A textured ground seen by a synthetic CAHVOR pair, written as files.
  const vision::StereoModels m = vision::synth::cahvorPair();
  const vision::synth::Texture tex(31, 40, 0.04, 0.25);
  cv::imwrite(path("l.png"), vision::synth::renderGround(m.left, tex));
  cv::imwrite(path("r.png"), vision::synth::renderGround(m.right, tex));
  vision::writeCameraModel(path("l.cahvor"), m.left);
  vision::writeCameraModel(path("r.cahvor"), m.right);
  const Result r = run({"--left", path("l.png"), "--right", path("r.png"), "--models-left",
                        path("l.cahvor"), "--models-right", path("r.cahvor"), "--range", "1", "10",
                        "--out-points", path("p.ply"), "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const std::string key = "\"points\":";
  const std::size_t at = r.out.find(key);
  ASSERT_NE(at, std::string::npos) << r.out;
  const long points = std::stol(r.out.substr(at + key.size()));
  EXPECT_GT(points, 320 * 240 / 4);
  const std::string ply = readFile(path("p.ply"));
  EXPECT_THAT(ply, HasSubstr("element vertex " + std::to_string(points) + "\n"));
  EXPECT_EQ(ply.size() - (ply.find("end_header\n") + 11), static_cast<std::size_t>(points) * 15);
}

TEST_F(StereoCli, PointsNeedModelsOfTheImageSize) {
  // The MSL Navcam model is for 1024×1024 px images, not Tsukuba's.
  const std::string model = kData + "mars/NRB_701383954RAS_F0933408NCAM00200M1.cahvor";
  const Result r = run({"--left", kLeft, "--right", kRight, "--models-left", model,
                        "--models-right", model, "--out-points", path("p.ply")});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("camera model is for 1024x1024 px images"));
  EXPECT_TRUE(empty());
  const Result n = run({"--left", kLeft, "--right", kRight, "--out-points", path("p.ply")});
  EXPECT_EQ(n.code, kExitUsage);
  EXPECT_THAT(n.err, HasSubstr("--out-points needs camera models"));
  EXPECT_TRUE(empty());
}

TEST_F(StereoCli, BadInputGivesOneMessageExitTwoAndNoFile) {
  std::ofstream(path("empty.png")).close();
  std::ofstream(path("junk.png")) << "not an image";
  const std::string cones = kData + "middlebury/cones/im6.png";
  const std::string out = path("d.pfm");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--left", path("missing.png"), "--right", kRight}, "no such file"},
      {{"--left", path("empty.png"), "--right", kRight}, "cannot read the image"},
      {{"--left", kLeft, "--right", path("junk.png")}, "cannot read the image"},
      {{"--left", kLeft, "--right", cones}, "expected equal sizes"},
      {{"--left", kLeft, "--right", kRight, "--ndisp", "0"}, "--ndisp 0"},
      {{"--left", kLeft, "--right", kRight, "--ndisp", "-3"}, "--ndisp -3"},
      {{"--left", kLeft, "--right", kRight, "--ndisp", "384"}, "fewer disparities than"},
      {{"--left", kLeft, "--right", kRight, "--ndisp", "380"}, "leave nothing to search"},
      {{"--left", kLeft, "--right", kRight, "--window", "8"}, "--window 8"},
      {{"--left", kLeft, "--right", kRight, "--window", "33"}, "--window 33"},
      {{"--left", kLeft, "--right", kRight, "--window", "31"}, "stereo.window"},
      {{"--left", kLeft, "--right", kRight, "--range", "0.5", "3"}, "needs --models-left"},
      {{"--left", kLeft, "--right", kRight, "--range", "3", "0.5"}, "--range"},
      {{"--left", kLeft, "--right", kRight, "--ndisp", "16", "--range", "1", "2"}, "alternatives"},
      {{"--left", kLeft, "--right", kRight, "--models-left", kLeft}, "go together"},
      {{"--left", kLeft, "--right", kRight, "--levels", "9"}, "--levels 9"},
      {{"--left", kLeft, "--right", kRight, "--prefilter", "sobel"}, "expected x-gradient or dog"},
      {{"--left", kLeft, "--right", kRight, "--max-cost", "-1"}, "--max-cost -1"},
      {{"--left", kLeft, "--right", kRight, "--max-cost", "100"}, "stereo.max-cost"},
      {{"--left", kLeft, "--right", kRight, "--out-disparity", path("d.tif")}, ".pfm or .png"},
      {{"--left", kLeft, "--right", kRight, "--out-picture", path("no/such/v.png")},
       "does not exist"},
      {{"--left", kLeft}, "right"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    if (std::find(args.begin(), args.end(), "--out-disparity") == args.end()) {
      args.push_back("--out-disparity");
      args.push_back(out);
    }
    const Result r = run(args);
    SCOPED_TRACE(c.message);
    EXPECT_EQ(r.code, kExitUsage) << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(StereoCli, ColourInputIsConvertedWithALogLine) {
  // Logs go to the process's stderr, so this runs the real binary.
  const std::string bin = FTSIM_BINARY_DIR "/bin/ftsim";
  ASSERT_TRUE(fs::exists(bin)) << bin;
  const std::string cmd = bin + " stereo --left " + kLeft + " --right " + kRight +
                          " --ndisp 16 --out-disparity " + path("d.pfm") + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) output += buf.data();
  EXPECT_EQ(::pclose(pipe), 0) << output;
  EXPECT_THAT(output, HasSubstr("left image " + kLeft + " has 3 channels: converted to grey"));
  EXPECT_TRUE(fs::exists(path("d.pfm")));
}

}  // namespace
}  // namespace ftsim::app
