#include "structures/encode_all.h"

#include <algorithm>

#include "common/errors.h"

namespace ssv {

ReduceOptions reduce_options_for(const StructureRequest& req, int levels) {
  if (req.matching == Matching::kIdentity) throw UsageError("matching must be exact or paper");
  auto needs = [&](SourceGraph g) {
    return std::any_of(req.formats.begin(), req.formats.end(), [&](Format f) { return format_entry(f).graph == g; });
  };
  ReduceOptions o;
  o.levels = levels;
  o.plain = needs(SourceGraph::kPlain);
  o.symmetric = needs(SourceGraph::kReflective);
  o.sym_matching = req.matching;
  o.svo_stream = needs(SourceGraph::kSvoStream);
  o.tree = needs(SourceGraph::kTree);
  return o;
}

void encode_each_consuming(Reducer::Result& r, const EncodeInput& in, const StructureRequest& req,
                           const std::function<void(size_t, Structure&&)>& sink) {
  // Graph by graph: the formats of the plain graph, then the tree, then the reflective
  // graph, then the SVO; each graph is released after its last structure.
  constexpr SourceGraph kOrder[] = {SourceGraph::kPlain, SourceGraph::kTree, SourceGraph::kReflective,
                                    SourceGraph::kSvoStream};
  for (SourceGraph g : kOrder) {
    for (size_t i = 0; i < req.formats.size(); ++i) {
      if (format_entry(req.formats[i]).graph != g) continue;
      StructureRequest one = req;
      one.formats = {req.formats[i]};
      sink(i, std::move(encode_all(r, in, one).front()));
    }
    switch (g) {
      case SourceGraph::kPlain: r.plain.reset(); break;
      case SourceGraph::kTree: r.tree.reset(); break;
      case SourceGraph::kReflective: r.sym.reset(); break;
      case SourceGraph::kSvoStream: r.svo_stream.reset(); break;
    }
  }
}

std::vector<Structure> encode_all_consuming(Reducer::Result& r, const EncodeInput& in, const StructureRequest& req) {
  // Results are put back in request order.
  std::vector<std::optional<Structure>> slots(req.formats.size());
  encode_each_consuming(r, in, req, [&](size_t i, Structure&& s) { slots[i] = std::move(s); });
  std::vector<Structure> out;
  for (auto& s : slots) out.push_back(std::move(*s));
  return out;
}

std::vector<Structure> encode_all(const Reducer::Result& r, const EncodeInput& in, const StructureRequest& req) {
  std::vector<Structure> out;
  for (Format f : req.formats) out.push_back(format_entry(f).encode(r, in, req.encode));
  return out;
}

}  // namespace ssv
