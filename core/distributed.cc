// SPDX-License-Identifier: BSD-3-Clause
#include "core/distributed.h"

#include "core/byte_stream.h"
#include "core/fault_injection.h"
#include "core/parallel.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace aat {

namespace {

enum class MessageType : uint8_t {
  kBegin = 1,
  kItem = 2,
  kEnd = 3,
  kStop = 4,
  kResult = 5,
  kError = 6,
};

std::string Message(MessageType type,
                    int64_t item = -1,
                    const std::string& payload = "") {
  ByteWriter w;
  w.Put(type).Put(item);
  w.PutRaw(payload.data(), payload.size());
  return w.Take();
}

struct ParsedMessage {
  MessageType type;
  int64_t item;
  std::string payload;
};

ParsedMessage Parse(const std::string& message) {
  ByteReader r(message);
  ParsedMessage m;
  m.type = r.Get<MessageType>();
  m.item = r.Get<int64_t>();
  constexpr size_t kHeader = sizeof(MessageType) + sizeof(int64_t);
  m.payload = message.substr(kHeader);
  return m;
}

TaskChannel* cluster_workers = nullptr;

}  // namespace

std::string StopMessage() { return Message(MessageType::kStop); }

TaskChannel* ClusterWorkers() { return cluster_workers; }
void SetClusterWorkers(TaskChannel* channel) { cluster_workers = channel; }

void ServeTasks(WorkerEnd* end, int num_threads, const TaskRegistry& registry) {
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<std::pair<int64_t, std::function<std::string()>>> work;
  std::vector<std::string> outbox;
  bool stop = false;
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, num_threads); ++t) {
    threads.emplace_back([&] {
      for (;;) {
        std::pair<int64_t, std::function<std::string()>> job;
        {
          std::unique_lock<std::mutex> lock(mutex);
          wake.wait(lock, [&] { return stop || !work.empty(); });
          if (work.empty()) return;  // stop
          job = std::move(work.front());
          work.pop_front();
        }
        std::string reply;
        try {
          reply = Message(MessageType::kResult, job.first, job.second());
        } catch (const std::exception& e) {
          reply = Message(MessageType::kError, job.first, e.what());
        }
        std::lock_guard<std::mutex> lock(mutex);
        outbox.push_back(std::move(reply));
      }
    });
  }
  std::unique_ptr<TaskHandler> handler;
  std::string kind;
  auto flush = [&] {
    std::vector<std::string> out;
    {
      std::lock_guard<std::mutex> lock(mutex);
      out.swap(outbox);
    }
    for (std::string& message : out) end->Send(std::move(message));
  };
  for (bool running = true; running;) {
    flush();
    std::string raw;
    if (!end->Receive(&raw)) continue;
    const ParsedMessage m = Parse(raw);
    switch (m.type) {
      case MessageType::kBegin: {
        kind = m.payload;
        const auto it = registry.find(kind);
        handler = it == registry.end() ? nullptr : it->second();
        break;
      }
      case MessageType::kItem: {
        WorkerItemFaultPoint();
        std::function<std::string()> job;
        try {
          if (!handler) {
            throw std::runtime_error("no task \"" + kind + "\" in this worker");
          }
          job = handler->Accept(m.payload);
        } catch (const std::exception& e) {
          end->Send(Message(MessageType::kError, m.item, e.what()));
          break;
        }
        std::lock_guard<std::mutex> lock(mutex);
        work.emplace_back(m.item, std::move(job));
        wake.notify_one();
        break;
      }
      case MessageType::kEnd:
        // Every item of the stage has been answered (rank 0 waits for
        // that before END).
        handler.reset();
        break;
      case MessageType::kStop:
        running = false;
        break;
      default:
        break;
    }
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    stop = true;
  }
  wake.notify_all();
  for (std::thread& thread : threads) thread.join();
  flush();
}

void DistributedFor(int64_t n,
                    int num_threads,
                    TaskChannel* channel,
                    const RemoteWork& remote,
                    const std::function<void(int64_t)>& local) {
  if (n <= 0) return;
  if (channel == nullptr || channel->NumWorkers() == 0) {
    ParallelFor(n, num_threads, local);
    return;
  }
  std::atomic<int64_t> next{0};
  internal::FirstError error;
  std::vector<std::thread> threads;
  const int num_local = internal::ThreadsFor(n, num_threads);
  for (int t = 0; t < num_local; ++t) {
    threads.emplace_back([&] {
      while (!error.failed()) {
        const int64_t i = next.fetch_add(1);
        if (i >= n) break;
        error.Run([&] { local(i); });
      }
    });
  }
  const int num_workers = channel->NumWorkers();
  for (int w = 0; w < num_workers; ++w) {
    channel->Send(w, Message(MessageType::kBegin, -1, remote.kind));
  }
  std::vector<int> busy(num_workers, 0);
  int64_t outstanding = 0;
  for (;;) {
    for (int w = 0; w < num_workers; ++w) {
      while (!error.failed() && busy[w] < channel->SlotsOf(w)) {
        const int64_t i = next.fetch_add(1);
        if (i >= n) break;
        std::optional<std::string> input;
        error.Run([&] { input = remote.input(i, w); });
        if (!input) continue;
        channel->Send(w, Message(MessageType::kItem, i, *input));
        ++busy[w];
        ++outstanding;
      }
    }
    if ((next.load() >= n || error.failed()) && outstanding == 0) break;
    int w = -1;
    std::string raw;
    if (!channel->Receive(&w, &raw)) continue;
    const ParsedMessage m = Parse(raw);
    if (m.type == MessageType::kResult) {
      error.Run([&] { remote.done(m.item, m.payload); });
    } else {
      error.Run([&] {
        throw std::runtime_error("worker " + std::to_string(w + 1) + ", " +
                                 remote.kind + " item " +
                                 std::to_string(m.item) + ": " + m.payload);
      });
    }
    --busy[w];
    --outstanding;
  }
  for (int w = 0; w < num_workers; ++w) {
    channel->Send(w, Message(MessageType::kEnd));
  }
  for (std::thread& thread : threads) thread.join();
  error.Rethrow();
}

}  // namespace aat
