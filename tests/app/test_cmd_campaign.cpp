// `ftsim campaign` on the command line: a tiny campaign run, its status,
// summary and results; bad input exits 2 with a message naming it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli_run.h"

namespace ftsim::app {
namespace {

using test::run;

const std::string kTiny = FTSIM_SOURCE_DIR "/tests/campaign/tiny.yaml";

std::string scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("ftsim_cmd_campaign_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path + ext);
  return path;
}

TEST(CmdCampaign, BadInputExitsTwoNamingWhatWasWrong) {
  auto r = run({"campaign", "--db", scratch("x.sqlite")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--config"), std::string::npos) << r.err;

  r = run({"campaign", "status", "--db", scratch("absent.sqlite")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("absent.sqlite"), std::string::npos) << r.err;

  const std::string text = scratch("notes.sqlite");
  std::ofstream(text) << "not a database\n";
  r = run({"campaign", "summary", "--db", text});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("notes.sqlite"), std::string::npos) << r.err;

  r = run({"campaign", "--config", kTiny, "--set", "campaign.targets=cache=1", "--db",
           scratch("y.sqlite")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("campaign.targets"), std::string::npos) << r.err;
}

TEST(CmdCampaign, RunsReportsAndRefusesAnotherConfigurationOnItsDatabase) {
  const std::string db = scratch("tiny.sqlite"), out = scratch("out");
  const std::vector<std::string> small = {"--set", "campaign.job-trials=2", "--set",
                                          "campaign.traverse-trials=0"};
  std::vector<std::string> args = {"campaign", "--config", kTiny, "--db", db, "--out-dir", out};
  args.insert(args.end(), small.begin(), small.end());
  auto r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| simplex-g4 |"), std::string::npos) << r.out;
  for (const char* f : {"/campaign.csv", "/campaign.md", "/campaign.png"})
    EXPECT_TRUE(std::filesystem::exists(out + f)) << f;

  r = run({"campaign", "status", "--db", db});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("6 of 6 trials done (complete)"), std::string::npos) << r.out;

  r = run({"campaign", "summary", "--db", db, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"architecture\":\"dmr-temporal-g4\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"wrong_arcs_per_1000_sols_high\""), std::string::npos) << r.out;

  r = run({"campaign", "results", "--db", db});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("trial "), std::string::npos) << r.out;
  const std::string results = r.out;

  // Run again: nothing left to do, the same results.
  r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(run({"campaign", "results", "--db", db}).out, results);

  // Another configuration on the same database: refused, nothing changed.
  args.insert(args.end(), {"--set", "campaign.seed=5"});
  r = run(args);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("another configuration"), std::string::npos) << r.err;
  EXPECT_EQ(run({"campaign", "results", "--db", db}).out, results);
}

}  // namespace
}  // namespace ftsim::app
