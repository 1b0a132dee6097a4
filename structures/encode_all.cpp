#include "structures/encode_all.h"

#include <algorithm>

#include "common/errors.h"

namespace ssv {

ReduceOptions reduce_options_for(const StructureRequest& req, int levels) {
  if (req.matching == Matching::kIdentity) throw UsageError("matching must be exact or paper");
  auto has = [&](Format f) { return std::find(req.formats.begin(), req.formats.end(), f) != req.formats.end(); };
  ReduceOptions o;
  o.levels = levels;
  o.plain = has(Format::kSvdag) || has(Format::kEsvdag);
  o.symmetric = has(Format::kUssvdag) || has(Format::kSsvdag);
  o.sym_matching = req.matching;
  o.svo_stream = has(Format::kSvo);
  o.tree = has(Format::kPointerSvo);
  return o;
}

void encode_each_consuming(Reducer::Result& r, const EncodeInput& in, const StructureRequest& req,
                           const std::function<void(size_t, Structure&&)>& sink) {
  // Graph by graph: the formats of the plain graph, then the tree, then the symmetric
  // graph, then the SVO.
  auto uses = [](Format f) {
    switch (f) {
      case Format::kSvdag:
      case Format::kEsvdag: return 0;
      case Format::kPointerSvo: return 1;
      case Format::kUssvdag:
      case Format::kSsvdag: return 2;
      case Format::kSvo: return 3;
    }
    return 3;
  };
  for (int g = 0; g < 4; ++g) {
    for (size_t i = 0; i < req.formats.size(); ++i) {
      if (uses(req.formats[i]) != g) continue;
      StructureRequest one = req;
      one.formats = {req.formats[i]};
      sink(i, std::move(encode_all(r, in, one).front()));
    }
    if (g == 0) r.plain.reset();
    if (g == 1) r.tree.reset();
    if (g == 2) r.sym.reset();
    if (g == 3) r.svo_stream.reset();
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
  for (Format f : req.formats) {
    switch (f) {
      case Format::kSvo: out.push_back(encode_svo(*r.svo_stream, r.svo, in)); break;
      case Format::kSvdag: out.push_back(encode_svdag(*r.plain, in, req.encode)); break;
      case Format::kUssvdag: out.push_back(encode_ussvdag(*r.sym, in, req.encode)); break;
      case Format::kEsvdag: out.push_back(encode_esvdag(*r.plain, in, req.encode)); break;
      case Format::kSsvdag: out.push_back(encode_ssvdag(*r.sym, in, req.encode)); break;
      case Format::kPointerSvo: out.push_back(encode_pointer_svo(*r.tree, in, req.encode)); break;
    }
  }
  return out;
}

}  // namespace ssv
