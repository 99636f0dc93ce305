#include "standin/standin_car.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "bridge/security.h"
#include "bridge/writer_guard.h"

namespace ecovil::standin {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
bool Finite(double v) { return std::isfinite(v); }

double ParseNumber(std::string_view text, const char* what) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v))
    throw std::invalid_argument(std::string(what) + ": '" + std::string(text) +
                                "' is not a number");
  return v;
}

std::pair<double, double> ParsePair(std::string_view text, const char* what) {
  const auto colon = text.find(':');
  if (colon == std::string_view::npos)
    throw std::invalid_argument(std::string(what) + ": expected A:B, got '" + std::string(text) +
                                "'");
  return {ParseNumber(text.substr(0, colon), what), ParseNumber(text.substr(colon + 1), what)};
}

core::SimTimeMs Ms(double t_s) { return core::FromSeconds(t_s); }

}  // namespace

void Validate(const StandinOptions& o) {
  Require(!o.ego_id.empty() && o.ego_id.size() <= bridge::kMaxIdLength,
          "--ego-id: 1..64 characters");
  if (!o.car.empty()) {
    try {
      (void)bridge::CarPartition(o.car);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--car: ") + e.what());
    }
  }
  bridge::GuidPrefix server{};
  Require(o.server_writer.empty() || bridge::ParseGuidPrefix(o.server_writer, &server),
          "--server-writer: '" + o.server_writer +
              "' is not a GUID prefix (24 hex digits, ':' '.' '-' ignored)");
  Require(Finite(o.rate_hz) && o.rate_hz > 0.0 && o.rate_hz <= 1000.0,
          "--rate-hz must be in (0, 1000]");
  Require(Finite(o.deadline_periods) && o.deadline_periods >= 0.0,
          "--deadline-periods must be >= 0 (0 = none)");
  Require(o.model_step_ms >= 1 && o.model_step_ms <= 100, "--model-step-ms must be in [1, 100]");
  Require(1e3 / o.rate_hz >= static_cast<double>(o.model_step_ms),
          "--rate-hz: the publishing period must be at least --model-step-ms");
  Require(Finite(o.duration_s) && o.duration_s >= 0.0,
          "--duration-s must be >= 0 (0 = until a signal)");
  Require(Finite(o.initial_position_m), "--initial-position-m must be finite");
  Require(Finite(o.initial_speed_mps) && o.initial_speed_mps >= 0.0,
          "--initial-speed-mps must be >= 0");
  Require(Finite(o.origin_x_m) && Finite(o.origin_y_m) && Finite(o.heading_deg),
          "track origin/heading must be finite");
  Require(Finite(o.latency_ms) && o.latency_ms >= 0.0, "--latency-ms must be >= 0");
  Require(Finite(o.phase_lead_ms) && o.phase_lead_ms >= 0.0 && o.phase_lead_ms < 1e3 / o.rate_hz,
          "--phase-lead-ms must be in [0, one period)");
  Require(Finite(o.jitter_ms) && o.jitter_ms >= 0.0, "--jitter-ms must be >= 0");
  Require(Finite(o.noise_position_m) && o.noise_position_m >= 0.0,
          "--noise-position-m must be >= 0");
  Require(Finite(o.noise_speed_mps) && o.noise_speed_mps >= 0.0, "--noise-speed-mps must be >= 0");
  Require(Finite(o.noise_accel_mps2) && o.noise_accel_mps2 >= 0.0,
          "--noise-accel-mps2 must be >= 0");
  for (const Dropout& d : o.dropouts)
    Require(Finite(d.start_s) && d.start_s >= 0.0 && Finite(d.duration_s) && d.duration_s > 0.0,
            "--dropout A:B needs A >= 0 and B > 0");
  for (double t : o.restarts_at_s) Require(Finite(t) && t >= 0.0, "--restart-at-s must be >= 0");
  Require(Finite(o.restart_gap_s) && o.restart_gap_s >= 0.0, "--restart-gap-s must be >= 0");
  for (double t : o.nan_at_s) Require(Finite(t) && t >= 0.0, "--nan-at-s must be >= 0");
  for (const JumpInjection& j : o.jumps)
    Require(Finite(j.at_s) && j.at_s >= 0.0, "--jump-at T:M needs T >= 0");
  Require(Finite(o.lane_width_m) && o.lane_width_m >= 2.0 && o.lane_width_m <= 6.0,
          "--lane-width must be in [2, 6] m");
  for (std::size_t i = 0; i < o.lane_schedule.size(); ++i) {
    const LaneChange& c = o.lane_schedule[i];
    Require(Finite(c.at_s) && c.at_s >= 0.0 && c.at_s <= 1e6,
            "--lane-schedule: times must be in [0, 1e6] s");
    Require(c.lane >= 0 && c.lane <= kMaxLane,
            "--lane-schedule: lanes must be 0.." + std::to_string(kMaxLane));
    Require(i == 0 || c.at_s > o.lane_schedule[i - 1].at_s,
            "--lane-schedule: times must increase strictly");
  }
  Require(Finite(o.cruise_speed_mps) && o.cruise_speed_mps >= 0.0,
          "--cruise-speed-mps must be >= 0");
  Require(Finite(o.speed_gain_1ps) && o.speed_gain_1ps >= 0.0, "--speed-gain-1ps must be >= 0");
  Require(Finite(o.reference_timeout_s) && o.reference_timeout_s > 0.0,
          "--reference-timeout-s must be > 0");
  Require(Finite(o.lost_reference_decel_mps2) && o.lost_reference_decel_mps2 > 0.0,
          "--lost-reference-decel-mps2 must be > 0");
}

Dropout ParseDropout(std::string_view text) {
  const auto [a, b] = ParsePair(text, "--dropout");
  return {a, b};
}

JumpInjection ParseJump(std::string_view text) {
  const auto [a, b] = ParsePair(text, "--jump-at");
  return {a, b};
}

std::vector<LaneChange> ParseLaneSchedule(std::string_view text) {
  std::vector<LaneChange> out;
  if (text.empty())
    throw std::invalid_argument("--lane-schedule: empty (expected T1:L1,T2:L2,...)");
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const std::string_view entry = text.substr(begin, comma - begin);
    const std::string quoted = "'" + std::string(entry) + "'";
    const auto colon = entry.find(':');
    if (colon == std::string_view::npos)
      throw std::invalid_argument("--lane-schedule: entry " + quoted + " is not T:L");
    LaneChange c;
    c.at_s = ParseNumber(entry.substr(0, colon), "--lane-schedule (time)");
    const std::string_view lane = entry.substr(colon + 1);
    const auto [ptr, ec] = std::from_chars(lane.data(), lane.data() + lane.size(), c.lane);
    if (lane.empty() || ec != std::errc() || ptr != lane.data() + lane.size())
      throw std::invalid_argument("--lane-schedule: entry " + quoted +
                                  ": the lane is not an integer");
    if (c.at_s < 0.0 || c.at_s > 1e6)
      throw std::invalid_argument("--lane-schedule: entry " + quoted + ": time outside [0, 1e6] s");
    if (c.lane < 0 || c.lane > kMaxLane)
      throw std::invalid_argument("--lane-schedule: entry " + quoted + ": lane outside 0.." +
                                  std::to_string(kMaxLane));
    if (!out.empty() && c.at_s <= out.back().at_s)
      throw std::invalid_argument("--lane-schedule: entry " + quoted +
                                  ": times must increase strictly");
    out.push_back(c);
    if (out.size() > 256) throw std::invalid_argument("--lane-schedule: more than 256 entries");
    begin = comma + 1;
  }
  return out;
}

// ---- LaneSchedule ------------------------------------------------------------------------------

LaneSchedule::LaneSchedule(const StandinOptions& o) {
  double at_m = LaneOffsetM(0, o.lane_width_m);  // lane 0 before the first change
  for (const LaneChange& c : o.lane_schedule) {
    const core::SimTimeMs at_ms = Ms(c.at_s);
    const double to_m = LaneOffsetM(c.lane, o.lane_width_m);
    if (!changes_.empty()) at_m = Eval(changes_.back(), at_ms);
    // A change at t = 0 is where the car starts.
    changes_.push_back({at_ms, at_ms == 0 ? to_m : at_m, to_m});
  }
}

double LaneSchedule::Eval(const Change& c, core::SimTimeMs t_ms) {
  const double u = std::clamp(core::ToSeconds(t_ms - c.at_ms) / kLaneChangeDuration_s, 0.0, 1.0);
  const double smooth = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  return c.from_m + (c.to_m - c.from_m) * smooth;
}

double LaneSchedule::OffsetM(core::SimTimeMs t_ms) const {
  if (changes_.empty()) return 0.0;
  // The last change started at or before t_ms (before the first one: its start offset).
  const Change* current = &changes_.front();
  for (const Change& c : changes_) {
    if (c.at_ms > t_ms) break;
    current = &c;
  }
  return Eval(*current, t_ms);
}

// ---- PhaseTarget -------------------------------------------------------------------------------

std::optional<std::int64_t> PhaseTarget(std::int64_t deadline_wall_ns, std::int64_t lead_ns,
                                        const PhaseClock& c) {
  // Offset of the deadline from now, refused outside +- max_offset_ns (overflow-safe).
  std::int64_t ahead_ns = 0;
  if (__builtin_sub_overflow(deadline_wall_ns, c.now_wall_ns, &ahead_ns) ||
      ahead_ns > c.max_offset_ns || ahead_ns < -c.max_offset_ns)
    return std::nullopt;
  if (lead_ns < 0 || lead_ns > c.max_offset_ns) return std::nullopt;
  // Everything below is within a few max_offset_ns of now_loop_ns.
  std::int64_t target_ns = c.now_loop_ns + ahead_ns - lead_ns;
  // Down to a model step (floor, also for a negative target): never after the target.
  std::int64_t r = target_ns % c.step_ns;
  if (r < 0) r += c.step_ns;
  target_ns -= r;
  // The first such time after now: whole periods later, in one step (no loop).
  if (target_ns <= c.now_loop_ns)
    target_ns += ((c.now_loop_ns - target_ns) / c.period_ns + 1) * c.period_ns;
  return target_ns;
}

// ---- FaultSchedule -----------------------------------------------------------------------------

FaultSchedule::FaultSchedule(const StandinOptions& o) {
  for (const Dropout& d : o.dropouts)
    dropouts_ms_.emplace_back(Ms(d.start_s), Ms(d.start_s + d.duration_s));
  for (double t : o.restarts_at_s) restarts_.push_back({Ms(t), 0.0, false});
  for (double t : o.nan_at_s) nans_.push_back({Ms(t), 0.0, false});
  for (const JumpInjection& j : o.jumps) jumps_.push_back({Ms(j.at_s), j.offset_m, false});
}

bool FaultSchedule::InDropout(core::SimTimeMs t_ms) const {
  for (const auto& [start, end] : dropouts_ms_)
    if (t_ms >= start && t_ms < end) return true;
  return false;
}

bool FaultSchedule::TakeDue(std::vector<Event>* events, core::SimTimeMs t_ms, double* value) {
  bool due = false;
  for (Event& e : *events) {
    if (e.done || t_ms < e.at_ms) continue;
    e.done = true;
    if (value != nullptr) *value += e.value;
    due = true;
  }
  return due;
}

bool FaultSchedule::TakeRestart(core::SimTimeMs t_ms) { return TakeDue(&restarts_, t_ms, nullptr); }
bool FaultSchedule::TakeNan(core::SimTimeMs t_ms) { return TakeDue(&nans_, t_ms, nullptr); }
double FaultSchedule::TakeJump(core::SimTimeMs t_ms) {
  double offset = 0.0;
  (void)TakeDue(&jumps_, t_ms, &offset);
  return offset;
}

// ---- StandinCar
// ----------------------------------------------------------------------------------

double TrackingCommand(double ref_accel_mps2, double ref_speed_mps, double speed_mps,
                       double gain_1ps) {
  return ref_accel_mps2 + gain_1ps * (ref_speed_mps - speed_mps);
}

StandinCar::StandinCar(const StandinOptions& o)
    : options_(o),
      model_(o.vehicle, control::VehicleState{o.initial_position_m, o.initial_speed_mps, 0.0}),
      lanes_(o),
      lateral_m_(lanes_.OffsetM(0)),
      ref_speed_mps_(o.initial_speed_mps),
      rng_(o.seed) {}

void StandinCar::OnReference(const bridge::EgoReference& ref, core::SimTimeMs t_ms) {
  ref_accel_mps2_ = ref.accel_mps2;
  ref_speed_mps_ = ref.speed_mps;
  ref_time_ms_ = t_ms;
  ++references_received_;
}

double StandinCar::Step(core::SimTimeMs t_ms, core::SimTimeMs dt_ms) {
  const double v = model_.state().speed_mps;
  double u = 0.0;
  if (options_.controller == ControllerKind::kCruise) {
    u = TrackingCommand(0.0, options_.cruise_speed_mps, v, options_.speed_gain_1ps);
    reference_timed_out_ = false;
  } else {
    reference_timed_out_ = core::ToSeconds(t_ms - ref_time_ms_) > options_.reference_timeout_s;
    // A non-finite reference is treated like a missing one: brake.
    const bool usable =
        !reference_timed_out_ && std::isfinite(ref_accel_mps2_) && std::isfinite(ref_speed_mps_);
    u = usable ? TrackingCommand(ref_accel_mps2_, ref_speed_mps_, v, options_.speed_gain_1ps)
               : -options_.lost_reference_decel_mps2;
  }
  if (lanes_.active()) lateral_m_ = lanes_.OffsetM(t_ms + dt_ms);
  return model_.Step(u, dt_ms);  // clamps u to the limits (CONTROLLERS.md)
}

void StandinCar::TrackToMap(double position_m, double* x_m, double* y_m) const {
  // Navigational heading: 0 = north (+y), 90 = east (+x).
  const double h_rad = options_.heading_deg * M_PI / 180.0;
  *x_m = options_.origin_x_m + position_m * std::sin(h_rad);
  *y_m = options_.origin_y_m + position_m * std::cos(h_rad);
}

bridge::EgoState StandinCar::Measure() {
  const control::VehicleState& s = model_.state();
  bridge::EgoState e;
  e.vehicle_id = bridge::FixedId(options_.ego_id);
  const double along_m = s.position_m + options_.noise_position_m * normal_(rng_);
  // Right of the track positive here (the noise's sign is symmetric; the lane offset is to the
  // left).
  const double across_m = options_.noise_position_m * normal_(rng_) - lateral_m_;
  TrackToMap(along_m, &e.x_m, &e.y_m);
  const double h_rad = options_.heading_deg * M_PI / 180.0;
  e.x_m += across_m * std::cos(h_rad);  // lateral noise, perpendicular to the track
  e.y_m -= across_m * std::sin(h_rad);
  e.heading_deg = options_.heading_deg;
  e.speed_mps = std::max(0.0, s.speed_mps + options_.noise_speed_mps * normal_(rng_));
  e.accel_mps2 = s.accel_mps2 + options_.noise_accel_mps2 * normal_(rng_);
  e.has_route_position = true;
  e.route_position_m = along_m;
  return e;
}

}  // namespace ecovil::standin
