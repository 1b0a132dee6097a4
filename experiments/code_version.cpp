#include "experiments/code_version.h"

namespace ssv {

std::string build_code_key(const StageCodeVersions& v) {
  // 12 hex digits (48 bits) of each stage's hash, each behind its stage's letter, so the
  // folder name shows which stage differs. std::string first: GCC 12 warns -Wrestrict on
  // operator+(const char*, string&&) (a false positive, GCC bug 105329).
  return std::string("vx") + v.voxelize.substr(0, 12) + "-r" + v.reduce.substr(0, 12) + "-e" + v.encode.substr(0, 12);
}

}  // namespace ssv
