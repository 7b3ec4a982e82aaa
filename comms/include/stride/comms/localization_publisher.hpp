// Localization estimates onto rt/stride/cmd/localization_pose, as an external localization system
// would send them to the robot: the simulator's vcan mode publishes its LocalizationSource with
// it (stride-sim vcan --dds). Each estimate is stamped with the instant it describes, on the
// robot's clock. Not real-time: write() may allocate and stall.
#pragma once

#include <cstdint>
#include <memory>

#include "stride/firmware/commands.hpp"

namespace stride::comms {

class Participant;

class LocalizationPublisher {
 public:
  explicit LocalizationPublisher(Participant& participant);
  ~LocalizationPublisher();
  LocalizationPublisher(const LocalizationPublisher&) = delete;
  LocalizationPublisher& operator=(const LocalizationPublisher&) = delete;

  // False when the write failed.
  bool publish(const firmware::LocalizationPoseCommand& estimate);
  std::uint64_t published() const { return published_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t published_ = 0;
};

}  // namespace stride::comms
