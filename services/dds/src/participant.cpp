#include "hil/dds/participant.hpp"

#include "hil/dds/mismatch.hpp"
#include "hil/security/keystore.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>
#include <stdexcept>

namespace hil::dds {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::types::ReturnCode_t;

namespace detail {

Guid guid_of(const fdds::InstanceHandle_t& h) {
  Guid g{};
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = h.value[i];
  return g;
}

std::int64_t ns_of(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<std::int64_t>(t.seconds()) * 1000000000LL + static_cast<std::int64_t>(t.nanosec());
}

void WriterMatches::on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) {
  set.change(guid_of(s.last_subscription_handle), s.current_count_change);
}

void ReaderMatches::on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) {
  set.change(guid_of(s.last_publication_handle), s.current_count_change);
}

void ReaderMatches::on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus& s) {
  if (s.total_count_change > 0) deadlines_missed += static_cast<std::uint64_t>(s.total_count_change);
}

}  // namespace detail

void MatchSet::change(const Guid& remote, int delta) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (delta > 0) remote_.insert(remote);
  else if (delta < 0) remote_.erase(remote);
}

int MatchSet::count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(remote_.size());
}

std::vector<Guid> MatchSet::remotes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {remote_.begin(), remote_.end()};
}

bool MatchSet::has_participant(const GuidPrefix& prefix) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Guid& g : remote_)
    if (prefix_of(g) == prefix) return true;
  return false;
}

namespace {

constexpr const char* kPropRole = "hil.role";
constexpr const char* kPropHost = "hil.host";
constexpr const char* kPropPid = "hil.pid";
constexpr const char* kPropPartition = "hil.partition";
constexpr const char* kPropRun = "hil.run";

GuidPrefix prefix_of(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
  GuidPrefix out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = p.value[i];
  return out;
}

Guid guid_of(const eprosima::fastrtps::rtps::GUID_t& g) {
  Guid out{};
  for (std::size_t i = 0; i < 12; ++i) out[i] = g.guidPrefix.value[i];
  for (std::size_t i = 0; i < 4; ++i) out[12 + i] = g.entityId.value[i];
  return out;
}

std::string host_name() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

std::shared_ptr<rtps::UDPv4TransportDescriptor> udp(const std::vector<std::string>& whitelist) {
  auto d = std::make_shared<rtps::UDPv4TransportDescriptor>();
  d->interfaceWhiteList = whitelist;
  // Larger socket buffers: KEEP_ALL over UDP with OS defaults sustained only ~8k
  // samples/s here, 4 MiB about 63k/s (docs/fastdds.md#socket-buffers).
  d->sendBufferSize = 4 << 20;
  d->receiveBufferSize = 4 << 20;
  // Unicast discovery probes participant ids 0..N-1 on each peer; 32 left the 9th and
  // 10th of ten runs on one domain unseen. 120 is the most whose ports stay inside the
  // domain's 250-port block (docs/fastdds.md#max-initial-peers).
  d->maxInitialPeersRange = kMaxInitialPeersRange;
  return d;
}

std::shared_ptr<rtps::SharedMemTransportDescriptor> shm() {
  auto d = std::make_shared<rtps::SharedMemTransportDescriptor>();
  // The default 512-message port queue sustained about 15k samples/s, 8192 about 135k/s.
  d->port_queue_capacity(8192);
  return d;
}

Locator_t udp_locator(const std::string& address, int port) {
  Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(l, address);
  l.port = static_cast<std::uint32_t>(port);
  return l;
}

void add_peer(fdds::DomainParticipantQos& qos, const std::string& address) {
  // Port 0: Fast DDS derives the well-known discovery ports of the domain.
  qos.wire_protocol().builtin.initialPeersList.push_back(udp_locator(address, 0));
}

/// The discovery servers of `cfg` as Fast DDS wants them: entry i is server id i, with
/// the GUID prefix `fastdds discovery -i i` and ROS_DISCOVERY_SERVER use.
rtps::RemoteServerList_t remote_servers(const DdsConfig& cfg) {
  rtps::RemoteServerList_t out;
  for (std::size_t i = 0; i < cfg.discovery_server.size(); ++i) {
    ServerAddress a;
    if (const std::string why = parse_server_address(cfg.discovery_server[i], &a); !why.empty())
      throw std::runtime_error("dds.discovery_server[" + std::to_string(i) + "]: expected " + why + ", found '" +
                               cfg.discovery_server[i] + "'");
    rtps::RemoteServerAttributes server;
    rtps::get_server_client_default_guidPrefix(static_cast<int>(i), server.guidPrefix);
    server.metatrafficUnicastLocatorList.push_back(udp_locator(a.ip, a.port));
    out.push_back(server);
  }
  return out;
}

/// Transport and discovery of each network profile and discovery mode; whatever a user
/// XML profile said about them is replaced. Builtin transports bind every interface and
/// multicast on all of them (eth0 included), so they are never used.
void apply_profile(const DdsConfig& cfg, fdds::DomainParticipantQos& qos) {
  const auto& known = transports();
  if (std::find(known.begin(), known.end(), cfg.transport) == known.end())
    throw std::runtime_error("unknown dds.transport '" + cfg.transport + "'");
  if (const auto issues = check(cfg); !issues.empty()) throw std::runtime_error(issues.front().str());
  auto& t = qos.transport();
  t.use_builtin_transports = false;
  t.user_transports.clear();
  auto& b = qos.wire_protocol().builtin;
  b.initialPeersList.clear();
  b.discovery_config.m_DiscoveryServers.clear();
  b.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::SIMPLE;
  const std::string& p = cfg.transport;
  const bool network = p == "network";
  if (uses_shared_memory(cfg)) t.user_transports.push_back(shm());
  if (p == "loopback" || p == "shm" || p == "udp_loopback") {
    if (p != "shm") {
      t.user_transports.push_back(udp({"127.0.0.1"}));
      if (cfg.discovery == "unicast") add_peer(qos, "127.0.0.1");
    }
  } else if (network) {
    t.user_transports.push_back(udp(cfg.interfaces));
    if (cfg.discovery == "unicast") {
      // No multicast is sent once initial peers are given; this host's own addresses
      // too, so processes on one host meet as well.
      for (const auto& a : cfg.interfaces) add_peer(qos, a);
      for (const auto& a : cfg.peers) add_peer(qos, a);
    }
    // multicast: no initial peers, so Fast DDS announces on the domain's multicast
    // address (239.255.0.1, port 7400 + 250 d) through the whitelisted interfaces.
  } else {
    throw std::runtime_error("unknown dds.transport '" + p + "'");
  }
  if (cfg.discovery == "server") {
    b.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    b.discovery_config.m_DiscoveryServers = remote_servers(cfg);
  }
  // Announce quickly so processes started in any order meet at once (docs/fastdds.md#transport-profiles).
  b.discovery_config.initial_announcements.count = 5;
  b.discovery_config.initial_announcements.period = {0, 100000000};
  b.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(cfg.lease_duration_s);
  b.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(kAnnouncementPeriodS);
  // A client pings its servers this often until they answer.
  b.discovery_config.discoveryServer_client_syncperiod = {0, 250000000};
}

/// The DDS-Security plugins with the identity's files (docs/security.md): PKI-DH
/// authentication, Permissions access control, AES-GCM-GMAC cryptography, all built
/// into Debian's Fast DDS. The files were checked when the configuration was loaded.
void add_security(fdds::DomainParticipantQos& qos, const SecurityConfig& s, const std::string& identity) {
  const security::Paths k{s.keystore};
  auto& props = qos.properties().properties();
  // Fast DDS reads "file://" + the path (an absolute path gives "file:///...").
  auto file = [](const std::string& path) { return "file://" + path; };
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(k.identity_ca_cert()));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(k.cert(identity)));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(k.key(identity)));
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(k.permissions_ca_cert()));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(k.governance_p7s()));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(k.permissions_p7s(identity)));
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

/// CN and OU of a certificate subject as an identity token carries it, in either the
/// RFC 2253 form ("CN=a,OU=b,O=c") or OpenSSL's one-line form ("/O=c/OU=b/CN=a").
void parse_subject(const std::string& subject, std::string& cn, std::string& ou) {
  std::size_t i = 0;
  while (i < subject.size()) {
    std::size_t j = subject.find_first_of(",/", i);
    if (j == std::string::npos) j = subject.size();
    std::string part = subject.substr(i, j - i);
    while (!part.empty() && part.front() == ' ') part.erase(part.begin());
    if (part.rfind("CN=", 0) == 0) cn = part.substr(3);
    else if (part.rfind("OU=", 0) == 0) ou = part.substr(3);
    i = j + 1;
  }
}

/// Says once per source where Fast DDS took XML profiles from besides dds.profiles,
/// so a site file never changes a run silently (docs/fastdds.md#profile-loading).
void note_environment_profiles(const std::string& who) {
  static std::mutex m;
  static std::set<std::string> noted;
  std::string what;
  if (const char* f = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); f && *f)
    what = std::string("FASTRTPS_DEFAULT_PROFILES_FILE=") + f;
  else if (::access("DEFAULT_FASTRTPS_PROFILES.xml", R_OK) == 0)
    what = "./DEFAULT_FASTRTPS_PROFILES.xml (loaded by Fast DDS from the working directory)";
  std::lock_guard<std::mutex> lock(m);
  if (what.empty() || !noted.insert(what).second) return;
  std::fprintf(stderr,
               "hil-%s: note: %s: its default profiles are the base of every QoS; dds.* and the topology's QoS win "
               "(docs/fastdds.md#profile-loading)\n",
               who.c_str(), what.c_str());
}

void common_endpoint_qos(Qos q, bool reader, fdds::ReliabilityQosPolicy& rel, fdds::DurabilityQosPolicy& dur,
                         fdds::HistoryQosPolicy& hist, fdds::ResourceLimitsQosPolicy& res) {
  rel.kind = fdds::RELIABLE_RELIABILITY_QOS;
  rel.max_blocking_time = eprosima::fastrtps::Duration_t(static_cast<long double>(kMaxBlockingS));
  dur.kind = fdds::VOLATILE_DURABILITY_QOS;
  switch (q) {
    case Qos::kStream:
      hist.kind = fdds::KEEP_ALL_HISTORY_QOS;
      res.max_samples = 4096;
      res.max_instances = 1;
      res.max_samples_per_instance = 4096;
      res.allocated_samples = 64;
      break;
    case Qos::kLatest:
      // The writer never waits for a slow reader; the reader keeps every sample until it
      // is taken, so a flood from one writer cannot displace another's and every
      // rejected sample is counted (docs/interface.md#qos).
      if (reader) {
        hist.kind = fdds::KEEP_ALL_HISTORY_QOS;
        res.max_samples = 4096;
        res.max_instances = 1;
        res.max_samples_per_instance = 4096;
        res.allocated_samples = 64;
      } else {
        hist.kind = fdds::KEEP_LAST_HISTORY_QOS;
        hist.depth = 32;
      }
      break;
    case Qos::kCommand:
      dur.kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      hist.kind = fdds::KEEP_LAST_HISTORY_QOS;
      hist.depth = 1;
      break;
    case Qos::kHeartbeat:
      hist.kind = fdds::KEEP_LAST_HISTORY_QOS;
      hist.depth = 32;
      break;
    case Qos::kMonitor:
      rel.kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
      hist.kind = fdds::KEEP_LAST_HISTORY_QOS;
      hist.depth = 256;
      break;
  }
}

}  // namespace

/// Discovery events into the directory. Endpoint status callbacks are left to the
/// endpoints' own listeners (the participant's mask is empty).
class Participant::Listener : public fdds::DomainParticipantListener {
 public:
  explicit Listener(Directory& d) : d_(d) {}

  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const GuidPrefix prefix = prefix_of(info.info.m_guid.guidPrefix);
    if (info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT) {
      d_.participant_gone(prefix);
      return;
    }
    PeerInfo p;
    p.prefix = prefix;
    p.name = info.info.m_participantName.to_string();
    const auto& lease = info.info.m_leaseDuration;
    p.lease_s = static_cast<double>(lease.seconds) + 1e-9 * static_cast<double>(lease.nanosec);
    for (const auto& prop : info.info.m_properties) {
      const std::string k = prop.first();
      if (k == kPropRole) p.role = prop.second();
      else if (k == kPropHost) p.host = prop.second();
      else if (k == kPropPid) p.pid = static_cast<std::uint32_t>(std::strtoul(prop.second().c_str(), nullptr, 10));
      else if (k == kPropPartition) p.partition = prop.second();
      else if (k == kPropRun) p.run = prop.second();
    }
    for (const auto& prop : info.info.identity_token_.properties())
      if (prop.name() == "dds.cert.sn") parse_subject(prop.value(), p.identity, p.identity_role);
    d_.participant_seen(p);
  }

  void onParticipantAuthentication(fdds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
    d_.participant_authenticated(prefix_of(info.guid.guidPrefix), info.status == S::AUTHORIZED_PARTICIPANT);
  }

  void on_subscriber_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    if (info.status == S::REMOVED_READER) {
      d_.endpoint_gone(guid_of(info.info.guid()));
      return;
    }
    const auto& q = info.info.m_qos;
    d_.endpoint_seen({guid_of(info.info.guid()), false, info.info.topicName().to_string(),
                      info.info.typeName().to_string(), q.m_partition.names(),
                      q.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS, static_cast<int>(q.m_durability.kind)});
  }

  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    if (info.status == S::REMOVED_WRITER) {
      d_.endpoint_gone(guid_of(info.info.guid()));
      return;
    }
    const auto& q = info.info.m_qos;
    d_.endpoint_seen({guid_of(info.info.guid()), true, info.info.topicName().to_string(),
                      info.info.typeName().to_string(), q.m_partition.names(),
                      q.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS, static_cast<int>(q.m_durability.kind)});
  }

 private:
  Directory& d_;
};

Participant::Participant(const DdsConfig& cfg, const Identity& id, const RunConfig& run)
    : Participant(cfg, id, run.clock) {
  run_ = run;
}

Participant::Participant(const DdsConfig& cfg, const Identity& id, ClockMode clock)
    : cfg_(cfg), id_(id), clock_(clock), listener_(std::make_unique<Listener>(directory_)) {
  if (const auto env = environment_issues(); !env.empty()) throw std::runtime_error(env.front().str());
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Profiles in FASTRTPS_DEFAULT_PROFILES_FILE are read lazily: load them first or
  // the built-in defaults are returned (docs/fastdds.md#profile-loading). dds.profiles
  // comes after, so its default profiles win over the environment's.
  factory->load_profiles();
  note_environment_profiles(id.name);
  if (!cfg.profiles.empty()) {
    if (factory->load_XML_profiles_file(cfg.profiles) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("dds.profiles: Fast DDS refused the XML profiles file '" + cfg.profiles + "'");
    // The factory's default QoS is taken from the default profile again only when reset.
    factory->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT);
  }
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(id.name);
  auto& props = qos.properties().properties();
  props.emplace_back(kPropRole, role_name(id.role), true);
  props.emplace_back(kPropHost, host_name(), true);
  props.emplace_back(kPropPid, std::to_string(::getpid()), true);
  props.emplace_back(kPropPartition, cfg.partition, true);
  apply_profile(cfg, qos);
  if (id.role == Role::kRecorder) {
    // A recorder reads the lockstep streams reliably but is no step of the loop: once it
    // dies, its peers must forget it before a write that waits for it gives up (4 s at
    // most), about a second after the writers' 4096 samples filled (docs/fastdds.md#dead-reader).
    auto& d = qos.wire_protocol().builtin.discovery_config;
    d.leaseDuration = eprosima::fastrtps::Duration_t(cfg.recorder_lease_s);
    d.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(cfg.recorder_lease_s / 4);
  }
  const std::string identity = identity_name();
  if (cfg.security.given) add_security(qos, cfg.security, identity);
  directory_.set_secured(cfg.security.given);
  if (const std::string w = security_warning(cfg, id.name); !w.empty()) std::fprintf(stderr, "%s\n", w.c_str());
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(cfg.domain_id), qos, listener_.get(),
                                             fdds::StatusMask::none());
  if (!participant_)
    throw std::runtime_error("cannot create DDS participant '" + id.name + "' on domain " +
                             std::to_string(cfg.domain_id) + " (transport " + cfg.transport + ", discovery " +
                             cfg.discovery +
                             (cfg.security.given ? ", DDS-Security refused identity '" + identity + "' of keystore " +
                                                       cfg.security.keystore + "; hil security check " +
                                                       cfg.security.keystore + " " + identity + " says why"
                                                 : std::string()) +
                             ")");
  fdds::PublisherQos pq = participant_->get_default_publisher_qos();
  fdds::SubscriberQos sq = participant_->get_default_subscriber_qos();
  pq.partition().clear();
  sq.partition().clear();
  pq.partition().push_back(cfg.partition.c_str());
  sq.partition().push_back(cfg.partition.c_str());
  publisher_ = participant_->create_publisher(pq);
  subscriber_ = participant_->create_subscriber(sq);
  if (!publisher_ || !subscriber_)
    throw std::runtime_error("cannot create DDS publisher/subscriber for partition '" + cfg.partition + "'");
}

std::string Participant::write_failure(const char* topic, std::uint32_t rc, const MatchSet& matched) const {
  using RC = eprosima::fastrtps::types::ReturnCode_t;
  std::string why;
  if (rc == RC::RETCODE_TIMEOUT)
    why = "no room within twice the max blocking time (2 x " + std::to_string(kMaxBlockingS) +
          " s): a reliable reader acknowledged none of the writer's last samples (it hangs, or died and is not "
          "forgotten yet)";
  else if (rc == RC::RETCODE_OUT_OF_RESOURCES)
    why = "Fast DDS is out of resources for it";
  else
    why = "Fast DDS refused it (return code " + std::to_string(rc) + ")";
  std::vector<std::string> names;
  for (const Guid& g : matched.remotes()) {
    const std::string n = directory_.name_of(g);
    names.push_back(n.empty() ? "participant " + to_string(prefix_of(g)) : n);
  }
  std::sort(names.begin(), names.end());
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return std::string(topic) + " not written: " + why + " (matched readers: " + (list.empty() ? "none" : list) + ")";
}

Participant::~Participant() {
  // Contained entities first (endpoints are owned and deleted by their holders).
  if (participant_) {
    const StallScope stall("deleting participant", id_.name.c_str());
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  // What Fast DDS logged is printed before the process may leave (hil::cli::leave).
  fdds::Log::Flush();
}

fdds::Topic* Participant::topic_for(const std::string& name, fdds::TypeSupport (*make)()) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  fdds::TypeSupport ts = make();
  ts.register_type(participant_);
  auto* t = participant_->create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("cannot create DDS topic " + name);
  topics_[name] = t;
  return t;
}

fdds::DataWriter* Participant::make_writer(fdds::Topic* t, const TopicInfo& info, Qos q,
                                           fdds::DataWriterListener* l, const MatchSet* m) {
  if (!info.writers.has(id_.role))
    throw std::logic_error(std::string("role ") + role_name(id_.role) + " does not write " + info.name +
                           " (writers: " + info.writers.str() + "; services/dds/include/hil/dds/topology.hpp)");
  if (q == Qos::kMonitor) throw std::logic_error("Qos::kMonitor is for readers only (writer on " + std::string(info.name) + ")");
  // The publisher's default (a user XML profile's, else Fast DDS's) for what is not set here.
  fdds::DataWriterQos wq = publisher_->get_default_datawriter_qos();
  common_endpoint_qos(q, false, wq.reliability(), wq.durability(), wq.history(), wq.resource_limits());
  wq.data_sharing().off();
  wq.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  // The default 3 s heartbeat repairs a lost sample on a fast stream far too late.
  wq.reliable_writer_qos().times.heartbeatPeriod = {0, 20000000};
  wq.reliable_writer_qos().times.nackResponseDelay = {0, 0};
  if (const double d = deadline_s(info, q); d > 0) wq.deadline().period = eprosima::fastrtps::Duration_t(d);
  auto* w = publisher_->create_datawriter(t, wq, l, fdds::StatusMask::publication_matched());
  if (!w) throw std::runtime_error("cannot create DDS writer on " + t->get_name() + refused_by_access_control());
  std::lock_guard<std::mutex> lock(mutex_);
  endpoints_.push_back({&info, true, m, w, q});
  return w;
}

fdds::DataReader* Participant::make_reader(fdds::Topic* t, const TopicInfo& info, Qos q,
                                           fdds::DataReaderListener* l, const MatchSet* m,
                                           const std::atomic<std::uint64_t>* missed) {
  if (!info.readers.has(id_.role))
    throw std::logic_error(std::string("role ") + role_name(id_.role) + " does not read " + info.name +
                           " (readers: " + info.readers.str() + "; services/dds/include/hil/dds/topology.hpp)");
  fdds::DataReaderQos rq = subscriber_->get_default_datareader_qos();
  common_endpoint_qos(q, true, rq.reliability(), rq.durability(), rq.history(), rq.resource_limits());
  rq.data_sharing().off();
  const double deadline = deadline_s(info, q);
  if (deadline > 0) rq.deadline().period = eprosima::fastrtps::Duration_t(deadline);
  auto mask = fdds::StatusMask::subscription_matched();
  if (deadline > 0) mask << fdds::StatusMask::requested_deadline_missed();
  auto* r = subscriber_->create_datareader(t, rq, l, mask);
  if (!r) throw std::runtime_error("cannot create DDS reader on " + t->get_name() + refused_by_access_control());
  std::lock_guard<std::mutex> lock(mutex_);
  endpoints_.push_back({&info, false, m, r, q, missed});
  return r;
}

std::string Participant::identity_name() const {
  // A service is the identity of its name (app::dds_config); a tool that names none is
  // the identity of its role ("operator", "monitor").
  return cfg_.security.identity.empty() ? role_name(id_.role) : cfg_.security.identity;
}

std::string Participant::refused_by_access_control() const {
  if (!cfg_.security.given) return "";
  return ": refused by DDS-Security access control (identity '" + identity_name() + "' of keystore " + cfg_.security.keystore +
         " has no grant for it; docs/security.md#roles)";
}

void Participant::destroy(fdds::DataWriter* w) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    endpoints_.erase(std::remove_if(endpoints_.begin(), endpoints_.end(), [w](const Endpoint& e) { return e.entity == w; }),
                     endpoints_.end());
  }
  if (!w || !publisher_) return;
  const StallScope stall("deleting the writer of", w->get_topic()->get_name().c_str());
  publisher_->delete_datawriter(w);
}

void Participant::destroy(fdds::DataReader* r) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    endpoints_.erase(std::remove_if(endpoints_.begin(), endpoints_.end(), [r](const Endpoint& e) { return e.entity == r; }),
                     endpoints_.end());
  }
  if (!r || !subscriber_) return;
  const StallScope stall("deleting the reader of", r->get_topicdescription()->get_name().c_str());
  subscriber_->delete_datareader(r);
}

double Participant::deadline_s(const TopicInfo& topic, Qos q) const {
  // The loop's streams only (operator commands and heartbeats have no period).
  if (!run_ || clock_ != ClockMode::kRealtime || q == Qos::kCommand || q == Qos::kHeartbeat || q == Qos::kMonitor)
    return 0.0;
  // The writer's period: the plant steps at dt, the controller and the gateway at theirs.
  const std::string name = topic.name;
  const RunConfig& r = *run_;
  auto or_dt = [&r](double p) { return p > 0 ? p : r.dt_s; };
  double period = 0.0;
  // (hil/clock has none: a follower notices a silent clock itself, sim_clock.hpp.)
  if (name == "hil/plant_state") period = r.dt_s;
  else if (name == "hil/actuator_command" || name == "hil/controller_status") period = or_dt(r.controller_period_s);
  else if (name == "hil/actuator_state") period = or_dt(r.gateway_period_s);
  // Periods are simulated time: on the wall they take period / time_scale; as fast as
  // possible (0) has no period to miss.
  period = r.wall_period(period);
  return period > 0 ? kDeadlinePeriods * period : 0.0;
}

std::uint64_t Participant::missed_deadlines() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::uint64_t n = 0;
  for (const Endpoint& e : endpoints_)
    if (e.missed) n += e.missed->load();
  return n;
}

GuidPrefix Participant::prefix() const { return prefix_of(participant_->guid().guidPrefix); }

std::vector<std::string> Participant::unmatched(const std::vector<std::string>& peers) const {
  // The prefix of each expected peer in this partition, by its announced name.
  std::map<std::string, GuidPrefix> prefix;
  for (const PeerInfo& p : directory_.participants())
    if (p.partition == cfg_.partition) prefix[p.name] = p.prefix;
  // Secured: discovered, but its authentication not (yet) reported.
  std::map<std::string, GuidPrefix> pending;
  for (const PeerInfo& p : directory_.unauthenticated())
    if (p.partition == cfg_.partition) pending[p.name] = p.prefix;
  std::vector<std::string> missing;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Endpoint& e : endpoints_) {
    if (!e.topic->handshake) continue;
    const Roles& other = e.writer ? e.topic->readers : e.topic->writers;
    for (const std::string& peer : peers) {
      if (peer == id_.name) continue;
      const auto role = role_of(peer);
      if (!role || !other.has(*role)) continue;
      const auto it = prefix.find(peer);
      if (it != prefix.end() && e.matches->has_participant(it->second)) continue;
      const auto un = pending.find(peer);
      if (it == prefix.end() && un != pending.end()) {
        // Fast DDS matches a secured participant's endpoints only once it authenticated
        // (access control checks them with its permissions): matched means authenticated,
        // whatever the callback said.
        if (e.matches->has_participant(un->second)) continue;
        missing.push_back(std::string(e.topic->name) + (e.writer ? " writer -> " : " reader <- ") + peer +
                          " (discovered, not authenticated: its DDS-Security handshake has not completed; "
                          "docs/fastdds.md#security-handshake-stall)");
        continue;
      }
      // Why not, from what discovery found (docs/fastdds.md#silent-mismatches).
      const LocalEndpoint mine{e.topic->name, e.topic->type, e.writer, true, e.qos == Qos::kCommand ? 1 : 0,
                               cfg_.partition};
      missing.push_back(std::string(e.topic->name) + (e.writer ? " writer -> " : " reader <- ") + peer + " (" +
                        explain_unmatched(directory_, mine, peer, id_.name) + ")");
    }
  }
  return missing;
}

DiscoveryServer::DiscoveryServer(int domain, int id, const ServerAddress& listen)
    : listener_(std::make_unique<Participant::Listener>(directory_)) {
  if (id < 0 || id > 255) throw std::runtime_error("discovery server id " + std::to_string(id) + ": expected 0..255");
  if (!is_ipv4(listen.ip) || listen.ip == "0.0.0.0")
    throw std::runtime_error("discovery server address '" + listen.ip + "': expected the IPv4 address of one interface");
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name("discovery-server-" + std::to_string(id));
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  qos.transport().user_transports.push_back(udp({listen.ip}));
  auto& b = qos.wire_protocol().builtin;
  b.initialPeersList.clear();
  b.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::SERVER;
  b.discovery_config.m_DiscoveryServers.clear();
  b.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(kDefaultLeaseDurationS);
  b.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(kAnnouncementPeriodS);
  b.metatrafficUnicastLocatorList.clear();
  b.metatrafficUnicastLocatorList.push_back(udp_locator(listen.ip, listen.port));
  rtps::get_server_client_default_guidPrefix(id, qos.wire_protocol().prefix);
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain), qos, listener_.get(),
                                             fdds::StatusMask::none());
  if (!participant_)
    throw std::runtime_error("cannot start a discovery server on " + listen.ip + ":" + std::to_string(listen.port) +
                             " (id " + std::to_string(id) + "): the address is not this host's or the port is in use");
}

DiscoveryServer::~DiscoveryServer() {
  if (participant_) fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace hil::dds
