// Worker threads for the env pool (DESIGN §6).
#include "env/worker_pool.h"

#include <stdexcept>
#include <string>

namespace areq {

WorkerPool::WorkerPool(int num_threads) : num_threads_(num_threads) {
  if (num_threads < 1 || num_threads > 1024) {
    throw std::invalid_argument("num_threads = " + std::to_string(num_threads) +
                                " is invalid: expected an integer in [1, 1024]");
  }
  for (int w = 1; w < num_threads_; ++w) threads_.emplace_back(&WorkerPool::worker_main, this, w);
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void WorkerPool::run_chunk(int chunk) {
  const int begin = static_cast<int>(static_cast<long>(job_items_) * chunk / num_threads_);
  const int end = static_cast<int>(static_cast<long>(job_items_) * (chunk + 1) / num_threads_);
  if (begin >= end) return;
  try {
    (*job_)(begin, end);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

void WorkerPool::worker_main(int worker) {
  long seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
    }
    run_chunk(worker);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

void WorkerPool::parallel_for(int num_items, const std::function<void(int, int)>& fn) {
  if (num_items <= 0) return;
  if (num_threads_ == 1) {
    fn(0, num_items);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &fn;
    job_items_ = num_items;
    error_ = nullptr;
    pending_ = num_threads_ - 1;
    ++generation_;
  }
  start_cv_.notify_all();
  run_chunk(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_cv_.wait(lock, [&] { return pending_ == 0; });
  job_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace areq
