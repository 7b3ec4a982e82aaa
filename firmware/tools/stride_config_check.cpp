// stride-config-check: validates robot configs and prints what the firmware would run.
//   stride-config-check robot.yaml [more.yaml...]
// Exit 0 when every file is valid (summary with bus loads on stdout), 1 when one is not (the
// message, naming file, line and key, on stderr), 2 on a usage error.
#include <cstdio>
#include <exception>

#include "stride/firmware/config.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: %s robot.yaml [more.yaml...]\n", argv[0]);
    return 2;
  }
  int status = 0;
  for (int i = 1; i < argc; ++i) {
    try {
      const stride::firmware::RobotConfig config = stride::firmware::load_robot_config(argv[i]);
      std::printf("%s: OK\n%s", argv[i], stride::firmware::summary(config).c_str());
    } catch (const stride::firmware::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      status = 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", argv[i], e.what());
      status = 1;
    }
  }
  return status;
}
