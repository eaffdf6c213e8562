#pragma once
/// @file The processes a campaign (Monte Carlo, sweep) is split over: one process, or the ranks
/// of an MPI job (`mpirun -n N targetkit run ...`, include/targetkit/sim/mpi_process_group.hpp).
/// Work item i belongs to rank i mod size, so each rank's share is fixed by the item count and
/// the rank count alone, and a result gathered on rank 0 in index order is the one process's.
#include <cstddef>
#include <string>
#include <vector>

namespace targetkit::sim {

class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  /// This process's rank, 0 ≤ rank < size.
  [[nodiscard]] virtual int rank() const = 0;
  /// Number of processes.
  [[nodiscard]] virtual int size() const = 0;
  /// Number of processes of the group on this machine (for sharing its cores among them).
  [[nodiscard]] virtual int local_size() const = 0;
  /// Collective: each rank's bytes, on every rank, in rank order.
  [[nodiscard]] virtual std::vector<std::string> all_gather(const std::string& local) const = 0;
  /// Collective: the largest of the ranks' values, on every rank.
  [[nodiscard]] virtual int max(int value) const = 0;

  /// Rank 0 writes the files and prints; the other ranks are silent.
  [[nodiscard]] bool is_root() const { return rank() == 0; }
  /// Whether item `index` of a campaign belongs to this rank (index mod size == rank).
  [[nodiscard]] bool owns(std::size_t index) const {
    return index % static_cast<std::size_t>(size()) == static_cast<std::size_t>(rank());
  }
  /// The indices in [0, count) this rank owns, ascending.
  [[nodiscard]] std::vector<std::size_t> owned(std::size_t count) const;
};

/// The group of this process alone (rank 0 of 1).
const ProcessGroup& single_process();

/// Whether this process was started by an MPI launcher (mpirun / mpiexec set
/// OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_RANK): the CLI initialises MPI only then.
bool launched_by_mpi();

}  // namespace targetkit::sim
