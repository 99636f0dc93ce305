#pragma once
// Seeded generator of random feasible free-flow problems (E5 data with E3/E4-consistent bounds),
// shared by the reference tests, `ecovil reference --random` and the reference benchmark.
//
// Construction (feasible by design): a nominal schedule drives each segment at a random speed in
// [nominal_speed_min_ratio, nominal_speed_max_ratio] * v_max (so each nominal duration exceeds
// xi_min = l / v_max); each signal's window [t_min,n, t_max,n] is placed around the nominal
// entering time, then tightened forward/backward as E3 does (t_min,i >= t_min,i-1 + xi_min,i,
// t_max,i <= t_max,i+1 - xi_min,i+1, t_max,N+1 = t_f). The nominal schedule stays inside, so the
// problem is feasible. The end is a stop sign (v_f = 0, fixed) or a virtual point (free) at random.

#include <cstdint>

#include "planner/car_following.h"
#include "planner/timing_problem.h"

namespace ecovil::reference {

struct RandomProblemOptions {
  int min_signals = 1;  // N drawn uniformly in [min_signals, max_signals] (<= planner::kMaxSignals)
  int max_signals = 6;
  double v_max_min_mps = 13.9;  // speed limit drawn in [v_max_min, v_max_max]
  double v_max_max_mps = 22.2;
  double segment_min_m = 150.0;  // signal spacing
  double segment_max_m = 500.0;
  double nominal_speed_min_ratio = 0.45;
  double nominal_speed_max_ratio = 0.9;
  double early_allowance_max_s = 6.0;  // t_min,n = t_nom - U(0, early_allowance_max_s)
  double late_allowance_min_s =
      0.5;  // t_max,n = t_nom + U(late_allowance_min_s, late_allowance_max_s)
  double late_allowance_max_s = 14.0;
  double stop_sign_probability = 0.5;
  double virtual_point_m = 100.0;     // free-end segment length
  double stop_segment_min_m = 100.0;  // stop-sign segment length range
  double stop_segment_max_m = 400.0;
};

// Small deterministic generator (splitmix64), so a seed means the same problem on every platform.
class ProblemRng {
 public:
  explicit ProblemRng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next();
  double Uniform(double lo, double hi);  // [lo, hi)
  int UniformInt(int lo, int hi);        // [lo, hi]

 private:
  std::uint64_t state_;
};

[[nodiscard]] planner::TimingProblem GenerateRandomTimingProblem(
    ProblemRng& rng, const RandomProblemOptions& options = {});

// The problem `index` of the sequence started by `seed` (independent of the problems before it).
[[nodiscard]] planner::TimingProblem RandomTimingProblem(std::uint64_t seed, int index,
                                                         const RandomProblemOptions& options = {});

// A random car-following situation (E10-E13 input): leader 5..60 m ahead, speeds 0..20 m/s,
// leader acceleration -3..2 m/s^2, default horizon, time gap and standstill gap.
[[nodiscard]] planner::CarFollowingProblem RandomCarFollowingProblem(std::uint64_t seed, int index);

}  // namespace ecovil::reference
