// Stop 35: this machine's load latency by working-set size (raytrace/profile_stops2.md, "Stop 35"): a
// random cyclic chase of 64-byte lines over 1-256 MiB, one chain, then eight independent
// chains at once. Built and run by hand: g++ -O2 mem_latency.cpp -o mem_latency && ./mem_latency
// (what it printed is in mem_latency.txt).
#include <chrono>
#include <cstdio>
#include <cstdint>
#include <random>
#include <vector>
#include <numeric>
#include <algorithm>
int main() {
  for (size_t mb : {1, 4, 16, 64, 256}) {
    size_t n = mb * 1024 * 1024 / 64;
    std::vector<uint32_t> perm(n); std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(1));
    std::vector<uint32_t> next(n * 16);
    for (size_t i = 0; i < n; ++i) next[size_t(perm[i]) * 16] = perm[(i + 1) % n] * 16;
    size_t steps = 20000000; uint32_t p = 0;
    auto t = std::chrono::steady_clock::now();
    for (size_t i = 0; i < steps; ++i) p = next[p];
    double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t).count() / steps;
    // independent: 8 chains
    uint32_t q[8]; for (int k = 0; k < 8; ++k) q[k] = perm[k * (n / 8)] * 16;
    t = std::chrono::steady_clock::now();
    for (size_t i = 0; i < steps / 8; ++i) for (int k = 0; k < 8; ++k) q[k] = next[q[k]];
    double ns8 = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t).count() / steps;
    printf("%zu MiB: chase %.1f ns/load, 8 chains %.1f ns/load (%u %u)\n", mb, ns, ns8, p, q[0]);
  }
}
