// The one place that creates DDS participants, topics, readers and writers.
//
// Every process goes through Participant, so transport, discovery, partition, identity
// and QoS are decided here and nowhere else. A participant has a process name and a role
// (topology.hpp); it creates only the endpoints its role has in the topology table, with
// the table's QoS for the run's clock mode. Every endpoint keeps the set of remote
// endpoints it is matched with, so the start handshake checks each expected peer by
// identity, and every sample taken carries the process that wrote it.
#pragma once

#include "hil/dds/directory.hpp"
#include "hil/dds/stall_guard.hpp"
#include "hil/dds/topology.hpp"
#include "hil/run/dds_config.hpp"
#include "hil/run/run_config.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace hil::dds {

/// Unicast discovery probes participant ids 0..N-1 on each peer address; 120 is the most
/// whose ports stay inside one domain's 250-port block (docs/fastdds.md#max-initial-peers).
constexpr std::uint32_t kMaxInitialPeersRange = 120;

/// s; the longest a reliable writer waits for room in its history (only keep-all stream
/// writers ever wait: for a reader 4096 samples behind); Writer::write waits twice at most,
/// within the stall guard's limit.
constexpr int kMaxBlockingS = 2;

/// Realtime deadline of the loop's streams, in periods of their writer.
constexpr double kDeadlinePeriods = 5.0;

/// Who a process is on the bus.
struct Identity {
  std::string name;  ///< unique in its run: "plant", "controller", "recorder-2"
  Role role;         ///< what it may write and read (topology.hpp)
};

/// Remote endpoints an endpoint is matched with (updated from Fast DDS threads).
class MatchSet {
 public:
  void change(const Guid& remote, int delta);
  int count() const;
  /// True when one of the matched endpoints belongs to the participant `prefix`.
  bool has_participant(const GuidPrefix& prefix) const;
  /// The matched endpoints now.
  std::vector<Guid> remotes() const;

 private:
  mutable std::mutex mutex_;
  std::set<Guid> remote_;
};

/// Where a taken sample came from.
struct Origin {
  Guid writer{};           ///< the writer's GUID
  std::string process;     ///< the writing process's name from discovery ("" if unknown)
  /// With DDS-Security: the writer's authenticated identity (certificate CN) and its
  /// role (OU); "" without security.
  std::string identity;
  std::string identity_role;
  std::int64_t received_ns = 0;  ///< reception time (CLOCK_REALTIME), ns
};

/// When a sample was received, on the steady clock (Origin::received_ns is CLOCK_REALTIME).
inline std::chrono::steady_clock::time_point steady_time_of(std::int64_t realtime_ns) {
  const auto now_rt = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  return std::chrono::steady_clock::now() - std::chrono::nanoseconds(now_rt - realtime_ns);
}

class Participant;

namespace detail {
Guid guid_of(const eprosima::fastdds::dds::InstanceHandle_t& h);
std::int64_t ns_of(const eprosima::fastrtps::rtps::Time_t& t);

class WriterMatches : public eprosima::fastdds::dds::DataWriterListener {
 public:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override;
  MatchSet set;
};
class ReaderMatches : public eprosima::fastdds::dds::DataReaderListener {
 public:
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s) override;
  MatchSet set;
  std::atomic<std::uint64_t> deadlines_missed{0};
};
}  // namespace detail

/// Typed writer; owned by the caller, must not outlive its Participant.
template <class T>
class Writer {
 public:
  Writer(Participant& p, std::unique_ptr<detail::WriterMatches> l, eprosima::fastdds::dds::DataWriter* w);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  /// Writes `sample`; false when Fast DDS did not take it, with *why (when given) saying
  /// why and naming the matched readers. A reliable keep-all writer waits up to twice the
  /// max blocking time for room; a reader that stopped acknowledging (hung, or died and
  /// not yet forgotten: docs/fastdds.md#dead-reader) can take that room.
  bool write(const T& sample, std::string* why = nullptr);
  /// Blocks until every matched reader acknowledged all samples (or timeout).
  bool wait_acked(std::chrono::nanoseconds timeout) {
    eprosima::fastrtps::Duration_t d(static_cast<int32_t>(timeout.count() / 1000000000),
                                     static_cast<uint32_t>(timeout.count() % 1000000000));
    return w_->wait_for_acknowledgments(d) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  /// Takes the writer's lock in Fast DDS and returns at once; a writer that Fast DDS
  /// deadlocked (docs/fastdds.md#monitor-deadlock) never returns, and the stall guard
  /// then ends the process naming it.
  void probe() {
    const StallScope stall("probing the writer of", topic_);
    (void)w_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 0));
  }
  /// Readers currently matched to this writer.
  int matched() const { return listener_->set.count(); }
  const MatchSet& matches() const { return listener_->set; }

 private:
  Participant& p_;
  std::unique_ptr<detail::WriterMatches> listener_;  // outlives w_ (deleted after it)
  eprosima::fastdds::dds::DataWriter* w_;
  const char* topic_;  // the topic's name, owned by the participant's topic
};

/// Typed reader without data callbacks: take() waits on the reader itself.
template <class T>
class Reader {
 public:
  Reader(Participant& p, std::unique_ptr<detail::ReaderMatches> l, eprosima::fastdds::dds::DataReader* r);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  /// Takes the next valid sample, waiting up to `timeout`; fills *from when given.
  /// False on timeout.
  bool take(T& out, std::chrono::nanoseconds timeout = std::chrono::nanoseconds(0), Origin* from = nullptr);
  /// Writers currently matched to this reader.
  int matched() const { return listener_->set.count(); }
  const MatchSet& matches() const { return listener_->set; }

 private:
  Participant& p_;
  std::unique_ptr<detail::ReaderMatches> listener_;
  eprosima::fastdds::dds::DataReader* r_;
};

class Participant {
 public:
  /// Creates the domain participant with the transport profile of `cfg`, announcing
  /// `id` (name, role, host, pid, partition). `clock` picks each topic's QoS profile.
  /// Throws std::runtime_error naming the domain and profile if DDS refuses.
  Participant(const DdsConfig& cfg, const Identity& id, ClockMode clock = ClockMode::kLockstep);
  /// A process of a run: in realtime the loop's streams (plant state, commands, actuator
  /// state, controller status) also get a DDS deadline of kDeadlinePeriods periods of
  /// their writer, offered by writers and requested by readers; misses are counted
  /// (missed_deadlines(), the health topic). A writer that offers no deadline does not
  /// match such a reader (DDS deadline compatibility). docs/interface.md#deadlines
  Participant(const DdsConfig& cfg, const Identity& id, const RunConfig& run);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// A writer of T with the topology's QoS for this run's clock mode, or `q`. Throws
  /// std::logic_error when this role does not write T (topology.hpp).
  template <class T>
  std::unique_ptr<Writer<T>> writer() {
    return writer<T>(Topic<T>::info().qos(clock_));
  }
  template <class T>
  std::unique_ptr<Writer<T>> writer(Qos q) {
    auto l = std::make_unique<detail::WriterMatches>();
    auto* w = make_writer(topic<T>(), Topic<T>::info(), q, l.get(), &l->set);
    return std::make_unique<Writer<T>>(*this, std::move(l), w);
  }
  /// A reader of T, likewise.
  template <class T>
  std::unique_ptr<Reader<T>> reader() {
    return reader<T>(Topic<T>::info().qos(clock_));
  }
  template <class T>
  std::unique_ptr<Reader<T>> reader(Qos q) {
    auto l = std::make_unique<detail::ReaderMatches>();
    auto* r = make_reader(topic<T>(), Topic<T>::info(), q, l.get(), &l->set, &l->deadlines_missed);
    return std::make_unique<Reader<T>>(*this, std::move(l), r);
  }

  const std::string& name() const { return id_.name; }
  Role role() const { return id_.role; }
  ClockMode clock() const { return clock_; }
  const DdsConfig& config() const { return cfg_; }
  /// True when this participant runs with DDS-Security (dds.security given).
  bool secured() const { return cfg_.security.given; }
  /// Requested deadlines missed so far, over all of this participant's readers.
  std::uint64_t missed_deadlines() const;
  /// The deadline an endpoint of `topic` gets with profile `q` (0 = none), s.
  double deadline_s(const TopicInfo& topic, Qos q) const;
  const Directory& directory() const { return directory_; }
  /// This participant's own GUID prefix (how its peers' directories know it).
  GuidPrefix prefix() const;

  /// The start handshake of the topology: for every endpoint of this process on a
  /// handshake topic and every peer in `peers` (process names) whose role is on the
  /// other side of that topic, whether the endpoint is matched with that peer's own
  /// endpoint. Returns what is missing, e.g. "hil/plant_state writer -> controller";
  /// empty when complete. Peers are recognised by identity (discovery), never by count.
  std::vector<std::string> unmatched(const std::vector<std::string>& peers) const;

  /// Why a write of `topic` failed with Fast DDS return code `rc`, naming the readers
  /// matched then: "hil/plant_state not written: ... (matched readers: controller, ...)".
  std::string write_failure(const char* topic, std::uint32_t rc, const MatchSet& matched) const;

  // Used by Writer/Reader destructors.
  void destroy(eprosima::fastdds::dds::DataWriter* w);
  void destroy(eprosima::fastdds::dds::DataReader* r);

 private:
  template <class T>
  eprosima::fastdds::dds::Topic* topic() {
    return topic_for(Topic<T>::info().name, [] {
      return eprosima::fastdds::dds::TypeSupport(new typename Topic<T>::PubSub());
    });
  }
  eprosima::fastdds::dds::Topic* topic_for(const std::string& name, eprosima::fastdds::dds::TypeSupport (*make)());
  eprosima::fastdds::dds::DataWriter* make_writer(eprosima::fastdds::dds::Topic* t, const TopicInfo& info, Qos q,
                                                   eprosima::fastdds::dds::DataWriterListener* l, const MatchSet* m);
  eprosima::fastdds::dds::DataReader* make_reader(eprosima::fastdds::dds::Topic* t, const TopicInfo& info, Qos q,
                                                   eprosima::fastdds::dds::DataReaderListener* l, const MatchSet* m,
                                                   const std::atomic<std::uint64_t>* missed);

  /// ": refused by DDS-Security access control (identity ...)" when secured, else "".
  std::string refused_by_access_control() const;
  /// The DDS-Security identity this participant joins with.
  std::string identity_name() const;

  struct Endpoint {
    const TopicInfo* topic;
    bool writer;
    const MatchSet* matches;
    const void* entity;  // the Fast DDS writer or reader, to forget it when destroyed
    Qos qos;
    const std::atomic<std::uint64_t>* missed = nullptr;  // readers: deadlines missed
  };
  class Listener;
  friend class DiscoveryServer;

  DdsConfig cfg_;
  Identity id_;
  ClockMode clock_;
  std::optional<RunConfig> run_;  // known for a run's processes: the deadlines follow from it
  Directory directory_;
  std::unique_ptr<Listener> listener_;  // outlives participant_
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  mutable std::mutex mutex_;
  std::vector<Endpoint> endpoints_;
};

/// A Fast DDS discovery server: a participant with the SERVER discovery protocol that
/// listens on one UDPv4 address and port and tells its clients about each other
/// (`hil discovery-server`). Server id i has the GUID prefix a client derives from entry i
/// of dds.discovery_server, the same as `fastdds discovery -i i` and ROS_DISCOVERY_SERVER.
class DiscoveryServer {
 public:
  /// Throws std::runtime_error naming the address when Fast DDS refuses (port in use).
  DiscoveryServer(int domain, int id, const ServerAddress& listen);
  ~DiscoveryServer();
  DiscoveryServer(const DiscoveryServer&) = delete;
  DiscoveryServer& operator=(const DiscoveryServer&) = delete;
  /// The clients (and other servers) it knows now.
  const Directory& directory() const { return directory_; }

 private:
  Directory directory_;
  std::unique_ptr<Participant::Listener> listener_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
};

template <class T>
Writer<T>::Writer(Participant& p, std::unique_ptr<detail::WriterMatches> l, eprosima::fastdds::dds::DataWriter* w)
    : p_(p), listener_(std::move(l)), w_(w), topic_(w->get_topic()->get_name().c_str()) {}
template <class T>
Writer<T>::~Writer() {
  p_.destroy(w_);
}
template <class T>
bool Writer<T>::write(const T& sample, std::string* why) {
  const StallScope stall("writing", topic_);
  using RC = eprosima::fastrtps::types::ReturnCode_t;
  auto rc = w_->write(const_cast<T*>(&sample), eprosima::fastdds::dds::HANDLE_NIL);
  // A reader forgotten while the write waited for room (a dead one, at its lease) did
  // not always wake it in Fast DDS 2.9.1, and a lease can end late: once more after a
  // timeout, so a write waits at most twice kMaxBlockingS (docs/fastdds.md#dead-reader).
  if (rc == RC::RETCODE_TIMEOUT) rc = w_->write(const_cast<T*>(&sample), eprosima::fastdds::dds::HANDLE_NIL);
  if (rc == RC::RETCODE_OK) return true;
  if (why) *why = p_.write_failure(topic_, rc(), listener_->set);
  return false;
}
template <class T>
Reader<T>::Reader(Participant& p, std::unique_ptr<detail::ReaderMatches> l, eprosima::fastdds::dds::DataReader* r)
    : p_(p), listener_(std::move(l)), r_(r) {}
template <class T>
Reader<T>::~Reader() {
  p_.destroy(r_);
}

template <class T>
bool Reader<T>::take(T& out, std::chrono::nanoseconds timeout, Origin* from) {
  using namespace eprosima::fastdds::dds;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    SampleInfo info;
    while (r_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (from) {
        from->writer = detail::guid_of(info.publication_handle);
        from->process = p_.directory().name_of(from->writer);
        from->identity = p_.directory().identity_of(from->writer, &from->identity_role);
        from->received_ns = detail::ns_of(info.reception_timestamp);
      }
      return true;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now);
    eprosima::fastrtps::Duration_t d(static_cast<int32_t>(left.count() / 1000000000),
                                     static_cast<uint32_t>(left.count() % 1000000000));
    r_->wait_for_unread_message(d);
  }
}

}  // namespace hil::dds
