// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The MPI transport of core/distributed.h, built only when CMake finds MPI
// (AAT_WITH_MPI): `mpirun -n N aat run ...` starts N processes; rank 0 runs
// the command and hands the items of the extract and match stages out to
// ranks 1..N-1 (docs/cluster.md). Started without an MPI launcher, `aat`
// never initialises MPI and runs alone.

#include "core/distributed.h"

#include <memory>

namespace aat {

// Whether an MPI launcher started this process (mpirun/mpiexec of Open MPI
// or MPICH, srun with PMI or PMIx).
bool LaunchedByMpi();

// MPI for the life of the process: initialised by the constructor (every
// rank; the workers' thread counts gathered on rank 0), finalised by the
// destructor, which on rank 0 first sends every worker STOP.
class MpiCluster {
 public:
  MpiCluster(int* argc, char*** argv);
  ~MpiCluster();
  MpiCluster(const MpiCluster&) = delete;
  MpiCluster& operator=(const MpiCluster&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Rank 0: the workers (ranks 1..N-1).
  TaskChannel* channel();
  // A worker: runs the stages rank 0 begins until STOP.
  void Serve(const TaskRegistry& registry);

 private:
  class Transport;
  int rank_ = 0;
  int size_ = 1;
  int num_threads_ = 1;
  std::unique_ptr<Transport> transport_;
};

}  // namespace aat
