// Host cost of dispatching navigation jobs to co-processor worker processes
// (issue 6, "Measure"): what the master pays, in host time, for running a
// navigation cycle under dmr-spatial on two local `ftsim-coproc` workers
// instead of in its own process.
//
//   dispatch_overhead [--json] [--reps N] [--echo-batch N] [--worker-threads N]
//                     [--coproc PATH]
//
// Cases, all measured in the same run and interleaved (every repetition runs
// each variant once, in an order that alternates between repetitions, so
// slow drift of the shared host's load hits all of them alike):
//
//   nav_cycle     one navigation cycle's jobs: a StereoJob on the 512×512
//                 front-hazard pair of the default scenario at its start pose
//                 (rendered once, before timing) and a GestaltJob on its range
//                 points with the initial map. A cycle is what the traverse
//                 loop does per step: encode the stereo job, run it, decode
//                 the accepted result, encode the GESTALT job, run it, decode.
//                 Variants: in-process on the master (InProcessComputer) with
//                 one OpenCV thread — the master is one processor, as each
//                 co-processor is — and dmr-spatial over two workers
//                 (WorkerPool + PoolRunner + PolicyComputer). overhead_pct =
//                 (dmr − in-process) / in-process × 100; target ≤ 5 %. Also
//                 in-process with every core (OpenCV default threads), for
//                 reference only. The breakdown separates the round trip of
//                 each replica, the master's pool bookkeeping, its digests and
//                 vote, the frame work on either side (encodes, decodes,
//                 CRC-32C) and the whole-body copies the pool and the policy
//                 make around it (both replayed on the real bytes, the way
//                 the pool and the worker handle them), the XXH3 digests and
//                 the bytes moved per cycle. cpu_overhead_pct is the
//                 load-independent view: (master CPU + one worker's CPU in a
//                 dmr cycle − CPU of the in-process cycle) / the latter × 100
//                 — about what the overhead would be with the replicas on
//                 cores of their own and no other load. socket_floor_ms is
//                 the least that moving the cycle's frames between threads
//                 through Unix sockets costs (both replicas' jobs out, both
//                 results back, no CRC, no codec, no pool), measured in the
//                 same run; socket_floor_pct relates it to the in-process
//                 cycle: no transport over sockets can get below it.
//   nav_cycle_full_res
//                 the same cycle with the stereo job at full resolution
//                 (StereoParams levels 0: a 512×512 disparity image instead
//                 of 256×256 — a heavier but realistic navigation cycle, more
//                 compute per transferred byte); same figures, in-process and
//                 dmr-spatial only.
//   empty_job     round trip of an empty echo job to one worker [µs].
//   payload_1mib  echo of a 1 MiB payload to one worker; mib_per_s counts the
//                 payload in both directions (2 MiB per round trip).
//
// The workers run their jobs with one OpenCV thread (the pool's
// worker-threads default, `ftsim-coproc --threads 1`): each stands for one
// co-processor, as the one-thread in-process reference stands for the
// master, and two workers with a thread per core each would oversubscribe a
// 2-core host.
//
// Figures are medians over the repetitions (p10 – p90 in the table); CPU
// times (this process, and each worker from /proc/PID/task/*/schedstat) stay
// honest when other processes share the host. Load averages at the start and
// the end are printed.
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/core/utility.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ftsim/base/json.h"
#include "ftsim/coproc/crc32c.h"
#include "ftsim/coproc/frame.h"
#include "ftsim/coproc/job_kinds.h"
#include "ftsim/coproc/jobs.h"
#include "ftsim/coproc/nav_jobs.h"
#include "ftsim/experiments/throughput.h"
#include "ftsim/nav/gestalt.h"
#include "ftsim/rh_proc/redundancy.h"
#include "ftsim/rh_proc/worker_pool.h"
#include "ftsim/voter/vote.h"
#include "ftsim/world/camera_rig.h"
#include "ftsim/world/render.h"
#include "ftsim/world/scenario.h"
#include "ftsim/world/world_params.h"

namespace {

using namespace ftsim;
using coproc::Bytes;
using coproc::JobKind;
using Clock = std::chrono::steady_clock;

constexpr const char* kUsage =
    "Usage: dispatch_overhead [--json] [--reps N] [--echo-batch N] [--worker-threads N]\n"
    "                         [--coproc PATH]\n"
    "Host cost of running a navigation cycle's jobs (stereo + GESTALT) under\n"
    "dmr-spatial on two local ftsim-coproc workers versus in the master's own\n"
    "process, plus the round trip of an empty echo job and 1 MiB echo throughput.\n"
    "\n"
    "Options:\n"
    "  --json            one JSON object per case (key \"case\") instead of a table\n"
    "  --reps N          repetitions of every case, interleaved; >= 15 (default 15)\n"
    "  --echo-batch N    echo round trips per repetition and echo case; 1..10000\n"
    "                    (default 20)\n"
    "  --worker-threads N  OpenCV threads per worker, 0 = one per core (default: the\n"
    "                    pool's worker-threads default, 1)\n"
    "  --coproc PATH     the worker executable (default: ftsim-coproc beside this\n"
    "                    binary, or $FTSIM_COPROC)\n"
    "  -h, --help        show this help\n";

[[noreturn]] void usageError(const std::string& msg) {
  std::fprintf(stderr, "dispatch_overhead: %s (see dispatch_overhead --help)\n", msg.c_str());
  std::exit(2);
}

// A failed run (not a usage error): unwinds, so the worker pool shuts its
// workers down and removes its runtime directory; main prints it, exit 1.
struct RunFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};
[[noreturn]] void fail(const std::string& msg) { throw RunFailed(msg); }

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// CPU time of every thread of another process [ms] (schedstat: ns on CPU).
double processCpuMs(pid_t pid) {
  double ns = 0;
  std::error_code ec;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& t : std::filesystem::directory_iterator(tasks, ec)) {
    std::ifstream in(t.path() / "schedstat");
    double run = 0;
    if (in >> run) ns += run;
  }
  return ns * 1e-6;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double loadAvg1() {
  double l[1] = {NAN};
  return ::getloadavg(l, 1) == 1 ? l[0] : NAN;
}

// Samples by figure name.
class Samples {
 public:
  void add(const std::string& key, double v) { values_[key].push_back(v); }
  double median(const std::string& key) const { return quantile(at(key), 0.5); }
  double q(const std::string& key, double p) const { return quantile(at(key), p); }
  const std::vector<double>& at(const std::string& key) const {
    static const std::vector<double> kNone;
    const auto it = values_.find(key);
    return it == values_.end() ? kNone : it->second;
  }

 private:
  std::map<std::string, std::vector<double>> values_;
};

// Wraps the pool runner to time what happens inside it (the pool's dispatch
// and wait) apart from what the policy does around it (digests, vote).
class TimedRunner : public rh_proc::ReplicaRunnerWrapper {
 public:
  using ReplicaRunnerWrapper::ReplicaRunnerWrapper;
  std::vector<rh_proc::Execution> runOnCoprocessors(
      JobKind kind, std::vector<rh_proc::ReplicaRequest> replicas) override {
    const auto t0 = Clock::now();
    auto ex = inner_.runOnCoprocessors(kind, std::move(replicas));
    pool_ms += msSince(t0);
    return ex;
  }
  rh_proc::Execution runOnMaster(JobKind kind, const rh_proc::JobBody& body) override {
    ++master_runs;
    return inner_.runOnMaster(kind, body);
  }

  double pool_ms = 0;
  int master_runs = 0;
};

// The mission clocks the computers run on (modelled time is not what this
// benchmark measures, but every job runs on one): the master and the two
// co-processors of the dmr-spatial architecture measured here.
rh_proc::MissionModels benchModels(int coprocessors) {
  const auto& procs = experiments::processorsIn(FTSIM_SOURCE_DIR "/configs/processors");
  rh_proc::MissionModels m;
  m.master = &procs.at("rad750-133");
  for (int i = 0; i < coprocessors; ++i) m.coprocessors.push_back(&procs.at("g4-7455-1000"));
  return m;
}

// Everything a cycle needs, built once outside the timed loop.
struct CycleInputs {
  vision::StereoParams stereo;
  cv::Mat left, right;
  vision::StereoModels models;
  nav::GestaltParams gestalt;
  nav::MapState map;
  vision::Pose estimate;
  Eigen::Vector2d goal;
};

struct JobTiming {
  double computer_ms = 0;  // JobComputer::run
  rh_proc::JobDecision decision;
};

struct CycleResult {
  double total_ms = 0, cpu_ms = 0;
  double codec_ms = 0;  // job encodes + result decodes on the master
  JobTiming stereo, gestalt;
  Bytes stereo_body, gestalt_body;
};

// One job through the computer, timed; a job without an accepted result
// ends the run.
void runJob(rh_proc::JobComputer& computer, rh_proc::Mission& mission, JobKind kind,
            const Bytes& body, JobTiming& timing, const char* what) {
  const auto t = Clock::now();
  timing.decision = computer.run(mission, kind, body);
  timing.computer_ms = msSince(t);
  if (!timing.decision.accepted)
    fail(std::string("the ") + what + " job produced no accepted result");
}

CycleResult runCycle(rh_proc::JobComputer& computer, rh_proc::Mission& mission,
                     const CycleInputs& in) {
  CycleResult r;
  const double c0 = cpuMs();
  const auto t0 = Clock::now();
  auto t = Clock::now();
  r.stereo_body = coproc::encode(coproc::StereoJob{in.stereo, in.left, in.right, in.models});
  r.codec_ms += msSince(t);
  runJob(computer, mission, JobKind::kStereo, r.stereo_body, r.stereo, "stereo");
  t = Clock::now();
  const coproc::StereoJobResult sr = coproc::decodeStereoResult(*r.stereo.decision.accepted);
  r.gestalt_body =
      coproc::encode(coproc::GestaltJob{in.gestalt, in.map, sr.points, in.estimate, in.goal});
  r.codec_ms += msSince(t);
  runJob(computer, mission, JobKind::kGestalt, r.gestalt_body, r.gestalt, "GESTALT");
  t = Clock::now();
  const nav::GestaltOutput go = coproc::decodeGestaltResult(*r.gestalt.decision.accepted);
  r.codec_ms += msSince(t);
  r.total_ms = msSince(t0);
  r.cpu_ms = cpuMs() - c0;
  volatile std::uint32_t sink = go.chosen;
  (void)sink;
  return r;
}

// The frame work of one job on the master (encode + send side, then receive
// + decode side, the copies PoolRunner and the policy make around it) and on
// a worker, replayed on the real bytes, as the pool does it: the job body is
// copied once into the requests' shared body and its message head and
// CRC-32C computed once for both replicas (each replica's frame is its own
// 24-byte header, then the shared bytes, gathered by the socket write); the
// worker decodes the job message as a view and returns its result as parts
// (body moved, CRC once); the master verifies each result and takes its body
// out of the frame in place. [ms]
struct FrameWork {
  double master_ms = 0;  // coproc frame work on the master: encodes, CRC, decodes (2 replicas)
  double copies_ms = 0;  // whole-body copies rh_proc makes around it (2 replicas)
  double worker_ms = 0;  // per replica
  double crc_ms = 0;     // CRC-32C alone, every payload, both sides, 2 replicas
  std::size_t sent = 0, received = 0;  // frame bytes of one replica, header included
};

FrameWork frameWork(JobKind kind, const Bytes& body, const Bytes& result) {
  FrameWork w;
  const auto k = static_cast<std::uint16_t>(kind);
  // Master: the one body copy into the shared JobBody (PoolRunner), then the
  // message head and CRC (once per job), then each replica's header.
  auto t = Clock::now();
  const rh_proc::JobBody shared(body);
  w.copies_ms += msSince(t);
  t = Clock::now();
  const coproc::MessageParts job = coproc::jobParts(k, shared.shared());
  for (int r = 0; r < 2; ++r) {
    volatile auto h = coproc::encodeHeader(coproc::MessageType::kJob, 1 + r,
                                           static_cast<std::uint32_t>(job.size()), job.crc);
    (void)h;
  }
  w.master_ms += msSince(t);
  // The bytes a worker receives (the channel's read buffer), built untimed.
  const Bytes job_frame = coproc::encodeFrame(coproc::MessageType::kJob, 1, job);
  w.sent = job_frame.size();
  // Worker: verify, decode the job message (a view); result message as parts.
  Bytes result_copy = result;  // what the executor returns, built untimed
  t = Clock::now();
  const auto jh = coproc::parseHeader(job_frame);
  const std::span<const std::uint8_t> jp(job_frame.data() + coproc::kHeaderSize,
                                         job_frame.size() - coproc::kHeaderSize);
  if (jh.error || coproc::verifyPayload(jh.header, jp)) fail("job frame does not verify");
  const coproc::JobView jm = coproc::decodeJobView(jp);
  const coproc::MessageParts res = coproc::resultParts(
      coproc::ResultMessage{k, coproc::JobStatus::kOk, "", std::move(result_copy)});
  w.worker_ms += msSince(t);
  const Bytes result_frame = coproc::encodeFrame(coproc::MessageType::kResult, 1, res);
  w.received = result_frame.size();
  // Master, per replica: verify and decode the result message (body taken
  // in place); PoolRunner moves it; the policy copies the accepted one.
  Bytes accepted_copy;
  for (int r = 0; r < 2; ++r) {
    Bytes rp(result_frame.begin() + coproc::kHeaderSize, result_frame.end());  // read buffer
    t = Clock::now();
    const auto rh = coproc::parseHeader(result_frame);
    if (rh.error || coproc::verifyPayload(rh.header, rp)) fail("result frame does not verify");
    coproc::ResultMessage rm = coproc::decodeResult(std::move(rp));
    const Bytes exec = std::move(rm.body);  // PoolRunner: Execution::result
    w.master_ms += msSince(t);
    if (r == 0) {
      t = Clock::now();
      accepted_copy = exec;  // the policy: JobDecision::accepted
      w.copies_ms += msSince(t);
    }
  }
  // CRC-32C alone over every payload as computed: the job once on the
  // master and once per worker, each result once per worker and once on the
  // master.
  t = Clock::now();
  volatile std::uint32_t c = coproc::crc32c(jp);
  const std::span<const std::uint8_t> rs(result_frame.data() + coproc::kHeaderSize,
                                         result_frame.size() - coproc::kHeaderSize);
  for (int r = 0; r < 2; ++r) c = c ^ coproc::crc32c(jp) ^ coproc::crc32c(rs) ^ coproc::crc32c(rs);
  w.crc_ms = msSince(t);
  if (jm.body.size() != body.size() || accepted_copy.size() != result.size())
    fail("frame replay lost bytes");
  return w;
}

// The floor under any transport of a cycle's bytes through the kernel: the
// job frames of both replicas written by this thread into two Unix stream
// socket pairs, each read whole by a peer thread (a stand-in worker, no
// decoding) which then writes a result frame of the real size back, read
// whole here; stereo then GESTALT sizes, serially as in a cycle. No CRC, no
// codec, no pool: only the kernel copies, wake-ups and scheduling that
// moving these bytes between processes costs at the least. [ms per cycle]
class SocketFloor {
 public:
  explicit SocketFloor(std::vector<std::pair<std::size_t, std::size_t>> sizes)
      : sizes_(std::move(sizes)) {
    for (auto& p : peers_) {
      int fd[2];
      if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fd) != 0) fail("socketpair failed");
      const int buf = 4 << 20;
      for (const int f : fd) ::setsockopt(f, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
      p.master = fd[0];
      p.peer = fd[1];
    }
    std::size_t biggest = 0;
    for (const auto& [a, b] : sizes_) biggest = std::max({biggest, a, b});
    out_.assign(biggest, 0x5a);
    for (auto& p : peers_) {
      p.in.resize(biggest);
      p.thread = std::thread([this, &p] { serve(p); });
    }
    in_.resize(biggest);
  }
  ~SocketFloor() {
    for (auto& p : peers_) ::shutdown(p.master, SHUT_RDWR);
    for (auto& p : peers_) {
      p.thread.join();
      ::close(p.master);
      ::close(p.peer);
    }
  }
  double cycleMs() {
    const auto t0 = Clock::now();
    for (const auto& [job, result] : sizes_) {
      for (auto& p : peers_)
        if (!whole(::write, p.master, out_.data(), job)) fail("socket floor: a job write failed");
      for (auto& p : peers_)
        if (!whole(::read, p.master, in_.data(), result))
          fail("socket floor: a stand-in worker stopped answering");
    }
    return msSince(t0);
  }

 private:
  struct Peer {
    int master = -1, peer = -1;
    std::thread thread;
    Bytes in;
  };
  // ::read or ::write (`io`) until all n bytes have moved; false on an
  // error or a closed peer.
  template <class Io, class Byte>
  static bool whole(Io io, int fd, Byte* p, std::size_t n) {
    while (n > 0) {
      const ssize_t k = io(fd, p, n);
      if (k <= 0) return false;
      p += k;
      n -= static_cast<std::size_t>(k);
    }
    return true;
  }
  void serve(Peer& p) {
    for (;;)
      for (const auto& [job, result] : sizes_)
        if (!whole(::read, p.peer, p.in.data(), job) ||
            !whole(::write, p.peer, out_.data(), result))
          return;
  }
  std::vector<std::pair<std::size_t, std::size_t>> sizes_;
  std::array<Peer, 2> peers_;
  Bytes out_, in_;
};

struct Options {
  bool json = false;
  int reps = 15;
  int echo_batch = 20;
  int worker_threads = rh_proc::SupervisionParams{}.worker_threads;
  std::string coproc_path;
};

int run(const Options& opt) {
  const bool json = opt.json;
  const int reps = opt.reps;
  const int echo_batch = opt.echo_batch;
  const std::string& coproc_path = opt.coproc_path;
  spdlog::set_level(spdlog::level::warn);

  const double load_start = loadAvg1();

  // --- Inputs, built once: the default scenario at its start pose. ---------
  const world::ScenarioParams scenario;
  const world::WorldParams wp;
  const rh_proc::TraverseParams tp;
  const world::Scene scene = world::makeScene(scenario);
  const world::StereoRenderer renderer(scene, wp.rover, wp.render, scenario.sun);
  const world::StereoRig rig(tp.camera, *wp.cameras.find(tp.camera), wp.rover);
  const vision::Pose pose = world::settle(scene.terrain(), wp.rover, scenario.start[0],
                                          scenario.start[1], scenario.startYaw());
  const world::StereoFrame frame = renderer.render(rig, pose, 0);
  CycleInputs in;
  in.stereo = tp.stereo;
  in.left = frame.left.image;
  in.right = frame.right.image;
  in.models = rig.models();
  in.gestalt = nav::GestaltParams{};
  in.map = nav::initMap(in.gestalt, pose);
  in.estimate = pose;
  in.goal = scenario.goalPoint();
  if (in.left.cols != 512 || in.left.rows != 512)
    fail("expected a 512x512 pair, rendered " + std::to_string(in.left.cols) + "x" +
         std::to_string(in.left.rows));

  // The second case: the same pair at full resolution (no pyramid level, a
  // 512×512 disparity image instead of 256×256), a realistic heavier
  // navigation cycle (more compute and more result bytes per job).
  CycleInputs in_full = in;
  in_full.stereo.levels = 0;
  const std::array<const CycleInputs*, 2> inputs = {&in, &in_full};
  const std::array<std::string, 2> prefix = {"", "full_"};

  // --- Computers. -----------------------------------------------------------
  rh_proc::InProcessComputer in_process;
  rh_proc::SupervisionParams sup;
  sup.worker_threads = opt.worker_threads;
  rh_proc::WorkerPool pool(coproc_path, {"ppc7455-1000", "ppc7455-1000"}, sup);
  try {
    pool.start();
  } catch (const std::exception& e) {
    fail(std::string("cannot start the workers: ") + e.what());
  }
  rh_proc::PoolRunner pool_runner(pool, "rad750-133");
  TimedRunner timed(pool_runner);
  rh_proc::RedundancyParams rp;
  rp.policy = rh_proc::Policy::kDmrSpatial;
  rh_proc::PolicyComputer dmr(rp, timed);
  rh_proc::Mission master_mission(benchModels(0)), dmr_mission(benchModels(2));
  const int default_threads = cv::getNumThreads();

  auto inProcess = [&](const CycleInputs& ci, int threads) {
    cv::setNumThreads(threads);
    CycleResult r = runCycle(in_process, master_mission, ci);
    cv::setNumThreads(default_threads);
    return r;
  };
  std::vector<double> worker_cpu0(2);
  auto dmrCycle = [&](const CycleInputs& ci, double* pool_ms, double* worker_cpu_ms) {
    for (int s = 0; s < 2; ++s) worker_cpu0[s] = processCpuMs(pool.pid(s));
    timed.pool_ms = 0;
    CycleResult r = runCycle(dmr, dmr_mission, ci);
    *pool_ms = timed.pool_ms;
    *worker_cpu_ms = 0;
    for (int s = 0; s < 2; ++s) *worker_cpu_ms += (processCpuMs(pool.pid(s)) - worker_cpu0[s]) / 2;
    return r;
  };

  // --- Warm-up and a check that both paths accept the same results. --------
  struct CaseBytes {
    Bytes stereo_body, gestalt_body, stereo_result, gestalt_result;
  };
  std::array<CaseBytes, 2> cb;
  for (int c = 0; c < 2; ++c) {
    const CycleResult w_in = inProcess(*inputs[c], 1);
    const CycleResult w_all = inProcess(*inputs[c], default_threads);
    double w_pool = 0, w_cpu = 0;
    const CycleResult w_dmr = dmrCycle(*inputs[c], &w_pool, &w_cpu);
    if (*w_in.stereo.decision.accepted != *w_dmr.stereo.decision.accepted ||
        *w_in.gestalt.decision.accepted != *w_dmr.gestalt.decision.accepted ||
        *w_in.stereo.decision.accepted != *w_all.stereo.decision.accepted ||
        *w_in.gestalt.decision.accepted != *w_all.gestalt.decision.accepted)
      fail("in-process and dmr-spatial accepted different results (fault-free runs must agree)");
    cb[c] = {w_dmr.stereo_body, w_dmr.gestalt_body, *w_dmr.stereo.decision.accepted,
             *w_dmr.gestalt.decision.accepted};
  }
  auto frameBytes = [](std::size_t job_body, std::size_t result_body) {
    return std::pair{coproc::kHeaderSize + 2 + 8 + job_body,
                     coproc::kHeaderSize + 2 + 1 + 4 + 8 + result_body};
  };
  std::array<std::unique_ptr<SocketFloor>, 2> floors;
  for (int c = 0; c < 2; ++c) {
    floors[c] = std::make_unique<SocketFloor>(
        std::vector{frameBytes(cb[c].stereo_body.size(), cb[c].stereo_result.size()),
                    frameBytes(cb[c].gestalt_body.size(), cb[c].gestalt_result.size())});
    floors[c]->cycleMs();
  }

  const rh_proc::JobBody empty_body(coproc::encodeEchoJob({0, {}}));
  Bytes mib(1u << 20);
  for (std::size_t i = 0; i < mib.size(); ++i)
    mib[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 24);
  const rh_proc::JobBody mib_body(coproc::encodeEchoJob({0, mib}));
  auto echo = [&](const rh_proc::JobBody& body, const Bytes& expect, bool compare) {
    const auto t0 = Clock::now();
    std::vector<rh_proc::JobOutcome> out =
        pool.run({rh_proc::JobRequest{0, JobKind::kEcho, body, std::chrono::milliseconds(0)}});
    const double ms = msSince(t0);
    if (out.size() != 1 || !out[0].completed || out[0].result.status != coproc::JobStatus::kOk)
      fail("an echo job did not complete");
    if (out[0].result.body.size() != expect.size() || (compare && out[0].result.body != expect))
      fail("an echo came back different");
    return ms;
  };
  const Bytes nothing;
  echo(empty_body, nothing, true);
  echo(mib_body, mib, true);

  // --- Timed, interleaved repetitions. --------------------------------------
  Samples s;
  int mismatches = 0, losses = 0, retries = 0, fallbacks = 0;
  const int spawned_before = pool.spawned();
  constexpr int kVariants = 5;  // in-process, all cores, dmr (nav_cycle); in-process, dmr (full)
  for (int rep = 0; rep < reps; ++rep) {
    // The variants in a rotating order.
    for (int k = 0; k < kVariants; ++k) {
      const int variant = (rep + k) % kVariants;
      const int c = variant < 3 ? 0 : 1;
      const CycleInputs& ci = *inputs[c];
      const std::string& p = prefix[c];
      if (variant == 0 || variant == 3) {
        const CycleResult r = inProcess(ci, 1);
        s.add(p + "in_ms", r.total_ms);
        s.add(p + "in_cpu_ms", r.cpu_ms);
        s.add(p + "in_codec_ms", r.codec_ms);
        s.add(p + "in_stereo_ms", r.stereo.computer_ms);
        s.add(p + "in_gestalt_ms", r.gestalt.computer_ms);
      } else if (variant == 1) {
        const CycleResult r = inProcess(ci, default_threads);
        s.add("all_ms", r.total_ms);
      } else {
        double pool_ms = 0, wcpu = 0;
        const CycleResult r = dmrCycle(ci, &pool_ms, &wcpu);
        s.add(p + "dmr_ms", r.total_ms);
        s.add(p + "dmr_cpu_ms", r.cpu_ms);
        s.add(p + "dmr_worker_cpu_ms", wcpu);
        s.add(p + "dmr_codec_ms", r.codec_ms);
        s.add(p + "dmr_pool_ms", pool_ms);
        s.add(p + "dmr_decide_ms", r.stereo.computer_ms + r.gestalt.computer_ms - pool_ms);
        for (const auto* j : {&r.stereo, &r.gestalt}) {
          const auto& d = j->decision;
          mismatches += d.counts[rh_proc::Decision::kMismatch];
          losses += d.counts[rh_proc::Decision::kLost];
          retries += d.counts[rh_proc::Decision::kRetry];
          fallbacks += d.counts[rh_proc::Decision::kFallback];
          double slowest = 0, sum = 0;
          for (const auto& e : d.executions) {
            slowest = std::max(slowest, e.host_ms);
            sum += e.host_ms;
          }
          const std::string name = j == &r.stereo ? "stereo" : "gestalt";
          s.add(p + "dmr_" + name + "_ms", j->computer_ms);
          s.add(p + "dmr_" + name + "_slowest_ms", slowest);
          s.add(p + "dmr_" + name + "_mean_ms", sum / static_cast<double>(d.executions.size()));
        }
      }
    }
    // Pieces replayed on the real bytes (master side, this process), and
    // the socket floor.
    for (int c = 0; c < 2; ++c) {
      const std::string& p = prefix[c];
      const FrameWork fs = frameWork(JobKind::kStereo, cb[c].stereo_body, cb[c].stereo_result);
      const FrameWork fg = frameWork(JobKind::kGestalt, cb[c].gestalt_body, cb[c].gestalt_result);
      s.add(p + "master_frame_ms", fs.master_ms + fg.master_ms);  // both replicas
      s.add(p + "master_copies_ms", fs.copies_ms + fg.copies_ms);
      s.add(p + "worker_frame_ms", fs.worker_ms + fg.worker_ms);  // per replica
      s.add(p + "crc_ms", fs.crc_ms + fg.crc_ms);
      s.add(p + "bytes_sent", static_cast<double>(2 * (fs.sent + fg.sent)));
      s.add(p + "bytes_received", static_cast<double>(2 * (fs.received + fg.received)));
      const auto t = Clock::now();
      for (int r = 0; r < 2; ++r) {
        volatile auto a = voter::digest(cb[c].stereo_result).low;
        volatile auto b = voter::digest(cb[c].gestalt_result).low;
        (void)a;
        (void)b;
      }
      s.add(p + "digest_ms", msSince(t));
      s.add(p + "floor_ms", floors[c]->cycleMs());
    }
    // Echo cases, alternating order.
    for (int k = 0; k < 2; ++k) {
      if ((rep + k) % 2 == 0) {
        for (int i = 0; i < echo_batch; ++i)
          s.add("empty_us", 1e3 * echo(empty_body, nothing, false));
      } else {
        for (int i = 0; i < echo_batch; ++i) s.add("mib_ms", echo(mib_body, mib, false));
      }
    }
  }
  const int respawns = pool.spawned() - spawned_before;
  const double load_end = loadAvg1();

  // --- Figures. -------------------------------------------------------------
  struct CaseFigures {
    double in_ms, dmr_ms, overhead_pct, cpu_overhead_pct, floor_pct;
    std::vector<double> ov;  // per-repetition overhead, for its spread
  };
  std::array<CaseFigures, 2> fig;
  for (int c = 0; c < 2; ++c) {
    const std::string& p = prefix[c];
    CaseFigures& f = fig[c];
    f.in_ms = s.median(p + "in_ms");
    f.dmr_ms = s.median(p + "dmr_ms");
    for (std::size_t i = 0; i < s.at(p + "in_ms").size(); ++i)
      f.ov.push_back(100.0 * (s.at(p + "dmr_ms")[i] - s.at(p + "in_ms")[i]) / s.at(p + "in_ms")[i]);
    f.overhead_pct = 100.0 * (f.dmr_ms - f.in_ms) / f.in_ms;
    // Load-independent view: the CPU on the critical path of a dmr cycle
    // (the master's own work plus one replica's worker, the other replica
    // running beside it) against the CPU of the in-process cycle.
    f.cpu_overhead_pct = 100.0 *
                         (s.median(p + "dmr_cpu_ms") + s.median(p + "dmr_worker_cpu_ms") -
                          s.median(p + "in_cpu_ms")) /
                         s.median(p + "in_cpu_ms");
    // The share of the in-process cycle that moving the bytes alone costs.
    f.floor_pct = 100.0 * s.median(p + "floor_ms") / f.in_ms;
  }
  const double mib_ms = s.median("mib_ms");
  const double mib_per_s = 2.0 / (mib_ms * 1e-3);
  std::vector<double> mibps;
  for (const double m : s.at("mib_ms")) mibps.push_back(2.0 / (m * 1e-3));
  // Frame sizes on the wire, from the protocol's own encoders (the echo
  // comes back as the payload itself, checked above).
  const auto echo_kind = static_cast<std::uint16_t>(JobKind::kEcho);
  const std::size_t mib_sent =
      coproc::encodeFrame({coproc::MessageType::kJob, 1,
                           coproc::encode(coproc::JobMessage{echo_kind, mib_body.bytes()})})
          .size();
  const std::size_t mib_received =
      coproc::encodeFrame(
          {coproc::MessageType::kResult, 1,
           coproc::encode(coproc::ResultMessage{echo_kind, coproc::JobStatus::kOk, "", mib})})
          .size();
  const std::array<const char*, 2> case_names = {"nav_cycle", "nav_cycle_full_res"};

  if (json) {
    auto line = [&](const char* name) {
      return JsonLine()
          .add("case", name)
          .add("reps", reps)
          .add("load_avg_1m_start", load_start)
          .add("load_avg_1m_end", load_end)
          .add("worker_threads", opt.worker_threads);
    };
    auto addQ = [&](JsonLine& j, const std::string& key, const std::string& sample) {
      j.add(key, s.median(sample))
          .add(key.substr(0, key.rfind('_')) + "_p10" + key.substr(key.rfind('_')),
               s.q(sample, 0.1))
          .add(key.substr(0, key.rfind('_')) + "_p90" + key.substr(key.rfind('_')),
               s.q(sample, 0.9));
    };
    for (int c = 0; c < 2; ++c) {
      const std::string& p = prefix[c];
      const CaseFigures& f = fig[c];
      JsonLine nav = line(case_names[c]);
      nav.add("stereo_levels", inputs[c]->stereo.levels);
      addQ(nav, "in_process_ms", p + "in_ms");
      addQ(nav, "dmr_spatial_ms", p + "dmr_ms");
      nav.add("overhead_pct", f.overhead_pct)
          .add("overhead_p10_pct", quantile(f.ov, 0.1))
          .add("overhead_p90_pct", quantile(f.ov, 0.9))
          .add("overhead_ms", f.dmr_ms - f.in_ms)
          .add("cpu_overhead_pct", f.cpu_overhead_pct)
          .add("socket_floor_ms", s.median(p + "floor_ms"))
          .add("socket_floor_pct", f.floor_pct);
      if (c == 0) nav.add("in_process_all_cores_ms", s.median("all_ms"));
      nav.add("in_process_cpu_ms", s.median(p + "in_cpu_ms"))
          .add("dmr_master_cpu_ms", s.median(p + "dmr_cpu_ms"))
          .add("dmr_worker_cpu_ms", s.median(p + "dmr_worker_cpu_ms"))
          .add("stereo_in_process_ms", s.median(p + "in_stereo_ms"))
          .add("stereo_dmr_ms", s.median(p + "dmr_stereo_ms"))
          .add("stereo_replica_slowest_ms", s.median(p + "dmr_stereo_slowest_ms"))
          .add("stereo_replica_mean_ms", s.median(p + "dmr_stereo_mean_ms"))
          .add("gestalt_in_process_ms", s.median(p + "in_gestalt_ms"))
          .add("gestalt_dmr_ms", s.median(p + "dmr_gestalt_ms"))
          .add("gestalt_replica_slowest_ms", s.median(p + "dmr_gestalt_slowest_ms"))
          .add("gestalt_replica_mean_ms", s.median(p + "dmr_gestalt_mean_ms"))
          .add("dmr_pool_ms", s.median(p + "dmr_pool_ms"))
          .add("dmr_digest_vote_ms", s.median(p + "dmr_decide_ms"))
          .add("codec_ms", s.median(p + "in_codec_ms"))
          .add("master_frame_ms", s.median(p + "master_frame_ms"))
          .add("master_copies_ms", s.median(p + "master_copies_ms"))
          .add("worker_frame_ms", s.median(p + "worker_frame_ms"))
          .add("crc_ms", s.median(p + "crc_ms"))
          .add("digest_ms", s.median(p + "digest_ms"))
          .add("bytes_sent", static_cast<std::int64_t>(s.median(p + "bytes_sent")))
          .add("bytes_received", static_cast<std::int64_t>(s.median(p + "bytes_received")))
          .add("stereo_job_bytes", static_cast<std::int64_t>(cb[c].stereo_body.size()))
          .add("stereo_result_bytes", static_cast<std::int64_t>(cb[c].stereo_result.size()))
          .add("gestalt_job_bytes", static_cast<std::int64_t>(cb[c].gestalt_body.size()))
          .add("gestalt_result_bytes", static_cast<std::int64_t>(cb[c].gestalt_result.size()));
      if (c == 0)
        nav.add("mismatches", mismatches)
            .add("losses", losses)
            .add("retries", retries)
            .add("fallbacks", fallbacks)
            .add("respawns", respawns);
      std::cout << nav << "\n";
    }
    JsonLine e = line("empty_job");
    addQ(e, "round_trip_us", "empty_us");
    e.add("samples", static_cast<std::int64_t>(s.at("empty_us").size()));
    std::cout << e << "\n";
    JsonLine m = line("payload_1mib");
    m.add("mib_per_s", mib_per_s)
        .add("mib_per_s_p10", quantile(mibps, 0.1))
        .add("mib_per_s_p90", quantile(mibps, 0.9))
        .add("mib_per_round_trip", 2)
        .add("round_trip_ms", mib_ms)
        .add("payload_bytes", static_cast<std::int64_t>(mib.size()))
        .add("bytes_sent", static_cast<std::int64_t>(mib_sent))
        .add("bytes_received", static_cast<std::int64_t>(mib_received))
        .add("samples", static_cast<std::int64_t>(s.at("mib_ms").size()));
    std::cout << m << "\n";
    return 0;
  }

  std::printf(
      "dispatch_overhead: median of %d interleaved reps [p10 - p90]; 2 workers %s\n"
      "load average (1 min): %.2f at start, %.2f at end; %d cores; OpenCV threads: in-process "
      "1 (reference) / %d (all cores), workers %d (worker-threads)\n\n",
      reps, coproc_path.c_str(), load_start, load_end,
      static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)), default_threads, opt.worker_threads);
  auto row = [&](const char* cs, const char* f, const std::string& key, const char* unit) {
    std::printf("%-13s %-44s %10.3f %-4s [%.3f - %.3f]\n", cs, f, s.median(key), unit,
                s.q(key, 0.1), s.q(key, 0.9));
  };
  auto val = [&](const char* cs, const char* f, double v, const char* unit) {
    std::printf("%-13s %-44s %10.3f %-4s\n", cs, f, v, unit);
  };
  std::printf("%-13s %-44s %10s\n", "case", "figure", "median");
  for (int c = 0; c < 2; ++c) {
    const std::string& p = prefix[c];
    const CaseFigures& f = fig[c];
    const CaseBytes& b = cb[c];
    if (c == 1)
      std::printf("%s (stereo levels %d: %dx%d disparity)\n", case_names[c],
                  inputs[c]->stereo.levels, in.left.cols >> inputs[c]->stereo.levels,
                  in.left.rows >> inputs[c]->stereo.levels);
    const char* cs = c == 0 ? case_names[0] : "";
    row(cs, "in-process (master, 1 thread)", p + "in_ms", "ms");
    row("", "dmr-spatial (2 workers)", p + "dmr_ms", "ms");
    std::printf("%-13s %-44s %10.2f %-4s [%.2f - %.2f]  (target <= 5 %%)\n", "", "host overhead",
                f.overhead_pct, "%", quantile(f.ov, 0.1), quantile(f.ov, 0.9));
    val("", "  overhead", f.dmr_ms - f.in_ms, "ms");
    row("", "socket floor: the cycle's frames, no CRC/codec", p + "floor_ms", "ms");
    val("", "  socket floor / in-process cycle", f.floor_pct, "%");
    if (c == 0) row("", "in-process, all cores (reference)", "all_ms", "ms");
    row("", "stereo job: in-process computer.run", p + "in_stereo_ms", "ms");
    row("", "stereo job: dmr computer.run", p + "dmr_stereo_ms", "ms");
    row("", "  slowest replica round trip", p + "dmr_stereo_slowest_ms", "ms");
    row("", "  mean replica round trip", p + "dmr_stereo_mean_ms", "ms");
    row("", "gestalt job: in-process computer.run", p + "in_gestalt_ms", "ms");
    row("", "gestalt job: dmr computer.run", p + "dmr_gestalt_ms", "ms");
    row("", "  slowest replica round trip", p + "dmr_gestalt_slowest_ms", "ms");
    row("", "  mean replica round trip", p + "dmr_gestalt_mean_ms", "ms");
    row("", "dmr: inside WorkerPool (2 jobs)", p + "dmr_pool_ms", "ms");
    row("", "dmr: digests + vote + accept (2 jobs)", p + "dmr_decide_ms", "ms");
    row("", "codec: job encode + result decode", p + "in_codec_ms", "ms");
    row("", "frame work on master (2 jobs x 2 replicas)", p + "master_frame_ms", "ms");
    row("", "body copies in pool/policy (2 jobs)", p + "master_copies_ms", "ms");
    row("", "frame work per worker (2 jobs)", p + "worker_frame_ms", "ms");
    row("", "  CRC-32C, all payloads, both sides", p + "crc_ms", "ms");
    row("", "XXH3 digests (4 results)", p + "digest_ms", "ms");
    row("", "CPU: in-process cycle", p + "in_cpu_ms", "ms");
    row("", "CPU: master in dmr cycle", p + "dmr_cpu_ms", "ms");
    row("", "CPU: per worker in dmr cycle", p + "dmr_worker_cpu_ms", "ms");
    val("", "CPU overhead (master + one worker vs in-proc)", f.cpu_overhead_pct, "%");
    std::printf("%-13s %-44s %10.0f B\n", "", "bytes sent per cycle (2 replicas)",
                s.median(p + "bytes_sent"));
    std::printf("%-13s %-44s %10.0f B\n", "", "bytes received per cycle (2 replicas)",
                s.median(p + "bytes_received"));
    std::printf("%-13s %-44s %zu / %zu B\n", "", "  stereo job / result body (one replica)",
                b.stereo_body.size(), b.stereo_result.size());
    std::printf("%-13s %-44s %zu / %zu B\n", "", "  gestalt job / result body (one replica)",
                b.gestalt_body.size(), b.gestalt_result.size());
    if (c == 0)
      std::printf("%-13s %-44s %d mismatch, %d lost, %d retry, %d fallback, %d respawn\n", "",
                  "decisions (both cases)", mismatches, losses, retries, fallbacks, respawns);
  }
  row("empty_job", "round trip (one worker)", "empty_us", "us");
  std::printf("%-13s %-44s %10.1f %-4s [%.1f - %.1f]\n", "payload_1mib",
              "echo throughput (payload both ways)", mib_per_s, "MiB/s", quantile(mibps, 0.1),
              quantile(mibps, 0.9));
  row("", "round trip", "mib_ms", "ms");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  int reps = 15;
  int echo_batch = 20;
  int worker_threads = rh_proc::SupervisionParams{}.worker_threads;
  std::string coproc_path;
  auto intArg = [&](int& i, const char* name, int lo, int hi) {
    if (i + 1 >= argc) usageError(std::string(name) + " needs a value");
    const std::string v = argv[++i];
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || n < lo || n > hi)
      usageError(std::string(name) + " '" + v + "': expected an integer in " + std::to_string(lo) +
                 ".." + std::to_string(hi));
    return static_cast<int>(n);
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--reps") {
      reps = intArg(i, "--reps", 15, 100000);
    } else if (a == "--echo-batch") {
      echo_batch = intArg(i, "--echo-batch", 1, 10000);
    } else if (a == "--worker-threads") {
      worker_threads = intArg(i, "--worker-threads", 0, 1024);
    } else if (a == "--coproc") {
      if (i + 1 >= argc) usageError("--coproc needs a value");
      coproc_path = argv[++i];
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else {
      usageError("unknown argument '" + a + "'");
    }
  }
  if (coproc_path.empty()) coproc_path = rh_proc::defaultCoprocPath();
  if (::access(coproc_path.c_str(), X_OK) != 0)
    usageError("worker executable '" + coproc_path +
               "' is missing or not executable; build ftsim-coproc or pass --coproc PATH");
  try {
    return run({json, reps, echo_batch, worker_threads, coproc_path});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dispatch_overhead: %s\n", e.what());
    return 1;
  }
}
