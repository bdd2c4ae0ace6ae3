// A fixed set of worker threads that run one parallel-for at a time (DESIGN §1 EnvPool, §6).
// The calling thread takes a share of the work too, so `num_threads` = 1 starts no thread.
// Items are split into contiguous, equal chunks by index; which thread runs an item never
// changes what the item computes, so results do not depend on the thread count.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace areq {

class WorkerPool {
 public:
  explicit WorkerPool(int num_threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int num_threads() const { return num_threads_; }

  // Calls fn(begin, end) on disjoint ranges covering [0, num_items) and waits for all of them.
  // The first exception thrown by any range is rethrown here.
  void parallel_for(int num_items, const std::function<void(int, int)>& fn);

 private:
  void worker_main(int worker);
  void run_chunk(int chunk);

  int num_threads_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_items_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace areq
