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
  // Waits while blocked(count) holds and neither side has stopped.
  auto wait_on = [&](std::atomic<size_t>& count, auto&& blocked) {
    for (size_t v = count.load(std::memory_order_acquire); blocked(v) && !stop.load(); v = count.load(std::memory_order_acquire))
      count.wait(v);
  };
  auto post = [](std::atomic<size_t>& count, size_t v) {
    count.store(v, std::memory_order_release);
    count.notify_one();
  };
  // Stops both sides; the other side's wait on `count` wakes, as the count changes.
  auto halt = [&](std::atomic<size_t>& count) {
    stop.store(true);
    count.fetch_add(1);
    count.notify_one();
  };
  std::thread producer([&] {
    try {
      for (size_t k = 0; k < chunks; ++k) {
        wait_on(used, [&](size_t u) { return u + depth <= k; });
        if (stop.load()) return;
        produce(k, slots[k % depth]);
        post(made, k + 1);
      }
    } catch (...) {
      err = std::current_exception();
      halt(made);
    }
  });
  try {
    for (size_t k = 0; k < chunks; ++k) {
      wait_on(made, [&](size_t m) { return m <= k; });
      if (stop.load()) break;
      consume(k, slots[k % depth]);
      post(used, k + 1);
    }
  } catch (...) {
    halt(used);
    producer.join();
    throw;
  }
  producer.join();
  if (err) std::rethrow_exception(err);
}

}  // namespace ssv
