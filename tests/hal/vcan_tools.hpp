// Helpers for the vcan tests: shell commands (ip, tc, cansend), a candump capture, waiting for
// frames without spinning (user-mode Linux has one CPU: a spinning test starves its peers).
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "stride/hal/can_frame.hpp"
#include "stride/hal/socketcan_bus.hpp"

namespace stride::test {

// Runs `cmd` with /bin/sh and returns its exit status (-1 if it could not run).
int sh(const std::string& cmd);

std::int64_t now_ns();

// "ID#DATA" as candump -L and cansend write it: 3 hex digits for standard ids, 8 for extended,
// data in upper-case hex.
std::string candump_text(const hal::CanFrame& frame);

// `candump -L <interface>` writing to a temporary file. The constructor returns once candump is
// demonstrably listening (it has logged a marker frame sent for the purpose).
class Candump {
 public:
  explicit Candump(std::string interface);
  ~Candump();
  Candump(const Candump&) = delete;
  Candump& operator=(const Candump&) = delete;
  // Waits until `expected` frames (markers excluded) are logged or `timeout_ms` passes, stops
  // candump and returns the lines as "<interface> ID#DATA", without timestamps and markers.
  std::vector<std::string> stop(std::size_t expected, int timeout_ms = 3000);

 private:
  std::vector<std::string> read_lines() const;
  std::string interface_;
  std::string path_;
  pid_t pid_ = -1;
};

// Calls bus.receive() until `want` frames are in `out` or `timeout_ms` passes, sleeping in poll()
// on the socket in between. Returns how many frames were received.
std::size_t receive_for(hal::SocketCanBus& bus, std::span<hal::CanFrame> out, std::size_t want,
                        int timeout_ms);

// Calls bus.receive() (discarding data frames) until pred() holds or `timeout_ms` passes.
bool pump_until(hal::SocketCanBus& bus, const std::function<bool()>& pred, int timeout_ms);

}  // namespace stride::test
