// The timing the hand-compiled probes of results/embree/s*_probes share: the least wall
// time of n calls of fn, in seconds.
#pragma once
#include <algorithm>
#include <chrono>

template <class Fn>
double best_of(int n, Fn&& fn) {
  double best = 1e30;
  for (int k = 0; k < n; ++k) {
    const auto a = std::chrono::steady_clock::now();
    fn();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  return best;
}
