#pragma once
// An encoded structure: its figures and the word buffer its layout header reads.
// Structures are made only by an encoder (structures/encode.h) or by the loader
// (structures/structure_file.h); both validate what they produce.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "builders/reduce/dag.h"
#include "common/grid.h"

namespace ssv {

// kPointerSvo is the trace baseline: the SVO with pointers, i.e. the SVDAG layout over
// the unmerged tree. It is not one of the five compared structures (kAllFormats).
enum class Format : uint32_t { kSvo = 1, kSvdag = 2, kUssvdag = 3, kEsvdag = 4, kSsvdag = 5, kPointerSvo = 6 };
inline constexpr Format kAllFormats[] = {Format::kSvo, Format::kSvdag, Format::kEsvdag, Format::kUssvdag,
                                         Format::kSsvdag};
const char* format_name(Format f);  // "svo", "svdag", ..., "psvo"
std::optional<Format> parse_format(const std::string& name);
bool format_is_symmetric(Format f);  // USSVDAG, SSVDAG
bool format_is_compact(Format f);    // ESVDAG, SSVDAG

// Node order inside each level of the compact formats.
enum class Ordering : uint8_t {
  kRefs,         // most referenced first (the paper)
  kRefsPerWord,  // most references per level-word of node size first
};
const char* ordering_name(Ordering o);
std::optional<Ordering> parse_ordering(const std::string& name);

struct EncodeOptions {
  Ordering ordering = Ordering::kRefs;
  bool compact_pointers = true;  // off: every pointer takes 32 bits (ablation)
};

struct StructureInfo {
  Format format = Format::kSvo;
  int levels = 0;
  GridSpec grid;
  uint64_t voxels = 0;
  Matching matching = Matching::kIdentity;  // symmetric formats: exact or paper
  Ordering ordering = Ordering::kRefs;      // compact formats only
  bool compact_pointers = true;             // compact formats only
  // Nodes per level of the construction graph (2^3 grids at level L-1), as the paper counts.
  std::vector<uint64_t> nodes_per_level;
  // Bytes of node data: what the paper's memory figures count (no index, no padding).
  uint64_t data_bytes = 0;

  uint64_t nodes() const;
  double mib() const { return double(data_bytes) / (1024.0 * 1024.0); }
  double bits_per_voxel() const { return voxels ? 8.0 * double(data_bytes) / double(voxels) : 0.0; }
};

class Structure {
 public:
  const StructureInfo& info() const { return info_; }
  std::span<const uint32_t> words() const { return words_; }

 private:
  Structure(StructureInfo info, std::vector<uint32_t> words) : info_(std::move(info)), words_(std::move(words)) {}
  StructureInfo info_;
  std::vector<uint32_t> words_;
  friend struct StructureFactory;
};

// The only way to make a Structure; used by the encoders and the loader.
struct StructureFactory {
  static Structure make(StructureInfo info, std::vector<uint32_t> words);
};

}  // namespace ssv
