#pragma once
// One bottom-up reduction for every structure. It consumes the voxelizer's brick stream
// (Morton order) and hash-conses each node the moment its subtree is complete, one
// table per level, so memory follows the output graphs plus one open node per level,
// never the full octree. The matching policy decides which subtrees merge: identity
// (PlainDag) or reflections (SymDag, exact or paper). The SVO is only counted, unless
// its pointerless byte stream is asked for.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "builders/reduce/dag.h"
#include "common/byte_levels.h"
#include "common/grid.h"

namespace ssv {

class BrickWorker;

// Non-empty nodes per level of the full octree (the 2^3 grids at level L-1).
struct SvoCounts {
  std::vector<uint64_t> nodes_per_level;
  uint64_t voxels = 0;
  uint64_t total() const;
};

// The pointerless SVO (Schnabel & Klein): per level, one child-mask byte per node in
// breadth-first order, which for an octree is Morton order within each level. Past
// ReduceOptions::svo_spill.resident_bytes the levels live in temporary files (gone with
// the last copy of the stream), so they are never all in memory at large resolutions.
// Copies share the bytes.
class SvoStream {
 public:
  const ByteLevels& levels() const { return *levels_; }
  const std::shared_ptr<const ByteLevels>& shared() const { return levels_; }

 private:
  SvoStream() = default;
  std::shared_ptr<const ByteLevels> levels_;
  friend class Reducer;
};

struct ReduceOptions {
  int levels = 0;
  bool plain = true;                      // build the PlainDag
  bool symmetric = true;                  // build the SymDag
  Matching sym_matching = Matching::kExact;
  bool svo_stream = false;                // keep the pointerless SVO bytes
  SpillOptions svo_spill;                 // where and when those bytes leave memory
  bool tree = false;                      // also keep the unmerged tree (pointer-SVO baseline)
  // 2 or more: the reflective graph and the tree are reduced on a thread of their own,
  // beside the plain graph and the SVO on the caller's. Each builder sees the same brick
  // stream in the same order, so the graphs are identical to a one-thread reduction.
  int threads = 1;
};

class Reducer {
 public:
  explicit Reducer(const ReduceOptions& opt);
  ~Reducer();
  Reducer(const Reducer&) = delete;
  Reducer& operator=(const Reducer&) = delete;

  // Bricks must arrive in strictly increasing code order with non-zero bits.
  void consume(std::span<const Brick> bricks);

  struct Result {
    std::optional<PlainDag> plain;
    std::optional<SymDag> sym;
    SvoCounts svo;
    std::optional<SvoStream> svo_stream;
    std::optional<PlainDag> tree;  // every node distinct: the SVO with pointers
  };
  // Bytes the reduction holds now (vector capacities), per builder and part: where a
  // large build's memory goes ("plain.graph", "plain.tables", "sym.brick_cache", ...).
  std::vector<std::pair<std::string, uint64_t>> memory_use() const;

  // Closes the open nodes and computes reference counts. Throws InputError when no voxel
  // was consumed.
  Result finish();

  // CPU seconds of the reducer's own thread (0 with one thread), complete after finish():
  // a stage's CPU time counts it beside the caller's.
  double worker_cpu_seconds() const { return worker_cpu_s_; }
  bool threaded() const { return worker_ != nullptr; }

 private:
  template <bool Sym>
  class Builder;
  class SvoCounter;
  // Closes a builder and moves its levels into the graph type only the reducer can make.
  template <bool Sym>
  static Dag<Sym> take(Builder<Sym>& b, Matching m);
  ReduceOptions opt_;
  std::unique_ptr<Builder<false>> plain_;
  std::unique_ptr<Builder<true>> sym_;
  std::unique_ptr<Builder<false>> tree_;
  std::unique_ptr<SvoCounter> svo_;
  std::unique_ptr<BrickWorker> worker_;  // runs sym_ and tree_ when threaded
  double worker_cpu_s_ = 0;
  uint64_t last_code_ = 0;
  bool any_ = false;
};

}  // namespace ssv
