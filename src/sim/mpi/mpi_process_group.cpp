#include "targetkit/sim/mpi_process_group.hpp"

#include <fmt/format.h>
#include <mpi.h>

#include <climits>
#include <cstdint>
#include <cstdlib>

#include "targetkit/core/error.hpp"

namespace targetkit::sim {

MpiProcessGroup::MpiProcessGroup() {
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    throw Error("MPI_Init_thread failed");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm local = MPI_COMM_NULL;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
  if (local != MPI_COMM_NULL) {
    MPI_Comm_size(local, &local_size_);
    MPI_Comm_free(&local);
  }
}

MpiProcessGroup::~MpiProcessGroup() { MPI_Finalize(); }

std::vector<std::string> MpiProcessGroup::all_gather(const std::string& local) const {
  if (local.size() > static_cast<std::size_t>(INT_MAX)) {
    throw Error(fmt::format("MPI gather: {} bytes on rank {} exceed the 2 GiB of one message",
                            local.size(), rank_));
  }
  const int mine = static_cast<int>(local.size());
  std::vector<int> counts(static_cast<std::size_t>(size_));
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::vector<int> displs(counts.size());
  std::int64_t total = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    displs[r] = static_cast<int>(total);
    total += counts[r];
    if (total > INT_MAX) {
      throw Error(
          fmt::format("MPI gather: {} bytes in all exceed the 2 GiB of one message", total));
    }
  }
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Allgatherv(local.data(), mine, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE,
                 MPI_COMM_WORLD);
  std::vector<std::string> out;
  out.reserve(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r) {
    out.push_back(
        all.substr(static_cast<std::size_t>(displs[r]), static_cast<std::size_t>(counts[r])));
  }
  return out;
}

int MpiProcessGroup::max(int value) const {
  int out = value;
  MPI_Allreduce(&value, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

void MpiProcessGroup::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

}  // namespace targetkit::sim
