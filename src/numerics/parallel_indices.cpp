#include "numerics/parallel_indices.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace stallflutter {

int worker_count(int threads, std::size_t runs) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(runs, 1)));
}

void for_each_index_in_parallel(std::size_t count, int workers, const std::function<void(std::size_t)>& work,
                                const std::function<void(std::size_t)>& completed, const std::function<bool()>& stop) {
  if (workers <= 1) {
    for (std::size_t i = 0; i < count; ++i) {
      work(i);
      if (completed) completed(i);
      if (stop && stop()) return;
    }
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> abort{false};
  std::mutex mutex;
  std::condition_variable finished;
  std::deque<std::size_t> done;  // completed, not yet handed to `completed`
  std::size_t running = static_cast<std::size_t>(workers);
  std::exception_ptr failure;
  {
    std::vector<std::jthread> pool;
    pool.reserve(static_cast<std::size_t>(workers));
    for (int w = 0; w < workers; ++w) {
      pool.emplace_back([&] {
        while (!abort.load()) {
          const std::size_t i = next.fetch_add(1);
          if (i >= count) break;
          try {
            work(i);
          } catch (...) {
            const std::lock_guard lock(mutex);
            if (!failure) failure = std::current_exception();
            abort = true;
            break;
          }
          const std::lock_guard lock(mutex);
          done.push_back(i);
          finished.notify_all();
        }
        const std::lock_guard lock(mutex);
        --running;
        finished.notify_all();
      });
    }
    try {
      std::unique_lock lock(mutex);
      while (true) {
        finished.wait(lock, [&] { return !done.empty() || running == 0; });
        if (done.empty()) break;  // every worker has stopped
        const std::size_t i = done.front();
        done.pop_front();
        lock.unlock();
        if (completed) completed(i);
        const bool stopped = stop && stop();
        lock.lock();
        if (stopped) abort = true;
      }
    } catch (...) {
      abort = true;  // the runs under way finish, then the workers are joined
      throw;
    }
  }  // joins the workers
  if (failure) std::rethrow_exception(failure);
}

}  // namespace stallflutter
