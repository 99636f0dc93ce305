#include "vil/session.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "control/vehicle_model.h"
#include "core/check.h"

namespace ecovil::vil {

namespace {

bridge::VehicleKind ToVehicleKind(core::DriverKind k) {
  switch (k) {
    case core::DriverKind::kHuman: return bridge::VehicleKind::kHv;
    case core::DriverKind::kGlosa:
      return bridge::VehicleKind::kHv;  // a human with an advisory
    case core::DriverKind::kAutomated: return bridge::VehicleKind::kAv;
    case core::DriverKind::kConnectedAutomated:
    case core::DriverKind::kConnectedAutomatedQueue:
    case core::DriverKind::kConnectedAutomatedFuel:
      return bridge::VehicleKind::kCav;
  }
  return bridge::VehicleKind::kHv;
}

// Light state -> SAE J2735 MovementPhaseState (protected movement, one lane).
bridge::PhaseState ToPhaseState(core::LightState s) {
  switch (s) {
    case core::LightState::kGreen:
      return bridge::PhaseState::kProtectedMovementAllowed;
    case core::LightState::kAmber:
      return bridge::PhaseState::kProtectedClearance;
    case core::LightState::kRed:
      return bridge::PhaseState::kStopAndRemain;
  }
  return bridge::PhaseState::kUnavailable;
}

bridge::ReferenceMode ToReferenceMode(control::DrivingMode m) {
  switch (m) {
    case control::DrivingMode::kFreeFlow: return bridge::ReferenceMode::kFreeFlow;
    case control::DrivingMode::kCarFollowing: return bridge::ReferenceMode::kCarFollowing;
    case control::DrivingMode::kStopping: return bridge::ReferenceMode::kStopping;
  }
  return bridge::ReferenceMode::kStopping;
}

constexpr double kRoadEndMargin_m = 5.0;

}  // namespace

const char* ToString(EgoControllerMode m) {
  switch (m) {
    case EgoControllerMode::kNone: return "none";
    case EgoControllerMode::kAv: return "av";
    case EgoControllerMode::kCav: return "cav";
    case EgoControllerMode::kCavQueue:
      return "cav-q";
    case EgoControllerMode::kCavFuel:
      return "cav-fuel";
  }
  return "none";
}

EgoControllerMode ParseEgoControllerMode(const std::string& text) {
  if (text == "none") return EgoControllerMode::kNone;
  if (text == "av") return EgoControllerMode::kAv;
  if (text == "cav") return EgoControllerMode::kCav;
  if (text == "cav-q") return EgoControllerMode::kCavQueue;
  if (text == "cav-fuel") return EgoControllerMode::kCavFuel;
  if (text == "hv") {
    throw std::invalid_argument(
        "--ego-controller hv is not supported: SUMO's Wiedemann 99 cannot drive an injected ego. "
        "Use --ego-controller none and let the driver (or ecovil_standin --controller cruise) drive");
  }
  throw std::invalid_argument("--ego-controller must be none, av, cav, cav-q or cav-fuel (got '" +
                              text + "')");
}

bool SessionOptions::IsValid(std::string* why) const {
  if (rate_hz != 10 && rate_hz != 20) {
    return core::Invalid(why, "rate_hz", "must be 10 or 20 (got " + std::to_string(rate_hz) + ")");
  }
  if (!(stopping_decel_mps2 > 0.0)) return core::Invalid(why, "stopping_decel_mps2", "must be > 0");
  if (reference_points < 1 || reference_points > static_cast<int>(bridge::kMaxTrajectoryPoints)) {
    return core::Invalid(why, "reference_points",
                         "must be in 1.." + std::to_string(bridge::kMaxTrajectoryPoints));
  }
  return core::NestedValid(monitor, "monitor", why);
}

void ApplyRate(SessionOptions* o, core::Scenario* sc) {
  core::RequireValid(*o, "session options");
  sc->step_ms = 1000 / o->rate_hz;
  const std::int64_t period_ns = 1'000'000'000LL / o->rate_hz;
  o->monitor.stale_after_ns = 3 * period_ns;  // about three periods, as the DDS deadline
  // The hand-over rule of the writer binding (bridge/writer_guard.h): a new publisher (a restarted
  // car) takes over after one deadline of silence of the old one, here as in the bridge.
  o->monitor.validator.owner_silence_ns = 3 * period_ns;
  if (o->ego_controller == EgoControllerMode::kAv) sc->ego_kind = core::DriverKind::kAutomated;
  if (o->ego_controller == EgoControllerMode::kCav) sc->ego_kind = core::DriverKind::kConnectedAutomated;
  if (o->ego_controller == EgoControllerMode::kCavQueue)
    sc->ego_kind = core::DriverKind::kConnectedAutomatedQueue;
  if (o->ego_controller == EgoControllerMode::kCavFuel)
    sc->ego_kind = core::DriverKind::kConnectedAutomatedFuel;
  core::RequireValid(o->monitor, "session options: monitor");  // with the stale thresholds just set
}

ResolvedSession ResolveSession(const std::string& scenario_file, int rate_hz, EgoControllerMode mode,
                               const std::string& out_dir, std::int64_t extrapolate_ahead_ns) {
  ResolvedSession r;
  r.options.extrapolate_ahead_ns = extrapolate_ahead_ns;
  r.scenario = core::LoadScenario(scenario_file);
  r.options.rate_hz = rate_hz;
  r.options.ego_controller = mode;
  r.options.out_dir = out_dir;
  ApplyRate(&r.options, &r.scenario);
  core::ValidateScenario(r.scenario);
  return r;
}

experiment::CorridorRunSetup CorridorRunSetupFor(const SessionOptions& o) {
  experiment::CorridorRunSetup s;
  s.run_dir = o.out_dir;
  s.write_outputs = o.write_outputs;
  s.clean_run_dir = true;  // also deferred: no earlier run's summary / CSV beside the new recording
  s.plot = o.plot;
  s.command_line = o.command_line;
  s.gui = o.gui;
  s.ego_injected = true;
  s.check_write_every_steps = 0;  // a tick never throws: a failed write surfaces at Finish
  return s;
}

Session::Session(const core::Scenario& scenario, const SessionOptions& options)
    : scenario_(scenario),
      options_(options),
      transform_(TrackTransform::FromScenario(scenario.vil)),
      monitor_(options.monitor),
      lanes_(scenario.RoadLanes()) {
  core::RequireValid(options_, "session options");
  // The corridor run of `ecovil run` (experiment/corridor_run.h): SUMO, the hosted virtual AVs /
  // CAVs, the recorder and the outputs. The ego has no hosted behaviour (it is injected); its
  // controller (if any) runs here with the hosting options of the headless ego, but the lag model,
  // and only produces the reference.
  run_ = std::make_unique<experiment::CorridorRun>(scenario_, CorridorRunSetupFor(options_));
  if (options_.ego_controller != EgoControllerMode::kNone)
    ego_controller_ = run_->MakeEgoController();
  if (ego_controller_)
    run_->CountController({sim::kEgoId, scenario_.ego_kind, ego_controller_.get()});
  spat_in_range_.assign(run_->corridor().spat().size(), false);
  surroundings_.ego_id.Assign(sim::kEgoId);
  reference_.vehicle_id.Assign(sim::kEgoId);
}

Session::~Session() = default;

bool Session::Done() const {
  if (run_->finished()) return true;
  return run_->corridor().now_ms() >=
             scenario_.BeginMs() + core::FromSeconds(scenario_.max_duration_s) ||
         run_->corridor().AllArrived();
}

void Session::Tick(const TickInput& in) {
  const double step_s = core::ToSeconds(scenario_.step_ms);
  const std::int64_t step_ns = static_cast<std::int64_t>(scenario_.step_ms) * 1'000'000;
  const std::int64_t ahead_ns = options_.extrapolate_ahead_ns < 0 ? step_ns : options_.extrapolate_ahead_ns;
  // 1. Validate: on the road after the transform into the network frame.
  ego_tick_ = monitor_.Update(in.samples, in.now_ns, [this](const bridge::EgoState& s) {
    const Pose n = TrackToNetwork({s.x_m, s.y_m, s.heading_deg}, transform_);
    return std::optional<double>(DistanceToRoad(scenario_, n.x_m, n.y_m));
  });
  const sim::VehicleState& ego_now = run_->corridor().ego();
  // 2. Inject the pose extrapolated to the tick's deadline (+ extrapolate_ahead_ns).
  if (ego_now.arrived) {
    ego_action_ = EgoAction::kGone;
  } else if (ego_tick_.health == bridge::EgoHealth::kOk && ego_tick_.has_state) {
    const bridge::EgoState x =
        bridge::ExtrapolateEgo(ego_tick_.newest.state, in.tick_time_ns + ahead_ns, options_.monitor.max_extrapolation_ns);
    injected_ = TrackToNetwork({x.x_m, x.y_m, x.heading_deg}, transform_);
    // Near the end of the road moveToXY would pin the ego to the lane end (SUMO emergency-stops
    // it there); from here on SUMO drives it off the network at the car's speed.
    if (injected_.x_m >= scenario_.RoadEndM() - kRoadEndMargin_m) {
      run_->corridor().CommandEgoSpeed(x.speed_mps);
    } else if (scenario_.imported) {
      run_->corridor().InjectEgoAtRoute(injected_.x_m, x.speed_mps);  // route frame: x = s
    } else if (lanes_ > 1) {
      // Several lanes (frame.h "Lanes"): the car's lateral offset picks the lane; the ego goes onto
      // that lane's centre line in SUMO (moveToXY maps to the closest lane: exactly this one).
      const double w = scenario_.vil.lane_width_m;
      selected_lane_ = LaneAtOffset(LateralOffsetM(injected_.y_m, w), w, lanes_).value_or(0);
      run_->corridor().InjectEgo(injected_.x_m, SumoLaneCentreY(selected_lane_, lanes_),
                                 injected_.heading_deg, x.speed_mps);
    } else {
      run_->corridor().InjectEgo(injected_.x_m, injected_.y_m, injected_.heading_deg, x.speed_mps);
    }
    ego_action_ = EgoAction::kInjected;
    ever_ok_ = true;
  } else if (!ever_ok_) {
    run_->corridor().CommandEgoSpeed(0.0);  // before the first sample the ego waits at its start
    ego_action_ = EgoAction::kWaiting;
  } else {
    // Stale or rejected: keep simulating, the ego brakes as the stopping reference tells the car.
    run_->corridor().CommandEgoSpeed(
        std::max(0.0, ego_now.speed_mps - options_.stopping_decel_mps2 * step_s));
    ego_action_ = EgoAction::kStopping;
  }
  // 3.-4. Hosted behaviours and the step.
  try {
    run_->corridor().Step();
  } catch (const std::exception& e) {
    if (step_errors_++ == 0) first_step_error_ = e.what();
  }
  ++ticks_;
  run_->Observe();
  // 5. Outputs, once per tick.
  BuildOutputs(in);
}

void Session::BuildOutputs(const TickInput& in) {
  const auto& vehicles = run_->corridor().vehicles();
  const sim::VehicleState& ego = run_->corridor().ego();
  const core::SimTimeMs now_ms = run_->corridor().now_ms();
  const std::int64_t stamp_ns = in.tick_time_ns + static_cast<std::int64_t>(scenario_.step_ms) * 1'000'000;
  // Surroundings: vehicles within range of the ego (all present ones while the ego is absent).
  surroundings_.tick = in.tick;
  surroundings_.sim_time_ms = now_ms;
  surroundings_.stamp_ns = stamp_ns;
  surroundings_.ego_lane_index = ego.lane;
  surroundings_.vehicles.clear();
  const double range_m = scenario_.vil.surroundings_range_m;
  for (std::size_t i = 0; i + 1 < vehicles.size(); ++i) {
    const auto& v = vehicles[i];
    if (!v.present) continue;
    if (ego.present && std::abs(v.s_m - ego.s_m) > range_m) continue;
    bridge::SurroundingVehicle sv;
    sv.vehicle_id.Assign(v.id);
    sv.kind = ToVehicleKind(v.kind);
    sv.route_position_m = v.s_m;
    // Bumper to bumper: ahead, its rear to the ego's front; behind, the ego's rear to its front.
    const double d = v.s_m - ego.s_m;
    sv.gap_to_ego_m = !ego.present ? 0.0
                      : d >= 0.0   ? d - scenario_.vehicle_length_m
                                   : d + scenario_.vehicle_length_m;
    sv.speed_mps = v.speed_mps;
    sv.accel_mps2 = v.accel_mps2;
    sv.length_m = scenario_.vehicle_length_m;
    // The generated road runs along +x; an imported route is published through the route frame.
    // Several lanes: in the car's lanes (frame.h "Lanes"), lane k's centre line k widths left of
    // the start pose's.
    Pose p;
    if (scenario_.imported) {
      const double y =
          lanes_ > 1 ? kLaneCentreY_m + v.lane * scenario_.vil.lane_width_m : kLaneCentreY_m;
      p = NetworkToTrack({v.s_m, y, 90.0}, transform_);
    } else {
      const double y =
          lanes_ > 1 ? SumoToCarLateralY(v.y_m, v.lane, lanes_, scenario_.vil.lane_width_m) : v.y_m;
      p = NetworkToTrack({v.x_m, y, 90.0}, transform_);
    }
    sv.x_m = p.x_m;
    sv.y_m = p.y_m;
    sv.heading_deg = p.heading_deg;
    sv.lane_index = v.lane;
    if (!surroundings_.vehicles.push_back(sv)) break;
  }
  // SPaT of the signals ahead within the V2I range; those that left it are disposed.
  spat_.clear();
  spat_left_.clear();
  const auto& signals = run_->corridor().spat();
  for (std::size_t i = 0; i < signals.size() && i < spat_in_range_.size(); ++i) {
    const auto& sp = signals[i];
    const double dist_m = sp.position_m - ego.s_m;
    const bool in_range = ego.present && dist_m > 0.0 && dist_m <= scenario_.v2i_range_m;
    if (!in_range) {
      if (spat_in_range_[i]) spat_left_.push_back(bridge::FixedId(sp.id));
      spat_in_range_[i] = false;
      continue;
    }
    spat_in_range_[i] = true;
    bridge::SignalTiming st;
    st.signal_id.Assign(sp.id);
    st.sim_time_ms = now_ms;
    st.stamp_ns = stamp_ns;
    st.route_position_m = sp.position_m;
    st.distance_from_ego_m = dist_m;
    st.event_state = ToPhaseState(sp.state);
    // J2735 min / max / likely end time, absolute on the sim clock. Fixed time: min = max =
    // likely. Actuated: the earliest and the latest end; likely = min (no prediction).
    st.min_end_time_ms = st.likely_end_time_ms = sp.next_change_ms;
    st.max_end_time_ms = sp.next_change_max_ms;
    st.time_to_change_ms = sp.next_change_ms - now_ms;
    st.cycle_ms = static_cast<std::int32_t>(sp.cycle_ms);
    st.actuated = sp.actuated;
    for (int w = 0; w < sp.num_windows; ++w) {
      if (!st.green_windows.push_back(sp.windows[w])) break;
    }
    spat_.push_back(st);
  }
  // Ego reference: the server's controller on the post-step state, or a stopping reference.
  has_reference_ = false;
  if (!ego_controller_ || !ego.present) return;
  reference_.tick = in.tick;
  reference_.sim_time_ms = now_ms;
  reference_.stamp_ns = stamp_ns;
  reference_.trajectory.clear();
  const double step_s = core::ToSeconds(scenario_.step_ms);
  double command = 0.0;
  // Waiting (no sample accepted yet: no writer bound, the operator's confirmation pending): the car
  // is told to stand, not the controller's plan; a car that rolled off its start pose before its
  // binding could no longer arm (issue 21).
  if (ego_action_ == EgoAction::kStopping || ego_action_ == EgoAction::kWaiting ||
      ego_tick_.health == bridge::EgoHealth::kStale ||
      ego_tick_.health == bridge::EgoHealth::kRejected) {
    command = -options_.stopping_decel_mps2;
    reference_.mode = bridge::ReferenceMode::kStopping;
  } else {
    (void)ego_controller_->CommandAccel(run_->corridor().BehaviourInputFor(ego));
    const auto& out = ego_controller_->last_output();
    command = out.command_mps2;
    reference_.mode = ToReferenceMode(out.mode);
  }
  // The command held through the lag model the ego controller is configured with (CONTROLLERS.md):
  // speed at the next tick, and a short trajectory of reference_points steps.
  std::array<control::VehicleState, bridge::kMaxTrajectoryPoints> predicted;
  const std::span<control::VehicleState> points(
      predicted.data(), static_cast<std::size_t>(options_.reference_points));
  control::PredictHeldCommand({ego.s_m, ego.speed_mps, ego.accel_mps2}, command, step_s,
                              ego_controller_->options().vehicle.lag_time_constant_s, points);
  reference_.accel_mps2 = command;
  reference_.speed_mps = points[0].speed_mps;
  for (std::size_t k = 0; k < points.size(); ++k) {
    (void)reference_.trajectory.push_back({static_cast<std::int32_t>((k + 1) * scenario_.step_ms),
                                           points[k].position_m, points[k].speed_mps,
                                           points[k].accel_mps2});
  }
  has_reference_ = true;
}

TickOutputRecord Session::OutputRecord(std::uint64_t tick) const {
  const auto& e = ego();
  TickOutputRecord out;
  out.tick = tick;
  out.sim_time_ms = run_->corridor().now_ms();
  out.ego_action = static_cast<int>(ego_action_);
  out.ego_health = static_cast<int>(ego_tick_.health);
  out.ego_present = e.present;
  out.ego_s_m = e.s_m;
  out.ego_speed_mps = e.speed_mps;
  out.ego_accel_mps2 = e.accel_mps2;
  out.ref_accel_mps2 = has_reference_ ? reference_.accel_mps2 : 0.0;
  out.ref_speed_mps = has_reference_ ? reference_.speed_mps : 0.0;
  out.surroundings = static_cast<std::uint32_t>(surroundings_.vehicles.size());
  out.spat = static_cast<std::uint32_t>(spat_.size());
  if (lanes_ > 1) {
    out.has_lanes = true;
    out.ego_lane = e.lane;
    for (std::size_t i = 0; i < surroundings_.vehicles.size() && i < out.surrounding_lanes.size();
         ++i)
      out.surrounding_lanes[i] = static_cast<std::uint8_t>(
          std::clamp(surroundings_.vehicles[i].lane_index, 0, kMaxRecordedLane));
  }
  return out;
}

void Session::FillStatus(bridge::SessionStatus* s) const {
  s->ego_id.Assign(sim::kEgoId);
  s->tick = ticks_;
  s->sim_time_ms = run_->corridor().now_ms();
  s->ego_health = ego_tick_.health;
  monitor_.FillFaults(&s->faults);
  // SUMO errors only (the ego's injection, a hosted vehicle's step): a controller's fallback,
  // best-effort or SPaT-exhausted steps are its command sources, counted in summary.json.
  s->faults.hosted_vehicle_errors =
      static_cast<std::uint64_t>(run_->corridor().ego_input_errors()) + step_errors_;
}

experiment::RunResult Session::Finish() { return run_->Finish(); }

}  // namespace ecovil::vil
