#pragma once
// The MPI world of a `vos` process: rank and size when vos was built with -DVOS_WITH_MPI=ON
// and started by an MPI launcher (mpirun, mpiexec, or Slurm's srun), a world of one
// otherwise. Only what `vos precompute` needs to split its blocks over ranks
// (cmd_precompute.cpp, docs/scale.md): a barrier, a logical AND over ranks, sums, and a
// broadcast of one 64-bit value.
//
// MPI is initialised only when the environment shows a launcher (OMPI_COMM_WORLD_SIZE,
// PMI_SIZE, PMIX_RANK), so a plain `vos` run never pays for (or depends on) MPI start-up.
#include <cstdint>

namespace vos::cmd {

class MpiWorld {
public:
  MpiWorld(int* argc, char*** argv);  // MPI_Init_thread when launched by MPI
  ~MpiWorld();                        // MPI_Finalize
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }

  void barrier() const;
  bool all(bool ok) const;                         // true when ok on every rank
  std::uint64_t sum(std::uint64_t v) const;        // over ranks
  std::uint64_t broadcast(std::uint64_t v) const;  // rank 0's value

  static MpiWorld* current();  // the process's world (set by the constructor), or nullptr

private:
  int rank_ = 0, size_ = 1;
  [[maybe_unused]] bool initialized_ = false;  // read only when built with MPI (VOS_WITH_MPI)
};

}  // namespace vos::cmd
