#include "stride/comms/localization_publisher.hpp"

#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride_msgsPubSubTypes.h"

namespace stride::comms {

struct LocalizationPublisher::Impl {
  explicit Impl(Participant& p)
      : participant(p),
        writer(&p.writer<stride_msgs::msg::LocalizationPoseCommandPubSubType>(
            topic::kLocalizationPose, QosClass::kStream)) {}
  ~Impl() { participant.publisher().delete_datawriter(writer); }
  Participant& participant;
  dds::DataWriter* writer;
  stride_msgs::msg::LocalizationPoseCommand m;
};

LocalizationPublisher::LocalizationPublisher(Participant& participant)
    : impl_(std::make_unique<Impl>(participant)) {}
LocalizationPublisher::~LocalizationPublisher() = default;

bool LocalizationPublisher::publish(const firmware::LocalizationPoseCommand& estimate) {
  to_msg(estimate, impl_->m);
  if (!impl_->writer->write(&impl_->m)) return false;
  ++published_;
  return true;
}

}  // namespace stride::comms
