// Speed of the simulated world (host time, one core).
//
//   world_render [--json] [--reps N]
//
// Cases (median of N repetitions after one warm-up; the table adds p10–p90
// and the median CPU time of the process, which stays honest when other
// processes share the host):
//   generate_yard_20m   Scene::generate of the default 20 m × 20 m Pathfinder
//                       yard at 1 cm (relief, albedo, rocks, min/max levels).
//   render_pair_512     one 512 × 512 front-hazard stereo pair (CAHVORE, both
//                       eyes, shadows incl. the rover's, noise) in that yard,
//                       the rig's ray tables and the renderer (its shadow map
//                       for the sun) built beforehand, once per rig / scenario.
//   render_pair_512_nav the same for the 45° mast navigation pair.
//   renderer_setup      StereoRenderer construction: the terrain shadow map.
//   build_rays_512      building one 512 × 512 CAHVORE rig (two ray tables).
//   drive_17m           a 17 m traverse of 0.35 m arcs with slip, settling and
//                       ground-truth checks at every 2 cm step.
// Targets (issue 4): render_pair_512 ≤ 50 ms, generate_yard_20m ≤ 1 s.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "ftsim/base/json.h"
#include "ftsim/world/camera_rig.h"
#include "ftsim/world/render.h"
#include "ftsim/world/rover.h"
#include "ftsim/world/scenario.h"
#include "ftsim/world/scene.h"

namespace {

using namespace ftsim::world;
using Clock = std::chrono::steady_clock;

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// CPU time of this process [ms]: unlike wall time, not inflated when other
// processes share the cores (the host is shared while benchmarks run).
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

void measure(const char* name, int reps, bool json, const std::function<void()>& f) {
  f();  // warm-up
  std::vector<double> ms, cpu;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    const double c0 = cpuMs();
    f();
    cpu.push_back(cpuMs() - c0);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  const double med = quantile(ms, 0.5);
  if (json)
    std::cout << ftsim::JsonLine()
                     .add("case", name)
                     .add("ms", med)
                     .add("p10_ms", quantile(ms, 0.1))
                     .add("p90_ms", quantile(ms, 0.9))
                     .add("cpu_ms", quantile(cpu, 0.5))
                     .add("reps", reps)
              << "\n";
  else
    std::printf("%-22s %10.2f ms   [%.2f - %.2f]   cpu %.2f ms\n", name, med, quantile(ms, 0.1),
                quantile(ms, 0.9), quantile(cpu, 0.5));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  int reps = 15;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: world_render [--json] [--reps N>=3]\n");
      return 2;
    }
  }
  if (reps < 3) {
    std::fprintf(stderr, "world_render: --reps must be >= 3\n");
    return 2;
  }
  if (!json) std::printf("world_render: median of %d reps [p10 - p90], one core\n", reps);

  ScenarioParams sc;  // Pathfinder, seed 1, the ~17 m traverse of the defaults
  const YardParams yard = yardFor(sc);
  const std::vector<KeepOut> keep = keepOutsFor(sc);
  measure("generate_yard_20m", std::max(3, reps / 3), json, [&] {
    volatile auto n = Scene::generate(yard, sc.seed, keep).rocks().size();
    (void)n;
  });

  const Scene scene = Scene::generate(yard, sc.seed, keep);
  const RoverParams rover;
  const CameraRigsParams cams;
  const StereoRig haz("front_haz", cams.front_haz, rover);
  const StereoRig nav("front_nav", cams.front_nav, rover);
  const StereoRenderer renderer(scene, rover, RenderParams{}, sc.sun);
  const ftsim::vision::Pose pose =
      settle(scene.terrain(), rover, sc.start[0], sc.start[1], sc.startYaw());
  std::uint64_t frame = 0;
  measure("render_pair_512", reps, json, [&] {
    const StereoFrame f = renderer.render(haz, pose, frame++);
    volatile int v = f.left.image.at<unsigned char>(0, 0);
    (void)v;
  });
  measure("render_pair_512_nav", reps, json, [&] {
    const StereoFrame f = renderer.render(nav, pose, frame++);
    volatile int v = f.left.image.at<unsigned char>(0, 0);
    (void)v;
  });
  measure("renderer_setup", std::max(3, reps / 3), json, [&] {
    const StereoRenderer r(scene, rover, RenderParams{}, sc.sun);  // the sun's shadow map
    volatile const void* p = &r;
    (void)p;
  });
  measure("build_rays_512", std::max(3, reps / 3), json, [&] {
    const StereoRig r("front_haz", cams.front_haz, rover);
    volatile float v = r.left().rays[0].ifov;
    (void)v;
  });
  measure("drive_17m", std::max(3, reps / 3), json, [&] {
    RoverSim sim(scene, rover, SlipParams{}, sc.start[0], sc.start[1], sc.startYaw(), sc.seed,
                 sc.goalPoint());
    for (int i = 0; i < 49; ++i) sim.execute(Motion::arc(i % 3 == 0 ? 0.2 : -0.1, 0.35));
  });
  return 0;
}
