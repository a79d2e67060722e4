// Scenario and site files load through the validated config loader.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "ftsim/app/config.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/world/scenario.h"
#include "ftsim/world/scene.h"

namespace ftsim::world {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kConfigs = FTSIM_SOURCE_DIR "/configs/";

TEST(Scenarios, EveryShippedScenarioLoadsAndValidates) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(kConfigs + "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const ScenarioParams s = ftsim::loadParams<ScenarioParams>(e.path().string());
    EXPECT_FALSE(s.validate()) << e.path();
    EXPECT_EQ(s.name, e.path().stem().string());
    EXPECT_FALSE(s.description.empty());
    ++n;
  }
  EXPECT_GE(n, 4);
}

TEST(Scenarios, APathfinderTraverseOfAbout17Metres) {
  const ScenarioParams s =
      ftsim::loadParams<ScenarioParams>(kConfigs + "scenarios/pathfinder_17m.yaml");
  EXPECT_EQ(s.site, Site::kPathfinder);
  EXPECT_NEAR(std::hypot(s.goal[0] - s.start[0], s.goal[1] - s.start[1]), 17.0, 0.5);
  EXPECT_DOUBLE_EQ(yardFor(s).rocks.abundance, 0.19);
  // Its yard keeps the start and goal discs free of rocks.
  const Scene scene = makeScene(s);
  for (const Rock& r : scene.rocks())
    for (const KeepOut& k : keepOutsFor(s))
      ASSERT_GE(std::hypot(r.x - k.x, r.y - k.y), k.radius + r.semi_major);
}

TEST(Scenarios, FreeKAndSlopeOverrideTheSite) {
  ScenarioParams s;
  s.site = Site::kGusev;
  EXPECT_DOUBLE_EQ(yardFor(s).rocks.abundance, 0.05);
  s.rock_abundance = 0.12;
  s.slope_deg = 7;
  EXPECT_DOUBLE_EQ(yardFor(s).rocks.abundance, 0.12);
  EXPECT_DOUBLE_EQ(yardFor(s).terrain.slope_deg, 7);
  s.rock_abundance = 0.005;
  EXPECT_TRUE(s.validate());
}

TEST(Scenarios, BadFilesAreRejectedNamingTheKey) {
  const fs::path dir = fs::temp_directory_path() / ("ftsim_scen_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto error = [&](const std::string& text) {
    const std::string path = (dir / "s.yaml").string();
    std::ofstream(path) << text;
    try {
      ftsim::loadParams<ScenarioParams>(path);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("site: mars\n"), HasSubstr("one of: pathfinder, gusev, insight, phoenix"));
  EXPECT_THAT(error("seed: 1\nstrat: [1, 2, 3]\n"), HasSubstr("did you mean 'start'"));
  EXPECT_THAT(error("goal: [25, 3]\n"), HasSubstr("goal[0] = '25'"));
  EXPECT_THAT(error("sun:\n  elevation-deg: 95\n"), HasSubstr("sun.elevation-deg"));
  EXPECT_THAT(error("start: [1, 2]\n"), HasSubstr("a list of 3 values"));
  fs::remove_all(dir);
}

TEST(Sites, EachSiteFileRestatesItsPreset) {
  for (const auto& n : enumNames(Site{})) {
    const std::string path = kConfigs + "sites/" + std::string(n.name) + ".yaml";
    const YardParams from_file = ftsim::loadParams<YardParams>(path);
    EXPECT_EQ(ftsim::dumpParams(from_file), ftsim::dumpParams(sitePreset(n.value))) << path;
  }
  EXPECT_DOUBLE_EQ(sitePreset(Site::kPathfinder).rocks.abundance, 0.19);
  EXPECT_DOUBLE_EQ(sitePreset(Site::kGusev).rocks.abundance, 0.05);
  EXPECT_DOUBLE_EQ(sitePreset(Site::kInsight).rocks.abundance, 0.03);
  EXPECT_DOUBLE_EQ(sitePreset(Site::kPhoenix).rocks.abundance, 0.02);
}

TEST(WorldConfig, TheWorldSectionIsPartOfTheConfig) {
  const app::Config c = app::loadConfig(
      std::nullopt, {"world.slip.slip-base=0.07", "world.cameras.front-nav.width=256"});
  EXPECT_DOUBLE_EQ(c.world.slip.slip_base, 0.07);
  EXPECT_EQ(c.world.cameras.front_nav.width, 256);
  EXPECT_DOUBLE_EQ(c.world.rover.length, 1.04);
  EXPECT_THROW(app::loadConfig(std::nullopt, {"world.rover.wheel-radius=0.9"}), ConfigError);
  EXPECT_THROW(app::loadConfig(std::nullopt, {"world.cameras.front-haz.model=fisheye"}),
               ConfigError);
  // A field of view the distortion cannot cover is rejected, naming the pair.
  try {
    app::loadConfig(std::nullopt, {"world.cameras.front-nav.radial=[0, -2, 0]"});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("world.cameras.front-nav.radial"));
  }
}

}  // namespace
}  // namespace ftsim::world
