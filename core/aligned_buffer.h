#pragma once
// 64-byte aligned, zero-initialised column storage for structure-of-arrays state.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <span>
#include <type_traits>
#include <utility>

namespace shoal {

inline constexpr std::size_t kAlignment = 64;

// While set, every AlignedBuffer made on this thread adds its bytes here: how the registry
// measures what a batch needs when it cannot be allocated, and `shoal bench` a batch's memory.
inline thread_local std::size_t* aligned_bytes_counter = nullptr;

// Counts into `bytes` the AlignedBuffers this thread makes during the guard's lifetime (the
// previous counter, if any, is restored after, also when an exception leaves the scope).
class CountAlignedBytes {
 public:
  explicit CountAlignedBytes(std::size_t& bytes) : previous_(aligned_bytes_counter) {
    aligned_bytes_counter = &bytes;
  }
  ~CountAlignedBytes() { aligned_bytes_counter = previous_; }
  CountAlignedBytes(const CountAlignedBytes&) = delete;
  CountAlignedBytes& operator=(const CountAlignedBytes&) = delete;

 private:
  std::size_t* previous_;
};

// A fixed-size array of trivially copyable T on a cache-line boundary. Move-only; sized once at
// construction so that no step ever allocates. Padding up to a whole cache line is zeroed so that
// vector loads past the last element read defined bytes.
template <class T>
class AlignedBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "SoA columns hold plain data");

 public:
  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t size) : size_(size) {
    if (size == 0) return;
    // A size whose byte count would wrap (e.g. a negative count cast to size_t) cannot exist.
    if (size > (SIZE_MAX - kAlignment) / sizeof(T)) throw std::bad_alloc();
    std::size_t bytes = (size * sizeof(T) + kAlignment - 1) / kAlignment * kAlignment;
    if (aligned_bytes_counter != nullptr) *aligned_bytes_counter += bytes;
    data_ = static_cast<T*>(std::aligned_alloc(kAlignment, bytes));
    if (data_ == nullptr) throw std::bad_alloc();
    std::memset(static_cast<void*>(data_), 0, bytes);
  }
  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;
  AlignedBuffer(AlignedBuffer&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)) {}
  AlignedBuffer& operator=(AlignedBuffer&& other) noexcept {
    if (this != &other) {
      std::free(data_);
      data_ = std::exchange(other.data_, nullptr);
      size_ = std::exchange(other.size_, 0);
    }
    return *this;
  }
  ~AlignedBuffer() { std::free(data_); }

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  std::span<T> span() { return {data_, size_}; }
  std::span<const T> span() const { return {data_, size_}; }
  void fill(const T& value) {
    for (std::size_t i = 0; i < size_; ++i) data_[i] = value;
  }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace shoal
