// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Work spread over the processes of a distributed run (`mpirun -n N aat
// run ...`, docs/cluster.md): rank 0 runs the pipeline and owns the
// workspace database; ranks 1..N-1 are workers that run the items of a
// parallel stage (an image's feature extraction, a pair's matching) and send
// their results back, which rank 0 writes. Nothing here knows MPI: the
// transport is a TaskChannel (pipeline/mpi_cluster.h over MPI; an in-process
// one in the test).
//
// The protocol, one message at a time from rank 0 to a worker: BEGIN(kind),
// then ITEM(item, input) up to the worker's slots at once, each answered by
// RESULT(item, output) or ERROR(item, message), then END once every item has
// been answered; STOP ends the worker. Items are handed out dynamically: to
// rank 0's own threads and to the workers' free slots alike, whoever is
// free first.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace aat {

// Rank 0's end of the transport.
class TaskChannel {
 public:
  virtual ~TaskChannel() = default;
  virtual int NumWorkers() const = 0;
  // Items worker `worker` (0-based) runs at once (its threads).
  virtual int SlotsOf(int worker) const = 0;
  virtual void Send(int worker, std::string message) = 0;
  // A message of any worker if one arrives within about a millisecond.
  virtual bool Receive(int* worker, std::string* message) = 0;
};

// A worker's end of the transport.
class WorkerEnd {
 public:
  virtual ~WorkerEnd() = default;
  virtual void Send(std::string message) = 0;
  // A message of rank 0 if one arrives within about a millisecond.
  virtual bool Receive(std::string* message) = 0;
};

// The worker's side of one task kind, made at BEGIN and dropped at END.
class TaskHandler {
 public:
  virtual ~TaskHandler() = default;
  // On the worker's receiving thread, in the order rank 0 sent the items:
  // reads an item's input and returns its work, which one of the worker's
  // threads runs and whose return value is the item's output. (The order
  // lets rank 0 know what the handler holds, e.g. which images' features
  // it has kept: then an input need not carry them again.)
  virtual std::function<std::string()> Accept(const std::string& input) = 0;
};
using TaskRegistry =
    std::map<std::string, std::function<std::unique_ptr<TaskHandler>()>>;

// A worker's main loop: runs the items of every stage rank 0 begins on
// `num_threads` threads (>= 1) until STOP. An item whose handler throws is
// answered with ERROR (its message); an unknown kind too.
void ServeTasks(WorkerEnd* end, int num_threads, const TaskRegistry& registry);

// Rank 0's part of a parallel stage over items [0, n) of `kind`, handed out
// dynamically to `num_threads` local threads (<= 0: one per core), which
// run `local(i)`, and to the slots of `channel`'s workers. For a worker,
// `input(i, worker)` (on the calling thread) gives the item's input, or
// nullopt when there is nothing to do (the item is already accounted for,
// e.g. unchanged since the last run); `done(i, output)` (on the calling
// thread) takes its output. Without a channel or workers this is
// ParallelFor(n, num_threads, local). As ParallelFor, the first exception (a
// worker's ERROR included, as std::runtime_error naming the worker and the
// item) stops the hand-out; the items already out are awaited, then it is
// rethrown.
struct RemoteWork {
  std::string kind;
  std::function<std::optional<std::string>(int64_t item, int worker)> input;
  std::function<void(int64_t item, const std::string& output)> done;
};
void DistributedFor(int64_t n,
                    int num_threads,
                    TaskChannel* channel,
                    const RemoteWork& remote,
                    const std::function<void(int64_t)>& local);

// The workers of this process's run: set by `aat`'s main on rank 0 of an
// MPI run (pipeline/mpi_cluster.h), nullptr otherwise.
TaskChannel* ClusterWorkers();
void SetClusterWorkers(TaskChannel* channel);

// The message of STOP (what rank 0 sends each worker at the end of its run).
std::string StopMessage();

}  // namespace aat
