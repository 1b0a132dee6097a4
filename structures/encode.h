#pragma once
// The five encoders. Each takes the graph kind its format is defined over, so encoding a
// plain graph as SSVDAG (or a symmetric one as SVDAG) does not compile. Each validates
// the structure it produced before returning it. Offsets that do not fit a format are a
// LimitError, never a silent wrap.
#include "builders/reduce/dag.h"
#include "builders/reduce/reduce.h"
#include "structures/structure.h"

namespace ssv {

struct EncodeInput {
  GridSpec grid;
  uint64_t voxels = 0;
  // Threads an encoder may use; its bytes are the same for any count.
  int threads = 1;
};

// The closing step of every encoder: `info` as the encoder fills it (format, levels, the
// options it read, payload bytes), completed from its input (grid, voxel count) and its
// graph's nodes per level, made into the structure and checked by the format's validator
// before it is returned.
Structure finish_encode(StructureInfo info, const EncodeInput& in, std::vector<uint64_t> nodes_per_level,
                        std::vector<uint32_t> words, void (*validate)(const Structure&));

Structure encode_svo(const SvoStream& svo, const SvoCounts& counts, const EncodeInput& in);
// The SVDAG-layout formats read only opt.leaf (ordering and pointer compaction are
// options of the compact layout).
Structure encode_svdag(const PlainDag& dag, const EncodeInput& in, const EncodeOptions& opt = {});
// The trace baseline: `tree` must be the unmerged tree (Reducer::Result::tree).
Structure encode_pointer_svo(const PlainDag& tree, const EncodeInput& in, const EncodeOptions& opt = {});
Structure encode_ussvdag(const SymDag& dag, const EncodeInput& in, const EncodeOptions& opt = {});
Structure encode_esvdag(const PlainDag& dag, const EncodeInput& in, const EncodeOptions& opt);
Structure encode_ssvdag(const SymDag& dag, const EncodeInput& in, const EncodeOptions& opt);

}  // namespace ssv
