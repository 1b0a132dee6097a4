#pragma once
// An encoded structure: its figures and the word buffer its layout header reads.
// Structures are made only by an encoder (structures/encode.h) or by the loader
// (structures/structure_file.h); both validate what they produce.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "builders/reduce/dag.h"
#include "common/byte_levels.h"
#include "common/grid.h"

namespace ssv {

// A structure's id: the format code of its files. The registry (structures/registry.h)
// is the list of structures and says what each one is; the named codes below are only
// those that code outside a structure's folder refers to by name (the SVO as voxel
// cache, the paper's structures in SymVox import and export, the typed tests). A new
// structure takes a fresh code in its own folder, with no enumerator here.
enum class Format : uint32_t { kSvo = 1, kSvdag = 2, kUssvdag = 3, kEsvdag = 4, kSsvdag = 5, kPointerSvo = 6 };
const char* format_name(Format f);  // the registered name; "?" for an unknown code
std::optional<Format> parse_format(const std::string& name);
// Which encoding options a format reads (its registry entry): the matching of the
// reflective graph, node ordering and pointer compaction (compact layouts), leaf size.
bool format_reads_matching(Format f);
bool format_reads_ordering(Format f);
bool format_reads_compaction(Format f);
bool format_reads_leaf_size(Format f);
// Whether the generic C++/GLSL traversal walks it (the pointerless SVO is storage only).
bool format_is_traversable(Format f);

// Node order inside each level of the compact formats.
enum class Ordering : uint8_t {
  kRefs,         // most referenced first (the paper)
  kRefsPerWord,  // most references per level-word of node size first
};
const char* ordering_name(Ordering o);
std::optional<Ordering> parse_ordering(const std::string& name);

// Leaves of the DAG layouts. k2: the 2^3 grids are nodes of their own (one 32-bit word
// in the SVDAG layout, one half-word in the compact one), as the SSVDAG authors' code
// stores SVDAG and USSVDAG. k4: the last two levels grouped into 64-bit 4^3 bricks
// (Kampe et al.; the paper's SSVDAG, section 4.2).
enum class LeafSize : uint8_t { k2 = 2, k4 = 4 };
// The registered default; the paper's accounting: SVDAG, USSVDAG (and psvo, the SVDAG
// layout) 2^3; ESVDAG, SSVDAG 4^3.
LeafSize default_leaf_size(Format f);
std::optional<LeafSize> parse_leaf_size(const std::string& name);  // "2" or "4"
inline int leaf_side(LeafSize l) { return int(l); }

struct EncodeOptions {
  Ordering ordering = Ordering::kRefs;
  bool compact_pointers = true;  // off: every pointer takes 32 bits (ablation)
  std::optional<LeafSize> leaf;  // unset: default_leaf_size(format)
  LeafSize leaf_for(Format f) const { return leaf.value_or(default_leaf_size(f)); }
};

struct StructureInfo {
  Format format = Format::kSvo;
  int levels = 0;
  GridSpec grid{};
  uint64_t voxels = 0;
  Matching matching = Matching::kIdentity;  // symmetric formats: exact, paper or symvox
  Ordering ordering = Ordering::kRefs;      // compact formats only
  bool compact_pointers = true;             // compact formats only
  LeafSize leaf = LeafSize::k4;             // DAG formats only
  // Nodes per level of the construction graph (2^3 grids at level L-1), as the paper counts.
  std::vector<uint64_t> nodes_per_level{};
  // Bytes of node data: what the paper's memory figures count (no index, no padding).
  uint64_t data_bytes = 0;

  uint64_t nodes() const;
  double mib() const { return double(data_bytes) / (1024.0 * 1024.0); }
  double bits_per_voxel() const { return voxels ? 8.0 * double(data_bytes) / double(voxels) : 0.0; }
};

// The buffer is held as words, except for a streamed SVO (too large to hold; see
// structures/svo/svo_stream.h): it keeps only the layout's leading 1 + L words and reads
// its level bytes from files. words() is then a LimitError; buffer_words() and
// read_buffer() serve both.
class Structure {
 public:
  const StructureInfo& info() const { return info_; }
  std::span<const uint32_t> words() const {
    if (levels_) throw_streamed();
    return words_;
  }
  bool streamed() const { return bool(levels_); }
  uint64_t buffer_words() const;  // W, as the file header records it
  // The buffer's bytes in order, in pieces (the whole span when held).
  void read_buffer(const std::function<void(std::span<const char>)>& sink) const;
  // Held: the whole buffer. Streamed: the leading words, before the level bytes.
  std::span<const uint32_t> resident_words() const { return words_; }
  const std::shared_ptr<const ByteLevels>& streamed_levels() const { return levels_; }

 private:
  Structure(StructureInfo info, std::vector<uint32_t> words) : info_(std::move(info)), words_(std::move(words)) {}
  [[noreturn]] void throw_streamed() const;
  StructureInfo info_;
  std::vector<uint32_t> words_;
  std::shared_ptr<const ByteLevels> levels_;
  friend struct StructureFactory;
};

// The only way to make a Structure; used by the encoders and the loader.
struct StructureFactory {
  static Structure make(StructureInfo info, std::vector<uint32_t> words);
  // A streamed SVO: `head` its leading 1 + L words, `levels` its level bytes.
  static Structure make_streamed(StructureInfo info, std::vector<uint32_t> head, std::shared_ptr<const ByteLevels> levels);
};

}  // namespace ssv
