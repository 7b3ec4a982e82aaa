// One Fast DDS domain participant per process, configured from the robot config's `dds:` section:
// builtin transports off, then shared memory (same machine) and UDPv4 restricted to the
// configured interfaces (127.0.0.1 only by default), so that a fresh install speaks to this
// machine and nobody else. Types are registered and topics created once, on first use.
//
// Two environment variables override the config, for test rigs that run the firmware, the
// simulator and the tools side by side on a domain of their own: STRIDE_DDS_DOMAIN=N (0..232)
// and STRIDE_DDS_SHM=0 (UDP on the allowed interfaces only). Unset, the config holds.
//
// Not real-time: everything here allocates and may block. The real-time thread talks to
// TelemetryBridge::push() only.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <mutex>
#include <string>

#include "stride/comms/topics.hpp"
#include "stride/firmware/dds_config.hpp"

namespace stride::comms {

namespace dds = eprosima::fastdds::dds;

class Participant {
 public:
  // Throws std::runtime_error when the participant cannot be created (the message says why) or
  // an override in the environment is malformed.
  Participant(const firmware::DdsConfig& config, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds::DomainParticipant& get() { return *participant_; }
  dds::Publisher& publisher() { return *publisher_; }
  dds::Subscriber& subscriber() { return *subscriber_; }
  std::uint32_t domain_id() const { return domain_id_; }

  // The topic `name` of type PubSubType (e.g. stride_msgs::msg::JointStatesPubSubType), created
  // on first use.
  template <class PubSubType>
  dds::Topic& topic(const std::string& name) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = topics_.find(name); it != topics_.end()) return *it->second;
    dds::TypeSupport type(new PubSubType());
    return create_topic(name, type);
  }

  template <class PubSubType>
  dds::DataWriter& writer(const std::string& name, QosClass qos, int depth = 1) {
    return create_writer(topic<PubSubType>(name), qos, depth);
  }
  // best_effort: a reader that never makes the writer resend (live views).
  template <class PubSubType>
  dds::DataReader& reader(const std::string& name, QosClass qos, int depth = 1,
                          bool best_effort = false) {
    return create_reader(topic<PubSubType>(name), qos, depth, best_effort);
  }

 private:
  dds::Topic& create_topic(const std::string& name, dds::TypeSupport& type);
  dds::DataWriter& create_writer(dds::Topic& topic, QosClass qos, int depth);
  dds::DataReader& create_reader(dds::Topic& topic, QosClass qos, int depth, bool best_effort);

  std::uint32_t domain_id_;
  double heartbeat_period_s_;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, dds::Topic*> topics_;
};

// The Fast DDS QoS of a class (see topics.hpp). `depth` sizes the KEEP_LAST history of kTelemetry
// and kEvent; a reader's kTelemetry/kEvent history with depth <= 0 is KEEP_ALL (recorders).
// `heartbeat_period_s`: the reliable writers' (firmware::DdsConfig::heartbeat_period_s).
dds::DataWriterQos writer_qos(QosClass qos, int depth, double heartbeat_period_s = 0.1);
dds::DataReaderQos reader_qos(QosClass qos, int depth, bool best_effort);

// A domain id for a test process: 100 + pid % 132, so that tests running side by side seldom
// share one (the unit tests that would hear each other hold a ctest resource lock) and anything
// else on the machine, which uses 0 by default, is not heard.
std::uint32_t test_domain_id();

// A DdsConfig on `domain_id` with the default (loopback-only) transports.
firmware::DdsConfig loopback_config(std::uint32_t domain_id);

// `config` with the environment's overrides (STRIDE_DDS_DOMAIN, STRIDE_DDS_SHM) applied.
firmware::DdsConfig with_environment(firmware::DdsConfig config);

}  // namespace stride::comms
