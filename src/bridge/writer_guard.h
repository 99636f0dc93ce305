#pragma once
// Binds a reader to one writer of one key (issue 9: "no other writer can take the ego"). Without
// DDS Security nothing authenticates a writer, so the reader defends itself:
//
//  - a content filter on the reader's own topic entity runs in Cyclone's receive path, before a
//    sample enters the reader's history: samples of another key (vehicle id), of a writer whose
//    type name differs from ours, or of a second writer while the bound one is alive are dropped
//    there and counted. They never take a slot of the history, never create an instance (memory
//    stays bounded, the DDS deadline is only the bound key's), and never crowd out the bound
//    writer's samples however fast they come;
//  - binding: the first verified writer whose sample of the key arrives is bound (its GUID, as
//    the publication handle) — with an arming rule (options.arm, the ego: a sample at the
//    scenario's start pose, issue 21) only by a sample the rule accepts; a pin
//    (options.pin_guid_prefix) verifies only the writers of that participant. Hand-over rule:
//    another writer is bound only once the bound one has sent nothing for hand_over_after_ns (one
//    DDS deadline on the ego state, about three periods), and with same_participant_only (the
//    ego) only a writer of the bound writer's participant (the same GUID prefix: a writer
//    re-created by the same program); a writer of any other participant is never bound
//    automatically once a writer was bound. The publisher_id in the sample is not looked at
//    (anyone can copy it);
//  - two claimants (issue 21): while nothing is bound, a sample that passes the arming rules
//    makes its participant the candidate; with options.claim_window_ns it is bound only once its
//    samples have passed for that long, and with options.require_confirmation only after the
//    operator's Confirm() of that participant (Pending() tells whom). A second participant whose
//    samples pass arming while the candidate's writer lives is a rival: neither is bound, both
//    are refused and one ALARM names both ("two participants claim the ..."), until one of them
//    leaves (unmatched) or the operator confirms one. Release() unbinds at once: the next
//    binding needs the arming rules (and the confirmation) again;
//  - every refused claimant (a writer of the key that is not bound) is an alarm, once per
//    writer, through on_event: "ALARM: ... claims the <what> ...", with its GUID and, with
//    options.describe, the pose it claims; claimants counts them;
//  - a listener verifies each matched writer's type name (a writer of another type on our topic
//    name is matched by Cyclone when the types are assignable), and reports writers that are not
//    matched because their QoS is incompatible (e.g. no deadline, or a 10 Hz car against a 20 Hz
//    server), at once, through on_event.
//
// Thread-safety: the filter and the listener run on Cyclone's threads; all shared state is
// atomic. Counters() may be called from any thread, never blocks and does not allocate.

#include <dds/dds.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace ecovil::bridge {

// Receives one human-readable line per event (a refused writer, an incompatible QoS), on a DDS
// listener thread. Must not block for long.
using BridgeEventFn = std::function<void(const std::string& message)>;

// A DDS participant's GUID prefix (the first 12 bytes of each of its entities' GUIDs).
using GuidPrefix = std::array<std::uint8_t, 12>;
class WriterGuard;

struct WriterGuardOptions {
  std::string key;        // the only key let through (the vehicle id)
  std::string type_name;  // writers of another type name are refused
  std::string what;       // names the reader in messages, e.g. "ego state"
  std::int64_t hand_over_after_ns = 300'000'000;
  BridgeEventFn on_event;  // may be empty
  // Arming (see above): true for a sample that may bind the first writer; empty: any sample.
  // Runs in Cyclone's receive path: no blocking, no allocation.
  std::function<bool(const void* sample)> arm;
  // After the first binding, only writers of the bound participant (GUID prefix) are bound.
  bool same_participant_only = false;
  // Only writers of this participant are verified: 24 hex digits, ':' '.' '-' ignored
  // (ParseGuidPrefix); empty: any participant.
  std::string pin_guid_prefix;
  // The claimed pose of a refused claimant's sample, for its alarm (once per writer).
  std::function<std::string(const void* sample)> describe;

  // Nothing is bound without the operator: a writer whose sample passes arming becomes the
  // pending candidate (an event line with its participant and claimed pose), its samples are
  // refused; Confirm(participant) lets that participant's next passing sample bind.
  bool require_confirmation = false;
  // A candidate is bound only when its samples have passed arming for longer than this since its
  // first passing one (another participant's passing sample within it: two claimants, neither
  // bound). 0: the first passing sample binds.
  std::int64_t claim_window_ns = 0;

  // The car side (issue 21: "the car believes only the server").
  // Samples of every key are let through (a SPaT of any signal, a status of any session); the
  // writer rules still apply.
  bool any_key = false;
  // Arming by participant: the first binding (and any after a release) only by a writer whose
  // participant (GUID prefix) the rule accepts (the car: the participant that also writes the
  // session status and the surroundings, as the server does). Runs in Cyclone's receive path.
  std::function<bool(const GuidPrefix& participant)> arm_participant;
  // The bound writer's unmatching (it is gone: deleted, or its lease expired) releases the
  // binding: the next writer is bound only by the arming rules again (the car re-arms on a
  // restarted server; a writer of another participant never takes over while it lives).
  bool release_when_gone = false;
  // A follower binds nothing itself: it admits only writers of the participant bound by `follow`
  // (the car's SPaT, surroundings and status follow its reference binding); while that one has
  // nothing bound (a server that writes no reference), writers of a participant that has a
  // writer on follow's topic and passes follow's arm_participant. Must outlive this guard's
  // reader.
  const WriterGuard* follow = nullptr;
};

// "0123abcd:...": 24 hex digits, ':' '.' '-' and spaces ignored; false for anything else.
[[nodiscard]] bool ParseGuidPrefix(std::string_view text, GuidPrefix* out);
// "0123abcd:0123abcd:0123abcd" (the prefix) or with a fourth group (the entity id) for a GUID.
[[nodiscard]] std::string GuidPrefixText(const GuidPrefix& p);

struct WriterGuardCounters {
  std::uint64_t other_key = 0;          // samples of another key
  std::uint64_t foreign_writer = 0;     // samples of a second writer while the bound one is alive
  std::uint64_t unverified_writer = 0;  // samples of a refused / not yet verified writer
  std::uint64_t admitted = 0;           // samples let into the history
  std::uint64_t hand_overs = 0;         // writers bound after the previous one's silence
  std::uint64_t type_mismatch = 0;      // writers refused for another type name
  std::uint64_t incompatible_qos = 0;   // writers not matched for an incompatible QoS
  std::uint32_t matched_writers = 0;    // matched right now
  std::uint64_t bound_writer = 0;       // publication handle, 0: none yet
  std::uint64_t claimants = 0;          // writers of the key refused (each alarmed once)
  std::uint64_t pin_refused = 0;        // writers not verified: another participant than the pin
  std::uint64_t releases = 0;           // bindings released (the bound writer left, Release())
  std::uint64_t operator_releases = 0;  // of which by Release()
  std::uint64_t confirmations = 0;      // Confirm() calls that named a verified writer
  std::uint64_t awaiting = 0;  // samples of the candidate refused while it waits (claim window,
                               // the operator's confirmation, a rival): counted apart from foreign
  std::uint64_t two_claimants = 0;  // times two participants claimed while nothing was bound
  // All refused samples of this reader (foreign + unverified + other key).
  [[nodiscard]] std::uint64_t refused() const {
    return foreign_writer + unverified_writer + other_key;
  }
};

// Offset of the key string (a char array) in the sample type, e.g. offsetof(EgoState, vehicle_id).
class WriterGuard {
 public:
  WriterGuard(WriterGuardOptions options, std::size_t key_offset, std::size_t key_capacity);
  ~WriterGuard();
  WriterGuard(const WriterGuard&) = delete;
  WriterGuard& operator=(const WriterGuard&) = delete;

  // Sets the filter on topic, which must be an entity used by this reader only; call before the
  // reader is created. Throws DdsError.
  void InstallFilter(dds_entity_t topic);
  // The listener to create the reader with (owned by the guard).
  [[nodiscard]] const dds_listener_t* listener() const { return listener_; }

  [[nodiscard]] WriterGuardCounters Counters() const;
  [[nodiscard]] std::uint64_t bound_writer() const {
    return bound_.load(std::memory_order_acquire);
  }
  [[nodiscard]] const WriterGuardOptions& options() const { return options_; }

  // The filter's decision for one sample (public for the unit test; the filter calls it).
  // sample: the whole sample (for options.arm / describe), may be null when neither is set.
  bool Admit(const char* key, std::size_t key_capacity, std::uint64_t publication_handle,
             std::int64_t now_mono_ns, const void* sample = nullptr);
  // The bound writer's GUID ("prefix:entity"), "" when none yet (allocates: operator output).
  [[nodiscard]] std::string BoundWriterText() const;
  // The bound writer's participant; false when nothing is bound. Lock-free, no allocation.
  bool BoundParticipant(GuidPrefix* out) const;
  // Whether a verified (matched, right type, pin-conform) writer of this participant exists.
  [[nodiscard]] bool HasWriterOf(const GuidPrefix& participant) const;
  // The operator's view and decisions (issue 21). Lock-free; no allocation except the event
  // lines of Confirm and Release (operator output, off the tick). Any thread.
  // The candidate participant waiting to be bound (claim window, confirmation, or the first of
  // two claimants); false when there is none or something is bound.
  bool Pending(GuidPrefix* participant) const;
  // The second of two claimants while nothing is bound; false when there is none.
  bool Rival(GuidPrefix* participant) const;
  // From now on, the next sample of this participant that passes arming binds (no claim window,
  // no rival check); other participants are refused until Release(). False (nothing changes)
  // when no verified writer of it exists.
  bool Confirm(const GuidPrefix& participant);
  // Unbinds now (and forgets a confirmation and the candidates): the ego must arm again (and,
  // with require_confirmation, be confirmed again). Counts a release; an event line.
  void Release();
  // Listener entry points (public for the unit test).
  void OnMatched(dds_entity_t reader, const dds_subscription_matched_status_t& status);
  void OnIncompatibleQos(const dds_requested_incompatible_qos_status_t& status);
  // The tick's feedback: a sample of this writer was accepted by the validator. The last such
  // writer takes the binding back at once from a writer bound during its silence (whose samples
  // were not accepted: e.g. a stranger posing elsewhere). Lock-free, no allocation.
  // Only the bound writer's samples count: a sample of a writer released by the operator (still in
  // the reader's history when Release ran) must not make it trusted again.
  void NoteAccepted(std::uint64_t publication_handle) {
    if (publication_handle == bound_.load(std::memory_order_acquire))
      trusted_.store(publication_handle, std::memory_order_relaxed);
  }
  // Marks a writer verified without asking DDS (unit test); guid: its 16-byte GUID.
  bool Verify(std::uint64_t publication_handle, const std::array<std::uint8_t, 16>& guid = {});

 private:
  friend struct WriterGuardFilterAccess;
  static constexpr std::size_t kMaxWriters = 32;
  static constexpr std::uint64_t kReserved = ~std::uint64_t{0};  // a slot being filled
  // A verified writer: its handle (0: free), its GUID (written before the handle is published)
  // and whether its claim was alarmed.
  struct Slot {
    std::atomic<std::uint64_t> handle{0};
    std::array<std::uint8_t, 16> guid{};
    std::atomic<bool> alarmed{false};
  };
  Slot* Find(std::uint64_t handle);
  const Slot* Find(std::uint64_t handle) const;
  bool Verified(std::uint64_t handle) const { return Find(handle) != nullptr; }
  void Forget(std::uint64_t handle);
  void Event(const std::string& message) const;
  void Bind(std::uint64_t handle, std::int64_t now_ns);
  void Claim(std::uint64_t handle, const void* sample, const char* why);
  bool AdmitFollower(const Slot& slot, std::uint64_t handle, const void* sample);
  // The arming rules passed and nothing is bound: bind, or hold the candidate (see above).
  bool AdmitCandidate(const Slot& slot, std::uint64_t handle, std::int64_t now_ns,
                      const void* sample);
  bool PrefixOf(std::uint64_t handle, GuidPrefix* out) const;

  WriterGuardOptions options_;
  std::size_t key_offset_;
  std::size_t key_capacity_;
  dds_listener_t* listener_ = nullptr;
  std::array<Slot, kMaxWriters> slots_{};
  bool has_pin_ = false;
  GuidPrefix pin_{};
  std::atomic<std::uint64_t> bound_{0};
  // The bound writer's GUID (two halves; written by the thread that bound it).
  std::atomic<std::uint64_t> bound_guid_hi_{0}, bound_guid_lo_{0};
  std::atomic<std::uint64_t> trusted_{0};
  std::atomic<std::int64_t> bound_last_ns_{0};
  // Candidates while nothing is bound (publication handles; 0: none) and since when the
  // candidate's samples pass; the operator's confirmed participant (halves; valid when
  // confirmed_ is set).
  std::atomic<std::uint64_t> candidate_{0}, rival_{0};
  std::atomic<std::int64_t> candidate_since_ns_{0};
  std::atomic<bool> rival_alarmed_{false}, pending_told_{false};
  std::atomic<bool> confirmed_{false};
  // Incremented by Release before it unbinds: a binding decided before a release (a confirmed or
  // windowed candidate on a receive thread) is undone instead of outliving it.
  std::atomic<std::uint64_t> release_generation_{0};
  std::atomic<std::uint64_t> confirmed_hi_{0}, confirmed_lo_{0};
  std::atomic<std::uint64_t> other_key_{0}, foreign_{0}, unverified_{0}, admitted_{0},
      hand_overs_{0}, type_mismatch_{0}, incompatible_qos_{0}, claimants_{0}, pin_refused_{0},
      releases_{0}, operator_releases_{0}, confirmations_{0}, awaiting_{0}, two_claimants_{0};
  std::atomic<std::uint32_t> matched_{0};
};

// Offered-incompatible-QoS reports of a writer (our side offers less than a reader requests).
// Owns a listener to create the writer with.
class WriterEvents {
 public:
  WriterEvents(std::string what, BridgeEventFn on_event);
  ~WriterEvents();
  WriterEvents(const WriterEvents&) = delete;
  WriterEvents& operator=(const WriterEvents&) = delete;
  [[nodiscard]] const dds_listener_t* listener() const { return listener_; }
  [[nodiscard]] std::uint64_t incompatible_qos() const { return incompatible_.load(); }
  void OnIncompatibleQos(const dds_offered_incompatible_qos_status_t& status);

 private:
  std::string what_;
  BridgeEventFn on_event_;
  dds_listener_t* listener_ = nullptr;
  std::atomic<std::uint64_t> incompatible_{0};
};

// "DEADLINE", "RELIABILITY", ... for a dds_qos_policy_id_t.
[[nodiscard]] const char* QosPolicyName(std::uint32_t policy_id);

}  // namespace ecovil::bridge
