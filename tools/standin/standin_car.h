#pragma once
// The stand-in car (VIL.md "The stand-in car"): a program that speaks the car's side of the VIL
// topics. It simulates the vehicle model of CONTROLLERS.md (first-order lag, tau = 0.275 s,
// -4.5 m/s^2 .. wide-open-throttle lines) driving a straight track, tracks the server's
// reference (or cruises on its own), and publishes its state at a configurable rate with optional
// latency, jitter, noise and injected faults (dropouts, restarts, NaN samples, position jumps).
// This header is the testable part without DDS; standin_run.h runs it over DDS.

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/messages.h"
#include "control/vehicle_model.h"
#include "core/sim_time.h"

namespace ecovil::standin {

struct Dropout {
  double start_s = 0.0;     // stop publishing from t = start_s (car time since start) ...
  double duration_s = 0.0;  // ... for duration_s
};

struct JumpInjection {
  double at_s = 0.0;      // the first sample at or after at_s ...
  double offset_m = 0.0;  // ... is shifted by offset_m along the track (one sample only)
};

// --lane-schedule T:L: at car time T (s since start) the car moves laterally to lane L.
struct LaneChange {
  double at_s = 0.0;
  int lane = 0;  // 0 = the rightmost lane, up to kMaxLane
};
inline constexpr int kMaxLane = 3;  // road.lanes is 1..4 (issue 20)
inline constexpr double kLaneChangeDuration_s = 3.0;

enum class ControllerKind { kReference, kCruise };

struct StandinOptions {
  int domain_id = -1;  // < 0: Cyclone's default domain (from CYCLONEDDS_URI)
  bool ros2_names = false;  // ROS 2 topic / type names (bridge/ros2_names.h)
  std::string ego_id = "ego";
  std::string security_dir;  // DDS Security identity (tools/vil-security.sh: DIR/car); empty: plain
  // Car NAME of tools/vil-security.sh add-car (issue 21): the ego state goes out in the DDS
  // partition car_NAME (bridge::CarPartition), the only one that car's permissions grant; with
  // --security DIR/cars/NAME it is that car. Empty: the default partition (init's DIR/car).
  std::string car;
  // The server's participant (GUID prefix, 24 hex digits: `ecovil serve` prints it); empty: the
  // first plausible reference writer whose participant also writes status and surroundings.
  std::string server_writer;
  double rate_hz = 10.0;              // ego-state publishing rate
  double deadline_periods = 3.0;      // offered deadline (0 = none), must match the server's
  core::SimTimeMs model_step_ms = 5;  // vehicle-model step and loop period
  double duration_s = 0.0;            // 0: run until SIGINT / SIGTERM
  // Track frame: position s along a straight track from (origin_x_m, origin_y_m) with
  // navigational heading heading_deg (north = 0, clockwise; 90 = +x).
  double initial_position_m = 0.0;
  double initial_speed_mps = 0.0;
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
  double heading_deg = 90.0;
  // Multi-lane roads (issue 20): with a lane schedule the car drives (L + 0.5) * lane_width_m to
  // the left of the track's reference line (the line above), lane L = 0 at start, and moves to
  // each scheduled lane over kLaneChangeDuration_s (LaneSchedule). Empty: no lateral offset (the
  // poses of a one-lane track, byte-identical to before).
  std::vector<LaneChange> lane_schedule;
  double lane_width_m = 3.2;  // 2 .. 6 (the scenario's vil.lane_width_m)
  // Transport and sensor effects.
  double latency_ms = 0.0;        // measurement -> publication
  // > 0: align the sample phase to the server's tick (README "Sample phase"): publish each sample
  // this long before the server's next tick deadline, learnt from the surroundings' stamp
  // (= that deadline). 0: a free-running schedule.
  double phase_lead_ms = 0.0;
  double jitter_ms = 0.0;         // uniform +- on the latency (never below 0)
  double noise_position_m = 0.0;  // standard deviations of Gaussian noise
  double noise_speed_mps = 0.0;
  double noise_accel_mps2 = 0.0;
  std::uint64_t seed = 1;
  // Faults.
  std::vector<Dropout> dropouts;
  std::vector<double>
      restarts_at_s;             // the program "restarts": participant re-created, new publisher id
  double restart_gap_s = 0.5;    // silence during a restart
  std::vector<double> nan_at_s;  // one sample with NaN speed
  std::vector<JumpInjection> jumps;
  // Control.
  ControllerKind controller = ControllerKind::kReference;
  double cruise_speed_mps = 10.0;    // kCruise target
  double speed_gain_1ps = 1.0;       // u = a_ref + k (v_ref - v)
  double reference_timeout_s = 1.0;  // reference older than this: brake
  double lost_reference_decel_mps2 = 2.0;
  control::VehicleModelParams vehicle;
  // Output: one CSV row per published sample (empty: none).
  std::string csv_path;
};

// Throws std::invalid_argument with a message naming the option.
void Validate(const StandinOptions& options);

// "a:b" -> {a, b}; throws std::invalid_argument naming what on malformed text.
Dropout ParseDropout(std::string_view text);
JumpInjection ParseJump(std::string_view text);
// "T1:L1,T2:L2,...": times in s (>= 0, strictly increasing), lanes integers 0..kMaxLane; throws
// std::invalid_argument naming --lane-schedule and the bad entry.
std::vector<LaneChange> ParseLaneSchedule(std::string_view text);

// The car's lateral offset over time (VIL.md track frame: positive to the left of the track's
// reference line, i.e. counter-clockwise from the heading). Before the first change the car is in
// lane 0, or in the first entry's lane when that entry is at t = 0. Each change runs from the
// offset where the car is at its start to (L + 0.5) * width along a quintic smoothstep
// 10u^3 - 15u^4 + 6u^5, u = (t - T) / 3 s (zero lateral speed and acceleration at both ends); a
// change that starts during another one starts from where that one has got to. No allocation
// after construction.
class LaneSchedule {
 public:
  explicit LaneSchedule(const StandinOptions& options);
  [[nodiscard]] bool active() const { return !changes_.empty(); }
  // 0 without a schedule.
  [[nodiscard]] double OffsetM(core::SimTimeMs t_ms) const;
  // (L + 0.5) * width.
  [[nodiscard]] static double LaneOffsetM(int lane, double lane_width_m) {
    return (lane + 0.5) * lane_width_m;
  }

 private:
  struct Change {
    core::SimTimeMs at_ms;
    double from_m;
    double to_m;
  };
  [[nodiscard]] static double Eval(const Change& c, core::SimTimeMs t_ms);
  std::vector<Change> changes_;
};

// One-shot and interval faults on the car's clock (ms since start).
class FaultSchedule {
 public:
  explicit FaultSchedule(const StandinOptions& options);
  // Within a dropout window: nothing is measured or published.
  [[nodiscard]] bool InDropout(core::SimTimeMs t_ms) const;
  // True once per scheduled event, at the first call with t_ms at or after it.
  bool TakeRestart(core::SimTimeMs t_ms);
  bool TakeNan(core::SimTimeMs t_ms);
  // The jump offset due now (0 when none).
  double TakeJump(core::SimTimeMs t_ms);

 private:
  struct Event {
    core::SimTimeMs at_ms;
    double value;
    bool done;
  };
  static bool TakeDue(std::vector<Event>* events, core::SimTimeMs t_ms, double* value);
  std::vector<std::pair<core::SimTimeMs, core::SimTimeMs>> dropouts_ms_;  // [start, end)
  std::vector<Event> restarts_, nans_, jumps_;
};

// Phase alignment (README "Sample phase"): the car-loop time (ns since start, a whole number of
// model steps) of the next measurement so that the sample is published lead_ns before the server's
// tick deadline deadline_wall_ns (the surroundings' stamp, wall clock), the first such time after
// now_loop_ns. std::nullopt, and the schedule is left alone, when the stamp is not within
// max_offset_ns of now_wall_ns (a stamp a day ahead would stall publishing, a zero stamp spin the
// loop): no arithmetic overflows for any int64 input. Constant time. step_ns, period_ns > 0.
struct PhaseClock {
  std::int64_t now_wall_ns = 0;
  std::int64_t now_loop_ns = 0;
  std::int64_t step_ns = 5'000'000;
  std::int64_t period_ns = 100'000'000;
  std::int64_t max_offset_ns = 1'000'000'000;
};
[[nodiscard]] std::optional<std::int64_t> PhaseTarget(std::int64_t deadline_wall_ns,
                                                      std::int64_t lead_ns, const PhaseClock& c);

// u = a_ref + k (v_ref - v): feed-forward of the reference acceleration plus speed feedback.
[[nodiscard]] double TrackingCommand(double ref_accel_mps2, double ref_speed_mps, double speed_mps,
                                     double gain_1ps);

// Vehicle model plus controller, on the car's clock.
class StandinCar {
 public:
  explicit StandinCar(const StandinOptions& options);

  void OnReference(const bridge::EgoReference& ref, core::SimTimeMs t_ms);
  // Advances the model by dt_ms at car time t_ms (start of the step); returns the command applied.
  double Step(core::SimTimeMs t_ms, core::SimTimeMs dt_ms);
  // The current state as an ego-state sample (noise added, ids and stamp filled by the caller);
  // with a lane schedule, at the lateral offset of the last Step's end.
  [[nodiscard]] bridge::EgoState Measure();
  // Pose of a track position in the map frame.
  void TrackToMap(double position_m, double* x_m, double* y_m) const;

  [[nodiscard]] const control::VehicleState& state() const { return model_.state(); }
  [[nodiscard]] std::uint64_t references_received() const { return references_received_; }
  [[nodiscard]] bool reference_timed_out() const { return reference_timed_out_; }
  [[nodiscard]] double reference_speed_mps() const { return ref_speed_mps_; }
  [[nodiscard]] double reference_accel_mps2() const { return ref_accel_mps2_; }
  [[nodiscard]] double lateral_offset_m() const { return lateral_m_; }

 private:
  StandinOptions options_;
  control::VehicleModel model_;
  LaneSchedule lanes_;
  double lateral_m_;  // left of the track's reference line
  // Before the first reference the car holds its initial speed, as if told so at t = 0.
  double ref_accel_mps2_ = 0.0;
  double ref_speed_mps_;
  core::SimTimeMs ref_time_ms_ = 0;
  std::uint64_t references_received_ = 0;
  bool reference_timed_out_ = false;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace ecovil::standin
