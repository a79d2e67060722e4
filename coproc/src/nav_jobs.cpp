#include "ftsim/coproc/nav_jobs.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <mutex>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/coproc/persistent_state.h"

namespace ftsim::coproc {
namespace {

// Largest image side and cell count a job may carry (well above any real
// camera or grid; a bigger claim is a malformed job, not an allocation).
constexpr int kMaxImageSide = 16384;
constexpr std::int64_t kMaxCells = 1 << 24;

void putMat(Encoder& e, const cv::Mat& m) {
  e.put<std::int32_t>(m.rows);
  e.put<std::int32_t>(m.cols);
  e.put<std::int32_t>(m.type());
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  e.putBytes({c.data, c.total() * c.elemSize()});
}

cv::Mat getMat(Decoder& d, std::initializer_list<int> allowed_types) {
  const auto rows = d.get<std::int32_t>(), cols = d.get<std::int32_t>(),
             type = d.get<std::int32_t>();
  if (rows < 0 || cols < 0 || rows > kMaxImageSide || cols > kMaxImageSide)
    throw DecodeError("image of " + std::to_string(cols) + "x" + std::to_string(rows) +
                      " out of range");
  if (std::find(allowed_types.begin(), allowed_types.end(), type) == allowed_types.end())
    throw DecodeError("image type " + std::to_string(type) + " not allowed here");
  const Bytes b = d.getBytes();
  cv::Mat m(rows, cols, type);
  if (b.size() != m.total() * m.elemSize()) throw DecodeError("image bytes do not match its size");
  if (!b.empty()) std::memcpy(m.data, b.data(), b.size());
  return m;
}

void putVec3(Encoder& e, const vision::Vec3& v) {
  for (int k = 0; k < 3; ++k) e.put<double>(v[k]);
}
vision::Vec3 getVec3(Decoder& d) {
  vision::Vec3 v;
  for (int k = 0; k < 3; ++k) v[k] = d.get<double>();
  return v;
}

void putModel(Encoder& e, const vision::CameraModel& m) {
  e.put<std::uint8_t>(static_cast<std::uint8_t>(m.type));
  e.put<std::int32_t>(m.width);
  e.put<std::int32_t>(m.height);
  for (const auto* v : {&m.c, &m.a, &m.h, &m.v, &m.o, &m.r, &m.e}) putVec3(e, *v);
  e.put<double>(m.linearity);
}
vision::CameraModel getModel(Decoder& d) {
  vision::CameraModel m;
  const auto t = d.get<std::uint8_t>();
  if (t > static_cast<std::uint8_t>(vision::CameraModelType::kCahvore))
    throw DecodeError("unknown camera model type");
  m.type = static_cast<vision::CameraModelType>(t);
  m.width = d.get<std::int32_t>();
  m.height = d.get<std::int32_t>();
  for (auto* v : {&m.c, &m.a, &m.h, &m.v, &m.o, &m.r, &m.e}) *v = getVec3(d);
  m.linearity = d.get<double>();
  if (const std::string why = vision::checkModel(m); !why.empty())
    throw DecodeError("camera model: " + why);
  return m;
}

void putModels(Encoder& e, const std::optional<vision::StereoModels>& m) {
  e.putBool(m.has_value());
  if (!m) return;
  putModel(e, m->left);
  putModel(e, m->right);
}
std::optional<vision::StereoModels> getModels(Decoder& d) {
  if (!d.getBool()) return std::nullopt;
  vision::StereoModels m;
  m.left = getModel(d);
  m.right = getModel(d);
  return m;
}

// Work and filter counts are flat structs of 64-bit integers: their bytes
// are their canonical encoding on a little-endian host.
template <class T>
void putCounts(Encoder& e, const T& c) {
  static_assert(std::is_trivially_copyable_v<T> && sizeof(T) % 8 == 0);
  e.putPodVector(std::span<const T>(&c, 1));
}
template <class T>
T getCounts(Decoder& d) {
  const auto v = d.getPodVector<T>();
  if (v.size() != 1) throw DecodeError("work counts block of the wrong size");
  return v[0];
}

// Points as 3·N little-endian floats (Eigen vectors are not trivially
// copyable, but their storage is three packed floats).
void putPoints(Encoder& e, const std::vector<Eigen::Vector3f>& pts) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  e.putPodVector(
      std::span<const float>(pts.empty() ? nullptr : pts.front().data(), 3 * pts.size()));
}
std::vector<Eigen::Vector3f> getPoints(Decoder& d) {
  const std::vector<float> f = d.getPodVector<float>();
  if (f.size() % 3 != 0) throw DecodeError("point block is not a multiple of 3 floats");
  std::vector<Eigen::Vector3f> pts(f.size() / 3);
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {f[3 * i], f[3 * i + 1], f[3 * i + 2]};
  return pts;
}

template <class P>
P getValidParams(Decoder& d) {
  P p;
  d.getParams(p);
  if (const auto e = p.validate())
    throw DecodeError("invalid parameter " + e->key + " = '" + e->value + "': expected " +
                      e->expected);
  return p;
}

void putPose(Encoder& e, const vision::Pose& p) {
  for (const double v : {p.x, p.y, p.z, p.roll, p.pitch, p.yaw}) e.put<double>(v);
}
vision::Pose getPose(Decoder& d) {
  vision::Pose p;
  for (double* v : {&p.x, &p.y, &p.z, &p.roll, &p.pitch, &p.yaw}) *v = d.get<double>();
  return p;
}

void putMap(Encoder& e, const nav::MapState& m) {
  e.put<std::int32_t>(m.xelts);
  e.put<std::int32_t>(m.yelts);
  for (const double v : {m.x0, m.y0, m.xstep, m.ystep}) e.put<double>(v);
  e.put<std::int64_t>(m.origin_ix);
  e.put<std::int64_t>(m.origin_iy);
  e.put<std::uint64_t>(m.cycle);
  e.putPodVector(m.moments);
  e.putPodVector(m.goodness);
  e.putPodVector(m.certainty);
  e.putPodVector(m.unknown);
  e.putPodVector(m.idle);
}
nav::MapState getMap(Decoder& d) {
  nav::MapState m;
  m.xelts = d.get<std::int32_t>();
  m.yelts = d.get<std::int32_t>();
  if (m.xelts < 0 || m.yelts < 0 || static_cast<std::int64_t>(m.xelts) * m.yelts > kMaxCells)
    throw DecodeError("map of " + std::to_string(m.xelts) + "x" + std::to_string(m.yelts) +
                      " cells out of range");
  for (double* v : {&m.x0, &m.y0, &m.xstep, &m.ystep}) *v = d.get<double>();
  m.origin_ix = d.get<std::int64_t>();
  m.origin_iy = d.get<std::int64_t>();
  m.cycle = d.get<std::uint64_t>();
  m.moments = d.getPodVector<nav::CellMoments>();
  m.goodness = d.getPodVector<std::uint8_t>();
  m.certainty = d.getPodVector<std::uint8_t>();
  m.unknown = d.getPodVector<std::uint8_t>();
  m.idle = d.getPodVector<std::uint32_t>();
  if (!m.consistent()) throw DecodeError("map cell arrays do not match its size");
  return m;
}

void putRow(Encoder& e, const nav::VoteRow& r) {
  e.putPodVector(r.goodness);
  e.putPodVector(r.certainty);
}
nav::VoteRow getRow(Decoder& d) {
  nav::VoteRow r;
  r.goodness = d.getPodVector<std::uint8_t>();
  r.certainty = d.getPodVector<std::uint8_t>();
  return r;
}

std::mutex g_pipelines_mutex;
// Stereo pipelines by encoded parameters. A cache of derived tables
// (rectification maps) and of the parameters, not job state — a fresh worker
// rebuilds it — but read again by later jobs, so an upset in it persists:
// declared in jobPersistentState().
std::map<std::string, std::unique_ptr<vision::StereoPipeline>> g_pipelines;

vision::StereoPipeline& pipelineFor(const vision::StereoParams& p) {
  Encoder e;
  e.putParams(p);
  const Bytes& b = e.bytes();
  std::string key(b.begin(), b.end());
  std::lock_guard lock(g_pipelines_mutex);
  auto& slot = g_pipelines[key];
  if (!slot) slot = vision::StereoPipeline::create(p);
  return *slot;
}

}  // namespace

Bytes encode(const StereoJob& job) {
  Encoder e;
  e.putParams(job.params);
  putMat(e, job.left);
  putMat(e, job.right);
  putModels(e, job.models);
  return e.take();
}

StereoJob decodeStereoJob(std::span<const std::uint8_t> body) {
  Decoder d(body);
  StereoJob j;
  j.params = getValidParams<vision::StereoParams>(d);
  j.left = getMat(d, {CV_8UC1});
  j.right = getMat(d, {CV_8UC1});
  j.models = getModels(d);
  d.expectEnd();
  return j;
}

Bytes encode(const StereoJobResult& r) {
  Encoder e;
  putMat(e, r.disparity);
  e.put<std::int32_t>(r.level);
  e.put<std::int32_t>(r.min_disparity);
  e.put<std::int32_t>(r.num_disparities);
  putModels(e, r.rectified);
  putPoints(e, r.points);
  e.putPodVector(r.pixels);
  putCounts(e, r.filters);
  putCounts(e, r.work);
  return e.take();
}

StereoJobResult decodeStereoResult(std::span<const std::uint8_t> body) {
  Decoder d(body);
  StereoJobResult r;
  r.disparity = getMat(d, {CV_16SC1});
  r.level = d.get<std::int32_t>();
  r.min_disparity = d.get<std::int32_t>();
  r.num_disparities = d.get<std::int32_t>();
  r.rectified = getModels(d);
  r.points = getPoints(d);
  r.pixels = d.getPodVector<std::uint32_t>();
  if (r.pixels.size() != r.points.size()) throw DecodeError("one pixel index per point expected");
  for (const auto px : r.pixels)
    if (px >= r.disparity.total())
      throw DecodeError("point pixel index outside the disparity image");
  r.filters = getCounts<vision::StereoFilterCounts>(d);
  r.work = getCounts<vision::StereoWorkCounts>(d);
  d.expectEnd();
  return r;
}

Bytes encode(const GestaltJob& job) {
  Encoder e;
  e.putParams(job.params);
  putMap(e, job.map);
  putPoints(e, job.points);
  putPose(e, job.estimate);
  e.put<double>(job.goal.x());
  e.put<double>(job.goal.y());
  return e.take();
}

GestaltJob decodeGestaltJob(std::span<const std::uint8_t> body) {
  Decoder d(body);
  GestaltJob j;
  j.params = getValidParams<nav::GestaltParams>(d);
  j.map = getMap(d);
  j.points = getPoints(d);
  j.estimate = getPose(d);
  j.goal.x() = d.get<double>();
  j.goal.y() = d.get<double>();
  d.expectEnd();
  return j;
}

Bytes encodeGestaltResult(const nav::GestaltOutput& r) {
  Encoder e;
  putMap(e, r.map);
  for (const auto* v :
       {&r.analysis.elevation, &r.analysis.step, &r.analysis.roughness, &r.analysis.slope})
    e.putPodVector(*v);
  e.put<std::uint32_t>(static_cast<std::uint32_t>(r.arcs.size()));
  for (const nav::Arc& a : r.arcs) {
    e.put<std::uint8_t>(static_cast<std::uint8_t>(a.kind));
    e.put<double>(a.curvature);
    e.put<double>(a.turn);
  }
  putRow(e, r.waypoint);
  putRow(e, r.hazard);
  putRow(e, r.merged);
  e.putPodVector(r.vetoed);
  e.put<double>(r.eval_length);
  e.put<double>(r.goal_distance);
  e.put<std::uint32_t>(r.chosen);
  e.put<std::uint8_t>(static_cast<std::uint8_t>(r.command.kind));
  e.put<double>(r.command.curvature);
  e.put<double>(r.command.length);
  e.put<double>(r.command.turn);
  e.putBool(r.safe);
  e.put<std::uint8_t>(r.best_forward);
  e.putBool(r.need_rear_images);
  putCounts(e, r.work);
  return e.take();
}

nav::GestaltOutput decodeGestaltResult(std::span<const std::uint8_t> body) {
  Decoder d(body);
  nav::GestaltOutput r;
  r.map = getMap(d);
  for (auto* v :
       {&r.analysis.elevation, &r.analysis.step, &r.analysis.roughness, &r.analysis.slope})
    *v = d.getPodVector<float>();
  const auto n = d.get<std::uint32_t>();
  if (n > d.remaining() / 17) throw DecodeError("more arcs than the payload holds");
  auto kindOf = [](std::uint8_t k) {
    if (k > static_cast<std::uint8_t>(nav::ArcKind::kPointTurn))
      throw DecodeError("unknown arc kind");
    return static_cast<nav::ArcKind>(k);
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    nav::Arc a;
    a.kind = kindOf(d.get<std::uint8_t>());
    a.curvature = d.get<double>();
    a.turn = d.get<double>();
    r.arcs.push_back(a);
  }
  r.waypoint = getRow(d);
  r.hazard = getRow(d);
  r.merged = getRow(d);
  r.vetoed = d.getPodVector<std::uint8_t>();
  r.eval_length = d.get<double>();
  r.goal_distance = d.get<double>();
  r.chosen = d.get<std::uint32_t>();
  r.command.kind = kindOf(d.get<std::uint8_t>());
  r.command.curvature = d.get<double>();
  r.command.length = d.get<double>();
  r.command.turn = d.get<double>();
  r.safe = d.getBool();
  r.best_forward = d.get<std::uint8_t>();
  r.need_rear_images = d.getBool();
  r.work = getCounts<nav::GestaltWorkCounts>(d);
  d.expectEnd();
  if (r.chosen >= r.arcs.size() || r.merged.goodness.size() != r.arcs.size())
    throw DecodeError("chosen arc or vote rows inconsistent with the arcs");
  return r;
}

PersistentState& jobPersistentState() {
  static PersistentState state = [] {
    PersistentState s;
    s.add("stereo-pipeline", [](const PersistentState::Visitor& f) {
      std::lock_guard lock(g_pipelines_mutex);
      std::size_t n = 0;
      for (auto& [key, pipeline] : g_pipelines) {
        const std::string at = std::to_string(n++) + "/";
        pipeline->forEachKeptBuffer([&](std::string_view name, std::span<std::byte> bytes) {
          f(at + std::string(name), bytes);
        });
      }
    });
    return s;
  }();
  return state;
}

Bytes runStereoJob(std::span<const std::uint8_t> body, const StageProbes& probes) {
  const StereoJob job = decodeStereoJob(body);
  const vision::StereoResult s =
      pipelineFor(job.params).run(job.left, job.right, job.models, probes);
  StereoJobResult r;
  r.disparity = s.disparity;
  r.level = s.level;
  r.min_disparity = s.min_disparity;
  r.num_disparities = s.num_disparities;
  r.rectified = s.rectified;
  r.points.reserve(s.points.size());
  for (const auto& p : s.points) r.points.emplace_back(p.x, p.y, p.z);
  if (!s.points.empty()) {
    // Points come in row-major order of the pixels the mask marks.
    for (int y = 0; y < s.mask.rows; ++y)
      for (int x = 0; x < s.mask.cols; ++x)
        if (s.mask.at<std::uint8_t>(y, x))
          r.pixels.push_back(static_cast<std::uint32_t>(y * s.mask.cols + x));
    FTSIM_CHECK(r.pixels.size() == r.points.size(), "stereo mask and points disagree");
  }
  r.filters = s.filters;
  r.work = s.work;
  return encode(r);
}

Bytes runGestaltJob(std::span<const std::uint8_t> body, const StageProbes& probes) {
  GestaltJob job = decodeGestaltJob(body);
  const nav::GestaltOutput out =
      nav::gestaltStep(job.params, std::move(job.map), job.points, job.estimate, job.goal, probes);
  return encodeGestaltResult(out);
}

Bytes encodeMap(const nav::MapState& map) {
  Encoder e;
  putMap(e, map);
  return e.take();
}

}  // namespace ftsim::coproc
