#include "mpi_world.h"

#include <cstdlib>

#if defined(VOS_WITH_MPI)
// The C API only (Open MPI's and MPICH's headers otherwise pull in the removed C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace vos::cmd {
namespace {
MpiWorld* g_world = nullptr;  // the one world of the process (main() owns it)

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}
}  // namespace

MpiWorld* MpiWorld::current() { return g_world; }

#if defined(VOS_WITH_MPI)

MpiWorld::MpiWorld(int* argc, char*** argv) {
  g_world = this;
  if (!launched_by_mpi()) return;
  int provided = 0;
  // Only the main thread calls MPI (TBB workers never do).
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  initialized_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiWorld::~MpiWorld() {
  if (initialized_) MPI_Finalize();
  g_world = nullptr;
}

void MpiWorld::barrier() const {
  if (initialized_) MPI_Barrier(MPI_COMM_WORLD);
}

bool MpiWorld::all(bool ok) const {
  if (!initialized_) return ok;
  int in = ok ? 1 : 0, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return out == 1;
}

std::uint64_t MpiWorld::sum(std::uint64_t v) const {
  if (!initialized_) return v;
  unsigned long long in = v, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  return out;
}

std::uint64_t MpiWorld::broadcast(std::uint64_t v) const {
  if (!initialized_) return v;
  unsigned long long x = v;
  MPI_Bcast(&x, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  return x;
}

#else

MpiWorld::MpiWorld(int*, char***) {
  g_world = this;
  (void)launched_by_mpi;
}
MpiWorld::~MpiWorld() { g_world = nullptr; }
void MpiWorld::barrier() const {}
bool MpiWorld::all(bool ok) const { return ok; }
std::uint64_t MpiWorld::sum(std::uint64_t v) const { return v; }
std::uint64_t MpiWorld::broadcast(std::uint64_t v) const { return v; }

#endif

}  // namespace vos::cmd
