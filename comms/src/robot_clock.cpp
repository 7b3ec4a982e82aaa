#include "stride/comms/robot_clock.hpp"

#include <condition_variable>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <mutex>
#include <vector>

#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride_msgsPubSubTypes.h"

namespace stride::comms {
namespace {

namespace msg = stride_msgs::msg;

// Takes every sample of one topic and passes its stamp on.
template <class M>
class StampListener : public dds::DataReaderListener {
 public:
  explicit StampListener(std::function<void(std::int64_t)> on_stamp)
      : on_stamp_(std::move(on_stamp)) {}
  void on_data_available(dds::DataReader* reader) override {
    M m;
    dds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) on_stamp_(to_ns(m.header().stamp()));
    }
  }

 private:
  std::function<void(std::int64_t)> on_stamp_;
};

}  // namespace

struct RobotClock::Impl {
  explicit Impl(Participant& p) : participant(p) {
    auto on_stamp = [this](std::int64_t t) { update(t); };
    add<msg::CycleTiming, msg::CycleTimingPubSubType>(topic::kCycleTiming, on_stamp);
    add<msg::SupervisorState, msg::SupervisorStatePubSubType>(topic::kSupervisor, on_stamp);
    add<msg::EstimatorState, msg::EstimatorStatePubSubType>(topic::kEstimator, on_stamp);
  }
  ~Impl() {
    for (dds::DataReader* r : readers) participant.subscriber().delete_datareader(r);
  }

  template <class M, class PubSubType>
  void add(const char* name, const std::function<void(std::int64_t)>& on_stamp) {
    auto l = std::make_unique<StampListener<M>>(on_stamp);
    dds::DataReader& r =
        participant.reader<PubSubType>(name, QosClass::kTelemetry, 1, /*best_effort=*/true);
    r.set_listener(l.get());
    readers.push_back(&r);
    listeners.push_back(std::move(l));
  }

  void update(std::int64_t stamp_ns) {
    bool first = false;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      // Topics arrive interleaved: keep the newest stamp (the clock never runs backwards).
      const auto now = std::chrono::steady_clock::now();
      first = !stamp;
      if (!stamp || stamp_ns >= *stamp + elapsed_ns(now)) {
        stamp = stamp_ns;
        received = now;
      }
    }
    if (first) known.notify_all();
  }
  std::int64_t elapsed_ns(std::chrono::steady_clock::time_point now) const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(now - received).count();
  }

  Participant& participant;
  std::vector<std::unique_ptr<dds::DataReaderListener>> listeners;
  std::vector<dds::DataReader*> readers;
  mutable std::mutex mutex;
  mutable std::condition_variable known;  // the first stamp came
  std::optional<std::int64_t> stamp;
  std::chrono::steady_clock::time_point received{};
};

RobotClock::RobotClock(Participant& participant) : impl_(std::make_unique<Impl>(participant)) {}
RobotClock::~RobotClock() = default;

bool RobotClock::wait(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  return impl_->known.wait_for(lock, timeout, [this] { return impl_->stamp.has_value(); });
}

std::optional<std::int64_t> RobotClock::now_ns() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!impl_->stamp) return std::nullopt;
  return *impl_->stamp + impl_->elapsed_ns(std::chrono::steady_clock::now());
}

}  // namespace stride::comms
