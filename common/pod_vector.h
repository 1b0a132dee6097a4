#pragma once
// A growable array of trivially copyable values on malloc/realloc. The builder's graph
// levels grow to gigabytes; std::vector grows by allocating a new block and copying, so
// at each doubling the old and the new copy are both resident. glibc's realloc of a
// large (mmapped) block moves its pages with mremap instead, so growth costs neither a
// copy nor a transient, and untouched capacity is never resident.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <new>
#include <type_traits>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace ssv {

template <class T>
class PodVector {
  static_assert(std::is_trivially_copyable_v<T>, "PodVector holds trivially copyable values only");

 public:
  using value_type = T;
  using iterator = T*;
  using const_iterator = const T*;

  PodVector() = default;
  PodVector(size_t n, const T& v) { assign(n, v); }
  PodVector(std::initializer_list<T> l) { insert(end(), l.begin(), l.end()); }
  PodVector(const PodVector& o) { insert(end(), o.begin(), o.end()); }
  PodVector(PodVector&& o) noexcept : p_(o.p_), n_(o.n_), cap_(o.cap_) { o.p_ = nullptr, o.n_ = o.cap_ = 0; }
  PodVector& operator=(const PodVector& o) {
    if (this != &o) {
      clear();
      insert(end(), o.begin(), o.end());
    }
    return *this;
  }
  PodVector& operator=(PodVector&& o) noexcept {
    std::swap(p_, o.p_), std::swap(n_, o.n_), std::swap(cap_, o.cap_);
    return *this;
  }
  ~PodVector() { std::free(p_); }

  size_t size() const { return n_; }
  size_t capacity() const { return cap_; }
  bool empty() const { return n_ == 0; }
  T* data() { return p_; }
  const T* data() const { return p_; }
  T& operator[](size_t i) { return p_[i]; }
  const T& operator[](size_t i) const { return p_[i]; }
  T& back() { return p_[n_ - 1]; }
  const T& back() const { return p_[n_ - 1]; }
  T* begin() { return p_; }
  T* end() { return p_ + n_; }
  const T* begin() const { return p_; }
  const T* end() const { return p_ + n_; }

  void reserve(size_t n) {
    if (n > cap_) reallocate(n);
  }
  void push_back(const T& v) {
    if (n_ == cap_) reallocate(grown(n_ + 1));
    p_[n_++] = v;
  }
  // Appends [first, last); only appending is supported.
  void insert(const T* pos, const T* first, const T* last) {
    (void)pos;
    const size_t k = size_t(last - first);
    if (n_ + k > cap_) reallocate(grown(n_ + k));
    if (k) std::memcpy(p_ + n_, first, k * sizeof(T));
    n_ += k;
  }
  void resize(size_t n, const T& v = T{}) {
    reserve(n);
    std::fill(p_ + std::min(n, n_), p_ + n, v);
    n_ = n;
  }
  void assign(size_t n, const T& v) {
    n_ = 0;
    resize(n, v);
  }
  void clear() { n_ = 0; }
  void shrink_to_fit() {
    if (cap_ > n_) reallocate(n_);
  }

  friend bool operator==(const PodVector& a, const PodVector& b) {
    return a.n_ == b.n_ && (a.n_ == 0 || std::memcmp(a.p_, b.p_, a.n_ * sizeof(T)) == 0);
  }

 private:
  size_t grown(size_t need) const { return std::max(need, cap_ ? cap_ * 2 : size_t(16)); }
  void reallocate(size_t n) {
    if (n == 0) {
      std::free(p_);
      p_ = nullptr;
      cap_ = 0;
      return;
    }
    void* q = std::realloc(p_, n * sizeof(T));
    if (!q) throw std::bad_alloc();
    p_ = static_cast<T*>(q);
    cap_ = n;
    advise_huge_pages();
  }

  // The hash tables and levels are probed at random: with 4 KiB pages nearly every probe
  // of a multi-GiB array misses the TLB. Where transparent huge pages are "madvise"
  // (Debian's default), large blocks ask for them; a hint only, which the kernel may
  // ignore, and glibc's mremap growth keeps the mapping's flag.
  void advise_huge_pages() {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr size_t kMin = size_t{8} << 20, kHuge = size_t{2} << 20;
    if (cap_ * sizeof(T) < kMin) return;
    const uintptr_t a = (reinterpret_cast<uintptr_t>(p_) + kHuge - 1) & ~(kHuge - 1);
    const uintptr_t b = (reinterpret_cast<uintptr_t>(p_) + cap_ * sizeof(T)) & ~(kHuge - 1);
    if (b > a) madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);
#endif
  }

  T* p_ = nullptr;
  size_t n_ = 0, cap_ = 0;
};

}  // namespace ssv
