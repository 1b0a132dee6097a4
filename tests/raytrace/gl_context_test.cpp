// The headless GL context and the compute helper. This machine and a fresh Debian 12
// after scripts/setup.sh must have OpenGL 4.5 (llvmpipe at worst): no context is a
// failure, not a skip.
#include "raytrace/gl/gl_context.h"

#include <gtest/gtest.h>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <iostream>
#include <memory>
#include <numeric>
#include <optional>

#include "raytrace/gl/gl_compute.h"

namespace ssv::gl {
namespace {

class GlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    ASSERT_TRUE(GlContext::available(&why)) << "no OpenGL 4.5 context on this machine: " << why;
    ctx_.emplace();
  }
  void TearDown() override { ctx_.reset(); }
  std::optional<GlContext> ctx_;
};

const char* kWriteIds = R"(#version 450 core
layout(local_size_x = 8, local_size_y = 4, local_size_z = 2) in;
layout(std430, binding = 0) writeonly buffer Out { uint out_words[]; };
uniform uint salt;
uniform uvec3 extent;
void main() {
  uvec3 g = gl_GlobalInvocationID;
  uint i = (g.z * extent.y + g.y) * extent.x + g.x;
  out_words[i] = (g.x * 1000003u) ^ (g.y * 7919u) ^ (g.z * 131u) ^ salt;
}
)";

std::uint32_t expected_id_value(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t salt) {
  return (x * 1000003u) ^ (y * 7919u) ^ (z * 131u) ^ salt;
}

TEST_F(GlTest, ContextReportsGl45AndPositiveLimits) {
  const GlContext& c = *ctx_;
  EXPECT_TRUE(c.is_current());
  EXPECT_FALSE(c.vendor().empty());
  EXPECT_FALSE(c.renderer().empty());
  EXPECT_FALSE(c.platform().empty());
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  EXPECT_GE(major * 10 + minor, 45) << c.version();
  GLint profile = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
  const GlLimits& l = c.limits();
  EXPECT_GT(l.max_shader_storage_block_size, 0);
  EXPECT_GT(l.max_texture_buffer_size, 0);
  EXPECT_GT(l.max_compute_work_group_invocations, 0);
  EXPECT_GE(l.max_compute_work_group_invocations, 1024);  // GL 4.3 minimum
  EXPECT_GE(l.max_shader_storage_block_size, std::int64_t(1) << 24);  // GL 4.3 minimum, 16 MiB
  EXPECT_GE(l.max_shader_storage_buffer_bindings, 8);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(l.max_compute_work_group_count[size_t(i)], 65535);
    EXPECT_GT(l.max_compute_work_group_size[size_t(i)], 0);
  }
  EXPECT_EQ(max_storage_block_bytes(), l.max_shader_storage_block_size);
  std::cout << "GL: " << c.vendor() << " | " << c.renderer() << " | " << c.version() << " | GLSL "
            << c.glsl_version() << " | " << c.platform() << (c.software() ? " (software)" : "") << "\n"
            << "created in " << c.creation_seconds() * 1e3 << " ms; MAX_SHADER_STORAGE_BLOCK_SIZE "
            << l.max_shader_storage_block_size << " B, MAX_TEXTURE_BUFFER_SIZE " << l.max_texture_buffer_size
            << " texels, MAX_COMPUTE_WORK_GROUP_INVOCATIONS " << l.max_compute_work_group_invocations << "\n";
}

TEST_F(GlTest, ComputeWritesGlobalInvocationIdsAndBuffersPersist) {
  ComputeProgram prog(kWriteIds, "write_ids");
  EXPECT_EQ(prog.local_size(), (std::array<std::uint32_t, 3>{8, 4, 2}));
  const glm::uvec3 groups(5, 3, 2);
  const glm::uvec3 extent = groups * glm::uvec3(8, 4, 2);
  const std::size_t n = std::size_t(extent.x) * extent.y * extent.z;
  StorageBuffer out = StorageBuffer::zeros(n);
  EXPECT_EQ(out.bytes(), n * 4);
  out.bind(0);
  prog.set("salt", 0xabcd0000u);
  prog.set("extent", extent);
  prog.dispatch(groups.x, groups.y, groups.z);
  const std::vector<std::uint32_t> got = out.read();
  ASSERT_EQ(got.size(), n);
  for (std::uint32_t z = 0; z < extent.z; ++z)
    for (std::uint32_t y = 0; y < extent.y; ++y)
      for (std::uint32_t x = 0; x < extent.x; ++x)
        ASSERT_EQ(got[(z * extent.y + y) * extent.x + x], expected_id_value(x, y, z, 0xabcd0000u))
            << x << "," << y << "," << z;

  // A second program reads the first one's output from the same, still bound, buffer:
  // nothing is uploaded between the dispatches.
  ComputeProgram twice(R"(#version 450 core
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { uint in_words[]; };
layout(std430, binding = 1) writeonly buffer Out2 { uint out2[]; };
uniform uint count;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < count) out2[i] = in_words[i] * 2u + 1u;
}
)",
                       "twice");
  StorageBuffer out2 = StorageBuffer::zeros(n);
  out2.bind(1);
  twice.set("count", std::uint32_t(n));
  twice.dispatch(std::uint32_t((n + 63) / 64));
  const std::vector<std::uint32_t> got2 = out2.read();
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(got2[i], got[i] * 2u + 1u) << i;

  // Reading a sub-range, and a dispatch with a new uniform value on the same buffers.
  EXPECT_EQ(out.read(7, 3), std::vector<std::uint32_t>(got.begin() + 7, got.begin() + 10));
  prog.set("salt", 1u);
  prog.dispatch(groups.x, groups.y, groups.z);
  EXPECT_EQ(out.read(0, 1)[0], expected_id_value(0, 0, 0, 1u));
}

TEST_F(GlTest, UploadAndReadBackRoundTrip) {
  std::vector<std::uint32_t> words(10000);
  std::iota(words.begin(), words.end(), 0x12340000u);
  StorageBuffer b(words);
  EXPECT_EQ(b.words(), words.size());
  EXPECT_EQ(b.read(), words);
  const std::vector<std::uint32_t> patch = {1, 2, 3};
  b.upload(patch, 9997);
  EXPECT_EQ(b.read(9995), (std::vector<std::uint32_t>{words[9995], words[9996], 1, 2, 3}));
  EXPECT_THROW(b.upload(patch, 9998), GpuError);
  EXPECT_THROW(b.read(9999, 2), GpuError);
  b.fill(7);
  EXPECT_EQ(b.read(), std::vector<std::uint32_t>(words.size(), 7u));
  StorageBuffer empty(std::span<const std::uint32_t>{});
  EXPECT_EQ(empty.words(), 0u);
  EXPECT_TRUE(empty.read().empty());
  StorageBuffer moved = std::move(b);
  EXPECT_EQ(moved.read(0, 1)[0], 7u);
}

TEST_F(GlTest, BufferOverTheStorageBlockLimitIsRefused) {
  const std::int64_t limit = ctx_->max_shader_storage_block_size();
  EXPECT_NO_THROW(StorageBuffer::check_size(std::size_t(limit)));
  try {
    StorageBuffer::check_size(std::size_t(limit) + 4);
    FAIL() << "no GpuError";
  } catch (const GpuError& e) {
    EXPECT_EQ(std::string(e.what()), "structure of " + std::to_string(limit + 4) +
                                         " bytes exceeds the driver's shader storage block limit of " +
                                         std::to_string(limit) + " bytes");
  }
  // The constructor refuses before reading the data: the pages are never touched.
  const std::size_t words = std::size_t(limit) / 4 + 1;
  std::unique_ptr<std::uint32_t[]> big(new std::uint32_t[words]);
  EXPECT_THROW(StorageBuffer b(std::span<const std::uint32_t>(big.get(), words)), GpuError);
}

TEST_F(GlTest, SyntaxErrorThrowsWithTheCompileLogAndLine) {
  const std::string src =
      "#version 450 core\n"
      "layout(local_size_x = 1) in;\n"
      "void main() {\n"
      "  uint x = 1u +* ;\n"
      "}\n";
  // The driver's own log, fetched with plain GL, must appear whole in the message.
  const GLuint sh = glCreateShader(GL_COMPUTE_SHADER);
  const char* text = src.c_str();
  glShaderSource(sh, 1, &text, nullptr);
  glCompileShader(sh);
  GLint len = 0;
  glGetShaderiv(sh, GL_INFO_LOG_LENGTH, &len);
  std::string log(size_t(len), '\0');
  glGetShaderInfoLog(sh, len, nullptr, log.data());
  glDeleteShader(sh);
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  ASSERT_FALSE(log.empty());
  try {
    ComputeProgram p(src, "broken");
    FAIL() << "no GpuError";
  } catch (const GpuError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'broken' failed to compile"), std::string::npos) << msg;
    EXPECT_NE(msg.find(log), std::string::npos) << msg;
    EXPECT_NE(msg.find("4 |   uint x = 1u +* ;"), std::string::npos) << msg;
    std::cout << msg << "\n";
  }
}

TEST_F(GlTest, LinkErrorThrows) {
  // Compiles, but a compute program needs main() and a local size.
  try {
    ComputeProgram p("#version 450 core\nvoid helper() {}\n", "no_main");
    FAIL() << "no GpuError";
  } catch (const GpuError& e) {
    EXPECT_NE(std::string(e.what()).find("'no_main' failed to"), std::string::npos) << e.what();
  }
}

TEST_F(GlTest, UniformNameAndTypeAreChecked) {
  ComputeProgram prog(kWriteIds, "write_ids");
  EXPECT_TRUE(prog.has_uniform("salt"));
  EXPECT_FALSE(prog.has_uniform("sallt"));
  EXPECT_THROW(prog.set("sallt", 1u), GpuError);
  EXPECT_THROW(prog.set("salt", 1.0f), GpuError);
  EXPECT_THROW(prog.set("extent", glm::vec3(1)), GpuError);
  EXPECT_NO_THROW(prog.set("extent", glm::uvec3(1)));
  EXPECT_THROW(prog.dispatch(std::uint32_t(ctx_->limits().max_compute_work_group_count[0]) + 1u), GpuError);
}

TEST_F(GlTest, TimerQueryMeasuresADispatch) {
  ComputeProgram prog(kWriteIds, "write_ids");
  const glm::uvec3 groups(64, 64, 1);
  const glm::uvec3 extent = groups * glm::uvec3(8, 4, 2);
  StorageBuffer out = StorageBuffer::zeros(std::size_t(extent.x) * extent.y * extent.z);
  out.bind(0);
  prog.set("salt", 3u);
  prog.set("extent", extent);
  const std::uint64_t ns = gpu_time_ns([&] { prog.dispatch(groups.x, groups.y, groups.z); });
  EXPECT_GT(ns, 0u);
  TimerQuery q;
  EXPECT_FALSE(q.ready());
  EXPECT_THROW(q.elapsed_ns(), GpuError);
  q.begin();
  prog.dispatch(groups.x, groups.y, groups.z);
  q.end();
  EXPECT_GT(q.elapsed_ns(), 0u);
  EXPECT_GT(q.timestamp_ns(), 0u);
  EXPECT_TRUE(q.ready());
  EXPECT_THROW(q.end(), GpuError);
  // Only one GL_TIME_ELAPSED query may run at a time.
  TimerQuery q2;
  q.begin();
  EXPECT_THROW(q2.begin(), GpuError);
  q.end();
  std::cout << "dispatch of " << extent.x * extent.y * extent.z << " invocations: GL_TIME_ELAPSED " << ns
            << " ns; second run GL_TIME_ELAPSED " << q.elapsed_ns() << " ns, GL_TIMESTAMP span " << q.timestamp_ns()
            << " ns\n";
}

TEST(GlNoContext, CallsWithoutACurrentContextThrow) {
  // Before any context exists in this test, and after one is destroyed.
  {
    std::string why;
    ASSERT_TRUE(GlContext::available(&why)) << why;
    GlContext c;
    c.release_current();
    EXPECT_FALSE(c.is_current());
    EXPECT_THROW(StorageBuffer::zeros(4), GpuError);
    c.make_current();
    EXPECT_NO_THROW(StorageBuffer::zeros(4));
  }
  EXPECT_FALSE(has_current_context());
  try {
    ComputeProgram p(kWriteIds);
    FAIL() << "no GpuError";
  } catch (const GpuError& e) {
    EXPECT_NE(std::string(e.what()).find("no OpenGL context is current"), std::string::npos) << e.what();
  }
}

TEST(GlNoContext, TwoContextsOnOneDisplay) {
  // Destroying one context must not terminate the display under the other.
  std::optional<GlContext> a(std::in_place), b(std::in_place);
  a.reset();
  b->make_current();
  std::vector<std::uint32_t> w = {5, 6};
  StorageBuffer buf(w);
  EXPECT_EQ(buf.read(), w);
}

TEST(GlErrorLog, LineNumbersOfEveryDriverFormat) {
  EXPECT_EQ(ComputeProgram::error_lines("0:4(14): error: syntax error, unexpected '*'\n"
                                        "0:7(1): warning: unused\n"
                                        "0:9(2): error: `y' undeclared\n"),
            (std::vector<int>{4, 9}));
  EXPECT_EQ(ComputeProgram::error_lines("0(12) : error C0000: syntax error, unexpected '*'\n"
                                        "0(12) : error C0501: type name expected\n"),
            (std::vector<int>{12}));
  EXPECT_EQ(ComputeProgram::error_lines("ERROR: 0:3: 'x' : undeclared identifier\nERROR: 1 compilation errors."),
            (std::vector<int>{3}));
  EXPECT_TRUE(ComputeProgram::error_lines("error: linking failed\n").empty());
}

}  // namespace
}  // namespace ssv::gl
