// The layout headers are one source of truth for C++ and GLSL: check that each one,
// assembled as the shader program will assemble it, compiles as a GLSL 4.50 compute
// shader that calls the whole format interface.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "structures/common/glsl_source.h"
#include "structures/registry.h"

namespace {

namespace fs = std::filesystem;

std::string glslang() {
  for (const char* p : {"/usr/bin/glslangValidator", "/usr/local/bin/glslangValidator"})
    if (fs::exists(p)) return p;
  return {};
}

TEST(LayoutGlsl, EveryTraversableLayoutCompilesAsGlsl450) {
  const std::string tool = glslang();
  ASSERT_FALSE(tool.empty()) << "glslangValidator missing: scripts/setup.sh installs glslang-tools";
  const fs::path tmp = fs::temp_directory_path() / ("ssvdag_glsl_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  for (const ssv::FormatEntry* e : ssv::registered_formats()) {
    if (!e->traversable()) continue;
    const std::string fmt = e->layout_prefix;
    std::string src =
        "#version 450 core\n"
        "layout(local_size_x = 1) in;\n"
        "layout(std430, binding = 0) readonly buffer SsvWords { uint ssv_words[]; };\n"
        "layout(std430, binding = 1) buffer SsvOut { uint ssv_out[]; };\n";
    src += ssv::inline_includes(SSVDAG_SOURCE_DIR, e->layout_header);
    src += "void main() {\n"
           "  uint root = " + fmt + "_root(0u);\n"
           "  uint tag;\n"
           "  uint c = " + fmt + "_child(0u, 0u, root, 3u, tag);\n"
           "  uint lo, hi;\n"
           "  " + fmt + "_leaf(0u, c, lo, hi);\n"
           "  ssv_out[0] = " + fmt + "_child_mask(0u, 0u, root) + " + fmt + "_root_tag(0u) + tag +\n"
           "               " + fmt + "_has_child(0u, 0u, root, 3u) + ssv_brick_voxel(lo, hi, 5u, tag);\n";
    if (e->transforms) src += "  ssv_out[1] = " + fmt + "_compose(tag, 5u) + " + fmt + "_slot(tag, 3u);\n";
    src += "}\n";
    const std::string name = e->name;
    const fs::path f = tmp / (name + ".comp");
    std::ofstream(f) << src;
    const std::string cmd = tool + " -S comp " + f.string() + " > " + (tmp / (name + ".log")).string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    std::ifstream log(tmp / (name + ".log"));
    const std::string text{std::istreambuf_iterator<char>(log), {}};
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << fmt << ":\n" << text;
  }
  fs::remove_all(tmp);
}

}  // namespace
