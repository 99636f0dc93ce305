#pragma once
// Reduced Autonomie "MidSUV" fuel-rate model (CONTROLLERS.md "Fuel"; Khoudari et al., arXiv 2310.06297).
// v [m/s], a [m/s^2], grade [rad] -> fuel rate [g/s]. Pure functions; no allocation.

#include "core/sim_time.h"

namespace ecovil::control {

// Coefficient table of CONTROLLERS.md, defaults = MidSUV.
struct FuelModelParams {
  // idle / floor
  double idle_rate_gps = 0.1637;      // fc_idle
  double floor_rate_gps = 0.1637;     // beta0, applies for v <= v_c
  double cut_speed_mps = 9.16;        // v_c
  double idle_speed_mps = 0.1;        // v below this and |a| below idle_accel_mps2 -> idle
  double idle_accel_mps2 = 0.01;
  // cruise
  double c0 = 0.22498;
  double c1 = 0.021292;
  double c2 = 0.0;
  double c3 = 3.7654e-5;
  // accel
  double p0 = 0.17419;
  double p1 = 0.094617;
  double p2 = 0.00071347;
  double q0 = 0.0;
  double q1 = 0.02884;
  // grade
  double z0 = 2.3211;
  double z1 = 0.74453;
  double z2 = 0.013073;
  // fuel-cut line a0 + a1 v + a2 g + a3 v^2 + a4 v g
  double a0 = -0.26854;
  double a1 = -0.0015267;
  double a2 = -9.4305;
  double a3 = -0.00032843;
  double a4 = -0.0053817;
};

// Which branch of the model produced the rate (for tests and diagnostics).
enum class FuelBranch { kIdle, kFuelCut, kFloor, kPolynomial };

struct FuelRateResult {
  double rate_gps = 0.0;
  FuelBranch branch = FuelBranch::kPolynomial;
};

// Full evaluation with the branch taken.
[[nodiscard]] FuelRateResult EvaluateFuelRate(double speed_mps, double accel_mps2, double grade_rad,
                                        const FuelModelParams& params = {});

// fc(v, a, grade) in g/s, never negative.
[[nodiscard]] inline double FuelRate(double speed_mps, double accel_mps2, double grade_rad = 0.0,
                                     const FuelModelParams& params = {}) {
  return EvaluateFuelRate(speed_mps, accel_mps2, grade_rad, params).rate_gps;
}

// Integrates the fuel rate over simulation steps (rectangle rule on the step's state).
class FuelAccumulator {
 public:
  explicit FuelAccumulator(const FuelModelParams& params = {}) : params_(params) {}

  // Adds the fuel used over one step of length dt_ms at the given state; returns the step's grams.
  double Add(double speed_mps, double accel_mps2, double grade_rad, core::SimTimeMs dt_ms);

  [[nodiscard]] double total_fuel_g() const { return total_fuel_g_; }
  [[nodiscard]] double total_time_s() const { return core::ToSeconds(total_time_ms_); }
  [[nodiscard]] double total_distance_m() const { return total_distance_m_; }
  void Reset() {
    total_fuel_g_ = 0.0;
    total_time_ms_ = 0;
    total_distance_m_ = 0.0;
  }

 private:
  FuelModelParams params_;
  double total_fuel_g_ = 0.0;
  core::SimTimeMs total_time_ms_ = 0;
  double total_distance_m_ = 0.0;
};

}  // namespace ecovil::control
