#pragma once
namespace ssv {
// The git revision the binary was built from ("<rev>-dirty" with uncommitted changes).
const char* git_revision();
const char* project_version();
}  // namespace ssv
