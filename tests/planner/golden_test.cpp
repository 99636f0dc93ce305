// Golden regression artefact of the planner-only case (SCENARIOS.md): from rest at s = 0, t = 0 on
// the synthetic route, four reference tunings. Compares entering times, entering speeds, arrival
// time and cost with tests/planner/golden/plan_regression.csv (fixed precision, tolerances below).
// Re-bless (after an intended change, and say why in the commit):
//   ECOVIL_BLESS=1 build/<dir>/tests/planner/planner_golden_test
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "planner/planner.h"

namespace ecovil::planner {
namespace {

constexpr double kTimeTolS = 1e-3;
constexpr double kSpeedTolMps = 1e-3;
constexpr double kCostRelTol = 1e-5;

const std::string kGolden = std::string(ECOVIL_SOURCE_DIR) + "/tests/planner/golden/plan_regression.csv";

std::vector<std::string> Compute() {
  SignalPreview sp;
  const double pos[4] = {300.0, 600.0, 900.0, 1200.0}, onset[4] = {57.0, 47.0, 73.0, 59.0};
  for (int i = 0; i < 4; ++i) AddSignal(sp, MakePeriodicSpat({pos[i], 90.0, onset[i], 46.0, 5.0}, 0.0));
  const double tunings[4][3] = {{0.9, 5.0, 2.0}, {0.9, 1.0, 2.0}, {0.9, 5.0, 20.0}, {0.7, 5.0, 20.0}};
  std::vector<std::string> rows;
  for (int k = 0; k < 4; ++k) {
    PlannerOptions o;
    o.v2i_range_m = 1500.0;
    o.r_des = tunings[k][0];
    o.dt_des_s = tunings[k][1];
    o.dt_fea_s = tunings[k][2];
    Planner planner(o);
    const PlanResult r = planner.Plan({0.0, 0.0, 0.0}, sp, 1500.0, std::nullopt);
    for (int i = 0; i <= r.selection.num_signals; ++i) {
      char line[200];
      std::snprintf(line, sizeof line, "%d,%d,%.4f,%.4f,%.6f,%s", k, i + 1, r.timing.t_enter_s[i],
                    r.timing.v_enter_mps[i], r.timing.cost, std::string(core::ToString(r.status)).c_str());
      rows.emplace_back(line);
    }
  }
  return rows;
}

TEST(PlannerGolden, RegressionCaseMatchesTheBlessedArtefact) {
  const std::vector<std::string> rows = Compute();
  if (const char* bless = std::getenv("ECOVIL_BLESS"); bless && std::string(bless) == "1") {
    std::ofstream out(kGolden);
    out << "tuning,point,t_enter_s,v_enter_mps,cost_m2ps3,status\n";
    for (const auto& r : rows) out << r << "\n";
    GTEST_SKIP() << "blessed " << kGolden;
  }
  std::ifstream in(kGolden);
  ASSERT_TRUE(in.good()) << "missing " << kGolden << " (bless it: ECOVIL_BLESS=1)";
  std::string line;
  std::getline(in, line);  // header
  size_t n = 0;
  while (std::getline(in, line)) {
    ASSERT_LT(n, rows.size()) << "golden has more rows";
    int k0, i0, k1, i1;
    double t0, v0, c0, t1, v1, c1;
    char s0[32] = {}, s1[32] = {};
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%lf,%lf,%lf,%31s", &k0, &i0, &t0, &v0, &c0, s0), 6) << line;
    ASSERT_EQ(std::sscanf(rows[n].c_str(), "%d,%d,%lf,%lf,%lf,%31s", &k1, &i1, &t1, &v1, &c1, s1), 6);
    EXPECT_EQ(k0, k1);
    EXPECT_EQ(i0, i1);
    EXPECT_NEAR(t1, t0, kTimeTolS) << "tuning " << k0 << " point " << i0;
    EXPECT_NEAR(v1, v0, kSpeedTolMps) << "tuning " << k0 << " point " << i0;
    EXPECT_NEAR(c1, c0, kCostRelTol * std::abs(c0)) << "tuning " << k0;
    EXPECT_STREQ(s1, s0) << "tuning " << k0;
    ++n;
  }
  EXPECT_EQ(n, rows.size());
}

}  // namespace
}  // namespace ecovil::planner
