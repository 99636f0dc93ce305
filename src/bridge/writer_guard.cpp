#include "bridge/writer_guard.h"

#include <time.h>

#include <cstring>

#include "bridge/dds.h"

namespace ecovil::bridge {
namespace {

std::int64_t MonoNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

std::string GuidText(const dds_guid_t& g) {
  static const char* const kHex = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < sizeof g.v; ++i) {
    if (i > 0 && i % 4 == 0) s += ':';
    s += kHex[g.v[i] >> 4];
    s += kHex[g.v[i] & 15];
  }
  return s;
}

void OnMatchedCb(dds_entity_t reader, const dds_subscription_matched_status_t status, void* arg) {
  static_cast<WriterGuard*>(arg)->OnMatched(reader, status);
}
void OnRequestedIncompatibleCb(dds_entity_t, const dds_requested_incompatible_qos_status_t status,
                               void* arg) {
  static_cast<WriterGuard*>(arg)->OnIncompatibleQos(status);
}
void OnOfferedIncompatibleCb(dds_entity_t, const dds_offered_incompatible_qos_status_t status,
                             void* arg) {
  static_cast<WriterEvents*>(arg)->OnIncompatibleQos(status);
}

}  // namespace

// Cyclone's receive path: sample = the deserialised candidate, info->publication_handle = its
// writer.
struct WriterGuardFilterAccess {
  static bool Run(const void* sample, const dds_sample_info_t* info, void* arg) {
    auto* g = static_cast<WriterGuard*>(arg);
    const char* key = static_cast<const char*>(sample) + g->key_offset_;
    return g->Admit(key, g->key_capacity_, info != nullptr ? info->publication_handle : 0,
                    MonoNs());
  }
};

namespace {
bool FilterFn(const void* sample, const dds_sample_info_t* info, void* arg) {
  return WriterGuardFilterAccess::Run(sample, info, arg);
}
}  // namespace

WriterGuard::WriterGuard(WriterGuardOptions options, std::size_t key_offset,
                         std::size_t key_capacity)
    : options_(std::move(options)), key_offset_(key_offset), key_capacity_(key_capacity) {
  listener_ = dds_create_listener(this);
  dds_lset_subscription_matched_arg(listener_, &OnMatchedCb, this, false);
  dds_lset_requested_incompatible_qos_arg(listener_, &OnRequestedIncompatibleCb, this, false);
}

WriterGuard::~WriterGuard() { dds_delete_listener(listener_); }

void WriterGuard::InstallFilter(dds_entity_t topic) {
  dds_topic_filter f{};
  f.mode = DDS_TOPIC_FILTER_SAMPLE_SAMPLEINFO_ARG;
  f.f.sample_sampleinfo_arg = &FilterFn;
  f.arg = this;
  CheckDds(dds_set_topic_filter_extended(topic, &f), "dds_set_topic_filter_extended");
}

bool WriterGuard::Admit(const char* key, std::size_t key_capacity, std::uint64_t handle,
                        std::int64_t now_ns) {
  const std::size_t n = strnlen(key, key_capacity);
  if (n != options_.key.size() || std::memcmp(key, options_.key.data(), n) != 0) {
    other_key_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  if (!Verified(handle)) {
    unverified_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::uint64_t bound = bound_.load(std::memory_order_acquire);
  if (bound == handle) {
    bound_last_ns_.store(now_ns, std::memory_order_relaxed);
    admitted_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  // The last writer with an accepted sample reclaims the binding from a newcomer at once.
  if (bound != 0 && handle == trusted_.load(std::memory_order_relaxed) &&
      bound_.compare_exchange_strong(bound, handle, std::memory_order_acq_rel)) {
    bound_last_ns_.store(now_ns, std::memory_order_relaxed);
    hand_overs_.fetch_add(1, std::memory_order_relaxed);
    admitted_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  // Hand-over rule: nobody bound yet, or the bound writer silent for longer than the deadline.
  const bool free = bound == 0 || now_ns - bound_last_ns_.load(std::memory_order_relaxed) >
                                      options_.hand_over_after_ns;
  if (free && bound_.compare_exchange_strong(bound, handle, std::memory_order_acq_rel)) {
    bound_last_ns_.store(now_ns, std::memory_order_relaxed);
    if (bound != 0) hand_overs_.fetch_add(1, std::memory_order_relaxed);
    admitted_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  foreign_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool WriterGuard::Verified(std::uint64_t handle) const {
  if (handle == 0) return false;
  for (const auto& v : verified_) {
    if (v.load(std::memory_order_acquire) == handle) return true;
  }
  return false;
}

bool WriterGuard::Verify(std::uint64_t handle) {
  if (Verified(handle)) return true;
  for (auto& v : verified_) {
    std::uint64_t empty = 0;
    if (v.compare_exchange_strong(empty, handle, std::memory_order_acq_rel)) return true;
  }
  return false;
}

void WriterGuard::Forget(std::uint64_t handle) {
  for (auto& v : verified_) {
    std::uint64_t h = handle;
    (void)v.compare_exchange_strong(h, 0, std::memory_order_acq_rel);
  }
}

void WriterGuard::Event(const std::string& message) const {
  if (options_.on_event) options_.on_event(message);
}

void WriterGuard::OnMatched(dds_entity_t reader, const dds_subscription_matched_status_t& s) {
  matched_.store(s.current_count, std::memory_order_relaxed);
  const std::uint64_t h = s.last_publication_handle;
  if (s.current_count_change < 0) {
    Forget(h);
    return;
  }
  if (s.current_count_change <= 0 || h == 0) return;
  dds_builtintopic_endpoint_t* ep =
      reader > 0 ? dds_get_matched_publication_data(reader, h) : nullptr;
  if (ep == nullptr) return;  // already gone again
  const std::string type = ep->type_name != nullptr ? ep->type_name : "";
  const std::string guid = GuidText(ep->key);
  dds_builtintopic_free_endpoint(ep);
  if (type != options_.type_name) {
    type_mismatch_.fetch_add(1, std::memory_order_relaxed);
    Event(options_.what + ": writer " + guid + " refused: type '" + type + "', expected '" +
          options_.type_name + "' (its samples are dropped)");
    return;
  }
  if (!Verify(h))
    Event(options_.what + ": writer " + guid + " refused: more than 32 writers matched");
}

void WriterGuard::OnIncompatibleQos(const dds_requested_incompatible_qos_status_t& s) {
  incompatible_qos_.store(s.total_count, std::memory_order_relaxed);
  if (s.total_count_change <= 0) return;
  Event(options_.what + ": a writer is NOT matched, incompatible QoS " +
        QosPolicyName(s.last_policy_id) +
        (s.last_policy_id == DDS_DEADLINE_QOS_POLICY_ID
             ? " (it offers no deadline or a longer one than this side requests: check the car's "
               "rate and "
               "deadline against --rate)"
             : "") +
        "; incompatible writers so far: " + std::to_string(s.total_count));
}

WriterGuardCounters WriterGuard::Counters() const {
  WriterGuardCounters c;
  c.other_key = other_key_.load(std::memory_order_relaxed);
  c.foreign_writer = foreign_.load(std::memory_order_relaxed);
  c.unverified_writer = unverified_.load(std::memory_order_relaxed);
  c.admitted = admitted_.load(std::memory_order_relaxed);
  c.hand_overs = hand_overs_.load(std::memory_order_relaxed);
  c.type_mismatch = type_mismatch_.load(std::memory_order_relaxed);
  c.incompatible_qos = incompatible_qos_.load(std::memory_order_relaxed);
  c.matched_writers = matched_.load(std::memory_order_relaxed);
  c.bound_writer = bound_.load(std::memory_order_acquire);
  return c;
}

WriterEvents::WriterEvents(std::string what, BridgeEventFn on_event)
    : what_(std::move(what)), on_event_(std::move(on_event)) {
  listener_ = dds_create_listener(this);
  dds_lset_offered_incompatible_qos_arg(listener_, &OnOfferedIncompatibleCb, this, false);
}

WriterEvents::~WriterEvents() { dds_delete_listener(listener_); }

void WriterEvents::OnIncompatibleQos(const dds_offered_incompatible_qos_status_t& s) {
  incompatible_.store(s.total_count);
  if (s.total_count_change <= 0 || !on_event_) return;
  on_event_(what_ + ": a reader is NOT matched, incompatible QoS " +
            QosPolicyName(s.last_policy_id) +
            "; incompatible readers so far: " + std::to_string(s.total_count));
}

const char* QosPolicyName(std::uint32_t id) {
  switch (id) {
    case DDS_USERDATA_QOS_POLICY_ID:
      return "USER_DATA";
    case DDS_DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case DDS_PRESENTATION_QOS_POLICY_ID:
      return "PRESENTATION";
    case DDS_DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID:
      return "LATENCY_BUDGET";
    case DDS_OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    case DDS_LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case DDS_PARTITION_QOS_POLICY_ID:
      return "PARTITION";
    case DDS_RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID:
      return "DESTINATION_ORDER";
    case DDS_HISTORY_QOS_POLICY_ID:
      return "HISTORY";
    case DDS_RESOURCELIMITS_QOS_POLICY_ID:
      return "RESOURCE_LIMITS";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID:
      return "TYPE_CONSISTENCY";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    default:
      return "OTHER";
  }
}

}  // namespace ecovil::bridge
