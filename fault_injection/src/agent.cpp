#include "ftsim/fault_injection/agent.h"

#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/coproc/channel.h"
#include "ftsim/fault_injection/ptrace_target.h"

namespace ftsim::fault_injection {
namespace {

using coproc::Channel;
using coproc::MessageType;

// "flipped bit 5 of <what> at byte 1234".
std::string flipped(unsigned bit_in_byte, std::string_view what, std::size_t byte) {
  return "flipped bit " + std::to_string(bit_in_byte) + " of " + std::string(what) + " at byte " +
         std::to_string(byte);
}

void flipBit(std::span<std::byte> bytes, std::size_t byte, unsigned bit_in_byte) {
  bytes[byte] ^= std::byte(1u << bit_in_byte);
}

// A stage buffer's name in reports: stage[#index]/buffer.
std::string stageBufferName(const StageBuffer& b) {
  std::string s(b.stage);
  if (b.index >= 0) s += "#" + std::to_string(b.index);
  return s + "/" + std::string(b.buffer);
}

std::string targetText(const Fault& f) {
  std::string s = "target=" + std::string(detail::enumName(f.target));
  if (f.target == FaultTarget::kData) s += ", place=" + std::string(detail::enumName(f.place));
  return s;
}

// An armed job's thread's CPU time, read from /proc at the heartbeats the
// I/O thread answers. A job thread that has burnt the arm's CPU budget in
// the job is running away — the upset (a code bit, a register) sent it into
// a loop that the job's host deadline would end only seconds later — and is
// named kHangThreadName, as the agent's own spin fault is, so the master's
// hang check drops the worker at its next heartbeat. The modelled outcome
// is the same either way (a hang, decided by the mission clock); only the
// host waits less. CPU time, not wall time: a loaded host slows a correct
// job down but does not make it burn more CPU; the master sets the budget
// to many times what the job's kind took (FaultArmer::setRunawayCpu).
class RunawayWatch {
 public:
  // On the I/O thread, as the armed job is handed to the job thread.
  void start(std::uint32_t budget_ms) {
    if (tid_ == 0) tid_ = jobThreadOf(::getpid());
    budget_ns_ = static_cast<std::int64_t>(budget_ms) * 1'000'000;
    start_ns_ = cpuNs();
    running_ = budget_ms > 0 && start_ns_ >= 0;
    named_ = false;
  }
  // The job ended after all (a long loop, not an endless one): its thread
  // takes its name back, or the next job would be reported hung.
  void stop() {
    running_ = false;
    if (named_) setName(kJobThreadName);
    named_ = false;
  }
  void check() {
    if (!running_ || named_) return;
    const std::int64_t now = cpuNs();
    if (now < 0 || now - start_ns_ < budget_ns_) return;
    named_ = true;
    spdlog::warn("job thread {} ran away: {} ms of CPU in one job; reporting it hung", tid_,
                 (now - start_ns_) / 1'000'000);
    setName(kHangThreadName);
  }

 private:
  void setName(std::string_view name) const {
    std::ofstream comm("/proc/self/task/" + std::to_string(tid_) + "/comm");
    comm << name;
  }
  // [ns] CPU time the job thread has run: schedstat's first field, or (a
  // kernel without schedstats) utime + stime of its stat; -1 when neither
  // can be read.
  std::int64_t cpuNs() const {
    if (tid_ == 0) return -1;
    const std::string task = "/proc/self/task/" + std::to_string(tid_);
    long long ns = -1;
    if (std::ifstream in(task + "/schedstat"); in >> ns) return ns;
    std::ifstream in(task + "/stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto close = stat.rfind(')');
    if (close == std::string::npos) return -1;
    std::istringstream fields(stat.substr(close + 2));
    std::string skip;
    for (int i = 3; i < 14; ++i) fields >> skip;  // state .. cmajflt (fields 3-13)
    long long utime = 0, stime = 0;
    if (!(fields >> utime >> stime)) return -1;
    return (utime + stime) * (1'000'000'000 / ::sysconf(_SC_CLK_TCK));
  }

  pid_t tid_ = 0;
  std::int64_t budget_ns_ = 0, start_ns_ = 0;
  bool running_ = false, named_ = false;
};

// The agent's state for one worker process, shared by its probe (job thread)
// and the wrappers of its connections (I/O thread).
class Agent {
 public:
  explicit Agent(coproc::PersistentState& state) : state_(state) {}

  std::uint64_t newConnection() { return ++connections_; }

  // A kFaultArm frame for job `job_id` on connection `conn`.
  void arm(std::uint64_t conn, std::uint64_t job_id, std::span<const std::uint8_t> payload) {
    Armed a{conn, job_id, {}, 0, false, std::nullopt, 0, false};
    std::string text;
    try {
      const coproc::FaultArm arm = coproc::decodeFaultArm(payload);
      text = arm.fault;
      a.runaway_cpu_ms = arm.runaway_cpu_ms;
      a.fault = parseFault(text);
      if (!appliedByAgent(a.fault))
        a.outcome = FaultReport{false, "not a worker-side target (" + targetText(a.fault) + ")"};
      else if (a.fault.target == FaultTarget::kPersistent)
        a.outcome = flipPersistentBit(state_, a.fault.region, a.fault.bit);
    } catch (const coproc::DecodeError& e) {
      a.outcome = FaultReport{false, std::string("malformed fault-arm payload: ") + e.what()};
    } catch (const InputError& e) {
      a.outcome = FaultReport{false, std::string("cannot parse the armed fault: ") + e.what()};
    }
    spdlog::info("armed for job {}: {}{}", job_id, text,
                 a.outcome ? " -> " + a.outcome->detail : "");
    const std::lock_guard lock(mu_);
    if (armed_)
      spdlog::warn("a new arm replaces the one for job {}, which was never reported",
                   armed_->job_id);
    armed_ = std::move(a);
    looking_.store(false);
  }

  // Job `job_id` arrived on `conn` and is about to go to the job thread.
  void jobArrived(std::uint64_t conn, std::uint64_t job_id) {
    const std::lock_guard lock(mu_);
    if (!armed_ || armed_->conn != conn || armed_->job_id != job_id) return;
    watch_.start(armed_->runaway_cpu_ms);
    if (armed_->outcome) return;
    armed_->running = true;
    looking_.store(true);
  }

  // The report to send before job `job_id`'s result on `conn`, if it was
  // armed; `rejected` is why the worker refused the job, if it did.
  std::optional<FaultReport> takeReport(std::uint64_t conn, std::uint64_t job_id,
                                        const std::optional<std::string>& rejected) {
    const std::lock_guard lock(mu_);
    if (!armed_ || armed_->conn != conn || armed_->job_id != job_id) return std::nullopt;
    FaultReport r = armed_->outcome ? *armed_->outcome : notReached(*armed_);
    // A refused job never reached a stage: whatever the probe saw meanwhile
    // belonged to another job (one a lost connection left running). A
    // persistent bit stays applied: it went into the state, not the job.
    if (rejected && armed_->fault.target != FaultTarget::kPersistent)
      r = FaultReport{false, "the worker refused the job: " + *rejected};
    armed_.reset();
    looking_.store(false);
    return r;
  }

  // A heartbeat arrived: the moment to look at the running job's thread.
  void heartbeat() { watch_.check(); }
  // A result is about to go out: its job is over.
  void jobDone() { watch_.stop(); }

  void connectionClosed(std::uint64_t conn) {
    const std::lock_guard lock(mu_);
    if (!armed_ || armed_->conn != conn) return;
    armed_.reset();
    looking_.store(false);
  }

  // Every buffer of every job, on the job thread.
  void probe(const StageBuffer& b) {
    if (!looking_.load(std::memory_order_acquire)) return;
    std::unique_lock lock(mu_);
    if (!armed_ || !armed_->running || armed_->outcome) return;
    Armed& a = *armed_;
    const Fault& f = a.fault;
    ++a.buffers_seen;
    const std::string_view stage = f.target == FaultTarget::kData ? f.stage : f.at_stage;
    a.stage_seen = a.stage_seen || stage == kAny || b.stage == stage;
    if (f.target == FaultTarget::kData) {
      if (!namesStageBuffer(f, b) || b.valueBytes() == 0) return;
      a.outcome = FaultReport{true, flipStageBit(b, f.bit)};
      looking_.store(false);
      return;
    }
    if (stage != kAny && b.stage != stage) return;
    const Interrupt how = f.how;
    a.outcome = FaultReport{true, std::string(detail::enumName(how)) + " at " + stageBufferName(b)};
    looking_.store(false);
    lock.unlock();  // the I/O thread keeps working while this thread stops, spins or dies
    if (how == Interrupt::kStop || how == Interrupt::kSpin)
      ::pthread_setname_np(::pthread_self(), kHangThreadName);
    interrupt(how);
  }

 private:
  struct Armed {
    std::uint64_t conn = 0, job_id = 0;
    Fault fault;
    std::uint32_t runaway_cpu_ms = 0;    // [ms] CPU budget of its job; 0 = none
    bool running = false;                // its job went to the job thread
    std::optional<FaultReport> outcome;  // decided: applied, or why not
    std::size_t buffers_seen = 0;        // while looking
    bool stage_seen = false;             // a buffer of the named stage was shown
  };

  static FaultReport notReached(const Armed& a) {
    const Fault& f = a.fault;
    if (!a.running) return {false, "its job never ran"};
    if (a.buffers_seen == 0) return {false, "the job showed no stage boundary"};
    const std::string stage = f.target == FaultTarget::kData ? f.stage : f.at_stage;
    if (!a.stage_seen) return {false, "stage '" + stage + "' never reached"};
    std::string want = "buffer '" + f.buffer + "'";
    if (f.index >= 0) want += " at index " + std::to_string(f.index);
    return {false, "stage '" + stage + "' reached, but no " + want + " holding a value shown"};
  }

  // Stops, kills or hangs the process, or this thread, as a functional
  // interrupt of the modelled co-processor would.
  static void interrupt(Interrupt how) {
    switch (how) {
      case Interrupt::kSegv: {
        // A deliberate crash leaves no core file behind on the host.
        const rlimit none{0, 0};
        ::setrlimit(RLIMIT_CORE, &none);
        ::pthread_kill(::pthread_self(), SIGSEGV);
        return;
      }
      case Interrupt::kKill:
        ::kill(::getpid(), SIGKILL);
        return;
      case Interrupt::kStop:
        ::kill(::getpid(), SIGSTOP);  // returns if someone continues the process
        return;
      case Interrupt::kSpin: {
        // An atomic load each turn: a loop the compiler must keep, and that
        // never ends (nothing sets the flag).
        static std::atomic<bool> released{false};
        while (!released.load(std::memory_order_relaxed)) {
        }
        return;
      }
    }
  }

  coproc::PersistentState& state_;
  RunawayWatch watch_;
  std::atomic<std::uint64_t> connections_{0};
  std::mutex mu_;
  std::optional<Armed> armed_;        // at most one: the worker runs one job at a time
  std::atomic<bool> looking_{false};  // a running job's probes have a fault to place
};

// One master connection of an agent's worker: takes arms in, puts reports
// out just before the armed job's result.
class AgentChannel final : public coproc::ChannelWrapper {
 public:
  AgentChannel(std::shared_ptr<Channel> inner, std::shared_ptr<Agent> agent)
      : ChannelWrapper(std::move(inner)),
        agent_(std::move(agent)),
        conn_(agent_->newConnection()) {}

  void start(FrameHandler on_frame, CloseHandler on_close) override {
    // The handlers capture values, not this: the inner channel may outlive
    // its wrapper.
    auto said_hello = said_hello_;
    inner().start(
        [agent = agent_, conn = conn_, said_hello,
         on_frame = std::move(on_frame)](coproc::Frame f) {
          if (f.type == MessageType::kFaultArm && *said_hello)
            return agent->arm(conn, f.job_id, f.payload);
          if (f.type == MessageType::kJob) agent->jobArrived(conn, f.job_id);
          if (f.type == MessageType::kHeartbeat) agent->heartbeat();
          if (on_frame) on_frame(std::move(f));
        },
        [agent = agent_, conn = conn_, on_close = std::move(on_close)](
            coproc::CloseReason r, std::optional<coproc::FrameError> fe, std::string detail) {
          agent->connectionClosed(conn);
          if (on_close) on_close(r, fe, std::move(detail));
        });
  }

  // The worker sends its hello and its refusals of a job (busy) encoded.
  void sendEncoded(coproc::Bytes frame) override {
    if (const auto h = coproc::peekHeader(frame)) {
      if (h->type == MessageType::kHello) *said_hello_ = true;
      if (h->type == MessageType::kResult) reportBefore(h->job_id, rejection(frame));
    }
    ChannelWrapper::sendEncoded(std::move(frame));
  }

  // Results of jobs that ran come as parts, passed on as such (the body is
  // not copied). A job whose body did not decode comes this way too; its
  // arm was never reached.
  void sendParts(MessageType type, std::uint64_t job_id,
                 const coproc::MessageParts& parts) override {
    if (type == MessageType::kResult) reportBefore(job_id, std::nullopt);
    inner().sendParts(type, job_id, parts);
  }

 private:
  // Why an encoded result frame refuses its job, if it does.
  static std::optional<std::string> rejection(std::span<const std::uint8_t> frame) {
    try {
      const coproc::ResultMessage r = coproc::decodeResult(frame.subspan(coproc::kHeaderSize));
      if (r.status == coproc::JobStatus::kRejected) return r.error;
    } catch (const coproc::DecodeError&) {
      // Not ours to judge: the master's checks see the same bytes.
    }
    return std::nullopt;
  }

  void reportBefore(std::uint64_t job_id, const std::optional<std::string>& rejected) {
    if (!rejected) agent_->jobDone();  // a refusal (busy) ends no job
    if (const auto r = agent_->takeReport(conn_, job_id, rejected)) {
      spdlog::info("fault report for job {}: {} ({})", job_id,
                   r->applied ? "applied" : "not applied", r->detail);
      inner().send(MessageType::kFaultReport, job_id, coproc::encode(*r));
    }
  }

  std::shared_ptr<Agent> agent_;
  std::uint64_t conn_;
  // The worker has sent its hello here (after authentication, on TCP).
  std::shared_ptr<bool> said_hello_ = std::make_shared<bool>(false);
};

}  // namespace

bool agentReportsHang(pid_t pid) {
  std::error_code ec;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& t : std::filesystem::directory_iterator(tasks, ec)) {
    std::ifstream comm(t.path() / "comm");
    std::string name;
    if (std::getline(comm, name) && name == kHangThreadName) return true;
  }
  return false;
}

bool appliedByAgent(const Fault& f) {
  return (f.target == FaultTarget::kData && f.place == DataPlace::kStage) ||
         f.target == FaultTarget::kPersistent || f.target == FaultTarget::kCrash ||
         f.target == FaultTarget::kHang;
}

bool namesStageBuffer(const Fault& f, const StageBuffer& b) {
  return (f.stage == kAny || b.stage == f.stage) && (f.buffer == kAny || b.buffer == f.buffer) &&
         (f.index < 0 || b.index == f.index);
}

std::string flipStageBit(const StageBuffer& b, std::uint64_t bit) {
  const std::uint64_t v = bit % (static_cast<std::uint64_t>(b.valueBytes()) * 8);
  const std::size_t byte = b.offsetOf(static_cast<std::size_t>(v / 8));
  const auto in_byte = static_cast<unsigned>(v % 8);
  flipBit(b.bytes, byte, in_byte);
  return flipped(in_byte, stageBufferName(b), byte);
}

FaultReport flipPersistentBit(const coproc::PersistentState& state, std::string_view region,
                              std::uint64_t bit) {
  // Bits there are to hit: of the named region, or of all of them.
  std::uint64_t bits = 0;
  std::size_t regions = 0;
  bool found = false;
  state.forEach([&](std::string_view name, std::span<std::byte> bytes) {
    ++regions;
    if (region == kAny || name == region) {
      found = true;
      bits += static_cast<std::uint64_t>(bytes.size()) * 8;
    }
  });
  if (regions == 0) return {false, "the worker keeps no persistent state (yet)"};
  if (!found)
    return {false, "no persistent region '" + std::string(region) + "' among the " +
                       std::to_string(regions) + " the worker keeps"};
  if (bits == 0) return {false, "persistent region '" + std::string(region) + "' is empty"};
  // The regions are the same on this second pass: nothing runs meanwhile.
  std::uint64_t left = bit % bits;
  std::optional<std::string> done;
  state.forEach([&](std::string_view name, std::span<std::byte> bytes) {
    if (done || (region != kAny && name != region)) return;
    const std::uint64_t here = static_cast<std::uint64_t>(bytes.size()) * 8;
    if (left >= here) {
      left -= here;
      return;
    }
    const auto byte = static_cast<std::size_t>(left / 8);
    const auto in_byte = static_cast<unsigned>(left % 8);
    flipBit(bytes, byte, in_byte);
    done = flipped(in_byte, name, byte);
  });
  if (!done) return {false, "the persistent regions changed while being hit"};
  return {true, *done};
}

void installFaultAgent(coproc::WorkerOptions& options, coproc::PersistentState& state) {
  auto agent = std::make_shared<Agent>(state);
  options.probes.add([agent](const StageBuffer& b) { agent->probe(b); });
  options.wrap_channel = [agent, earlier = std::move(options.wrap_channel)](
                             std::shared_ptr<Channel> ch) -> std::shared_ptr<Channel> {
    if (earlier) ch = earlier(std::move(ch));
    return std::make_shared<AgentChannel>(std::move(ch), agent);
  };
}

}  // namespace ftsim::fault_injection
