#include "vil/latency_stats.h"

#include <algorithm>
#include <cmath>

namespace ecovil::vil {

void LatencyStats::Add(std::int64_t value_ns) {
  const std::int64_t v = std::max<std::int64_t>(0, value_ns);
  ++count_;
  max_ns_ = std::max(max_ns_, v);
  if (v >= range_ns()) {
    ++overflow_;
    return;
  }
  ++bins_[static_cast<std::size_t>(v / bin_ns_)];
}

std::int64_t LatencyStats::Percentile(double q) const {
  if (count_ == 0) return 0;
  const double qq = std::clamp(q, 0.0, 1.0);
  // Rank of the quantile sample, 1-based (nearest-rank definition).
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(qq * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    seen += bins_[i];
    if (seen >= rank) return std::min(max_ns_, static_cast<std::int64_t>(i + 1) * bin_ns_);
  }
  return max_ns_;
}

}  // namespace ecovil::vil
