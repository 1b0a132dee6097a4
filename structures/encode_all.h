#pragma once
// Which graphs a set of formats needs, and the encoding of all requested formats from
// one reduction: the glue between the reducer and the registered encoders.
#include <functional>
#include <vector>

#include "builders/reduce/reduce.h"
#include "structures/encode.h"
#include "structures/registry.h"

namespace ssv {

struct StructureRequest {
  std::vector<Format> formats = default_formats();
  Matching matching = Matching::kExact;  // for the symmetric formats
  EncodeOptions encode;
};

// Builds only the graphs the formats need (no SymDag without USSVDAG/SSVDAG, no SVO
// bytes without SVO).
ReduceOptions reduce_options_for(const StructureRequest& req, int levels);

// One structure per requested format, in request order.
std::vector<Structure> encode_all(const Reducer::Result& r, const EncodeInput& in, const StructureRequest& req);
// The same, releasing each graph (and the SVO bytes) as soon as the last format that
// needs it is encoded, so the peak holds one graph plus the structures, not every graph.
// Leaves r's SVO counts in place.
std::vector<Structure> encode_all_consuming(Reducer::Result& r, const EncodeInput& in, const StructureRequest& req);
// The same order of work, but each structure goes to `sink` (with its index in
// req.formats) the moment it is encoded, so a caller that writes and drops it holds one
// structure at a time: at 256K^3 the four DAG structures are 1.6 GiB together.
void encode_each_consuming(Reducer::Result& r, const EncodeInput& in, const StructureRequest& req,
                           const std::function<void(size_t, Structure&&)>& sink);

}  // namespace ssv
