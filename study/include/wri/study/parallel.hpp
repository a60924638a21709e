#pragma once
/// \file parallel.hpp
/// The thread pool of the studies: tasks handed out in order to a fixed number of threads.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace wri::study {

/// Runs task(i) for i = 0 .. count-1 on `threads` std::threads (the calling thread is one of
/// them), handing out indices in order as threads become free. Every task writes only its own
/// result slot, so the results do not depend on the number of threads or on the schedule. An
/// exception is rethrown after all threads have stopped: the one of the lowest task index, as the
/// serial loop (threads <= 1) would have thrown first.
template <class Task>
void parallel_for(std::size_t count, int threads, const Task& task) {
  if (threads <= 1 || count <= 1) {
    for (std::size_t i = 0; i < count; ++i) task(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(count);
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count) return;
      try {
        task(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  const std::size_t extra = std::min<std::size_t>(static_cast<std::size_t>(threads), count) - 1;
  for (std::size_t t = 0; t < extra; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace wri::study
