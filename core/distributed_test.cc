// SPDX-License-Identifier: BSD-3-Clause
// DistributedFor and ServeTasks (core/distributed.h) over an in-process
// transport: workers are threads, messages are byte strings in queues, so
// what a worker computes reaches rank 0 only through the protocol's bytes.
// The MPI transport itself runs in integration/mpi_run_test.
#include "core/distributed.h"

#include "core/byte_stream.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace aat {
namespace {

// A queue of messages with a short wait, as the MPI transport's Receive.
class Mailbox {
 public:
  void Push(std::string message, int from) {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.emplace_back(from, std::move(message));
    wake_.notify_one();
  }
  bool Pop(int* from, std::string* message) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!wake_.wait_for(lock, std::chrono::milliseconds(1), [&] {
          return !queue_.empty();
        })) {
      return false;
    }
    *from = queue_.front().first;
    *message = std::move(queue_.front().second);
    queue_.pop_front();
    return true;
  }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::pair<int, std::string>> queue_;
};

class InProcessCluster : public TaskChannel {
 public:
  InProcessCluster(int num_workers, int slots, const TaskRegistry& registry)
      : slots_(slots), inboxes_(num_workers) {
    for (int w = 0; w < num_workers; ++w) {
      threads_.emplace_back([this, w, &registry] {
        End end(this, w);
        ServeTasks(&end, slots_, registry);
      });
    }
  }
  ~InProcessCluster() override {
    for (int w = 0; w < NumWorkers(); ++w) Send(w, StopMessage());
    for (std::thread& t : threads_) t.join();
  }
  int NumWorkers() const override { return static_cast<int>(inboxes_.size()); }
  int SlotsOf(int) const override { return slots_; }
  void Send(int worker, std::string message) override {
    inboxes_[worker].Push(std::move(message), -1);
  }
  bool Receive(int* worker, std::string* message) override {
    return outbox_.Pop(worker, message);
  }

 private:
  class End : public WorkerEnd {
   public:
    End(InProcessCluster* cluster, int worker)
        : cluster_(cluster), worker_(worker) {}
    void Send(std::string message) override {
      cluster_->outbox_.Push(std::move(message), worker_);
    }
    bool Receive(std::string* message) override {
      int from;
      return cluster_->inboxes_[worker_].Pop(&from, message);
    }

   private:
    InProcessCluster* cluster_;
    int worker_;
  };
  int slots_;
  std::vector<Mailbox> inboxes_;
  Mailbox outbox_;
  std::vector<std::thread> threads_;
};

// The task "square": input an int64, output its square; negative inputs
// fail.
class SquareHandler : public TaskHandler {
 public:
  std::function<std::string()> Accept(const std::string& input) override {
    const int64_t x = ByteReader(input).Get<int64_t>();
    return [x] {
      if (x < 0) throw std::runtime_error("negative input");
      // Some work, so that local threads and workers both get items.
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      return ByteWriter().Put<int64_t>(x * x).Take();
    };
  }
};

TaskRegistry SquareRegistry() {
  return {{"square", [] { return std::make_unique<SquareHandler>(); }}};
}

std::string Encode(int64_t x) { return ByteWriter().Put<int64_t>(x).Take(); }

TEST(DistributedFor, EveryItemOnceWhereverItRuns) {
  const TaskRegistry registry = SquareRegistry();
  InProcessCluster cluster(3, 2, registry);
  constexpr int64_t kItems = 2000;
  std::vector<int64_t> result(kItems, -1);
  std::vector<int> runs(kItems, 0);
  std::mutex mutex;
  std::atomic<int> local_items{0}, remote_items{0}, skipped{0};
  std::set<int> workers_used;
  RemoteWork remote;
  remote.kind = "square";
  // Every tenth item "unchanged": nothing to do, anywhere.
  remote.input = [&](int64_t i, int worker) -> std::optional<std::string> {
    std::lock_guard<std::mutex> lock(mutex);
    if (i % 10 == 0) {
      ++skipped;
      ++runs[i];
      return std::nullopt;
    }
    workers_used.insert(worker);
    return Encode(i);
  };
  remote.done = [&](int64_t i, const std::string& output) {
    std::lock_guard<std::mutex> lock(mutex);
    result[i] = ByteReader(output).Get<int64_t>();
    ++runs[i];
    ++remote_items;
  };
  DistributedFor(kItems, 2, &cluster, remote, [&](int64_t i) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    std::lock_guard<std::mutex> lock(mutex);
    if (i % 10 == 0) {
      ++skipped;
    } else {
      result[i] = i * i;
    }
    ++runs[i];
    ++local_items;
  });
  for (int64_t i = 0; i < kItems; ++i) {
    ASSERT_EQ(runs[i], 1) << "item " << i;
    if (i % 10 != 0) {
      ASSERT_EQ(result[i], i * i) << "item " << i;
    }
  }
  EXPECT_GT(remote_items.load(), 0);
  EXPECT_GT(local_items.load(), 0);
  EXPECT_EQ(workers_used.size(), 3u);
  // A second stage on the same workers (BEGIN after END).
  std::vector<int64_t> second(100, 0);
  remote.input = [](int64_t i, int) -> std::optional<std::string> {
    return Encode(i + 1);
  };
  remote.done = [&](int64_t i, const std::string& output) {
    second[i] = ByteReader(output).Get<int64_t>();
  };
  DistributedFor(100, 1, &cluster, remote, [&](int64_t i) {
    second[i] = (i + 1) * (i + 1);
  });
  for (int64_t i = 0; i < 100; ++i) EXPECT_EQ(second[i], (i + 1) * (i + 1));
}

TEST(DistributedFor, AWorkersErrorIsRethrownNamingTheItem) {
  const TaskRegistry registry = SquareRegistry();
  InProcessCluster cluster(2, 1, registry);
  RemoteWork remote;
  remote.kind = "square";
  std::atomic<int> answered{0};
  std::atomic<bool> seven_sent{false};
  // Item 7 fails on whichever worker gets it. The one local thread holds
  // its first item until item 7 has gone out, so 7 is a worker's.
  remote.input = [&](int64_t i, int) -> std::optional<std::string> {
    if (i == 7) seven_sent = true;
    return Encode(i == 7 ? -1 : i);
  };
  remote.done = [&](int64_t, const std::string&) { ++answered; };
  try {
    DistributedFor(50, 1, &cluster, remote, [&](int64_t i) {
      if (i == 7) throw std::runtime_error("the local thread took item 7");
      for (int k = 0; k < 2000 && !seven_sent; ++k) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("square item 7: negative input"),
              std::string::npos)
        << e.what();
  }
  // The stage ended (END sent after the answers): the workers serve the
  // next one.
  std::atomic<int> second{0};
  remote.input = [](int64_t i, int) -> std::optional<std::string> {
    return Encode(i);
  };
  remote.done = [&](int64_t, const std::string&) { ++second; };
  DistributedFor(20, 1, &cluster, remote, [&](int64_t) { ++second; });
  EXPECT_EQ(second.load(), 20);
}

TEST(DistributedFor, UnknownTaskKindIsAnError) {
  const TaskRegistry registry = SquareRegistry();
  InProcessCluster cluster(1, 1, registry);
  RemoteWork remote;
  remote.kind = "cube";
  remote.input = [](int64_t i, int) -> std::optional<std::string> {
    return Encode(i);
  };
  remote.done = [](int64_t, const std::string&) {};
  // The local thread is slow: the worker gets items, and fails each.
  EXPECT_THROW(DistributedFor(200,
                              1,
                              &cluster,
                              remote,
                              [](int64_t) {
                                std::this_thread::sleep_for(
                                    std::chrono::milliseconds(2));
                              }),
               std::runtime_error);
}

TEST(DistributedFor, WithoutWorkersItIsAParallelFor) {
  std::vector<int> runs(100, 0);
  RemoteWork remote;
  remote.kind = "square";
  remote.input = [](int64_t, int) -> std::optional<std::string> {
    ADD_FAILURE() << "no worker to send to";
    return std::nullopt;
  };
  DistributedFor(100, 2, nullptr, remote, [&](int64_t i) { ++runs[i]; });
  for (int r : runs) EXPECT_EQ(r, 1);
}

TEST(ByteStream, RoundTripAndTruncation) {
  ByteWriter w;
  w.Put<int32_t>(-5).PutString("abc").PutVector(std::vector<float>{1, 2, 3});
  Eigen::Matrix3d m;
  m << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  w.PutMatrix(m);
  const std::string bytes = w.Take();
  ByteReader r(bytes);
  EXPECT_EQ(r.Get<int32_t>(), -5);
  EXPECT_EQ(r.GetString(), "abc");
  EXPECT_EQ(r.GetVector<float>(), (std::vector<float>{1, 2, 3}));
  Eigen::Matrix3d back;
  r.GetMatrix(&back);
  EXPECT_EQ(back, m);
  EXPECT_TRUE(r.AtEnd());
  const std::string cut = bytes.substr(0, bytes.size() - 1);
  ByteReader short_reader(cut);
  short_reader.Get<int32_t>();
  short_reader.GetString();
  short_reader.GetVector<float>();
  EXPECT_THROW(short_reader.GetMatrix(&back), std::runtime_error);
  // A declared length beyond the message.
  const std::string lying = ByteWriter().Put<uint64_t>(1000).Take();
  EXPECT_THROW(ByteReader(lying).GetVector<double>(), std::runtime_error);
  EXPECT_THROW(ByteReader(lying).GetString(), std::runtime_error);
}

}  // namespace
}  // namespace aat
