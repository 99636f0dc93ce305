// The QoS of every VIL topic against VIL.md's table (no DDS traffic: the policies are read back
// from the dds_qos_t objects).

#include "bridge/qos.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ecovil::bridge {
namespace {

struct Policies {
  dds_reliability_kind_t reliability{};
  dds_durability_kind_t durability{};
  dds_history_kind_t history{};
  int32_t depth = 0;
  dds_duration_t deadline_ns = 0;
};

Policies Read(const Qos& q) {
  Policies p;
  dds_duration_t max_blocking = 0;
  EXPECT_TRUE(dds_qget_reliability(q.get(), &p.reliability, &max_blocking));
  EXPECT_TRUE(dds_qget_durability(q.get(), &p.durability));
  EXPECT_TRUE(dds_qget_history(q.get(), &p.history, &p.depth));
  if (!dds_qget_deadline(q.get(), &p.deadline_ns)) p.deadline_ns = DDS_INFINITY;
  return p;
}

TEST(VilQos, EgoStateIsBestEffortKeepLastOneWithADeadlineOfThreePeriods) {
  QosOptions o;
  o.ego_period_ns = 50'000'000;  // 20 Hz
  const Policies w = Read(EgoStateQos(o, /*for_reader=*/false));
  EXPECT_EQ(w.reliability, DDS_RELIABILITY_BEST_EFFORT);
  EXPECT_EQ(w.durability, DDS_DURABILITY_VOLATILE);
  EXPECT_EQ(w.history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(w.depth, 1);
  EXPECT_EQ(w.deadline_ns, 150'000'000);
  const Policies r = Read(EgoStateQos(o, /*for_reader=*/true));
  EXPECT_EQ(r.depth, o.ego_reader_depth);
  EXPECT_EQ(r.deadline_ns, w.deadline_ns) << "offered == requested: always compatible";
}

TEST(VilQos, SurroundingsIsBestEffortKeepLastOne) {
  const Policies p = Read(SurroundingsQos());
  EXPECT_EQ(p.reliability, DDS_RELIABILITY_BEST_EFFORT);
  EXPECT_EQ(p.history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(p.depth, 1);
}

TEST(VilQos, SpatIsReliableTransientLocalKeepLastOne) {
  const Policies p = Read(SpatQos({}));
  EXPECT_EQ(p.reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(p.durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  EXPECT_EQ(p.history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(p.depth, 1);
}

TEST(VilQos, ReferenceIsReliableKeepLastOneAndStatusIsReliable) {
  const Policies r = Read(EgoReferenceQos({}));
  EXPECT_EQ(r.reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(r.durability, DDS_DURABILITY_VOLATILE);
  EXPECT_EQ(r.depth, 1);
  const Policies s = Read(SessionStatusQos({}));
  EXPECT_EQ(s.reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(s.depth, 1);
}

TEST(VilQos, RejectsANonPositivePeriodOrDepth) {
  QosOptions o;
  o.ego_period_ns = 0;
  EXPECT_THROW((void)EgoStateQos(o, false), std::invalid_argument);
  o = {};
  o.ego_reader_depth = 0;
  EXPECT_THROW((void)EgoStateQos(o, true), std::invalid_argument);
  o = {};
  o.ego_deadline_periods = -1.0;
  EXPECT_FALSE(o.IsValid());
}

}  // namespace
}  // namespace ecovil::bridge
