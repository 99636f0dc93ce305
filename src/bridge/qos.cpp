#include "bridge/qos.h"

#include <cmath>
#include <stdexcept>

#include "core/check.h"

namespace ecovil::bridge {

bool QosOptions::IsValid(std::string* why) const {
  using core::Invalid;
  if (ego_period_ns <= 0) return Invalid(why, "ego_period_ns", "must be > 0");
  if (!(ego_deadline_periods >= 0.0) || !std::isfinite(ego_deadline_periods))
    return Invalid(why, "ego_deadline_periods", "must be finite and >= 0");
  if (ego_reader_depth < 1) return Invalid(why, "ego_reader_depth", "must be >= 1");
  if (reliable_max_blocking_ns < 0) return Invalid(why, "reliable_max_blocking_ns", "must be >= 0");
  return true;
}

std::int64_t EgoDeadlineNs(const QosOptions& o) {
  if (o.ego_deadline_periods == 0.0) return DDS_INFINITY;
  return static_cast<std::int64_t>(
      std::llround(o.ego_deadline_periods * static_cast<double>(o.ego_period_ns)));
}

Qos EgoStateQos(const QosOptions& o, bool for_reader) {
  core::RequireValid(o, "QosOptions");
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, for_reader ? o.ego_reader_depth : 1);
  dds_qset_deadline(q.get(), EgoDeadlineNs(o));
  // The server's reader holds one instance (the ego; the topic filter keeps every other id out)
  // of at most ego_reader_depth samples: its memory is bounded whatever is published.
  if (for_reader) dds_qset_resource_limits(q.get(), o.ego_reader_depth, 1, o.ego_reader_depth);
  return q;
}

Qos SurroundingsQos() {
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  return q;
}

namespace {
Qos ReliableKeepLast1(const QosOptions& o, dds_durability_kind_t durability) {
  core::RequireValid(o, "QosOptions");
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, o.reliable_max_blocking_ns);
  dds_qset_durability(q.get(), durability);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  return q;
}
}  // namespace

Qos SpatQos(const QosOptions& o) { return ReliableKeepLast1(o, DDS_DURABILITY_TRANSIENT_LOCAL); }
Qos EgoReferenceQos(const QosOptions& o) { return ReliableKeepLast1(o, DDS_DURABILITY_VOLATILE); }
Qos EgoReferenceReaderQos(const QosOptions& o) {
  Qos q = ReliableKeepLast1(o, DDS_DURABILITY_VOLATILE);
  dds_qset_resource_limits(q.get(), 1, 1, 1);  // the car's own instance, the newest sample
  return q;
}
Qos SessionStatusQos(const QosOptions& o) {
  return ReliableKeepLast1(o, DDS_DURABILITY_TRANSIENT_LOCAL);
}

}  // namespace ecovil::bridge
