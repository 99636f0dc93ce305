#include "reference/transcription.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "reference/double_integrator_nlp.h"

namespace ecovil::reference {
namespace {

using detail::DoubleIntegratorNlp;
using detail::kMinIntervalDuration_s;

core::SolveStatus Validate(const TranscriptionProblem& p, const TranscriptionOptions& o) {
  const std::size_t nb = p.time_lo_s.size();
  if (nb < 2 || p.time_hi_s.size() != nb || p.time_guess_s.size() != nb ||
      p.min_duration_s.size() != nb - 1 || p.position_m.size() != nb ||
      p.position_guess_m.size() != nb) {
    return core::SolveStatus::kInvalidInput;
  }
  if (o.intervals_per_segment < 1 || o.intervals_per_segment > 10000 || !(o.tolerance > 0.0) ||
      o.max_iterations < 1) {
    return core::SolveStatus::kInvalidInput;
  }
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!std::all_of(p.time_lo_s.begin(), p.time_lo_s.end(), finite) ||
      !std::all_of(p.time_hi_s.begin(), p.time_hi_s.end(), finite) ||
      !std::all_of(p.time_guess_s.begin(), p.time_guess_s.end(), finite) ||
      !std::all_of(p.position_guess_m.begin(), p.position_guess_m.end(), finite) ||
      !std::all_of(p.min_duration_s.begin(), p.min_duration_s.end(),
                   [](double d) { return d >= 0.0; }) ||
      !std::isfinite(p.position_m[0]) || !std::isfinite(p.v0_mps) ||
      (p.fixed_final_speed && !std::isfinite(p.final_speed_mps)) ||
      (p.terminal_line &&
       (!std::isfinite(p.terminal_speed_coeff_s) || !std::isfinite(p.terminal_rhs_m)))) {
    return core::SolveStatus::kInvalidInput;
  }
  for (double pos : p.position_m) {
    if (std::isinf(pos)) return core::SolveStatus::kInvalidInput;
  }
  if (std::isnan(p.speed_min_mps) || std::isnan(p.speed_max_mps) || std::isnan(p.accel_min_mps2) ||
      std::isnan(p.accel_max_mps2)) {
    return core::SolveStatus::kInvalidInput;
  }
  // Feasibility of the time chain: earliest schedule T_b = max(lo_b, T_{b-1} + d_b) must respect
  // hi_b.
  double earliest = p.time_lo_s[0];
  for (std::size_t b = 0; b < nb; ++b) {
    if (p.time_lo_s[b] > p.time_hi_s[b]) return core::SolveStatus::kInfeasible;
    if (b > 0) {
      earliest = std::max(p.time_lo_s[b],
                          earliest + std::max(p.min_duration_s[b - 1], kMinIntervalDuration_s));
    }
    if (earliest > p.time_hi_s[b]) return core::SolveStatus::kInfeasible;
  }
  const std::size_t nodes = (nb - 1) * static_cast<std::size_t>(o.intervals_per_segment) + 1;
  const bool any_guess =
      !p.node_guess_s_m.empty() || !p.node_guess_v_mps.empty() || !p.node_guess_u_mps2.empty();
  if (any_guess && (p.node_guess_s_m.size() != nodes || p.node_guess_v_mps.size() != nodes ||
                    p.node_guess_u_mps2.size() != nodes)) {
    return core::SolveStatus::kInvalidInput;
  }
  if (!std::isfinite(p.u2_weight) || p.u2_weight < 0.0) return core::SolveStatus::kInvalidInput;
  if (p.speed_min_mps > p.speed_max_mps || p.accel_min_mps2 > p.accel_max_mps2) {
    return core::SolveStatus::kInfeasible;
  }
  return core::SolveStatus::kSolved;
}

}  // namespace

core::SolveStatus StatusFromIpopt(int ipopt_status) {
  switch (static_cast<Ipopt::ApplicationReturnStatus>(ipopt_status)) {
    case Ipopt::Solve_Succeeded:
      return core::SolveStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
      return core::SolveStatus::kMaxIterations;
    case Ipopt::Infeasible_Problem_Detected:
      return core::SolveStatus::kInfeasible;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition:
    case Ipopt::Invalid_Option:
      return core::SolveStatus::kInvalidInput;
    default:
      return core::SolveStatus::kNumericalError;
  }
}

std::string IpoptStatusName(int ipopt_status) {
  switch (static_cast<Ipopt::ApplicationReturnStatus>(ipopt_status)) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown";
}

TranscriptionResult SolveTranscription(const TranscriptionProblem& problem,
                                       const TranscriptionOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  TranscriptionResult result;
  result.status = Validate(problem, options);
  if (result.status != core::SolveStatus::kSolved) {
    result.solve_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto opts = app->Options();
  opts->SetIntegerValue("print_level", 0);
  opts->SetStringValue("sb", "yes");  // no banner
  opts->SetStringValue("linear_solver", "mumps");
  opts->SetStringValue("hessian_approximation", "exact");
  opts->SetNumericValue("tol", options.tolerance);
  opts->SetIntegerValue("max_iter", options.max_iterations);
  opts->SetNumericValue("max_cpu_time", options.max_cpu_time_s);
  opts->SetNumericValue("bound_relax_factor",
                        0.0);  // bounds exactly as stated (default relaxes by 1e-8)

  Ipopt::ApplicationReturnStatus st = app->Initialize("");  // "" = do not read ipopt.opt
  if (st == Ipopt::Solve_Succeeded) {
    Ipopt::SmartPtr<Ipopt::TNLP> nlp =
        new DoubleIntegratorNlp(problem, options.intervals_per_segment, &result);
    const auto opt_start = std::chrono::steady_clock::now();
    st = app->OptimizeTNLP(nlp);
    result.optimize_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - opt_start).count();
    if (Ipopt::IsValid(app->Statistics())) result.iterations = app->Statistics()->IterationCount();
  }
  result.ipopt_status = static_cast<int>(st);
  result.ipopt_status_name = IpoptStatusName(result.ipopt_status);
  result.status = StatusFromIpopt(result.ipopt_status);
  if (core::IsUsable(result.status) && !std::isfinite(result.cost))
    result.status = core::SolveStatus::kNumericalError;
  result.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace ecovil::reference
