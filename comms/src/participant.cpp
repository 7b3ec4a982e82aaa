#include "stride/comms/participant.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

namespace stride::comms {

namespace {

using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;

constexpr int kEventDepth = 256;

// The kernel silently caps SO_RCVBUF / SO_SNDBUF at these limits (socket(7)); Fast DDS does not
// say what it got, so a request above them is reported here, once per participant.
void warn_if_capped(std::uint32_t requested_bytes) {
  for (const char* limit : {"net.core.rmem_max", "net.core.wmem_max"}) {
    std::string path = std::string("/proc/sys/") + limit;
    for (char& c : path) c = c == '.' ? '/' : c;
    std::ifstream f(path);
    std::uint64_t max_bytes = 0;
    if (!(f >> max_bytes) || max_bytes >= requested_bytes) continue;
    std::fprintf(stderr,
                 "stride: warning: dds.socket_buffer_bytes %u is above %s (%llu): the kernel "
                 "gives the UDP sockets at most that (raise it with sysctl)\n",
                 requested_bytes, limit, static_cast<unsigned long long>(max_bytes));
  }
}

}  // namespace

Participant::Participant(const firmware::DdsConfig& configured, const std::string& name)
    : domain_id_(with_environment(configured).domain_id),
      heartbeat_period_s_(configured.heartbeat_period_s) {
  const firmware::DdsConfig config = with_environment(configured);
  dds::DomainParticipantQos qos;
  qos.name(name);
  // Builtin transports would listen on every interface; the configured ones only.
  qos.transport().use_builtin_transports = false;
  if (config.shared_memory) {
    auto shm = std::make_shared<SharedMemTransportDescriptor>();
    // The default 512 KB segment holds about 100 joint-state samples in flight: a reader that
    // falls behind for a moment (a loaded single-CPU machine) would make the writer drop. 8 MB is
    // seconds of telemetry at 500 Hz.
    shm->segment_size(8 * 1024 * 1024);
    shm->port_queue_capacity(4096);
    // A listening port whose process has not read it for this long is taken for dead and never
    // written to again. 1 s (the default) is too short for a starved single-CPU machine (the
    // vcan runner's user-mode Linux while other processes start); a process that really died
    // is cleaned up later, that is all.
    shm->healthy_check_timeout_ms(10'000);
    qos.transport().user_transports.push_back(shm);
  }
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  for (const std::string& address : config.interfaces) udp->interfaceWhiteList.push_back(address);
  if (config.socket_buffer_bytes != 0) {
    udp->sendBufferSize = config.socket_buffer_bytes;
    udp->receiveBufferSize = config.socket_buffer_bytes;
    warn_if_capped(config.socket_buffer_bytes);
  }
  qos.transport().user_transports.push_back(udp);

  dds::DomainParticipantFactory* factory = dds::DomainParticipantFactory::get_instance();
  participant_ = factory->create_participant(static_cast<dds::DomainId_t>(config.domain_id), qos);
  if (participant_ == nullptr) {
    throw std::runtime_error("Fast DDS: cannot create a participant on domain " +
                             std::to_string(config.domain_id) +
                             " (is /dev/shm mounted and the loopback interface up?)");
  }
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("Fast DDS: cannot create a publisher or subscriber");
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

dds::Topic& Participant::create_topic(const std::string& name, dds::TypeSupport& type) {
  // Registering a type twice under the same name is accepted by Fast DDS (same type).
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("Fast DDS: cannot register type " + type.get_type_name());
  }
  dds::Topic* t = participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("Fast DDS: cannot create topic " + name);
  topics_.emplace(name, t);
  return *t;
}

dds::DataWriter& Participant::create_writer(dds::Topic& topic, QosClass qos, int depth) {
  dds::DataWriter* w =
      publisher_->create_datawriter(&topic, writer_qos(qos, depth, heartbeat_period_s_));
  if (w == nullptr)
    throw std::runtime_error("Fast DDS: cannot create a writer on " + topic.get_name());
  return *w;
}

dds::DataReader& Participant::create_reader(dds::Topic& topic, QosClass qos, int depth,
                                            bool best_effort) {
  dds::DataReader* r = subscriber_->create_datareader(&topic, reader_qos(qos, depth, best_effort));
  if (r == nullptr)
    throw std::runtime_error("Fast DDS: cannot create a reader on " + topic.get_name());
  return *r;
}

dds::DataWriterQos writer_qos(QosClass qos, int depth, double heartbeat_period_s) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  switch (qos) {
    case QosClass::kTelemetry:
      q.history().depth = std::max(depth, 1);
      // Transient local: a recorder that joins late (discovery takes seconds on a slow machine)
      // still gets the history's worth of samples from before; live readers ask for volatile
      // and get only what comes after.
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      break;
    case QosClass::kEvent:
      q.history().depth = std::max(depth, kEventDepth);
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      break;
    case QosClass::kLatched:
    case QosClass::kPlan:
      q.history().depth = 1;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      break;
    case QosClass::kCommand:
      q.history().depth = 1;
      break;
    case QosClass::kStream:
      q.history().depth = std::max(depth, kStreamDepth);
      break;
  }
  // A sample lost on the way (a full receive queue) is repaired after the reader's NACK, which
  // the writer's heartbeat prompts: every 3 s by default, by when a 2 s history has dropped it.
  // 100 ms (the config's default) repairs well within the history.
  q.reliable_writer_qos().times.heartbeatPeriod =
      eprosima::fastrtps::Duration_t(static_cast<long double>(heartbeat_period_s));
  // Keep-last: a full history replaces its oldest sample; write() never waits for a reader.
  q.resource_limits().max_samples = q.history().depth;
  q.resource_limits().max_samples_per_instance = q.history().depth;
  q.resource_limits().max_instances = 1;
  return q;
}

dds::DataReaderQos reader_qos(QosClass qos, int depth, bool best_effort) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind =
      best_effort ? dds::BEST_EFFORT_RELIABILITY_QOS : dds::RELIABLE_RELIABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  switch (qos) {
    case QosClass::kTelemetry:
    case QosClass::kEvent:
      if (depth <= 0) {
        // A recorder: everything, including what the writer still holds from before it joined.
        q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
        q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
        // The defaults hold 400 samples per topic: less than a second at 500 Hz for a recorder
        // busy writing its files. Samples past the limit wait unacknowledged in the writer's
        // history, which is bounded too; room for a minute here (allocated as it fills).
        q.resource_limits().max_samples = 50'000;
        q.resource_limits().max_samples_per_instance = 50'000;
        q.resource_limits().max_instances = 1;
      } else {
        q.history().depth = depth;
      }
      break;
    case QosClass::kLatched:
    case QosClass::kPlan:
      q.history().depth = std::max(depth, 1);
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      break;
    case QosClass::kCommand:
      q.history().depth = std::max(depth, 1);
      break;
    case QosClass::kStream:
      if (depth <= 0) {
        // A recorder: keep everything it has not written yet (it reads as fast as it can).
        q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
        q.resource_limits().max_samples = 50'000;
        q.resource_limits().max_samples_per_instance = 50'000;
        q.resource_limits().max_instances = 1;
      } else {
        q.history().depth = std::max(depth, kStreamDepth);
      }
      break;
  }
  return q;
}

firmware::DdsConfig with_environment(firmware::DdsConfig config) {
  if (const char* d = std::getenv("STRIDE_DDS_DOMAIN")) {
    char* end = nullptr;
    const long v = std::strtol(d, &end, 10);
    if (end == d || *end != '\0' || v < 0 || v > 232) {
      throw std::runtime_error(std::string("STRIDE_DDS_DOMAIN must be 0..232 (got '") + d + "')");
    }
    config.domain_id = static_cast<std::uint32_t>(v);
  }
  if (const char* s = std::getenv("STRIDE_DDS_SHM")) {
    const std::string v = s;
    if (v != "0" && v != "1") {
      throw std::runtime_error("STRIDE_DDS_SHM must be 0 or 1 (got '" + v + "')");
    }
    config.shared_memory = v == "1";
  }
  return config;
}

// Domains 100-231: with 250 ports a domain from 7400, the last one's ports stay below 65536.
std::uint32_t test_domain_id() { return 100 + static_cast<std::uint32_t>(getpid()) % 132; }

firmware::DdsConfig loopback_config(std::uint32_t domain_id) {
  firmware::DdsConfig c;
  c.domain_id = domain_id;
  return c;
}

}  // namespace stride::comms
