#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <span>
#include <sstream>

#include "ftsim/app/cli.h"
#include "ftsim/app/config.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"

namespace ftsim::app {
using namespace rh_proc;      // NOLINT
using namespace experiments;  // NOLINT
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// A parameter struct with every supported field type, to exercise the loader.
enum class Mode { kFast, kSafe };
constexpr EnumName<Mode> kModeNames[] = {{Mode::kFast, "fast"}, {Mode::kSafe, "safe"}};
std::span<const EnumName<Mode>> enumNames(Mode) { return kModeNames; }

struct Inner {
  int cells = 50;
  template <class V>
  void visit(V& v) {
    v("cells", cells, "", "cells");
  }
};
struct Probe {
  int window = 7;
  double cell = 0.2;
  bool enabled = true;
  std::string name = "x";
  Mode mode = Mode::kFast;
  std::vector<double> weights = {1, 2};
  std::vector<std::string> tests = {"step"};
  std::array<double, 2> pair = {0, 0};
  Inner inner;
  template <class V>
  void visit(V& v) {
    v("window", window, "px", "window");
    v("cell", cell, "m", "cell");
    v("enabled", enabled, "", "enabled");
    v("name", name, "", "name");
    v("mode", mode, "", "mode");
    v("weights", weights, "", "weights");
    v("tests", tests, "", "tests");
    v("pair", pair, "m", "pair");
    v.section("inner", inner, "inner");
  }
};

Probe readProbe(const std::string& yaml) {
  Probe p;
  OriginMap origins("probe.yaml");
  YamlReader(origins, "", YAML::Load(yaml)).read(p);
  return p;
}

std::string probeError(const std::string& yaml) {
  try {
    readProbe(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ParamYaml, ReadsEveryFieldType) {
  const Probe p = readProbe(
      "window: 9\ncell: 0.1\nenabled: false\nname: hi\nmode: safe\nweights: [3, 4.5]\n"
      "tests: step,rough , border\npair: [1, 2]\ninner: {cells: 90}\n");
  EXPECT_EQ(p.window, 9);
  EXPECT_DOUBLE_EQ(p.cell, 0.1);
  EXPECT_FALSE(p.enabled);
  EXPECT_EQ(p.name, "hi");
  EXPECT_EQ(p.mode, Mode::kSafe);
  EXPECT_EQ(p.weights, (std::vector<double>{3, 4.5}));
  EXPECT_EQ(p.tests, (std::vector<std::string>{"step", "rough", "border"}));
  EXPECT_EQ(p.pair[1], 2);
  EXPECT_EQ(p.inner.cells, 90);
}

TEST(ParamYaml, AbsentKeysKeepDefaults) {
  const Probe p = readProbe("window: 11\n");
  EXPECT_EQ(p.window, 11);
  EXPECT_DOUBLE_EQ(p.cell, 0.2);
  EXPECT_EQ(p.inner.cells, 50);
}

// Each bad case must name the key path (and the file:line it sits on).
struct Bad {
  const char* what;
  const char* yaml;
  std::vector<std::string> expect;
};

TEST(ParamYaml, BadValuesAreRejectedNamingTheKey) {
  const std::vector<Bad> cases = {
      {"unknown key, nearest suggested",
       "windw: 3\n",
       {"probe.yaml:1", "unknown key 'windw'", "did you mean 'window'"}},
      {"unknown nested key",
       "inner:\n  cels: 3\n",
       {"probe.yaml:2", "'inner.cels'", "'inner.cells'"}},
      {"float for an integer", "window: 7.5\n", {"probe.yaml:1", "window = '7.5'", "an integer"}},
      {"text for a number", "cell: wide\n", {"cell = 'wide'", "a finite number"}},
      {"bool spelled wrong", "enabled: maybe\n", {"enabled = 'maybe'", "true or false"}},
      {"enum not a choice", "mode: fsat\n", {"mode = 'fsat'", "fast, safe", "did you mean 'fast'"}},
      {"list element wrong type", "weights: [1, x]\n", {"weights[1] = 'x'", "a finite number"}},
      {"array of wrong length", "pair: [1, 2, 3]\n", {"pair = 'a list'", "a list of 2 values"}},
      {"section given a scalar", "inner: 5\n", {"inner = '5'", "a mapping"}},
      {"list for a scalar", "window: [1, 2]\n", {"window = 'a list'", "an integer"}},
      {"integer out of type range", "window: 99999999999\n", {"window", "an integer"}},
      {"mapping for a string", "name: {a: 1}\n", {"name = 'a mapping'", "a string"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string msg = probeError(c.yaml);
    for (const auto& e : c.expect) EXPECT_THAT(msg, HasSubstr(e));
  }
}

class ConfigFiles : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    const auto path =
        std::filesystem::temp_directory_path() / ("ftsim_cfg_" + std::to_string(n_++) + ".yaml");
    std::ofstream(path) << text;
    paths_.push_back(path);
    return path.string();
  }
  void TearDown() override {
    for (const auto& p : paths_) std::filesystem::remove(p);
  }
  std::string error(const std::optional<std::string>& path,
                    const std::vector<std::string>& sets = {}) {
    try {
      loadConfig(path, sets);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(accepted)";
  }
  int n_ = 0;
  std::vector<std::filesystem::path> paths_;
};

TEST_F(ConfigFiles, ErrorsInListElementsPointAtTheirLine) {
  const std::string path = write(
      "throughput:\n"
      "  architectures:\n"
      "    - {name: a, policy: master-only, master: rad750-133}\n"
      "    - {name: b, policy: simplex, master: rad750-133, coprocessors: [g4-7400-500],\n"
      "       workers: [tcp://nowhere]}\n"
      "  baseline: a\n");
  const std::string msg = error(path);
  EXPECT_THAT(msg, HasSubstr(path + ":5: throughput.architectures[1].workers = 'tcp://nowhere'"));
  EXPECT_THAT(msg, HasSubstr("expected local or tcp://HOST:PORT"));
}

TEST_F(ConfigFiles, DefaultYamlLoadsAndRestatesTheCompiledDefaults) {
  const Config from_file = loadConfig(std::string(FTSIM_SOURCE_DIR "/configs/default.yaml"));
  EXPECT_EQ(dumpConfig(from_file), dumpConfig(Config{}));
}

TEST_F(ConfigFiles, DumpIsALoadableConfig) {
  Config c;
  c.camera_check.grid_step = 7.5;
  const std::string path = write(dumpConfig(c));
  EXPECT_DOUBLE_EQ(loadConfig(path).camera_check.grid_step, 7.5);
}

TEST_F(ConfigFiles, OverridesApplyAfterTheFile) {
  const std::string path = write("camera-check:\n  grid-step: 2\n");
  const Config c = loadConfig(path, {"camera-check.grid-step=8", "camera-check.probe-ahead=4"});
  EXPECT_DOUBLE_EQ(c.camera_check.grid_step, 8);
  EXPECT_DOUBLE_EQ(c.camera_check.probe_ahead, 4);
}

TEST_F(ConfigFiles, BadConfigsAreRejectedNamingFileKeyValueAndExpectation) {
  const std::string range = write("camera-check:\n  model: m\n  grid-step: -1\n");
  EXPECT_THAT(error(range),
              AllOf(HasSubstr(range + ":3"), HasSubstr("camera-check.grid-step = '-1'"),
                    HasSubstr("expected a value > 0")));
  const std::string section = write("camera-chek:\n  grid-step: 1\n");
  EXPECT_THAT(error(section),
              AllOf(HasSubstr(section + ":1"), HasSubstr("unknown key 'camera-chek'"),
                    HasSubstr("did you mean 'camera-check'")));
  const std::string type = write("camera-check:\n  probe-ahead: far\n");
  EXPECT_THAT(error(type),
              AllOf(HasSubstr(type + ":2"), HasSubstr("camera-check.probe-ahead = 'far'")));
  const std::string syntax = write("camera-check:\n  grid-step: [1\n");
  EXPECT_THAT(error(syntax), AllOf(HasSubstr(syntax), HasSubstr("not valid YAML")));
  const std::string top = write("- a\n- b\n");
  EXPECT_THAT(error(top), HasSubstr("expected a mapping"));
  const std::string empty_model = write("camera-check:\n  model: ''\n");
  EXPECT_THAT(error(empty_model), HasSubstr("camera-check.model"));
  EXPECT_THAT(error(std::string("/nonexistent/ftsim.yaml")), HasSubstr("/nonexistent/ftsim.yaml"));
}

// The redundancy layer's tolerant comparison is configurable like every
// other module: loaded, validated naming the key, shown by `config show`.
TEST_F(ConfigFiles, ToleranceSectionIsLoadedValidatedAndShown) {
  const Config d;
  EXPECT_EQ(d.tolerance.points_eps_m, ToleranceParams{}.points_eps_m);
  const Config c = loadConfig(write("tolerance:\n  points-eps: 0.02\n  max-bad-fraction: 0.1\n"));
  EXPECT_EQ(c.tolerance.points_eps_m, 0.02);
  EXPECT_EQ(c.tolerance.max_bad_fraction, 0.1);
  EXPECT_EQ(c.tolerance.map_rel_eps, ToleranceParams{}.map_rel_eps);
  const std::string shown = dumpConfig(d);
  EXPECT_THAT(shown, AllOf(HasSubstr("tolerance:"), HasSubstr("points-eps:"),
                           HasSubstr("map-rel-eps:"), HasSubstr("max-bad-fraction:")));
  const std::string bad = write("tolerance:\n  max-bad-fraction: 2\n");
  EXPECT_THAT(error(bad),
              AllOf(HasSubstr(bad + ":2"), HasSubstr("tolerance.max-bad-fraction = '2'")));
  EXPECT_THAT(error(std::nullopt, {"tolerance.points-eps=0"}),
              HasSubstr("tolerance.points-eps = '0'"));
  std::ostringstream out, err;
  ASSERT_EQ(runCli({"config", "show"}, out, err), 0) << err.str();
  EXPECT_THAT(out.str(), HasSubstr("tolerance:"));
}

TEST_F(ConfigFiles, BadOverridesNameTheOverride) {
  EXPECT_THAT(error(std::nullopt, {"camera-check.grid-stepp=3"}),
              AllOf(HasSubstr("--set camera-check.grid-stepp=3"),
                    HasSubstr("did you mean 'camera-check.grid-step'")));
  EXPECT_THAT(error(std::nullopt, {"camera-check.max-roundtrip=0"}),
              AllOf(HasSubstr("--set"), HasSubstr("camera-check.max-roundtrip = '0'")));
  EXPECT_THAT(error(std::nullopt, {"camera-check"}), HasSubstr("expected section.key=value"));
  EXPECT_THAT(error(std::nullopt, {"camera-check..x=1"}), HasSubstr("empty key component"));
}

}  // namespace
}  // namespace ftsim::app
