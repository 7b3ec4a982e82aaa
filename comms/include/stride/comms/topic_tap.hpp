// Reading any stride topic as rows of named columns, for the tools: stride-echo prints them,
// stride-record writes them as CSV (one file per topic, one header). Column names are the
// message's field names, nested with '.', vectors as .x/.y/.z (.w for quaternions) or .0, .1, ...;
// per-joint fields as <joint name>.<field>. A message whose sequence has variable length is one
// row per element (footsteps: one row per queued step) or its elements flattened (joints, topics).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "stride/comms/topics.hpp"

namespace eprosima::fastdds::dds {
class DataReader;
}

namespace stride::comms {

class Participant;

class RowWriter {
 public:
  virtual ~RowWriter() = default;
  virtual void begin_row() = 0;
  virtual void end_row() = 0;
  virtual void col(std::string_view name, double v) = 0;
  virtual void col(std::string_view name, std::int64_t v) = 0;
  virtual void col(std::string_view name, std::uint64_t v) = 0;
  virtual void col(std::string_view name, bool v) = 0;
  virtual void col(std::string_view name, std::string_view v) = 0;
  // The integer widths of the messages all map to the two 64-bit ones.
  void col(std::string_view name, std::int32_t v) { col(name, static_cast<std::int64_t>(v)); }
  void col(std::string_view name, std::int16_t v) { col(name, static_cast<std::int64_t>(v)); }
  void col(std::string_view name, std::uint32_t v) { col(name, static_cast<std::uint64_t>(v)); }
  void col(std::string_view name, std::uint8_t v) { col(name, static_cast<std::uint64_t>(v)); }
  void col(std::string_view name, const char* v) { col(name, std::string_view(v)); }
};

// What DDS says about a sample besides its contents.
struct SampleMeta {
  std::array<std::uint8_t, 16> writer{};  // the writer's GUID: sequence numbers are per writer
  std::uint64_t sequence = 0;             // the writer's sequence number, from 1, no gaps
  std::int64_t source_timestamp_ns = 0;   // the writer's wall clock at write()
  std::int64_t stamp_ns = 0;              // the message's header stamp (the cycle's time)
};

using EmitRows = std::function<void(RowWriter&)>;

// One reader of one topic whose samples come out as rows.
class TopicTap {
 public:
  virtual ~TopicTap() = default;
  // Takes every sample available now; returns how many.
  virtual std::size_t drain(
      const std::function<void(const SampleMeta&, const EmitRows&)>& on_sample) = 0;
  virtual eprosima::fastdds::dds::DataReader& reader() = 0;
  virtual const TopicInfo& info() const = 0;
};

// depth <= 0: keep everything until taken (recording); best_effort: a live view that never
// makes the writer resend.
std::unique_ptr<TopicTap> make_tap(Participant& participant, const TopicInfo& topic,
                                   bool best_effort, int depth);

}  // namespace stride::comms
