#include "bridge/writer_guard.h"

#include <time.h>

#include <cstring>
#include <stdexcept>

#include "bridge/dds.h"

namespace ecovil::bridge {
namespace {

std::int64_t MonoNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

std::string HexGroups(const std::uint8_t* v, std::size_t n) {
  static const char* const kHex = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0 && i % 4 == 0) s += ':';
    s += kHex[v[i] >> 4];
    s += kHex[v[i] & 15];
  }
  return s;
}

std::string GuidText(const dds_guid_t& g) { return HexGroups(g.v, sizeof g.v); }
std::string GuidText(const std::array<std::uint8_t, 16>& g) {
  return HexGroups(g.data(), g.size());
}
std::string GuidTextOf(std::uint64_t hi, std::uint64_t lo) {
  std::array<std::uint8_t, 16> g{};
  std::memcpy(g.data(), &hi, 8);
  std::memcpy(g.data() + 8, &lo, 8);
  return GuidText(g);
}

std::uint64_t PackHi(const GuidPrefix& p) {
  std::uint64_t v = 0;
  std::memcpy(&v, p.data(), 8);
  return v;
}
std::uint64_t PackLo(const GuidPrefix& p) {
  std::uint64_t v = 0;
  std::memcpy(&v, p.data() + 8, 4);
  return v;
}
GuidPrefix UnpackPrefix(std::uint64_t hi, std::uint64_t lo) {
  GuidPrefix p{};
  std::memcpy(p.data(), &hi, 8);
  std::memcpy(p.data() + 8, &lo, 4);
  return p;
}

bool SamePrefix(const std::array<std::uint8_t, 16>& a, const std::array<std::uint8_t, 16>& b) {
  return std::memcmp(a.data(), b.data(), 12) == 0;
}

std::uint64_t Half(const std::array<std::uint8_t, 16>& g, std::size_t at) {
  std::uint64_t v = 0;
  std::memcpy(&v, g.data() + at, 8);
  return v;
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
    return g->Admit(key, g->key_capacity_, info != nullptr ? info->publication_handle : 0, MonoNs(),
                    sample);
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
  if (!options_.pin_guid_prefix.empty()) {
    if (!ParseGuidPrefix(options_.pin_guid_prefix, &pin_))
      throw std::invalid_argument(options_.what + ": writer pin '" + options_.pin_guid_prefix +
                                  "': not a GUID prefix (24 hex digits)");
    has_pin_ = true;
  }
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
                        std::int64_t now_ns, const void* sample) {
  if (!options_.any_key) {
    const std::size_t n = strnlen(key, key_capacity);
    if (n != options_.key.size() || std::memcmp(key, options_.key.data(), n) != 0) {
      other_key_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  }
  const Slot* slot = Find(handle);
  if (slot == nullptr) {
    unverified_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  if (options_.follow != nullptr) return AdmitFollower(*slot, handle, sample);
  std::uint64_t bound = bound_.load(std::memory_order_acquire);
  if (bound == handle) {
    bound_last_ns_.store(now_ns, std::memory_order_relaxed);
    admitted_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  // The last writer with an accepted sample (a writer bound before) reclaims the binding from a
  // newcomer at once.
  if (bound != 0 && handle == trusted_.load(std::memory_order_relaxed) &&
      bound_.compare_exchange_strong(bound, handle, std::memory_order_acq_rel)) {
    Bind(handle, now_ns);
    hand_overs_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  if (bound == 0) {
    // Arming: the first binding only by a sample the rule accepts (the ego: at its start pose).
    if (options_.arm && (sample == nullptr || !options_.arm(sample))) {
      foreign_.fetch_add(1, std::memory_order_relaxed);
      Claim(handle, sample, "not at the start pose (arming rule), nothing bound yet");
      return false;
    }
    GuidPrefix participant{};
    std::memcpy(participant.data(), slot->guid.data(), participant.size());
    if (options_.arm_participant && !options_.arm_participant(participant)) {
      foreign_.fetch_add(1, std::memory_order_relaxed);
      Claim(handle, sample,
            "its participant does not (yet) write the other topics of the server (arming rule), "
            "nothing bound yet");
      return false;
    }
    return AdmitCandidate(*slot, handle, now_ns, sample);
  }
  // Hand-over rule: the bound writer silent for longer than the deadline, and (the ego) the
  // newcomer of the bound writer's participant.
  const bool silent =
      now_ns - bound_last_ns_.load(std::memory_order_relaxed) > options_.hand_over_after_ns;
  std::array<std::uint8_t, 16> bound_guid{};
  const std::uint64_t hi = bound_guid_hi_.load(std::memory_order_relaxed);
  const std::uint64_t lo = bound_guid_lo_.load(std::memory_order_relaxed);
  std::memcpy(bound_guid.data(), &hi, 8);
  std::memcpy(bound_guid.data() + 8, &lo, 8);
  const bool same = SamePrefix(slot->guid, bound_guid);
  if (bound != 0 && silent && (same || !options_.same_participant_only) &&
      bound_.compare_exchange_strong(bound, handle, std::memory_order_acq_rel)) {
    Bind(handle, now_ns);
    hand_overs_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  foreign_.fetch_add(1, std::memory_order_relaxed);
  Claim(handle, sample,
        !silent ? "the bound writer is alive"
        : !same ? "another participant than the bound writer's (no automatic hand-over)"
                : "refused");
  return false;
}

bool WriterGuard::AdmitCandidate(const Slot& slot, std::uint64_t handle, std::int64_t now_ns,
                                 const void* sample) {
  GuidPrefix mine{};
  std::memcpy(mine.data(), slot.guid.data(), mine.size());
  const std::uint64_t generation = release_generation_.load(std::memory_order_acquire);
  std::uint64_t bound = 0;
  auto bind = [&] {
    if (!bound_.compare_exchange_strong(bound, handle, std::memory_order_acq_rel)) return false;
    if (release_generation_.load(std::memory_order_acquire) != generation) {
      // The operator released while this sample was being decided: undo, refuse.
      std::uint64_t mine_bound = handle;
      (void)bound_.compare_exchange_strong(mine_bound, 0, std::memory_order_acq_rel);
      awaiting_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    candidate_.store(0, std::memory_order_relaxed);
    rival_.store(0, std::memory_order_relaxed);
    rival_alarmed_.store(false, std::memory_order_relaxed);
    pending_told_.store(false, std::memory_order_relaxed);
    Bind(handle, now_ns);
    return true;
  };
  auto refuse_bound = [&] {
    foreign_.fetch_add(1, std::memory_order_relaxed);
    Claim(handle, sample, "the bound writer is alive");
    return false;
  };
  // The operator decided: that participant binds at once, every other one is refused.
  if (confirmed_.load(std::memory_order_acquire)) {
    if (mine == UnpackPrefix(confirmed_hi_.load(std::memory_order_relaxed),
                             confirmed_lo_.load(std::memory_order_relaxed)))
      return bind() || refuse_bound();
    foreign_.fetch_add(1, std::memory_order_relaxed);
    Claim(handle, sample, "the operator confirmed another participant, nothing bound yet");
    return false;
  }
  // The candidate: the first participant with a passing sample whose writer still lives.
  std::uint64_t cand = candidate_.load(std::memory_order_acquire);
  GuidPrefix cp{};
  if (cand == 0 || !PrefixOf(cand, &cp)) {
    if (candidate_.compare_exchange_strong(cand, handle, std::memory_order_acq_rel)) {
      // First, or the previous candidate left (its rival, if this is it, is the candidate now).
      candidate_since_ns_.store(now_ns, std::memory_order_relaxed);
      pending_told_.store(false, std::memory_order_relaxed);
      std::uint64_t r = rival_.load(std::memory_order_acquire);
      if (r == handle || (r != 0 && !Verified(r))) {
        (void)rival_.compare_exchange_strong(r, 0, std::memory_order_acq_rel);
        rival_alarmed_.store(false, std::memory_order_relaxed);
      }
      cp = mine;
    } else if (!PrefixOf(cand, &cp)) {  // lost a race to a candidate that is gone again
      awaiting_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  }
  if (cp != mine) {
    // A second participant claims while nothing is bound: neither is bound, one alarm.
    std::uint64_t r = rival_.load(std::memory_order_acquire);
    GuidPrefix rp{};
    if (r == 0 || !PrefixOf(r, &rp)) {
      (void)rival_.compare_exchange_strong(r, handle, std::memory_order_acq_rel);
    } else if (rp != mine) {
      // A third participant while two already claim: refused, an alarm of its own (once per
      // writer), counted as a claimant.
      foreign_.fetch_add(1, std::memory_order_relaxed);
      Claim(handle, sample, "two other participants already claim it, nothing bound");
      return false;
    }
    awaiting_.fetch_add(1, std::memory_order_relaxed);
    if (!rival_alarmed_.exchange(true, std::memory_order_acq_rel)) {
      two_claimants_.fetch_add(1, std::memory_order_relaxed);
      claimants_.fetch_add(1, std::memory_order_relaxed);
      const std::string pose =
          options_.describe && sample != nullptr ? options_.describe(sample) : "";
      Event("ALARM: two participants claim the " + options_.what + ": participant " +
            GuidPrefixText(cp) + " and participant " + GuidPrefixText(mine) + " (writer " +
            GuidText(slot.guid) + (pose.empty() ? "" : ", claimed pose " + pose) +
            "); neither is bound until one of them leaves or the operator confirms one");
    }
    return false;
  }
  // The candidate's participant. A rival that still lives holds it.
  std::uint64_t r = rival_.load(std::memory_order_acquire);
  if (r != 0) {
    GuidPrefix rp{};
    if (PrefixOf(r, &rp) && rp != mine) {
      awaiting_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    if (rival_.compare_exchange_strong(r, 0, std::memory_order_acq_rel)) {
      // The rival left: the claim window starts again.
      candidate_since_ns_.store(now_ns, std::memory_order_relaxed);
      rival_alarmed_.store(false, std::memory_order_relaxed);
      Event(options_.what + ": the second claimant left; participant " + GuidPrefixText(mine) +
            " is the only claimant now");
    }
  }
  if (options_.require_confirmation) {
    awaiting_.fetch_add(1, std::memory_order_relaxed);
    if (!pending_told_.exchange(true, std::memory_order_acq_rel)) {
      const std::string pose =
          options_.describe && sample != nullptr ? options_.describe(sample) : "";
      Event(options_.what + ": participant " + GuidPrefixText(mine) + " (writer " +
            GuidText(slot.guid) + (pose.empty() ? "" : ", claimed pose " + pose) +
            ") awaits the operator's confirmation; not bound");
    }
    return false;
  }
  if (options_.claim_window_ns > 0 &&
      now_ns - candidate_since_ns_.load(std::memory_order_relaxed) <= options_.claim_window_ns) {
    awaiting_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return bind() || refuse_bound();
}

bool WriterGuard::PrefixOf(std::uint64_t handle, GuidPrefix* out) const {
  const Slot* s = Find(handle);
  if (s == nullptr) return false;
  std::memcpy(out->data(), s->guid.data(), out->size());
  return true;
}

bool WriterGuard::Pending(GuidPrefix* participant) const {
  if (bound_.load(std::memory_order_acquire) != 0) return false;
  const std::uint64_t c = candidate_.load(std::memory_order_acquire);
  return c != 0 && PrefixOf(c, participant);
}

bool WriterGuard::Rival(GuidPrefix* participant) const {
  if (bound_.load(std::memory_order_acquire) != 0) return false;
  const std::uint64_t r = rival_.load(std::memory_order_acquire);
  GuidPrefix c{};
  return r != 0 && Pending(&c) && PrefixOf(r, participant) && *participant != c;
}

bool WriterGuard::Confirm(const GuidPrefix& participant) {
  if (!HasWriterOf(participant)) return false;
  confirmed_.store(false, std::memory_order_release);
  confirmed_hi_.store(PackHi(participant), std::memory_order_relaxed);
  confirmed_lo_.store(PackLo(participant), std::memory_order_relaxed);
  confirmed_.store(true, std::memory_order_release);
  confirmations_.fetch_add(1, std::memory_order_relaxed);
  Event(options_.what + ": the operator confirmed participant " + GuidPrefixText(participant) +
        "; its next sample that passes arming binds, other participants are refused");
  return true;
}

void WriterGuard::Release() {
  // First the decisions a receive thread may act on (a binding it decided on them is undone:
  // release_generation_), then the binding. The GUID halves stay: BoundWriterText and
  // BoundParticipant read them only while something is bound, and the next Bind overwrites them.
  release_generation_.fetch_add(1, std::memory_order_acq_rel);
  confirmed_.store(false, std::memory_order_release);
  candidate_.store(0, std::memory_order_relaxed);
  rival_.store(0, std::memory_order_relaxed);
  rival_alarmed_.store(false, std::memory_order_relaxed);
  pending_told_.store(false, std::memory_order_relaxed);
  trusted_.store(0, std::memory_order_relaxed);
  const std::string was = GuidTextOf(bound_guid_hi_.load(std::memory_order_relaxed),
                                     bound_guid_lo_.load(std::memory_order_relaxed));
  const std::uint64_t was_bound = bound_.exchange(0, std::memory_order_acq_rel);
  trusted_.store(0, std::memory_order_relaxed);  // a NoteAccepted of the bound writer in between
  releases_.fetch_add(1, std::memory_order_relaxed);
  operator_releases_.fetch_add(1, std::memory_order_relaxed);
  Event(options_.what + ": released by the operator" +
        (was_bound != 0 ? " (was bound to writer " + was + ")" : " (nothing was bound)") +
        "; the next binding needs the arming rules again" +
        (options_.require_confirmation ? " and the operator's confirmation" : ""));
}

bool WriterGuard::AdmitFollower(const Slot& slot, std::uint64_t handle, const void* sample) {
  GuidPrefix leader{};
  const WriterGuard& f = *options_.follow;
  const bool bound = f.BoundParticipant(&leader);
  // Nothing bound yet (a session whose server writes no reference, e.g. --ego-controller none):
  // a participant that the leader's arming would take, with a writer of the leader's topic.
  GuidPrefix mine{};
  std::memcpy(mine.data(), slot.guid.data(), mine.size());
  if (bound ? mine == leader
            : f.HasWriterOf(mine) &&
                  (!f.options().arm_participant || f.options().arm_participant(mine))) {
    admitted_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  foreign_.fetch_add(1, std::memory_order_relaxed);
  Claim(handle, sample,
        bound ? "not of the server's participant (the bound reference writer's)"
              : "no server bound yet and its participant does not write the server's other topics");
  return false;
}

bool WriterGuard::BoundParticipant(GuidPrefix* out) const {
  if (bound_.load(std::memory_order_acquire) == 0) return false;
  const std::uint64_t hi = bound_guid_hi_.load(std::memory_order_relaxed);
  const std::uint64_t lo = bound_guid_lo_.load(std::memory_order_relaxed);
  if (hi == 0 && lo == 0) return false;  // being bound right now
  std::array<std::uint8_t, 16> g{};
  std::memcpy(g.data(), &hi, 8);
  std::memcpy(g.data() + 8, &lo, 8);
  std::memcpy(out->data(), g.data(), out->size());
  return true;
}

bool WriterGuard::HasWriterOf(const GuidPrefix& participant) const {
  for (const Slot& s : slots_) {
    const std::uint64_t h = s.handle.load(std::memory_order_acquire);
    if (h == 0 || h == kReserved) continue;
    if (std::memcmp(s.guid.data(), participant.data(), participant.size()) == 0) return true;
  }
  return false;
}

void WriterGuard::Bind(std::uint64_t handle, std::int64_t now_ns) {
  bound_last_ns_.store(now_ns, std::memory_order_relaxed);
  if (const Slot* s = Find(handle)) {
    bound_guid_hi_.store(Half(s->guid, 0), std::memory_order_relaxed);
    bound_guid_lo_.store(Half(s->guid, 8), std::memory_order_relaxed);
  }
  admitted_.fetch_add(1, std::memory_order_relaxed);
}

void WriterGuard::Claim(std::uint64_t handle, const void* sample, const char* why) {
  Slot* s = Find(handle);
  if (s == nullptr || s->alarmed.exchange(true, std::memory_order_acq_rel)) return;
  claimants_.fetch_add(1, std::memory_order_relaxed);
  std::string pose = options_.describe && sample != nullptr ? options_.describe(sample) : "";
  Event("ALARM: a writer claims the " + options_.what + ": writer " + GuidText(s->guid) +
        " (participant " + GuidText(s->guid).substr(0, 26) + ")" +
        (pose.empty() ? "" : ", claimed pose " + pose) + "; refused: " + why +
        (bound_.load(std::memory_order_relaxed) != 0 ? "; bound: " + BoundWriterText() : "") +
        " (its further samples are dropped silently, counted as foreign)");
}

std::string WriterGuard::BoundWriterText() const {
  if (bound_.load(std::memory_order_acquire) == 0) return "";
  std::array<std::uint8_t, 16> g{};
  const std::uint64_t hi = bound_guid_hi_.load(std::memory_order_relaxed);
  const std::uint64_t lo = bound_guid_lo_.load(std::memory_order_relaxed);
  if (hi == 0 && lo == 0) return "";  // being bound right now (Bind has not stored the GUID yet)
  std::memcpy(g.data(), &hi, 8);
  std::memcpy(g.data() + 8, &lo, 8);
  return GuidText(g);
}

WriterGuard::Slot* WriterGuard::Find(std::uint64_t handle) {
  if (handle == 0 || handle == kReserved) return nullptr;
  for (Slot& s : slots_) {
    if (s.handle.load(std::memory_order_acquire) == handle) return &s;
  }
  return nullptr;
}

const WriterGuard::Slot* WriterGuard::Find(std::uint64_t handle) const {
  return const_cast<WriterGuard*>(this)->Find(handle);
}

bool WriterGuard::Verify(std::uint64_t handle, const std::array<std::uint8_t, 16>& guid) {
  if (handle == 0 || handle == kReserved) return false;
  if (Verified(handle)) return true;
  for (Slot& s : slots_) {
    std::uint64_t empty = 0;
    if (s.handle.compare_exchange_strong(empty, kReserved, std::memory_order_acq_rel)) {
      s.guid = guid;
      s.alarmed.store(false, std::memory_order_relaxed);
      s.handle.store(handle, std::memory_order_release);
      return true;
    }
  }
  return false;
}

void WriterGuard::Forget(std::uint64_t handle) {
  for (Slot& s : slots_) {
    std::uint64_t h = handle;
    (void)s.handle.compare_exchange_strong(h, 0, std::memory_order_acq_rel);
  }
  std::uint64_t bound = handle;
  if (options_.release_when_gone &&
      bound_.compare_exchange_strong(bound, 0, std::memory_order_acq_rel)) {
    const std::string was = GuidTextOf(bound_guid_hi_.load(std::memory_order_relaxed),
                                       bound_guid_lo_.load(std::memory_order_relaxed));
    bound_guid_hi_.store(0, std::memory_order_relaxed);
    bound_guid_lo_.store(0, std::memory_order_relaxed);
    releases_.fetch_add(1, std::memory_order_relaxed);
    Event(options_.what + ": the bound writer " + was +
          " left; released (the next writer must pass the arming rules)");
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
  std::array<std::uint8_t, 16> key{};
  std::memcpy(key.data(), ep->key.v, key.size());
  dds_builtintopic_free_endpoint(ep);
  if (has_pin_ && std::memcmp(key.data(), pin_.data(), pin_.size()) != 0) {
    pin_refused_.fetch_add(1, std::memory_order_relaxed);
    Event(options_.what + ": writer " + guid + " refused: not of the pinned participant " +
          GuidPrefixText(pin_) + " (its samples are dropped)");
    return;
  }
  if (type != options_.type_name) {
    type_mismatch_.fetch_add(1, std::memory_order_relaxed);
    Event(options_.what + ": writer " + guid + " refused: type '" + type + "', expected '" +
          options_.type_name + "' (its samples are dropped)");
    return;
  }
  if (!Verify(h, key))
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
  c.claimants = claimants_.load(std::memory_order_relaxed);
  c.pin_refused = pin_refused_.load(std::memory_order_relaxed);
  c.releases = releases_.load(std::memory_order_relaxed);
  c.operator_releases = operator_releases_.load(std::memory_order_relaxed);
  c.confirmations = confirmations_.load(std::memory_order_relaxed);
  c.awaiting = awaiting_.load(std::memory_order_relaxed);
  c.two_claimants = two_claimants_.load(std::memory_order_relaxed);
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

bool ParseGuidPrefix(std::string_view text, GuidPrefix* out) {
  GuidPrefix p{};
  std::size_t digits = 0;
  for (const char c : text) {
    if (c == ':' || c == '.' || c == '-' || c == ' ') continue;
    int v = -1;
    if (c >= '0' && c <= '9') v = c - '0';
    if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
    if (c >= 'A' && c <= 'F') v = c - 'A' + 10;
    if (v < 0 || digits >= 2 * p.size()) return false;
    p[digits / 2] = static_cast<std::uint8_t>(p[digits / 2] | (digits % 2 == 0 ? v << 4 : v));
    ++digits;
  }
  if (digits != 2 * p.size()) return false;
  *out = p;
  return true;
}

std::string GuidPrefixText(const GuidPrefix& p) { return HexGroups(p.data(), p.size()); }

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
