#include "targetkit/sim/process_group.hpp"

#include <cstdlib>

namespace targetkit::sim {

std::vector<std::size_t> ProcessGroup::owned(std::size_t count) const {
  std::vector<std::size_t> out;
  const auto step = static_cast<std::size_t>(size());
  out.reserve(count / step + 1);
  for (auto i = static_cast<std::size_t>(rank()); i < count; i += step) out.push_back(i);
  return out;
}

namespace {

class SingleProcess final : public ProcessGroup {
 public:
  [[nodiscard]] int rank() const override { return 0; }
  [[nodiscard]] int size() const override { return 1; }
  [[nodiscard]] int local_size() const override { return 1; }
  [[nodiscard]] std::vector<std::string> all_gather(const std::string& local) const override {
    return {local};
  }
  [[nodiscard]] int max(int value) const override { return value; }
};

}  // namespace

const ProcessGroup& single_process() {
  static const SingleProcess kGroup;
  return kGroup;
}

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr ||
         std::getenv("PMI_RANK") != nullptr;
}

}  // namespace targetkit::sim
