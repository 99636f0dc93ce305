#pragma once
// Fixed-capacity building blocks of the bridge's messages: an id string and a vector that never
// allocate, so messages can be built and converted inside the real-time tick.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace ecovil::bridge {

// Matches the IDL's kMaxIdLength (idl/vil.idl); checked against the generated type in convert.cpp.
inline constexpr std::size_t kMaxIdLength = 64;

// A string of at most kMaxIdLength characters, stored inline. Longer input is truncated and
// flagged (truncated()), never silently accepted as another id.
class FixedId {
 public:
  FixedId() = default;
  FixedId(std::string_view s) {
    Assign(s);
  }  // NOLINT(google-explicit-constructor): ids read as strings
  FixedId(const char* s) : FixedId(std::string_view(s)) {}  // NOLINT

  void Assign(std::string_view s) {
    truncated_ = s.size() > kMaxIdLength;
    size_ = static_cast<std::uint8_t>(std::min(s.size(), kMaxIdLength));
    std::copy_n(s.data(), size_, chars_.data());
    chars_[size_] = '\0';
  }
  [[nodiscard]] std::string_view view() const { return {chars_.data(), size_}; }
  [[nodiscard]] const char* c_str() const { return chars_.data(); }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] bool truncated() const { return truncated_; }
  friend bool operator==(const FixedId& a, const FixedId& b) { return a.view() == b.view(); }
  friend bool operator==(const FixedId& a, std::string_view b) { return a.view() == b; }

 private:
  std::array<char, kMaxIdLength + 1> chars_{};
  std::uint8_t size_ = 0;
  bool truncated_ = false;
};

// std::array plus a length. push_back on a full vector drops the element and returns false.
template <typename T, std::size_t N>
class FixedVector {
 public:
  static constexpr std::size_t kCapacity = N;

  bool push_back(const T& v) {
    if (size_ >= N) return false;
    items_[size_++] = v;
    return true;
  }
  void clear() { size_ = 0; }
  // Sets the length (clamped to N); elements beyond the old length keep their old values.
  void resize(std::size_t n) { size_ = std::min(n, N); }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] static constexpr std::size_t capacity() { return N; }
  T& operator[](std::size_t i) { return items_[i]; }
  const T& operator[](std::size_t i) const { return items_[i]; }
  T* begin() { return items_.data(); }
  T* end() { return items_.data() + size_; }
  const T* begin() const { return items_.data(); }
  const T* end() const { return items_.data() + size_; }
  [[nodiscard]] std::span<const T> span() const { return {items_.data(), size_}; }
  // Same length and the same elements up to it (stale elements beyond the length do not count).
  friend bool operator==(const FixedVector& a, const FixedVector& b) {
    return a.size_ == b.size_ && std::equal(a.begin(), a.end(), b.begin());
  }

 private:
  std::array<T, N> items_{};
  std::size_t size_ = 0;
};

}  // namespace ecovil::bridge
