#pragma once
// RAII wrappers over the Cyclone DDS C API: every entity is move-only and deleted (dds_delete) by
// its destructor. Construction failures throw DdsError (set-up time only); the per-tick calls
// (Write, TakeEach, status getters) never throw and never block.

#include <dds/dds.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ecovil::bridge {

class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t code);
  [[nodiscard]] dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

// Throws DdsError(what) when handle_or_rc < 0; returns it otherwise.
dds_entity_t CheckDds(dds_entity_t handle_or_rc, const char* what);

// Owns one DDS entity handle.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { Reset(); }
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      Reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  [[nodiscard]] dds_entity_t handle() const { return handle_; }
  [[nodiscard]] bool valid() const { return handle_ > 0; }
  // Deleting a participant deletes its children; a child's later dds_delete then fails harmlessly
  // (DDS_RETCODE_BAD_PARAMETER / ALREADY_DELETED), which is ignored here.
  void Reset() {
    if (handle_ > 0) (void)dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

// Owns a dds_qos_t.
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  ~Qos() {
    if (qos_ != nullptr) dds_delete_qos(qos_);
  }
  Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
  Qos& operator=(Qos&& other) noexcept {
    if (this != &other) {
      if (qos_ != nullptr) dds_delete_qos(qos_);
      qos_ = std::exchange(other.qos_, nullptr);
    }
    return *this;
  }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  [[nodiscard]] dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

class Participant {
 public:
  // domain_id: a distinct id per concurrently running test; DDS_DOMAIN_DEFAULT for the
  // configured default. The configuration comes from CYCLONEDDS_URI. qos: e.g. the DDS Security
  // properties (security.h); null for none.
  explicit Participant(dds_domainid_t domain_id, const Qos* qos = nullptr);
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

class Topic {
 public:
  Topic(const Participant& participant, const dds_topic_descriptor_t* descriptor, const char* name,
        const Qos& qos);
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

// A publisher / subscriber in one DDS partition (PARTITION QoS); an empty name: the default
// partition (as a writer or reader created on the participant itself). A writer and a reader
// match only when they share a partition; under DDS Security the permissions name the partitions
// a subject may publish or subscribe in (tools/vil-security.sh: car NAME in car_NAME only).
class Publisher {
 public:
  Publisher(const Participant& participant, const std::string& partition);
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

class Subscriber {
 public:
  Subscriber(const Participant& participant, const std::string& partition);
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

struct MatchedCount {
  std::uint32_t current = 0;  // matched right now
  std::uint32_t total = 0;    // ever matched
};

struct DeadlineMissed {
  std::uint32_t total = 0;  // instances x periods missed since creation
  std::int32_t change = 0;  // since the previous call
};

// A writer of the generated C type T.
template <typename T>
class Writer {
 public:
  Writer(const Participant& participant, const Topic& topic, const Qos& qos,
         const dds_listener_t* listener = nullptr)
      : entity_(
            CheckDds(dds_create_writer(participant.handle(), topic.handle(), qos.get(), listener),
                     "dds_create_writer")) {}

  // A writer of publisher's partition.
  Writer(const Publisher& publisher, const Topic& topic, const Qos& qos,
         const dds_listener_t* listener = nullptr)
      : entity_(CheckDds(dds_create_writer(publisher.handle(), topic.handle(), qos.get(), listener),
                         "dds_create_writer")) {}

  // Non-blocking for best-effort and keep-last writers. False on a DDS error.
  [[nodiscard]] bool Write(const T& sample) const {
    return dds_write(entity_.handle(), &sample) >= 0;
  }
  // Writes the sample's key only: the instance is disposed (e.g. a signal left the V2I range).
  [[nodiscard]] bool Dispose(const T& key_sample) const {
    return dds_dispose(entity_.handle(), &key_sample) >= 0;
  }
  [[nodiscard]] MatchedCount Matched() const {
    dds_publication_matched_status_t s{};
    if (dds_get_publication_matched_status(entity_.handle(), &s) < 0) return {};
    return {s.current_count, s.total_count};
  }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

// A reader of the generated C type T. Samples are taken on loan (no copies into caller-owned
// generated types, so no sequence memory to manage) and handed to a callback.
template <typename T>
class Reader {
 public:
  static constexpr int kTakeBatch = 16;

  Reader(const Participant& participant, const Topic& topic, const Qos& qos,
         const dds_listener_t* listener = nullptr)
      : entity_(
            CheckDds(dds_create_reader(participant.handle(), topic.handle(), qos.get(), listener),
                     "dds_create_reader")) {}

  // A reader of subscriber's partition.
  Reader(const Subscriber& subscriber, const Topic& topic, const Qos& qos,
         const dds_listener_t* listener = nullptr)
      : entity_(
            CheckDds(dds_create_reader(subscriber.handle(), topic.handle(), qos.get(), listener),
                     "dds_create_reader")) {}

  // Takes up to max_samples available samples (never blocks) and calls
  // on_sample(const T&, const dds_sample_info_t&) for each with valid data (dispose and
  // unregister notifications are consumed without a call). Returns the number of valid samples,
  // or a negative DDS return code.
  template <typename Fn>
  int TakeEach(Fn&& on_sample, int max_samples = 1 << 30) const {
    int taken_valid = 0;
    int remaining = max_samples;
    while (remaining > 0) {
      std::array<void*, kTakeBatch> ptrs{};
      std::array<dds_sample_info_t, kTakeBatch> infos{};
      const int batch = remaining < kTakeBatch ? remaining : kTakeBatch;
      const dds_return_t n =
          dds_take(entity_.handle(), ptrs.data(), infos.data(), static_cast<std::size_t>(batch),
                   static_cast<std::uint32_t>(batch));
      if (n < 0) return taken_valid > 0 ? taken_valid : n;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        on_sample(*static_cast<const T*>(ptrs[i]), infos[i]);
        ++taken_valid;
        --remaining;
      }
      if (n > 0) (void)dds_return_loan(entity_.handle(), ptrs.data(), n);
      if (n < batch) break;
    }
    return taken_valid;
  }

  [[nodiscard]] DeadlineMissed RequestedDeadlineMissed() const {
    dds_requested_deadline_missed_status_t s{};
    if (dds_get_requested_deadline_missed_status(entity_.handle(), &s) < 0) return {};
    return {s.total_count, s.total_count_change};
  }
  [[nodiscard]] MatchedCount Matched() const {
    dds_subscription_matched_status_t s{};
    if (dds_get_subscription_matched_status(entity_.handle(), &s) < 0) return {};
    return {s.current_count, s.total_count};
  }
  // Writers that were not matched because their offered QoS is weaker (e.g. no deadline).
  [[nodiscard]] std::uint32_t IncompatibleQosCount() const {
    dds_requested_incompatible_qos_status_t s{};
    if (dds_get_requested_incompatible_qos_status(entity_.handle(), &s) < 0) return 0;
    return s.total_count;
  }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

// Blocks until one of the attached readers has data, or a timeout. For the stand-in car and tests;
// the server's tick polls with TakeEach instead.
class WaitSet {
 public:
  explicit WaitSet(const Participant& participant);
  // Attaches a read condition on any sample state of the reader.
  void Attach(dds_entity_t reader);
  // Returns the number of triggered conditions (0 on timeout), negative on error.
  int Wait(std::int64_t timeout_ns) const;
  // Makes every later Wait() return at once (for shutting down from another thread).
  void Trigger() const;

 private:
  // Declared first so the conditions, children of the readers, are deleted after the waitset.
  std::vector<Entity> conditions_;
  Entity waitset_;
};

}  // namespace ecovil::bridge
