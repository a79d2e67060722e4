// StereoJob and GestaltJob: encodings round-trip, executors are
// deterministic, a worker process gives the master's bytes, bad bodies are
// rejected with a reason.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "coproc_test_jobs.h"
#include "ftsim/coproc/jobs.h"
#include "ftsim/coproc/nav_jobs.h"

namespace ftsim::coproc {
namespace {

using test::gestaltJob;
using test::stereoJob;
using ::testing::HasSubstr;

TEST(StereoJob, EncodingRoundTrips) {
  const StereoJob j = stereoJob();
  const Bytes b = encode(j);
  const StereoJob back = decodeStereoJob(b);
  EXPECT_EQ(cv::norm(back.left, j.left, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(back.right, j.right, cv::NORM_INF), 0);
  ASSERT_TRUE(back.models);
  EXPECT_EQ(back.models->left, j.models->left);
  EXPECT_EQ(back.params.ndisp, 16);
  EXPECT_EQ(encode(back), b);
}

TEST(StereoJob, ExecutorIsDeterministicAndItsResultDecodes) {
  const Bytes body = encode(stereoJob());
  const ResultMessage a = executeJob(static_cast<std::uint16_t>(JobKind::kStereo), body);
  const ResultMessage b = executeJob(static_cast<std::uint16_t>(JobKind::kStereo), body);
  ASSERT_EQ(a.status, JobStatus::kOk) << a.error;
  EXPECT_EQ(a.body, b.body);
  const StereoJobResult r = decodeStereoResult(a.body);
  EXPECT_GT(r.points.size(), 1000u);
  EXPECT_EQ(r.points.size(), r.pixels.size());
  EXPECT_GT(r.work.correlations, 0);
  EXPECT_EQ(encode(r), a.body);
  // The recovered shift: most valid disparities are 8 px.
  int eight = 0;
  for (const auto px : r.pixels)
    eight += std::abs(vision::disparityPixels(r.disparity.at<std::int16_t>(static_cast<int>(px))) -
                      8) < 0.5;
  EXPECT_GT(eight, static_cast<int>(0.9 * r.pixels.size()));
}

TEST(GestaltJob, EncodingRoundTripsAndExecutorMatchesADirectStep) {
  const GestaltJob j = gestaltJob();
  const Bytes body = encode(j);
  const GestaltJob back = decodeGestaltJob(body);
  EXPECT_EQ(back.map, j.map);
  EXPECT_EQ(back.points.size(), j.points.size());
  EXPECT_EQ(encode(back), body);
  const ResultMessage r = executeJob(static_cast<std::uint16_t>(JobKind::kGestalt), body);
  ASSERT_EQ(r.status, JobStatus::kOk) << r.error;
  const nav::GestaltOutput direct = nav::gestaltStep(j.params, j.map, j.points, j.estimate, j.goal);
  EXPECT_EQ(r.body, encodeGestaltResult(direct));
  const nav::GestaltOutput decoded = decodeGestaltResult(r.body);
  EXPECT_EQ(decoded.chosen, direct.chosen);
  EXPECT_EQ(decoded.map, direct.map);
  EXPECT_EQ(decoded.merged, direct.merged);
  EXPECT_EQ(decoded.work, direct.work);
}

TEST(NavJobs, BadBodiesAreRejectedWithAReason) {
  const auto kind = static_cast<std::uint16_t>(JobKind::kGestalt);
  Bytes body = encode(gestaltJob());
  body.resize(body.size() / 2);
  const ResultMessage truncated = executeJob(kind, body);
  EXPECT_EQ(truncated.status, JobStatus::kRejected);
  EXPECT_THAT(truncated.error, HasSubstr("malformed job"));
  GestaltJob bad = gestaltJob();
  bad.params.max_curvature = 0;
  const ResultMessage invalid = executeJob(kind, encode(bad));
  EXPECT_EQ(invalid.status, JobStatus::kRejected);
  EXPECT_THAT(invalid.error, HasSubstr("max-curvature"));
  StereoJob sbad = stereoJob();
  sbad.params.window = 8;
  const ResultMessage even = executeJob(static_cast<std::uint16_t>(JobKind::kStereo), encode(sbad));
  EXPECT_EQ(even.status, JobStatus::kRejected);
  EXPECT_THAT(even.error, HasSubstr("window"));
  StereoJob mismatch = stereoJob();
  mismatch.right = cv::Mat(50, 50, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(executeJob(static_cast<std::uint16_t>(JobKind::kStereo), encode(mismatch)).status,
            JobStatus::kRejected);
}

}  // namespace
}  // namespace ftsim::coproc
