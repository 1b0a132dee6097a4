// The SymVox (SSVDAG authors') file reader: the first byte picks svdag / ussvdag /
// ssvdag, the rest is the file. A file that parses is decoded (up to 2^8 a side) and, up
// to 2^6, imported into our structure of the same name (reduction + encoder).
#include <cstdint>
#include <span>

#include "structures/symvox/symvox_format.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const ssv::SymvoxFormat formats[] = {ssv::SymvoxFormat::kSvdag, ssv::SymvoxFormat::kUssvdag,
                                              ssv::SymvoxFormat::kSsvdag};
  const ssv::SymvoxFormat f = formats[data[0] % 3];
  ++data, --size;
  ssv::fuzz::expect_clear_outcome([&] {
    const ssv::SymvoxGraph g = ssv::parse_symvox(std::span<const uint8_t>(data, size), f, "fuzz");
    if (g.header.levels > 8) return;
    ssv::decode_symvox(g, [](std::span<const ssv::Brick>) {});
    if (g.header.levels > 6) return;
    const auto path = ssv::fuzz::temp_file(std::string("fuzz.") + ssv::symvox_name(f), data, size);
    ssv::import_symvox(path, f, {ssv::symvox_native_format(f)});
  });
  return 0;
}
