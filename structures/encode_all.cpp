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
