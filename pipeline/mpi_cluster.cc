// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/mpi_cluster.h"

#include <mpi.h>
#include <sched.h>

#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <list>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace aat {

namespace {

constexpr int kTag = 7301;

// The CPUs this process may run on (a Slurm allocation or taskset narrows
// them), or AAT_WORKER_THREADS where set.
int WorkerThreads() {
  if (const char* given = std::getenv("AAT_WORKER_THREADS")) {
    const int n = std::atoi(given);
    if (n >= 1) return n;
  }
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    return std::max(1, CPU_COUNT(&set));
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

void Check(int code, const char* what) {
  if (code != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(code, text, &length);
    throw std::runtime_error(std::string("MPI: ") + what + ": " +
                             std::string(text, length));
  }
}

}  // namespace

bool LaunchedByMpi() {
  for (const char* name :
       {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

// Non-blocking sends (a large item and a large result may cross: blocking
// sends on both ends would wait for each other), progressed on every
// receive; receives by probing, with a short sleep when nothing has come,
// so that a waiting process leaves its core to the computing ones (the
// oversubscribed case of more ranks than cores).
class MpiCluster::Transport : public TaskChannel, public WorkerEnd {
 public:
  Transport(int rank, std::vector<int> slots)
      : rank_(rank), slots_(std::move(slots)) {}
  ~Transport() override { WaitForSends(); }

  int NumWorkers() const override { return static_cast<int>(slots_.size()); }
  int SlotsOf(int worker) const override { return slots_[worker]; }
  void Send(int worker, std::string message) override {
    SendTo(worker + 1, std::move(message));
  }
  bool Receive(int* worker, std::string* message) override {
    int source = -1;
    if (!ReceiveFrom(MPI_ANY_SOURCE, &source, message)) return false;
    *worker = source - 1;
    return true;
  }
  // WorkerEnd
  void Send(std::string message) override { SendTo(0, std::move(message)); }
  bool Receive(std::string* message) override {
    int source = -1;
    return ReceiveFrom(0, &source, message);
  }

  int64_t bytes_sent() const { return bytes_sent_; }
  int64_t bytes_received() const { return bytes_received_; }
  int64_t messages_sent() const { return messages_sent_; }

  void WaitForSends() {
    for (Pending& p : pending_) MPI_Wait(&p.request, MPI_STATUS_IGNORE);
    pending_.clear();
  }

 private:
  struct Pending {
    std::string bytes;
    MPI_Request request;
  };

  void SendTo(int rank, std::string message) {
    if (message.size() > static_cast<size_t>(INT_MAX)) {
      throw std::runtime_error("MPI: message of " +
                               std::to_string(message.size()) +
                               " bytes (at most 2 GiB)");
    }
    bytes_sent_ += static_cast<int64_t>(message.size());
    ++messages_sent_;
    pending_.push_back({std::move(message), MPI_REQUEST_NULL});
    Pending& p = pending_.back();
    Check(MPI_Isend(p.bytes.data(),
                    static_cast<int>(p.bytes.size()),
                    MPI_BYTE,
                    rank,
                    kTag,
                    MPI_COMM_WORLD,
                    &p.request),
          "send");
  }

  void Progress() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      int done = 0;
      Check(MPI_Test(&it->request, &done, MPI_STATUS_IGNORE), "send");
      it = done ? pending_.erase(it) : std::next(it);
    }
  }

  bool ReceiveFrom(int from, int* source, std::string* message) {
    Progress();
    int flag = 0;
    MPI_Status status;
    Check(MPI_Iprobe(from, kTag, MPI_COMM_WORLD, &flag, &status), "probe");
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      return false;
    }
    int count = 0;
    Check(MPI_Get_count(&status, MPI_BYTE, &count), "count");
    message->assign(static_cast<size_t>(count), '\0');
    Check(MPI_Recv(message->data(),
                   count,
                   MPI_BYTE,
                   status.MPI_SOURCE,
                   kTag,
                   MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE),
          "receive");
    *source = status.MPI_SOURCE;
    bytes_received_ += count;
    return true;
  }

  int rank_;
  std::vector<int> slots_;
  std::list<Pending> pending_;
  int64_t bytes_sent_ = 0, bytes_received_ = 0, messages_sent_ = 0;
};

MpiCluster::MpiCluster(int* argc, char*** argv) {
  int provided = 0;
  // Only the thread that made the cluster calls MPI (rank 0's dispatching
  // thread, a worker's receiving thread).
  Check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "init");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  num_threads_ = WorkerThreads();
  std::vector<int> threads(rank_ == 0 ? size_ : 0);
  Check(MPI_Gather(&num_threads_,
                   1,
                   MPI_INT,
                   threads.data(),
                   1,
                   MPI_INT,
                   0,
                   MPI_COMM_WORLD),
        "gather");
  std::vector<int> slots;
  if (rank_ == 0) slots.assign(threads.begin() + 1, threads.end());
  transport_ = std::make_unique<Transport>(rank_, std::move(slots));
}

MpiCluster::~MpiCluster() {
  if (rank_ == 0) {
    for (int w = 0; w < transport_->NumWorkers(); ++w) {
      transport_->Send(w, StopMessage());
    }
    // What crossed rank 0's link: the figure a cluster's network must carry.
    std::fprintf(stderr,
                 "mpi: %d ranks; rank 0 sent %.1f MB in %lld messages, "
                 "received %.1f MB\n",
                 size_,
                 transport_->bytes_sent() / 1e6,
                 static_cast<long long>(transport_->messages_sent()),
                 transport_->bytes_received() / 1e6);
  }
  transport_->WaitForSends();
  transport_.reset();
  MPI_Finalize();
}

TaskChannel* MpiCluster::channel() { return transport_.get(); }

void MpiCluster::Serve(const TaskRegistry& registry) {
  ServeTasks(transport_.get(), num_threads_, registry);
}

}  // namespace aat
