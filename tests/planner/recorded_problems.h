#pragma once
// Timing problems recorded from closed-loop runs where the solver once went wrong, shared by the
// solver and the no-allocation tests.

#include "planner/timing_problem.h"

namespace ecovil::planner::recorded {

// Synthetic, no traffic, CAV ego, V2I 1200 m, seed 2, t = 180.3 s: the ego 0.68 m before s2's stop
// line, whose green window opens 0.05 s later, the third segment saturated. With the sized first
// step off the saturation alone, the bounded stage crawled for 60 iterations and stopped at
// 12.50 m^2/s^3 (kMaxIterations); the optimum is 8.8327476 m^2/s^3.
inline TimingProblem StopLineCrawl() {
  TimingProblem p;
  p.t0_s = 0x1.689999999999ap+7;
  p.s0_m = 0x1.2ba8fb1e61d68p+9;
  p.v0_mps = 0x1.5abb11b956a8dp+2;
  p.num_signals = 3;
  p.t_final_s = 0x1.f5a2099688265p+7;
  p.fixed_final_speed = true;
  p.final_speed_mps = 0.0;
  p.v_max_mps = 0x1.1cccccccccccdp+4;
  const double position[4] = {0x1.2cp+9, 0x1.c2p+9, 0x1.2cp+10, 0x1.77p+10};
  const double xi_min[4] = {0x1.999999999999ap-5, 0x1.0da9b536a6d4dp+4, 0x1.0da9b536a6d4dp+4,
                            0x1.0da9b536a6d4dp+4};
  const double t_min[3] = {0x1.68b3333333334p+7, 0x1.98p+7, 0x1.bb7403d5d00f5p+7};
  const double t_max[3] = {0x1.6cb3333333334p+7, 0x1.9cp+7, 0x1.bf7403d5d00f5p+7};
  for (int i = 0; i < 4; ++i) {
    p.position_m[i] = position[i];
    p.xi_min_s[i] = xi_min[i];
    p.segment_v_max_mps[i] = p.v_max_mps;
  }
  for (int i = 0; i < 3; ++i) {
    p.t_min_s[i] = t_min[i];
    p.t_max_s[i] = t_max[i];
  }
  return p;
}

}  // namespace ecovil::planner::recorded
