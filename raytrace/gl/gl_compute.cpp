#include "raytrace/gl/gl_compute.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <utility>

#include <glm/gtc/type_ptr.hpp>

namespace ssv::gl {
namespace {

std::string shader_log(GLuint shader) {
  GLint len = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &len);
  std::string log(size_t(std::max(len, 0)), '\0');
  if (len > 0) glGetShaderInfoLog(shader, len, nullptr, log.data());
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log;
}

std::string program_log(GLuint program) {
  GLint len = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &len);
  std::string log(size_t(std::max(len, 0)), '\0');
  if (len > 0) glGetProgramInfoLog(program, len, nullptr, log.data());
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log;
}

std::vector<std::string_view> split_lines(std::string_view s) {
  std::vector<std::string_view> out;
  size_t pos = 0;
  while (pos <= s.size()) {
    size_t end = s.find('\n', pos);
    if (end == std::string_view::npos) end = s.size();
    out.push_back(s.substr(pos, end - pos));
    pos = end + 1;
  }
  return out;
}

// Parses digits at s[i...]; returns the number of digits read (0 when none).
size_t read_int(std::string_view s, size_t i, long& value) {
  size_t j = i;
  value = 0;
  while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j])) && j - i < 9) value = value * 10 + (s[j++] - '0');
  return j - i;
}

// The source line named at the start of one log line, or -1.
int line_of(std::string_view l) {
  size_t i = 0;
  while (i < l.size() && l[i] == ' ') ++i;
  // glslang / AMD: "ERROR: 0:12: ..."
  for (std::string_view tag : {"ERROR:", "error:"}) {
    if (l.substr(i, tag.size()) == tag) {
      i += tag.size();
      while (i < l.size() && l[i] == ' ') ++i;
      long file = 0, line = 0;
      size_t n = read_int(l, i, file);
      if (n == 0 || i + n >= l.size() || l[i + n] != ':') return -1;
      const size_t m = read_int(l, i + n + 1, line);
      return m ? int(line) : -1;
    }
  }
  long file = 0, line = 0;
  const size_t n = read_int(l, i, file);
  if (n == 0 || i + n >= l.size()) return -1;
  i += n;
  if (l[i] == ':') {  // Mesa: "0:12(5): error: ..."
    const size_t m = read_int(l, i + 1, line);
    if (m == 0) return -1;
    return int(line);
  }
  if (l[i] == '(') {  // NVIDIA: "0(12) : error C0000: ..."
    const size_t m = read_int(l, i + 1, line);
    if (m == 0 || i + 1 + m >= l.size() || l[i + 1 + m] != ')') return -1;
    return int(line);
  }
  return -1;
}

bool mentions_error(std::string_view l) {
  std::string s(l);
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s.find("error") != std::string::npos;
}

std::string with_offending_lines(std::string_view source, const std::string& log) {
  const std::vector<int> lines = ComputeProgram::error_lines(log);
  if (lines.empty()) return {};
  const std::vector<std::string_view> src = split_lines(source);
  std::ostringstream s;
  s << "\noffending source lines:";
  for (int n : lines) {
    s << "\n  " << std::setw(5) << n << " | ";
    if (n >= 1 && size_t(n) <= src.size())
      s << src[size_t(n) - 1];
    else
      s << "(beyond the end of the " << src.size() << "-line source)";
  }
  return s.str();
}

const char* type_name(GLenum t) {
  switch (t) {
    case GL_UNSIGNED_INT: return "uint";
    case GL_INT: return "int";
    case GL_FLOAT: return "float";
    case GL_BOOL: return "bool";
    case GL_UNSIGNED_INT_VEC2: return "uvec2";
    case GL_UNSIGNED_INT_VEC3: return "uvec3";
    case GL_UNSIGNED_INT_VEC4: return "uvec4";
    case GL_INT_VEC2: return "ivec2";
    case GL_INT_VEC3: return "ivec3";
    case GL_INT_VEC4: return "ivec4";
    case GL_FLOAT_VEC2: return "vec2";
    case GL_FLOAT_VEC3: return "vec3";
    case GL_FLOAT_VEC4: return "vec4";
    case GL_FLOAT_MAT3: return "mat3";
    case GL_FLOAT_MAT4: return "mat4";
    default: return "another type";
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------
// ComputeProgram

std::vector<int> ComputeProgram::error_lines(std::string_view log) {
  std::vector<int> out;
  for (std::string_view l : split_lines(log)) {
    if (!mentions_error(l)) continue;
    const int n = line_of(l);
    if (n >= 0 && std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  }
  return out;
}

ComputeProgram::ComputeProgram(std::string_view source, std::string name) : name_(std::move(name)) {
  require_current("compiling compute program '" + name_ + "'");
  while (glGetError() != GL_NO_ERROR) {
  }
  const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
  if (shader == 0) throw GpuError("compute program '" + name_ + "': glCreateShader failed");
  const GLchar* text = source.data();
  const GLint len = GLint(source.size());
  glShaderSource(shader, 1, &text, &len);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  std::string log = shader_log(shader);
  if (!ok) {
    glDeleteShader(shader);
    throw GpuError("compute program '" + name_ + "' failed to compile:\n" + log + with_offending_lines(source, log));
  }
  id_ = glCreateProgram();
  glAttachShader(id_, shader);
  glLinkProgram(id_);
  glDetachShader(id_, shader);
  glDeleteShader(shader);
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  const std::string plog = program_log(id_);
  if (!ok) {
    glDeleteProgram(id_);
    id_ = 0;
    throw GpuError("compute program '" + name_ + "' failed to link:\n" + plog + with_offending_lines(source, plog));
  }
  log_ = log;
  if (!plog.empty()) log_ += (log_.empty() ? "" : "\n") + plog;

  GLint size[3] = {0, 0, 0};
  glGetProgramiv(id_, GL_COMPUTE_WORK_GROUP_SIZE, size);
  for (int i = 0; i < 3; ++i) {
    local_size_[size_t(i)] = std::uint32_t(size[i]);
    GLint m = 0;
    glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, GLuint(i), &m);
    max_groups_[size_t(i)] = std::uint32_t(m);
  }
  // Active default-block uniforms (block members have no location).
  GLint count = 0;
  glGetProgramInterfaceiv(id_, GL_UNIFORM, GL_ACTIVE_RESOURCES, &count);
  for (GLint i = 0; i < count; ++i) {
    const GLenum props[] = {GL_LOCATION, GL_TYPE, GL_NAME_LENGTH};
    GLint vals[3] = {-1, 0, 0};
    glGetProgramResourceiv(id_, GL_UNIFORM, GLuint(i), 3, props, 3, nullptr, vals);
    if (vals[0] < 0) continue;
    std::string uname(size_t(std::max(vals[2], 1)), '\0');
    glGetProgramResourceName(id_, GL_UNIFORM, GLuint(i), vals[2], nullptr, uname.data());
    uname.resize(std::strlen(uname.c_str()));
    uniforms_[uname] = Uniform{vals[0], std::uint32_t(vals[1])};
    if (uname.size() > 3 && uname.ends_with("[0]")) uniforms_[uname.substr(0, uname.size() - 3)] = Uniform{vals[0], std::uint32_t(vals[1])};
  }
  check_error("compute program '" + name_ + "'");
}

ComputeProgram::~ComputeProgram() {
  if (id_ && has_current_context()) glDeleteProgram(id_);
}

ComputeProgram::ComputeProgram(ComputeProgram&& o) noexcept
    : id_(std::exchange(o.id_, 0)),
      name_(std::move(o.name_)),
      log_(std::move(o.log_)),
      local_size_(o.local_size_),
      max_groups_(o.max_groups_),
      uniforms_(std::move(o.uniforms_)) {}

ComputeProgram& ComputeProgram::operator=(ComputeProgram&& o) noexcept {
  if (this != &o) {
    if (id_ && has_current_context()) glDeleteProgram(id_);
    id_ = std::exchange(o.id_, 0);
    name_ = std::move(o.name_);
    log_ = std::move(o.log_);
    local_size_ = o.local_size_;
    max_groups_ = o.max_groups_;
    uniforms_ = std::move(o.uniforms_);
  }
  return *this;
}

bool ComputeProgram::has_uniform(std::string_view name) const { return uniforms_.count(std::string(name)) != 0; }

int ComputeProgram::location(std::string_view name, std::uint32_t type, const char* wanted) const {
  require_current("setting uniform '" + std::string(name) + "'");
  const auto it = uniforms_.find(std::string(name));
  if (it == uniforms_.end())
    throw GpuError("compute program '" + name_ + "' has no active uniform '" + std::string(name) + "'");
  const std::uint32_t have = it->second.type;
  // bool uniforms may be set through the int and uint entry points too.
  const bool compatible = have == type || (have == GL_BOOL && (type == GL_INT || type == GL_UNSIGNED_INT));
  if (!compatible)
    throw GpuError("compute program '" + name_ + "': uniform '" + std::string(name) + "' is " + type_name(have) +
                   ", set as " + wanted);
  return it->second.location;
}

void ComputeProgram::set(std::string_view n, std::uint32_t v) {
  glProgramUniform1ui(id_, location(n, GL_UNSIGNED_INT, "uint"), v);
}
void ComputeProgram::set(std::string_view n, std::int32_t v) { glProgramUniform1i(id_, location(n, GL_INT, "int"), v); }
void ComputeProgram::set(std::string_view n, float v) { glProgramUniform1f(id_, location(n, GL_FLOAT, "float"), v); }
void ComputeProgram::set(std::string_view n, bool v) { glProgramUniform1i(id_, location(n, GL_BOOL, "bool"), v ? 1 : 0); }
void ComputeProgram::set(std::string_view n, const glm::uvec2& v) {
  glProgramUniform2uiv(id_, location(n, GL_UNSIGNED_INT_VEC2, "uvec2"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::uvec3& v) {
  glProgramUniform3uiv(id_, location(n, GL_UNSIGNED_INT_VEC3, "uvec3"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::uvec4& v) {
  glProgramUniform4uiv(id_, location(n, GL_UNSIGNED_INT_VEC4, "uvec4"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::ivec2& v) {
  glProgramUniform2iv(id_, location(n, GL_INT_VEC2, "ivec2"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::ivec3& v) {
  glProgramUniform3iv(id_, location(n, GL_INT_VEC3, "ivec3"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::ivec4& v) {
  glProgramUniform4iv(id_, location(n, GL_INT_VEC4, "ivec4"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::vec2& v) {
  glProgramUniform2fv(id_, location(n, GL_FLOAT_VEC2, "vec2"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::vec3& v) {
  glProgramUniform3fv(id_, location(n, GL_FLOAT_VEC3, "vec3"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::vec4& v) {
  glProgramUniform4fv(id_, location(n, GL_FLOAT_VEC4, "vec4"), 1, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::mat3& v) {
  glProgramUniformMatrix3fv(id_, location(n, GL_FLOAT_MAT3, "mat3"), 1, GL_FALSE, glm::value_ptr(v));
}
void ComputeProgram::set(std::string_view n, const glm::mat4& v) {
  glProgramUniformMatrix4fv(id_, location(n, GL_FLOAT_MAT4, "mat4"), 1, GL_FALSE, glm::value_ptr(v));
}

void ComputeProgram::dispatch(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
  require_current("dispatching '" + name_ + "'");
  if (id_ == 0) throw GpuError("dispatch of a moved-from compute program");
  const std::uint32_t g[3] = {x, y, z};
  for (int i = 0; i < 3; ++i)
    if (g[i] > max_groups_[size_t(i)])
      throw GpuError("dispatch of '" + name_ + "': " + std::to_string(g[i]) + " work groups along " + "xyz"[i] +
                     " exceed GL_MAX_COMPUTE_WORK_GROUP_COUNT " + std::to_string(max_groups_[size_t(i)]));
  glUseProgram(id_);
  glDispatchCompute(x, y, z);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
  check_error("dispatch of '" + name_ + "'");
}

// ---------------------------------------------------------------------------------------
// StorageBuffer

std::int64_t max_storage_block_bytes() {
  require_current("GL_MAX_SHADER_STORAGE_BLOCK_SIZE");
  GLint64 v = 0;
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &v);
  return v;
}

void StorageBuffer::check_size(std::size_t bytes) {
  const std::int64_t limit = max_storage_block_bytes();
  if (limit <= 0 || bytes > std::uint64_t(limit))
    throw GpuError("structure of " + std::to_string(bytes) + " bytes exceeds the driver's shader storage block limit of " +
                   std::to_string(limit) + " bytes");
}

StorageBuffer::StorageBuffer(std::size_t words, const std::uint32_t* data) : words_(words) {
  require_current("creating a storage buffer");
  if (words > std::size_t(-1) / 8) throw GpuError("storage buffer of " + std::to_string(words) + " words: too large");
  check_size(words * 4);
  while (glGetError() != GL_NO_ERROR) {
  }
  glCreateBuffers(1, &id_);
  // GL rejects zero-sized storage; an empty buffer still gets one word.
  const std::size_t alloc = std::max<std::size_t>(words * 4, 4);
  const std::uint32_t zero = 0;
  const void* init = words ? static_cast<const void*>(data) : &zero;
  glNamedBufferStorage(id_, GLsizeiptr(alloc), init, GL_DYNAMIC_STORAGE_BIT);
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    glDeleteBuffers(1, &id_);
    id_ = 0;
    throw GpuError("cannot allocate a storage buffer of " + std::to_string(alloc) + " bytes (" +
                   (e == GL_OUT_OF_MEMORY ? std::string("GL_OUT_OF_MEMORY") : "GL error " + std::to_string(e)) + ")");
  }
}

StorageBuffer::StorageBuffer(std::span<const std::uint32_t> words) : StorageBuffer(words.size(), words.data()) {}

StorageBuffer StorageBuffer::zeros(std::size_t words) {
  StorageBuffer b(words, nullptr);  // null data: storage contents undefined; clear it
  b.fill(0);
  return b;
}

StorageBuffer::~StorageBuffer() {
  if (id_ && has_current_context()) glDeleteBuffers(1, &id_);
}

StorageBuffer::StorageBuffer(StorageBuffer&& o) noexcept
    : id_(std::exchange(o.id_, 0)), words_(std::exchange(o.words_, 0)) {}

StorageBuffer& StorageBuffer::operator=(StorageBuffer&& o) noexcept {
  if (this != &o) {
    if (id_ && has_current_context()) glDeleteBuffers(1, &id_);
    id_ = std::exchange(o.id_, 0);
    words_ = std::exchange(o.words_, 0);
  }
  return *this;
}

void StorageBuffer::upload(std::span<const std::uint32_t> words, std::size_t word_offset) {
  require_current("storage buffer upload");
  if (word_offset > words_ || words.size() > words_ - word_offset)
    throw GpuError("storage buffer upload of " + std::to_string(words.size()) + " words at " +
                   std::to_string(word_offset) + " overruns its " + std::to_string(words_) + " words");
  if (words.empty()) return;
  glNamedBufferSubData(id_, GLintptr(word_offset * 4), GLsizeiptr(words.size() * 4), words.data());
  check_error("storage buffer upload");
}

void StorageBuffer::fill(std::uint32_t value) {
  require_current("storage buffer fill");
  glClearNamedBufferData(id_, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &value);
  check_error("storage buffer fill");
}

void StorageBuffer::bind(std::uint32_t binding) const {
  require_current("storage buffer bind");
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, id_);
  check_error("binding a storage buffer at " + std::to_string(binding));
}

std::vector<std::uint32_t> StorageBuffer::read(std::size_t word_offset, std::size_t count) const {
  require_current("storage buffer read");
  if (word_offset > words_) throw GpuError("storage buffer read at word " + std::to_string(word_offset) + " past its end");
  if (count == npos) count = words_ - word_offset;
  if (count > words_ - word_offset)
    throw GpuError("storage buffer read of " + std::to_string(count) + " words at " + std::to_string(word_offset) +
                   " overruns its " + std::to_string(words_) + " words");
  std::vector<std::uint32_t> out(count);
  if (count == 0) return out;
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(id_, GLintptr(word_offset * 4), GLsizeiptr(count * 4), out.data());
  check_error("storage buffer read");
  return out;
}

// ---------------------------------------------------------------------------------------
// TimerQuery

TimerQuery::TimerQuery() {
  require_current("creating a timer query");
  glCreateQueries(GL_TIME_ELAPSED, 1, &ids_[0]);
  glCreateQueries(GL_TIMESTAMP, 2, &ids_[1]);
  check_error("creating a timer query");
}

void TimerQuery::destroy() {
  if (!ids_[0] || !has_current_context()) return;
  if (running_) glEndQuery(GL_TIME_ELAPSED);
  glDeleteQueries(3, ids_.data());
  ids_ = {};
}

TimerQuery::~TimerQuery() { destroy(); }

TimerQuery::TimerQuery(TimerQuery&& o) noexcept
    : ids_(std::exchange(o.ids_, {})),
      running_(std::exchange(o.running_, false)),
      ended_(std::exchange(o.ended_, false)) {}

TimerQuery& TimerQuery::operator=(TimerQuery&& o) noexcept {
  if (this != &o) {
    destroy();
    ids_ = std::exchange(o.ids_, {});
    running_ = std::exchange(o.running_, false);
    ended_ = std::exchange(o.ended_, false);
  }
  return *this;
}

void TimerQuery::begin() {
  require_current("timer query begin");
  if (running_) throw GpuError("timer query begun twice");
  glQueryCounter(ids_[1], GL_TIMESTAMP);
  glBeginQuery(GL_TIME_ELAPSED, ids_[0]);
  check_error("timer query begin (is another GL_TIME_ELAPSED query running?)");
  running_ = true;
  ended_ = false;
}

void TimerQuery::end() {
  require_current("timer query end");
  if (!running_) throw GpuError("timer query ended without begin");
  glEndQuery(GL_TIME_ELAPSED);
  glQueryCounter(ids_[2], GL_TIMESTAMP);
  running_ = false;
  ended_ = true;
  check_error("timer query end");
}

bool TimerQuery::ready() const {
  if (!ended_) return false;
  require_current("timer query");
  for (std::uint32_t id : ids_) {
    GLuint avail = GL_FALSE;
    glGetQueryObjectuiv(id, GL_QUERY_RESULT_AVAILABLE, &avail);
    if (avail != GL_TRUE) return false;
  }
  return true;
}

std::uint64_t TimerQuery::elapsed_ns() const {
  require_current("timer query result");
  if (!ended_) throw GpuError("timer query result requested before end()");
  GLuint64 ns = 0;
  glGetQueryObjectui64v(ids_[0], GL_QUERY_RESULT, &ns);
  check_error("timer query result");
  return ns;
}

std::uint64_t TimerQuery::timestamp_ns() const {
  require_current("timer query result");
  if (!ended_) throw GpuError("timer query result requested before end()");
  GLuint64 t0 = 0, t1 = 0;
  glGetQueryObjectui64v(ids_[1], GL_QUERY_RESULT, &t0);
  glGetQueryObjectui64v(ids_[2], GL_QUERY_RESULT, &t1);
  check_error("timer query result");
  return t1 > t0 ? t1 - t0 : 0;
}

}  // namespace ssv::gl
