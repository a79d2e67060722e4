// `ftsim world map|render|drive` end to end, in-process, on a small yard.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "ftsim/app/cli.h"
#include "ftsim/base/file_io.h"
#include "ftsim/world/image_io.h"

namespace ftsim::app {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

class WorldCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ftsim_world_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // A 4 m × 3 m Pathfinder-like yard keeps the commands fast.
    std::ofstream(path("yard.yaml"))
        << "terrain:\n  width: 4\n  length: 3\nrocks:\n  abundance: 0.19\n";
    std::ofstream(path("scenario.yaml")) << "name: small\nseed: 5\nstart: [0.8, 1.5, 10]\n"
                                            "goal: [3.5, 1.5]\nkeep-out-radius: 0.6\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& f) const { return (dir_ / f).string(); }
  Result run(std::vector<std::string> args) {
    std::ostringstream out, err;
    const int code = runCli(args, out, err);
    return {code, out.str(), err.str()};
  }
  std::vector<std::string> yard() {
    return {"--scenario", path("scenario.yaml"), "--site", path("yard.yaml")};
  }
  fs::path dir_;
};

TEST_F(WorldCli, MapWritesAHillShadeOfTheYard) {
  std::vector<std::string> a = {"world", "map", "--out", path("m.png"), "--px-per-m", "40"};
  for (const auto& s : yard()) a.push_back(s);
  const Result r = run(a);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("seed 5"));
  const cv::Mat m = cv::imread(path("m.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(m.cols, 160);
  EXPECT_EQ(m.rows, 120);
  EXPECT_EQ(m.channels(), 3);
}

TEST_F(WorldCli, DriveThenMapItsPath) {
  std::ofstream(path("motions.txt")) << "straight 0.7\narc 0.5 0.35 # left\nturn -20\narc 0 0.5\n";
  std::vector<std::string> a = {"world", "drive",      "--motions", path("motions.txt"),
                                "--csv", path("p.csv")};
  for (const auto& s : yard()) a.push_back(s);
  Result r = run(a);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("odometry error"));
  EXPECT_THAT(r.out, HasSubstr("  4  straight 0.5"));
  const std::string csv = readFile(path("p.csv"));
  EXPECT_THAT(csv, HasSubstr("motion,step,true_x,true_y"));
  a.push_back("--json");
  r = run(a);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5);
  EXPECT_THAT(r.out, HasSubstr("\"odometry_error_m\":"));
  EXPECT_THAT(r.out, HasSubstr("\"summary\":true"));
  std::vector<std::string> m = {"world", "map", "--out", path("pm.png"), "--path", path("p.csv")};
  for (const auto& s : yard()) m.push_back(s);
  r = run(m);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_TRUE(fs::exists(path("pm.png")));
}

TEST_F(WorldCli, RenderWritesThePairRangeAndModels) {
  std::vector<std::string> a = {"world",
                                "render",
                                "--camera",
                                "front_nav",
                                "--pose",
                                "0.6,1.5,5",
                                "--out-left",
                                path("l.png"),
                                "--out-right",
                                path("r.png"),
                                "--out-range",
                                path("range.pfm"),
                                "--out-left-model",
                                path("l.cahvor"),
                                "--set",
                                "world.cameras.front-nav.width=96",
                                "--set",
                                "world.cameras.front-nav.height=80",
                                "--json"};
  for (const auto& s : yard()) a.push_back(s);
  const Result r = run(a);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"camera\":\"front_nav\""));
  const cv::Mat l = cv::imread(path("l.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(l.cols, 96);
  EXPECT_EQ(l.rows, 80);
  EXPECT_EQ(l.type(), CV_8UC1);
  const cv::Mat range = world::decodePfm(readFile(path("range.pfm")), "range.pfm");
  EXPECT_EQ(range.cols, 96);
  EXPECT_GT(range.at<float>(79, 48), 0.5f);
  EXPECT_LT(range.at<float>(79, 48), 3.0f);
  EXPECT_THAT(readFile(path("l.cahvor")), HasSubstr("Dimensions = 96 80"));
}

TEST_F(WorldCli, BadInputFailsWithExitTwoAndWritesNothing) {
  std::vector<std::string> a = {"world",      "render",      "--camera",    "front_hz",
                                "--out-left", path("l.png"), "--out-right", path("r.png")};
  for (const auto& s : yard()) a.push_back(s);
  Result r = run(a);
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("did you mean 'front_haz'"));
  EXPECT_FALSE(fs::exists(path("l.png")));
  std::ofstream(path("bad.txt")) << "straight 1\nhop 2\n";
  std::vector<std::string> d = {"world",         "drive", "--motions",
                                path("bad.txt"), "--csv", path("p.csv")};
  for (const auto& s : yard()) d.push_back(s);
  r = run(d);
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("bad.txt:2: unknown motion 'hop'"));
  EXPECT_FALSE(fs::exists(path("p.csv")));
  r = run({"world", "map", "--site", "pathfindr", "--out", path("m.png")});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("did you mean 'pathfinder'"));
  r = run({"world", "map", "--k", "0.9", "--out", path("m.png")});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("rock-abundance"));
  EXPECT_FALSE(fs::exists(path("m.png")));
}

TEST_F(WorldCli, HelpDoesNotNeedTheRequiredOptions) {
  const Result r = run({"world", "render", "--help"});
  EXPECT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, HasSubstr("--out-range"));
}

}  // namespace
}  // namespace ftsim::app
