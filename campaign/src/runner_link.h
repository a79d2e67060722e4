// How the campaign's coordinator and its runners talk: one line per message
// (campaign.cpp lists them), over socketpairs to forked children on one
// machine, or over MPI between ranks (mpi_link.h).
//
// Single-threaded.
#pragma once

#include <sys/types.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace ftsim::campaign {

/// The coordinator's side: its runners, numbered 0..runners()−1.
class RunnerLink {
 public:
  virtual ~RunnerLink() = default;
  virtual int runners() const = 0;
  virtual void send(int runner, const std::string& line) = 0;
  /// The next line from any runner; an empty line: that runner is gone.
  virtual std::pair<int, std::string> receive() = 0;
  /// After every runner was told to quit: waits for them.
  virtual void close() = 0;
  /// Why a runner that is gone went (exit status, signal), for messages.
  virtual std::string goneWhy(int runner) = 0;
};

/// A runner's side.
class CoordinatorLink {
 public:
  virtual ~CoordinatorLink() = default;
  virtual void send(const std::string& line) = 0;
  /// The next line; empty when the coordinator is gone.
  virtual std::string receive() = 0;
};

/// Forks `n` runner processes, each running `body` with its link and then
/// exiting (_exit: the coordinator's buffers and atexit handlers are not
/// the child's). A child dies with its coordinator (PR_SET_PDEATHSIG).
class ForkedRunners : public RunnerLink {
 public:
  ForkedRunners(int n, const std::function<void(CoordinatorLink&)>& body);
  ~ForkedRunners() override;
  int runners() const override { return static_cast<int>(children_.size()); }
  void send(int runner, const std::string& line) override;
  std::pair<int, std::string> receive() override;
  void close() override;
  std::string goneWhy(int runner) override;

 private:
  struct Child {
    pid_t pid = -1;
    int fd = -1;
    std::string buffer;  // bytes received after the last full line
    bool gone = false;
  };
  void spawn(int n, pid_t parent, const std::function<void(CoordinatorLink&)>& body);

  std::vector<Child> children_;
};

}  // namespace ftsim::campaign
