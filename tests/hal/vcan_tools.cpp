#include "vcan_tools.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace stride::test {

namespace {
// An extended id no test uses, so that the marker never matches a test's standard-id filters.
constexpr std::uint32_t kMarkerId = 0x1FFF'FFF0;
constexpr const char* kMarkerText = "1FFFFFF0#";
}  // namespace

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  if (rc == -1 || !WIFEXITED(rc)) return -1;
  return WEXITSTATUS(rc);
}

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::string candump_text(const hal::CanFrame& f) {
  char buf[16 + 2 * hal::CanFrame::kMaxFdLen];
  int n = std::snprintf(buf, sizeof(buf), f.extended ? "%08X#" : "%03X#", f.id);
  for (std::size_t i = 0; i < f.len; ++i) {
    n += std::snprintf(buf + n, sizeof(buf) - static_cast<std::size_t>(n), "%02X", f.data[i]);
  }
  return buf;
}

Candump::Candump(std::string interface) : interface_(std::move(interface)) {
  char path[] = "/tmp/stride-candump-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) throw std::runtime_error("mkstemp failed");
  path_ = path;
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    dup2(fd, STDOUT_FILENO);
    execlp("candump", "candump", "-L", interface_.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fd);
  // Send markers until candump has logged one: then it is bound and every later frame is seen.
  hal::SocketCanOptions o;
  o.interface = interface_;
  o.error_frames = false;
  hal::SocketCanBus marker(o);
  hal::CanFrame m;
  m.id = kMarkerId;
  m.extended = true;
  m.len = 0;
  for (int i = 0; i < 100; ++i) {
    marker.send(std::span<const hal::CanFrame>(&m, 1));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(path_);
    std::string line;
    while (std::getline(in, line)) {
      if (line.find(kMarkerText) != std::string::npos) return;
    }
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
  throw std::runtime_error("candump did not start on " + interface_);
}

Candump::~Candump() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (!path_.empty()) unlink(path_.c_str());
}

std::vector<std::string> Candump::read_lines() const {
  std::vector<std::string> lines;
  std::ifstream in(path_);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find(kMarkerText) != std::string::npos) continue;
    // "(1797085425.046475) vcan0 123#DEADBEEF" -> "vcan0 123#DEADBEEF"
    const auto close_paren = line.find(") ");
    lines.push_back(close_paren == std::string::npos ? line : line.substr(close_paren + 2));
  }
  return lines;
}

std::vector<std::string> Candump::stop(std::size_t expected, int timeout_ms) {
  const std::int64_t deadline = now_ns() + std::int64_t{timeout_ms} * 1'000'000;
  while (read_lines().size() < expected && now_ns() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // candump flushes each line; SIGINT makes it exit cleanly.
  kill(pid_, SIGINT);
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
  return read_lines();
}

std::size_t receive_for(hal::SocketCanBus& bus, std::span<hal::CanFrame> out, std::size_t want,
                        int timeout_ms) {
  const std::int64_t deadline = now_ns() + std::int64_t{timeout_ms} * 1'000'000;
  std::size_t got = 0;
  want = std::min(want, out.size());
  while (true) {
    got += bus.receive(out.subspan(got));
    const std::int64_t left_ns = deadline - now_ns();
    if (got >= want || left_ns <= 0) return got;
    pollfd p{bus.fd(), POLLIN, 0};
    poll(&p, 1, static_cast<int>(left_ns / 1'000'000) + 1);
  }
}

bool pump_until(hal::SocketCanBus& bus, const std::function<bool()>& pred, int timeout_ms) {
  const std::int64_t deadline = now_ns() + std::int64_t{timeout_ms} * 1'000'000;
  std::array<hal::CanFrame, 16> sink;
  while (true) {
    bus.receive(sink);
    if (pred()) return true;
    const std::int64_t left_ns = deadline - now_ns();
    if (left_ns <= 0) return false;
    pollfd p{bus.fd(), POLLIN, 0};
    poll(&p, 1, static_cast<int>(std::min<std::int64_t>(left_ns / 1'000'000 + 1, 50)));
  }
}

}  // namespace stride::test
