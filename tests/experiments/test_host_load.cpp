// Host time never changes a decision or a modelled number: the same short
// throughput run, once on a quiet host and once with the host loaded by two
// busy processes this test starts (and stops), gives records identical byte
// for byte (mission times, decisions, digests, poses).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <vector>

#include "ftsim/app/config.h"
#include "ftsim/experiments/throughput.h"

namespace ftsim::experiments {
namespace {

// Two processes that spin until killed; stopped when the guard goes.
class BusyHost {
 public:
  explicit BusyHost(int n) {
    for (int i = 0; i < n; ++i) {
      const pid_t p = ::fork();
      if (p == 0) {
        volatile unsigned long x = 0;
        for (;;) x = x + 1;
      }
      if (p > 0) pids_.push_back(p);
    }
  }
  ~BusyHost() {
    for (const pid_t p : pids_) {
      ::kill(p, SIGKILL);
      ::waitpid(p, nullptr, 0);
    }
  }
  std::size_t size() const { return pids_.size(); }

 private:
  std::vector<pid_t> pids_;
};

std::string recordsOf(const ArchitectureParams& a) {
  const app::Config c;
  ThroughputParams tp = c.throughput;
  tp.cycles = 3;
  return modelledRecordText(runArchitecture(a, tp, c.world, c.gestalt, c.traverse, c.supervision));
}

TEST(HostLoad, RecordsAreIdenticalOnAQuietAndALoadedHost) {
  for (const ArchitectureParams& a : defaultArchitectures()) {
    if (a.name != "dmr-spatial-2xg4" && a.name != "tmr-3xg4" && a.name != "master-only-rad750-133")
      continue;
    SCOPED_TRACE(a.name);
    const std::string quiet = recordsOf(a);
    std::string loaded;
    {
      BusyHost busy(2);
      ASSERT_EQ(busy.size(), 2u);
      loaded = recordsOf(a);
    }
    ASSERT_FALSE(quiet.empty());
    EXPECT_EQ(loaded, quiet);
  }
}

}  // namespace
}  // namespace ftsim::experiments
