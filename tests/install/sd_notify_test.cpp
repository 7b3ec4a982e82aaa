// SystemdNotifier against a socket standing in for systemd's: the datagram arrives verbatim on a
// path and on an abstract name, and the watchdog interval follows $WATCHDOG_USEC / $WATCHDOG_PID.
#include "stride/firmware/sd_notify.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using stride::firmware::SystemdNotifier;

// systemd's end: a bound datagram socket. `name` starting with '@' is abstract.
class Listener {
 public:
  explicit Listener(const std::string& name) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un sa{};
    sa.sun_family = AF_UNIX;
    std::memcpy(sa.sun_path, name.data(), name.size());
    socklen_t len = offsetof(sockaddr_un, sun_path) + name.size();
    if (name[0] == '@') {
      sa.sun_path[0] = '\0';
    } else {
      ::unlink(name.c_str());
      path_ = name;
      ++len;
    }
    bound_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&sa), len) == 0;
    timeval tv{1, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Listener() {
    ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  std::string receive() const {
    char buf[256];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    return n < 0 ? std::string("<nothing>") : std::string(buf, static_cast<std::size_t>(n));
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
  std::string path_;
};

class SdNotifyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }
  void TearDown() override { SetUp(); }
};

TEST_F(SdNotifyTest, WithoutNotifySocketEverythingIsANoOp) {
  const SystemdNotifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_FALSE(n.notify("READY=1"));
  EXPECT_EQ(n.watchdog_interval_ns(), 0);
}

TEST_F(SdNotifyTest, SendsToAFilesystemSocket) {
  const std::string path = testing::TempDir() + "stride_notify_" + std::to_string(::getpid());
  const Listener l(path);
  ASSERT_TRUE(l.bound());
  ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  const SystemdNotifier n;
  ASSERT_TRUE(n.enabled());
  EXPECT_TRUE(n.notify("READY=1\nSTATUS=running"));
  EXPECT_EQ(l.receive(), "READY=1\nSTATUS=running");
}

TEST_F(SdNotifyTest, SendsToAnAbstractSocket) {
  const std::string name = "@stride_notify_" + std::to_string(::getpid());
  const Listener l(name);
  ASSERT_TRUE(l.bound());
  ::setenv("NOTIFY_SOCKET", name.c_str(), 1);
  const SystemdNotifier n;
  EXPECT_TRUE(n.notify("WATCHDOG=1"));
  EXPECT_EQ(l.receive(), "WATCHDOG=1");
}

TEST_F(SdNotifyTest, RelativeOrMissingSocketIsRefused) {
  ::setenv("NOTIFY_SOCKET", "relative/path", 1);
  EXPECT_FALSE(SystemdNotifier().enabled());
  ::setenv("NOTIFY_SOCKET", "/nonexistent/stride_notify", 1);
  EXPECT_FALSE(SystemdNotifier().notify("READY=1"));
}

TEST_F(SdNotifyTest, WatchdogIntervalIsHalfOfWatchdogUsec) {
  ::setenv("WATCHDOG_USEC", "2000000", 1);
  EXPECT_EQ(SystemdNotifier().watchdog_interval_ns(), 1'000'000'000);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  EXPECT_EQ(SystemdNotifier().watchdog_interval_ns(), 1'000'000'000);
}

TEST_F(SdNotifyTest, WatchdogForAnotherProcessOrMalformedIsIgnored) {
  ::setenv("WATCHDOG_USEC", "2000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  EXPECT_EQ(SystemdNotifier().watchdog_interval_ns(), 0);
  ::unsetenv("WATCHDOG_PID");
  ::setenv("WATCHDOG_USEC", "2s", 1);
  EXPECT_EQ(SystemdNotifier().watchdog_interval_ns(), 0);
}

}  // namespace
