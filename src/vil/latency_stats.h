#pragma once
// Fixed-memory latency statistics for the real-time loop: a histogram of kBins bins of bin_ns
// (default 1 us: 0 .. 20 ms; overflow kept as a count and the exact maximum), percentiles by a
// cumulative scan.
// Add() and the percentile queries neither allocate nor throw (the bins live in the object).

#include <array>
#include <cstdint>

namespace ecovil::vil {

class LatencyStats {
 public:
  static constexpr std::size_t kBins = 20'000;
  explicit LatencyStats(std::int64_t bin_ns = 1'000) : bin_ns_(bin_ns < 1 ? 1 : bin_ns) {}
  [[nodiscard]] std::int64_t range_ns() const { return bin_ns_ * static_cast<std::int64_t>(kBins); }

  void Add(std::int64_t value_ns);
  // Upper edge of the bin holding the q-quantile (q in [0, 1]); the maximum when it lies in the
  // overflow; 0 when empty.
  [[nodiscard]] std::int64_t Percentile(double q) const;
  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] std::int64_t max_ns() const { return max_ns_; }
  [[nodiscard]] std::uint64_t overflow() const { return overflow_; }

 private:
  std::int64_t bin_ns_;
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::uint64_t overflow_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace ecovil::vil
