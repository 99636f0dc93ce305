#include "reference/random_problems.h"

#include <algorithm>
#include <array>

namespace ecovil::reference {

std::uint64_t ProblemRng::Next() {
  // splitmix64 (Steele, Lea, Flood 2014).
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double ProblemRng::Uniform(double lo, double hi) {
  const double unit = static_cast<double>(Next() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * unit;
}

int ProblemRng::UniformInt(int lo, int hi) {
  if (hi <= lo) return lo;
  const auto span = static_cast<std::uint64_t>(hi - lo + 1);
  return lo + static_cast<int>(Next() % span);
}

planner::TimingProblem GenerateRandomTimingProblem(ProblemRng& rng, const RandomProblemOptions& o) {
  planner::TimingProblem p;
  const int n = std::clamp(rng.UniformInt(o.min_signals, o.max_signals), 0, planner::kMaxSignals);
  p.num_signals = n;
  p.v_max_mps = rng.Uniform(o.v_max_min_mps, o.v_max_max_mps);
  p.t0_s = rng.Uniform(0.0, 100.0);
  p.s0_m = rng.Uniform(0.0, 500.0);
  p.v0_mps = rng.Uniform(0.0, 1.0) * p.v_max_mps;
  p.fixed_final_speed = rng.Uniform(0.0, 1.0) < o.stop_sign_probability;
  p.final_speed_mps = 0.0;

  std::array<double, planner::kMaxPoints> t_nominal_s{};
  double s_m = p.s0_m;
  double t_s = p.t0_s;
  for (int i = 0; i <= n; ++i) {
    double length_m = 0.0;
    if (i < n) {
      length_m = rng.Uniform(o.segment_min_m, o.segment_max_m);
    } else {
      length_m = p.fixed_final_speed ? rng.Uniform(o.stop_segment_min_m, o.stop_segment_max_m)
                                     : o.virtual_point_m;
    }
    s_m += length_m;
    p.position_m[i] = s_m;
    p.xi_min_s[i] = length_m / p.v_max_mps;  // E1
    const double v_nominal_mps =
        rng.Uniform(o.nominal_speed_min_ratio, o.nominal_speed_max_ratio) * p.v_max_mps;
    // A stop at the end needs time to slow down: the 1.5 l / v rule of PLANNER.md §2.
    const double factor = (i == n && p.fixed_final_speed) ? 1.5 : 1.0;
    t_s += factor * length_m / v_nominal_mps;
    t_nominal_s[i] = t_s;
  }
  p.t_final_s = t_nominal_s[n];
  for (int i = 0; i < n; ++i) {
    p.t_min_s[i] = t_nominal_s[i] - rng.Uniform(0.0, o.early_allowance_max_s);
    p.t_max_s[i] = t_nominal_s[i] + rng.Uniform(o.late_allowance_min_s, o.late_allowance_max_s);
  }
  // E3-style tightening, forward then backward (the nominal schedule satisfies both).
  double lo_prev_s = p.t0_s;
  for (int i = 0; i < n; ++i) {
    p.t_min_s[i] = std::max(p.t_min_s[i], lo_prev_s + p.xi_min_s[i]);
    lo_prev_s = p.t_min_s[i];
  }
  double hi_next_s = p.t_final_s;
  for (int i = n - 1; i >= 0; --i) {
    p.t_max_s[i] = std::min(p.t_max_s[i], hi_next_s - p.xi_min_s[i + 1]);
    hi_next_s = p.t_max_s[i];
  }
  return p;
}

planner::TimingProblem RandomTimingProblem(std::uint64_t seed, int index,
                                           const RandomProblemOptions& options) {
  ProblemRng rng(seed * 0x100000001B3ULL +
                 static_cast<std::uint64_t>(index) * 0x9E3779B97F4A7C15ULL + 1);
  return GenerateRandomTimingProblem(rng, options);
}

planner::CarFollowingProblem RandomCarFollowingProblem(std::uint64_t seed, int index) {
  ProblemRng rng(~(seed * 0x100000001B3ULL) +
                 static_cast<std::uint64_t>(index) * 0xD1B54A32D192ED03ULL);
  planner::CarFollowingProblem p;
  p.s0_m = rng.Uniform(0.0, 500.0);
  p.v0_mps = rng.Uniform(0.0, 20.0);
  p.lead_position_m = p.s0_m + rng.Uniform(5.0, 60.0);
  p.lead_speed_mps = rng.Uniform(0.0, 20.0);
  p.lead_accel_mps2 = rng.Uniform(-3.0, 2.0);
  return p;
}

}  // namespace ecovil::reference
