#pragma once
/// @file The ranks of an MPI job as a ProcessGroup (library tk_sim_mpi, built when CMake finds
/// MPI: option TARGETKIT_WITH_MPI). Only the main thread calls MPI; campaign worker threads do
/// not (MPI_THREAD_FUNNELED).
#include <string>
#include <vector>

#include "targetkit/sim/process_group.hpp"

namespace targetkit::sim {

class MpiProcessGroup final : public ProcessGroup {
 public:
  /// MPI_Init_thread on MPI_COMM_WORLD. @throws Error if MPI cannot be initialised.
  MpiProcessGroup();
  /// MPI_Finalize.
  ~MpiProcessGroup() override;
  MpiProcessGroup(const MpiProcessGroup&) = delete;
  MpiProcessGroup& operator=(const MpiProcessGroup&) = delete;

  [[nodiscard]] int rank() const override { return rank_; }
  [[nodiscard]] int size() const override { return size_; }
  [[nodiscard]] int local_size() const override { return local_size_; }
  [[nodiscard]] std::vector<std::string> all_gather(const std::string& local) const override;
  [[nodiscard]] int max(int value) const override;
  /// MPI_Abort of the whole job with `code` (for an error on one rank while others wait).
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0;
  int size_ = 1;
  int local_size_ = 1;
};

}  // namespace targetkit::sim
