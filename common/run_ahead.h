#pragma once
// A two-stage loop over chunks 0..K-1: produce(k, slot) fills a slot, consume(k, slot)
// reads it. With two threads the producer runs on a thread of its own, up to
// slots.size() chunks ahead, and the consumer takes the chunks in order on the caller's
// thread, so whatever consume builds is exactly what the one-thread loop (produce then
// consume, chunk by chunk) builds. An exception on either side stops both and is rethrown
// on the caller's thread.
#include <atomic>
#include <cstddef>
#include <exception>
#include <span>
#include <thread>

namespace ssv {

template <class Slot, class Produce, class Consume>
void run_ahead(size_t chunks, int threads, std::span<Slot> slots, Produce&& produce, Consume&& consume) {
  const size_t depth = slots.size();
  if (threads < 2 || chunks < 2 || depth < 2) {
    for (size_t k = 0; k < chunks; ++k) {
      produce(k, slots[0]);
      consume(k, slots[0]);
    }
    return;
  }
  std::atomic<size_t> made{0}, used{0};  // chunks produced, consumed
  std::atomic<bool> stop{false};
  std::exception_ptr err;
  std::thread producer([&] {
    try {
      for (size_t k = 0; k < chunks; ++k) {
        for (size_t u = used.load(std::memory_order_acquire); u + depth <= k && !stop.load();
             u = used.load(std::memory_order_acquire))
          used.wait(u);
        if (stop.load()) return;
        produce(k, slots[k % depth]);
        made.store(k + 1, std::memory_order_release);
        made.notify_one();
      }
    } catch (...) {
      err = std::current_exception();
      stop.store(true);
      made.fetch_add(1);  // wakes the consumer, which sees `stop`
      made.notify_one();
    }
  });
  try {
    for (size_t k = 0; k < chunks; ++k) {
      for (size_t m = made.load(std::memory_order_acquire); m <= k && !stop.load(); m = made.load(std::memory_order_acquire))
        made.wait(m);
      if (stop.load()) break;
      consume(k, slots[k % depth]);
      used.store(k + 1, std::memory_order_release);
      used.notify_one();
    }
  } catch (...) {
    stop.store(true);
    used.fetch_add(1);
    used.notify_one();
    producer.join();
    throw;
  }
  producer.join();
  if (err) std::rethrow_exception(err);
}

}  // namespace ssv
