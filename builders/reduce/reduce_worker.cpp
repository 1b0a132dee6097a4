#include "builders/reduce/reduce_worker.h"

#include <ctime>

namespace ssv {

BrickWorker::BrickWorker(std::function<void(std::span<const Brick>)> run) : run_(std::move(run)) {
  pending_.reserve(kBatch);
  thread_ = std::thread([this] { loop(); });
}

BrickWorker::~BrickWorker() { stop(); }

void BrickWorker::drain() {
  if (!pending_.empty()) hand_over();
  std::unique_lock<std::mutex> lock(mu_);
  idle_.wait(lock, [&] { return (queue_.empty() && !busy_) || err_; });
  if (err_) std::rethrow_exception(err_);
}

double BrickWorker::finish() {
  drain();
  stop();
  return cpu_s_;
}

void BrickWorker::hand_over() {
  std::unique_lock<std::mutex> lock(mu_);
  space_.wait(lock, [&] { return queue_.size() < kDepth || err_; });
  if (err_) std::rethrow_exception(err_);
  queue_.push_back(std::move(pending_));
  if (!spare_.empty()) {
    pending_ = std::move(spare_.back());
    spare_.pop_back();
  } else {
    pending_ = {};
    pending_.reserve(kBatch);
  }
  ready_.notify_one();
}

void BrickWorker::loop() {
  for (;;) {
    std::vector<Brick> batch;
    {
      std::unique_lock<std::mutex> lock(mu_);
      ready_.wait(lock, [&] { return !queue_.empty() || closing_; });
      if (queue_.empty()) break;
      batch = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    space_.notify_one();
    std::exception_ptr err;
    try {
      run_(std::span<const Brick>(batch.data(), batch.size()));
    } catch (...) {
      err = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      busy_ = false;
      if (err) {
        err_ = err;
        queue_.clear();
      }
      batch.clear();
      spare_.push_back(std::move(batch));
    }
    idle_.notify_all();
    space_.notify_all();
    if (err) break;
  }
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  cpu_s_ = double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

void BrickWorker::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
    if (!err_) queue_.clear();
  }
  ready_.notify_all();
  thread_.join();
}

}  // namespace ssv
