#pragma once
// Compute-shader plumbing on the current GL context (gl_context.h): programs with typed
// uniform setters, shader storage buffers of 32-bit words, dispatch, read-back and
// GL_TIME_ELAPSED timing. Every object acts on the context current on the calling thread
// and must be destroyed while that same context is current (with none current, the
// destructor skips the GL delete; the context's own destruction frees the object). Buffers keep their contents across
// dispatches: data is uploaded once and only re-sent by an explicit upload().
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/gl/gl_context.h"

namespace ssv::gl {

class ComputeProgram {
 public:
  // Compiles and links one compute shader. Throws GpuError with the full info log and
  // the offending source lines (numbered as the driver numbers them, from 1) on failure.
  explicit ComputeProgram(std::string_view source, std::string name = "compute");
  ~ComputeProgram();
  ComputeProgram(ComputeProgram&& o) noexcept;
  ComputeProgram& operator=(ComputeProgram&& o) noexcept;
  ComputeProgram(const ComputeProgram&) = delete;
  ComputeProgram& operator=(const ComputeProgram&) = delete;

  std::uint32_t id() const { return id_; }
  const std::string& name() const { return name_; }
  const std::string& info_log() const { return log_; }  // warnings of a successful build
  std::array<std::uint32_t, 3> local_size() const { return local_size_; }

  // Uniform setters (glProgramUniform*: no need to bind the program). They throw
  // GpuError when the program has no active uniform of that name (a typo, or one the
  // compiler removed: test with has_uniform) or when its GLSL type differs.
  bool has_uniform(std::string_view name) const;
  void set(std::string_view name, std::uint32_t v);
  void set(std::string_view name, std::int32_t v);
  void set(std::string_view name, float v);
  void set(std::string_view name, bool v);
  void set(std::string_view name, const glm::uvec2& v);
  void set(std::string_view name, const glm::uvec3& v);
  void set(std::string_view name, const glm::uvec4& v);
  void set(std::string_view name, const glm::ivec2& v);
  void set(std::string_view name, const glm::ivec3& v);
  void set(std::string_view name, const glm::ivec4& v);
  void set(std::string_view name, const glm::vec2& v);
  void set(std::string_view name, const glm::vec3& v);
  void set(std::string_view name, const glm::vec4& v);
  void set(std::string_view name, const glm::mat3& v);
  void set(std::string_view name, const glm::mat4& v);

  // glDispatchCompute(x, y, z) in work groups, then a shader-storage and buffer-update
  // memory barrier, so the next dispatch and read() see the writes. Throws GpuError
  // when a count exceeds GL_MAX_COMPUTE_WORK_GROUP_COUNT or GL reports an error.
  void dispatch(std::uint32_t x, std::uint32_t y = 1, std::uint32_t z = 1) const;

  // Source line numbers named by error lines of a GLSL info log, in order, without
  // repeats. Understands Mesa "0:12(5): error", NVIDIA "0(12) : error" and
  // glslang/AMD "ERROR: 0:12:".
  static std::vector<int> error_lines(std::string_view log);

 private:
  struct Uniform {
    int location;
    std::uint32_t type;  // GLenum
  };
  int location(std::string_view name, std::uint32_t type, const char* type_name) const;

  std::uint32_t id_ = 0;
  std::string name_;
  std::string log_;
  std::array<std::uint32_t, 3> local_size_{};
  std::array<std::uint32_t, 3> max_groups_{};
  std::unordered_map<std::string, Uniform> uniforms_;
};

// The driver's GL_MAX_SHADER_STORAGE_BLOCK_SIZE in bytes, of the current context.
std::int64_t max_storage_block_bytes();

// A shader storage buffer of 32-bit words with immutable size (glNamedBufferStorage,
// GL_DYNAMIC_STORAGE_BIT): its contents persist until upload() or fill().
class StorageBuffer {
 public:
  // Throws GpuError("structure of N bytes exceeds the driver's shader storage block
  // limit of M bytes") when the buffer would be larger than the limit, and GpuError
  // when the allocation fails.
  explicit StorageBuffer(std::span<const std::uint32_t> words);
  static StorageBuffer zeros(std::size_t words);
  ~StorageBuffer();
  StorageBuffer(StorageBuffer&& o) noexcept;
  StorageBuffer& operator=(StorageBuffer&& o) noexcept;
  StorageBuffer(const StorageBuffer&) = delete;
  StorageBuffer& operator=(const StorageBuffer&) = delete;

  // The size check alone, for a caller that splits its data before allocating.
  static void check_size(std::size_t bytes);

  std::uint32_t id() const { return id_; }
  std::size_t words() const { return words_; }
  std::size_t bytes() const { return words_ * 4; }

  void upload(std::span<const std::uint32_t> words, std::size_t word_offset = 0);
  void fill(std::uint32_t value);
  // glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding); stays bound across dispatches.
  void bind(std::uint32_t binding) const;
  // Reads words [word_offset, word_offset + count) back (count npos: to the end).
  std::vector<std::uint32_t> read(std::size_t word_offset = 0, std::size_t count = npos) const;

  static constexpr std::size_t npos = std::size_t(-1);

 private:
  StorageBuffer(std::size_t words, const std::uint32_t* data);
  std::uint32_t id_ = 0;
  std::size_t words_ = 0;
};

// GPU time between begin() and end(), in nanoseconds, measured two ways at once:
// a GL_TIME_ELAPSED query (elapsed_ns) and a pair of GL_TIMESTAMP queries issued by
// glQueryCounter just outside it (timestamp_ns). Both agree on hardware drivers; Mesa
// llvmpipe (22.3) reports about 1 ns of GL_TIME_ELAPSED for compute dispatches, and only
// timestamp_ns measures there. Only one can be running at a time (a GL rule).
class TimerQuery {
 public:
  TimerQuery();
  ~TimerQuery();
  TimerQuery(TimerQuery&& o) noexcept;
  TimerQuery& operator=(TimerQuery&& o) noexcept;
  TimerQuery(const TimerQuery&) = delete;
  TimerQuery& operator=(const TimerQuery&) = delete;

  void begin();
  void end();
  bool ready() const;                  // both results available without waiting
  std::uint64_t elapsed_ns() const;    // GL_TIME_ELAPSED; waits for the result
  std::uint64_t timestamp_ns() const;  // GL_TIMESTAMP end - begin; waits for the result

 private:
  void destroy();
  std::array<std::uint32_t, 3> ids_{};  // time elapsed, timestamp at begin, at end
  bool running_ = false;
  bool ended_ = false;
};

// GL_TIME_ELAPSED of the GL work issued by f(), in nanoseconds (waits for it to
// finish). On llvmpipe use a TimerQuery and its timestamp_ns() instead.
template <class F>
std::uint64_t gpu_time_ns(F&& f) {
  TimerQuery q;
  q.begin();
  f();
  q.end();
  return q.elapsed_ns();
}

}  // namespace ssv::gl
