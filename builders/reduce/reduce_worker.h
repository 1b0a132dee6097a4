#pragma once
// Runs a consumer of the brick stream on a thread of its own (the reducer's builders of
// the reflective graph and the tree, beside the plain graph on the caller's thread). The
// caller copies the stream into batches (the voxelizer reuses its buffers) and hands them
// over a bounded queue, so what is in flight stays a few MiB whatever the speed
// difference; the consumer sees the bricks in order, in batches of its own cutting.
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "common/grid.h"

namespace ssv {

class BrickWorker {
 public:
  explicit BrickWorker(std::function<void(std::span<const Brick>)> run);
  // Without finish() first (an error on the caller's side), what is queued is dropped.
  ~BrickWorker();
  BrickWorker(const BrickWorker&) = delete;
  BrickWorker& operator=(const BrickWorker&) = delete;

  // Rethrows the consumer's error, if it has failed.
  void push(std::span<const Brick> bricks) {
    pending_.insert(pending_.end(), bricks.begin(), bricks.end());
    if (pending_.size() >= kBatch) hand_over();
  }

  // Returns once every brick pushed so far is consumed; rethrows the consumer's error.
  void drain();

  // Drains, ends the thread and returns its CPU seconds.
  double finish();

 private:
  static constexpr size_t kBatch = size_t{1} << 16, kDepth = 8;
  void hand_over();
  void loop();
  void stop();

  std::function<void(std::span<const Brick>)> run_;
  std::vector<Brick> pending_;
  std::mutex mu_;
  std::condition_variable ready_, space_, idle_;
  std::deque<std::vector<Brick>> queue_;
  std::vector<std::vector<Brick>> spare_;
  bool busy_ = false, closing_ = false;
  std::exception_ptr err_;
  double cpu_s_ = 0;
  std::thread thread_;
};

}  // namespace ssv
