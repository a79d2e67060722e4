// One full GESTALT update (grid initialisation, points to the map frame, add
// to grid, plane fits, traversability, arcs, votes, selection) on a 9 × 9 m
// grid at 50, 20 and 10 cm cells — the setting of the seed's Table 3, where a
// Pentium III 500 took 0.42 / 0.58 / 1.61 s (stereo included). One thread.
// BM_GestaltCycle/<cell> uses the seed's rover-width patch (obstacles grow
// by half the width, as Table 3 ran); /<cell>_footprint the patch holding
// the rover footprint at any heading, the traverse default (more cells per
// patch: 7 × 7 instead of 5 × 5 at 20 cm).
//
// The range points come from a synthetic stereo view: a mast camera 1 m up,
// looking 35° down with a 60° × 50° field of view, 256 × 256 rays cast onto
// gently undulating ground with rocks (occlusion included), range noise
// growing with the square of the range as stereo's does (0.1 px disparity
// error, 0.2 m baseline). Fixed seed: the same scene on every run.
//
//   gestalt_cycle                  Google Benchmark console output
//   gestalt_cycle --json           one JSON object per benchmark line
//   gestalt_cycle --benchmark_repetitions=10 --json   (adds mean/median/stddev lines)
//
// Counters: the scene's point count, the grid's cell count, every GESTALT
// work count of one update, and the host milliseconds per stage.
//
// BM_TraverseCycle: one whole cycle of `ftsim traverse` (render + stereo +
// GESTALT + drive) on the default scenario, in ms, with the stages' host ms.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "ftsim/base/json.h"
#include "ftsim/coproc/job_kinds.h"
#include "ftsim/experiments/simulated_rover.h"
#include "ftsim/nav/gestalt.h"

namespace {

using ftsim::nav::GestaltOutput;
using ftsim::nav::GestaltParams;
using ftsim::nav::GestaltStage;

struct Rock {
  double x, y, rx, ry, height;  // a half-ellipsoid on the ground [m]
};

struct Scene {
  std::vector<Rock> rocks;
  std::vector<Eigen::Vector3f> points;  // rover frame (the rover is at the world origin)
};

double ground(double x, double y) {
  return 0.03 * std::sin(0.8 * x + 0.3) * std::cos(0.6 * y) + 0.015 * std::sin(2.3 * x - 1.7 * y);
}

double height(const Scene& s, double x, double y) {
  double z = ground(x, y);
  for (const Rock& r : s.rocks) {
    const double u = (x - r.x) / r.rx, v = (y - r.y) / r.ry;
    const double d2 = u * u + v * v;
    if (d2 < 1) z = std::max(z, ground(r.x, r.y) + r.height * std::sqrt(1 - d2));
  }
  return z;
}

Scene makeScene() {
  Scene s;
  std::mt19937_64 rng(20010301);
  auto uniform = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  // A few rocks ahead of the rover, 8–40 cm tall.
  for (int k = 0; k < 9; ++k) {
    Rock r;
    r.x = 0.8 + 3.4 * uniform();
    r.y = -2.0 + 4.0 * uniform();
    r.rx = 0.08 + 0.25 * uniform();
    r.ry = r.rx * (0.7 + 0.6 * uniform());
    r.height = 0.08 + 0.32 * uniform();
    s.rocks.push_back(r);
  }
  // Stereo camera: 1 m up, 0.3 m forward, 35° down.
  const int cols = 256, rows = 256;
  const double hfov = 60 * std::numbers::pi / 180, vfov = 50 * std::numbers::pi / 180;
  const double tilt = 35 * std::numbers::pi / 180;
  const Eigen::Vector3d cam(0.3, 0.0, 1.0);
  const double baseline = 0.2, focal_px = cols / (2 * std::tan(hfov / 2)), sigma_px = 0.1;
  s.points.reserve(static_cast<std::size_t>(cols * rows));
  for (int r = 0; r < rows; ++r) {
    const double el = -tilt + vfov * (0.5 - (r + 0.5) / rows);  // elevation of the row
    for (int c = 0; c < cols; ++c) {
      const double az = hfov * (0.5 - (c + 0.5) / cols);
      const Eigen::Vector3d dir =
          Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el))
              .normalized();
      if (dir.z() >= -1e-3) continue;
      // March from where the ray is 0.6 m up (above every rock), 1 cm steps,
      // then bisect the crossing.
      double t = std::max(0.2, (cam.z() - 0.6) / -dir.z());
      const double t_max = 7.0;
      bool hit = false;
      double prev = t;
      for (; t < t_max; t += 0.01) {
        const Eigen::Vector3d q = cam + t * dir;
        if (q.z() <= height(s, q.x(), q.y())) {
          hit = true;
          break;
        }
        prev = t;
      }
      if (!hit) continue;
      double lo = prev, hi = t;
      for (int k = 0; k < 12; ++k) {
        const double mid = 0.5 * (lo + hi);
        const Eigen::Vector3d q = cam + mid * dir;
        (q.z() <= height(s, q.x(), q.y()) ? hi : lo) = mid;
      }
      const double range = 0.5 * (lo + hi);
      // Stereo range error: σ_z = z²·σ_d / (f·b), Box–Muller from the engine.
      const double g =
          std::sqrt(-2 * std::log(uniform())) * std::cos(2 * std::numbers::pi * uniform());
      const double noisy = range + g * range * range * sigma_px / (focal_px * baseline);
      const Eigen::Vector3d p = cam + noisy * dir;
      s.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                            static_cast<float>(p.z()));
    }
  }
  return s;
}

const Scene& scene() {
  static const Scene s = makeScene();
  return s;
}

// Table 1 defaults on the 9 × 9 m grid of Table 3, with the seed's
// rover-width patch (as Table 3 timed it, and as the calibration uses) or
// the footprint patch the traverse uses by default.
GestaltParams params(double cell, ftsim::nav::PatchExtent extent) {
  GestaltParams p;
  p.x0 = p.y0 = -4.5;
  p.xN = p.yN = 4.5;
  p.xstep = p.ystep = cell;
  p.patch_extent = extent;
  return p;
}

void BM_GestaltCycle(benchmark::State& state, double cell, ftsim::nav::PatchExtent extent) {
  const Scene& s = scene();
  if (s.points.size() < 50000) {
    state.SkipWithError("the synthetic scene has fewer than 50 000 range points");
    return;
  }
  const GestaltParams p = params(cell, extent);
  const ftsim::vision::Pose pose;
  const Eigen::Vector2d goal(8.0, 0.5);
  GestaltOutput out;
  ftsim::nav::GestaltHostTimes host{};
  for (auto _ : state) {
    out = ftsim::nav::gestaltStep(p, ftsim::nav::initMap(p, pose), s.points, pose, goal);
    benchmark::DoNotOptimize(out.chosen);
    for (std::size_t k = 0; k < host.size(); ++k) host[k] += out.host_ms[k];
  }
  state.counters["cell_m"] = cell;
  state.counters["patch_cells"] = (2 * p.patchRadiusX() + 1) * (2 * p.patchRadiusY() + 1);
  state.counters["points"] = static_cast<double>(s.points.size());
  state.counters["grid_cells"] = static_cast<double>(out.map.cellCount());
  out.work.visit([&](GestaltStage, const char* key, std::uint64_t v) {
    state.counters[key] = static_cast<double>(v);
  });
  const double n = static_cast<double>(state.iterations());
  for (std::size_t k = 0; k < host.size(); ++k)
    state.counters["host_ms_" + std::string(ftsim::nav::stageKey(static_cast<GestaltStage>(k)))] =
        host[k] / n;
  state.counters["chosen_arc"] = out.chosen;
}

constexpr auto kWidth = ftsim::nav::PatchExtent::kWidth;
constexpr auto kFootprint = ftsim::nav::PatchExtent::kFootprint;
BENCHMARK_CAPTURE(BM_GestaltCycle, 50cm, 0.5, kWidth)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GestaltCycle, 20cm, 0.2, kWidth)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GestaltCycle, 10cm, 0.1, kWidth)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GestaltCycle, 50cm_footprint, 0.5, kFootprint)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GestaltCycle, 20cm_footprint, 0.2, kFootprint)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GestaltCycle, 10cm_footprint, 0.1, kFootprint)->Unit(benchmark::kMillisecond);

// One whole cycle of the closed-loop traverse on the default scenario, in
// one process (render the forward pair at the true pose, stereo, GESTALT,
// drive), as `ftsim traverse` runs it: the first cycle of a fresh Traverse
// (building the yard is outside the timed region). Counters: host ms per
// stage from the cycle's own record.
void BM_TraverseCycle(benchmark::State& state) {
  ftsim::rh_proc::TraverseParams tp;
  tp.max_cycles = 1;
  tp.picture_every = 0;
  const ftsim::world::ScenarioParams scenario;
  const ftsim::world::WorldParams world;
  const GestaltParams gestalt;
  ftsim::rh_proc::InProcessComputer computer;
  double render = 0, stereo = 0, nav = 0, drive = 0, points = 0;
  for (auto _ : state) {
    state.PauseTiming();
    ftsim::experiments::YardTraverse t(
        scenario, world, gestalt, tp, computer,
        ftsim::experiments::masterOnlyModels("rad750-133", FTSIM_SOURCE_DIR "/configs/processors"));
    state.ResumeTiming();
    t.run();
    state.PauseTiming();
    const auto& r = t.records().at(0);
    render += r.host_render_ms;
    stereo += r.host_stereo_ms;
    nav += r.host_gestalt_ms;
    drive += r.host_drive_ms;
    points += static_cast<double>(r.gestalt_points);
    state.ResumeTiming();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["host_ms_render"] = render / n;
  state.counters["host_ms_stereo"] = stereo / n;
  state.counters["host_ms_gestalt"] = nav / n;
  state.counters["host_ms_drive"] = drive / n;
  state.counters["gestalt_points"] = points / n;
}
BENCHMARK(BM_TraverseCycle)->Unit(benchmark::kMillisecond)->Iterations(10);

// Prints each run as one JSON object (JSON Lines, the project's --json).
class JsonLinesReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      ftsim::JsonLine line;
      line.add("benchmark", run.benchmark_name());
      if (run.error_occurred) {
        line.add("error", run.error_message);
        GetOutputStream() << line << "\n";
        continue;
      }
      line.add("run_type", run.run_type == Run::RT_Aggregate ? "aggregate" : "iteration");
      if (run.run_type == Run::RT_Aggregate) line.add("aggregate", run.aggregate_name);
      line.add("iterations", static_cast<std::int64_t>(run.iterations));
      const double to_ms = 1e3 / benchmark::GetTimeUnitMultiplier(run.time_unit);
      line.add("real_time_ms", run.GetAdjustedRealTime() * to_ms);
      line.add("cpu_time_ms", run.GetAdjustedCPUTime() * to_ms);
      for (const auto& [name, counter] : run.counters) {
        const double v = counter.value;
        if (v == std::floor(v) && std::abs(v) < 0x1.0p53)
          line.add(name, static_cast<std::int64_t>(v));  // counts print as integers
        else
          line.add(name, v);
      }
      GetOutputStream() << line << "\n";
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strcmp(argv[i], "--json") == 0)
      json = true;
    else
      args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
  if (json) {
    JsonLinesReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
  } else {
    benchmark::RunSpecifiedBenchmarks();
  }
  benchmark::Shutdown();
  return 0;
}
