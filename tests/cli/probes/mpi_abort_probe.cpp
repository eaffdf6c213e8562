// A two-rank MPI job in which rank 1 ends the job with MpiProcessGroup::abort(3) while rank 0
// waits in a collective that rank 1 never joins: the path `targetkit run` takes when one rank
// fails after the ranks agreed (ProcessSetup::fail_job). The job must end, with code 3, instead
// of leaving rank 0 waiting for ever (Campaigns.AbortOnOneRankEndsTheJob).
#include <cstdio>

#include "targetkit/sim/mpi_process_group.hpp"

int main() {
  targetkit::sim::MpiProcessGroup group;
  if (group.rank() == 1) group.abort(3);
  (void)group.max(0);  // rank 1 never arrives
  std::puts("rank 0 left the collective: the abort did not end the job");
  return 0;
}
