#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "ftsim/base/errors.h"
#include "ftsim/vision/camera_model_io.h"
#include "synthetic_cameras.h"

namespace ftsim::vision {
namespace {

using ::testing::HasSubstr;

const char* kNavcam =
    FTSIM_SOURCE_DIR "/data/mars/NRB_701383954RAS_F0933408NCAM00200M1.cahvor";

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ftsim_test_" + name)).string();
}

TEST(CameraModelIo, ReadsTheRealNavcamModel) {
  const CameraModel m = readCameraModel(kNavcam);
  EXPECT_EQ(m.type, CameraModelType::kCahvor);
  EXPECT_DOUBLE_EQ(m.c.x(), 0.953083);
  EXPECT_DOUBLE_EQ(m.r.z(), -0.0057552);
  EXPECT_DOUBLE_EQ(m.v.y(), 157.005);
}

TEST(CameraModelIo, ReadWriteReadIsExact) {
  const std::vector<CameraModel> models = {synth::cahv(),       synth::cahvor(),
                                           synth::cahvore(0.0), synth::cahvore(0.4),
                                           synth::cahvore(1.0), readCameraModel(kNavcam)};
  for (std::size_t i = 0; i < models.size(); ++i) {
    const std::string path = tempPath("model" + std::to_string(i) + ".cahvore");
    writeCameraModel(path, models[i]);
    const CameraModel once = readCameraModel(path);
    EXPECT_EQ(once, models[i]) << formatCameraModel(models[i]);
    writeCameraModel(path, once);
    EXPECT_EQ(readCameraModel(path), once);
    std::filesystem::remove(path);
  }
}

TEST(CameraModelIo, CahvoreTypeFromTAndPOrMrcalModelLine) {
  const std::string base =
      "Dimensions = 100 80\nC = 0 0 0\nA = 0 0 1\nH = 50 0 49.5\nV = 0 50 39.5\n"
      "O = 0 0 1\nR = 0 0 0\nE = 0.001 0 0\n";
  EXPECT_EQ(parseCameraModel(base, "t").linearity, 1.0);  // no T: perspective
  EXPECT_EQ(parseCameraModel(base + "T = 1\n", "t").linearity, 1.0);
  EXPECT_EQ(parseCameraModel(base + "T = 2\n", "t").linearity, 0.0);
  EXPECT_EQ(parseCameraModel(base + "T = 3\nP = 0.37\n", "t").linearity, 0.37);
  EXPECT_EQ(parseCameraModel("Model = CAHVORE3,0.4 = general\n" + base, "t").linearity, 0.4);
  EXPECT_EQ(parseCameraModel("Model = CAHVORE2 = fisheye\n" + base, "t").linearity, 0.0);
}

TEST(CameraModelIo, AcceptsInformationalKeysCommentsAndCovarianceBlocks) {
  const std::string text =
      "# a JPL model\nModel = CAHVOR\nDimensions = 64 48\n"
      "C = 0 0 0   # centre\nA = 0 0 1\nH = 50 0 31.5\nV = 0 50 23.5\n"
      "O = 0 0 1\nR = 0 0.01 0\n"
      "S =\n 1 0 0\n 0 1 0\nHs = 50\nHc = 31.5\nVs = 50\nVc = 23.5\nTheta = -1.5707963\n";
  const CameraModel m = parseCameraModel(text, "t");
  EXPECT_EQ(m.type, CameraModelType::kCahvor);
  EXPECT_DOUBLE_EQ(m.r.y(), 0.01);
}

struct BadModel {
  const char* name;
  std::string text;
  std::string expect;  // substring of the error message
};

TEST(CameraModelIo, ErrorsNameTheLine) {
  const std::string ok = "Dimensions = 64 48\nC = 0 0 0\nA = 0 0 1\nH = 50 0 31.5\nV = 0 50 23.5\n";
  const std::vector<BadModel> cases = {
      {"missing V", "Dimensions = 64 48\nC = 0 0 0\nA = 0 0 1\nH = 50 0 31.5\n",
       "missing required vector 'V"},
      {"missing dims", "C = 0 0 0\nA = 0 0 1\nH = 50 0 31.5\nV = 0 50 23.5\n", "Dimensions"},
      {"malformed number", ok + "O = 0 0 1x\nR = 0 0 0\n", "m.cahvor:6: malformed O"},
      {"two numbers", "Dimensions = 64 48\nC = 0 0\nA = 0 0 1\nH = 50 0 31.5\nV = 0 50 23.5\n",
       ":2: malformed C"},
      {"E without O and R", ok + "E = 0 0 0\n", ":6: E given without both O and R"},
      {"R without O", ok + "R = 0 0 0\n", ":6: R given without O"},
      {"unknown key", ok + "Q = 1 2 3\n", ":6: unknown key 'Q'"},
      {"typo suggests", ok + "Theat = 1\n", "did you mean 'Theta'"},
      {"duplicate", ok + "C = 1 1 1\n", ":6: duplicate key 'C'"},
      {"general without P", ok + "O = 0 0 1\nR = 0 0 0\nE = 0 0 0\nT = 3\n", ":9: general CAHVORE"},
      {"no equals", ok + "hello\n", ":6: expected 'KEY = values'"},
      {"A parallel H", "Dimensions = 64 48\nC = 0 0 0\nA = 0 0 1\nH = 0 0 31.5\nV = 0 50 23.5\n",
       "H must not be parallel"},
      {"model line disagrees", "Model = CAHVOR\n" + ok, ":1: Model says CAHVOR"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    try {
      parseCameraModel(c.text, "m.cahvor");
      ADD_FAILURE() << "accepted a bad model";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.expect));
    }
  }
}

TEST(CameraModelIo, UnreadableFileNamesThePath) {
  try {
    readCameraModel("/nonexistent/x.cahvor");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/x.cahvor"));
  }
}

}  // namespace
}  // namespace ftsim::vision
