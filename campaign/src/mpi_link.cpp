#include "mpi_link.h"

#include <mpi.h>

#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace ftsim::campaign {
namespace {

constexpr int kTag = 13;

void sendTo(int rank, const std::string& line) {
  // A line is never empty on the wire: empty means "gone" to the reader.
  const std::string payload = line.empty() ? std::string(" ") : line;
  if (MPI_Send(payload.data(), static_cast<int>(payload.size()), MPI_CHAR, rank, kTag,
               MPI_COMM_WORLD) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Send to rank " + std::to_string(rank) + " failed");
}

std::pair<int, std::string> receiveFrom(int source) {
  MPI_Status status;
  if (MPI_Probe(source, kTag, MPI_COMM_WORLD, &status) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Probe failed");
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::vector<char> buf(static_cast<std::size_t>(count));
  if (MPI_Recv(buf.data(), count, MPI_CHAR, status.MPI_SOURCE, kTag, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Recv failed");
  return {status.MPI_SOURCE, std::string(buf.begin(), buf.end())};
}

}  // namespace

MpiSession::MpiSession() {
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Init_thread failed");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

void MpiSession::abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);  // MPI_Abort does not return; this keeps [[noreturn]] honest
}

void MpiRunnerLink::send(int runner, const std::string& line) { sendTo(runner + 1, line); }

std::pair<int, std::string> MpiRunnerLink::receive() {
  auto [rank, line] = receiveFrom(MPI_ANY_SOURCE);
  return {rank - 1, line};
}

void MpiCoordinatorLink::send(const std::string& line) { sendTo(0, line); }

std::string MpiCoordinatorLink::receive() { return receiveFrom(0).second; }

}  // namespace ftsim::campaign
