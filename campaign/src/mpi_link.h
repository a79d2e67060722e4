// The campaign's links over MPI (OpenMPI): rank 0 is the coordinator, ranks
// 1..size−1 its runners 0..size−2. Messages are the same lines as between
// forked runners (runner_link.h), one MPI message each.
//
// Single-threaded (MPI_THREAD_SINGLE).
#pragma once

#include <string>
#include <utility>

#include "runner_link.h"

namespace ftsim::campaign {

/// MPI_Init on construction, MPI_Finalize on destruction.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  /// Ends every rank of the job (MPI_Abort) with `code`.
  [[noreturn]] void abort(int code);
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

class MpiRunnerLink : public RunnerLink {
 public:
  explicit MpiRunnerLink(int runners) : runners_(runners) {}
  int runners() const override { return runners_; }
  void send(int runner, const std::string& line) override;
  std::pair<int, std::string> receive() override;
  void close() override {}
  std::string goneWhy(int) override { return "its rank ended"; }

 private:
  int runners_;
};

class MpiCoordinatorLink : public CoordinatorLink {
 public:
  void send(const std::string& line) override;
  std::string receive() override;
};

}  // namespace ftsim::campaign
