// stride-echo: prints a stride topic live.
//
//   stride-echo TOPIC [--count N] [--max-rate HZ] [--best-effort] [--timeout S]
//               [--config robot.yaml | --domain N] [--interfaces A,B]
//   stride-echo --list
//
// TOPIC: the short name (estimator, cmd/arm), the ROS 2 name (/stride/estimator) or the DDS name
// (rt/stride/estimator). Each sample: a line "--- TOPIC seq N stamp T s", then "field: value".
// --max-rate skips samples to print at most that many per second (a 500 Hz topic is a lot to
// read); --best-effort reads without making the robot's writer resend. Exit status: 0, 2 bad
// usage, 3 --timeout passed without a sample.
#include <csignal>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>

#include "stride/comms/participant.hpp"
#include "stride/comms/topic_tap.hpp"
#include "stride/comms/topics.hpp"
#include "tool_options.hpp"

namespace {

using namespace stride::comms;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

class Printer final : public RowWriter {
 public:
  void begin_row() override { ++row_; }
  void end_row() override {}
  void col(std::string_view n, double v) override { line(n, "%.9g", v); }
  void col(std::string_view n, std::int64_t v) override { line(n, "%" PRId64, v); }
  void col(std::string_view n, std::uint64_t v) override { line(n, "%" PRIu64, v); }
  void col(std::string_view n, bool v) override { line(n, "%s", v ? "true" : "false"); }
  void col(std::string_view n, std::string_view v) override {
    std::printf("%s%.*s: \"%.*s\"\n", prefix(), static_cast<int>(n.size()), n.data(),
                static_cast<int>(v.size()), v.data());
  }
  void reset() { row_ = 0; }

 private:
  template <class T>
  void line(std::string_view n, const char* fmt, T v) {
    std::printf("%s%.*s: ", prefix(), static_cast<int>(n.size()), n.data());
    std::printf(fmt, v);
    std::printf("\n");
  }
  const char* prefix() {
    // Rows after the first (one per queued footstep...) are numbered.
    if (row_ <= 1) return "";
    std::snprintf(buf_, sizeof buf_, "[%d] ", row_ - 1);
    return buf_;
  }
  int row_ = 0;
  char buf_[16] = {};
};

int usage(const char* why) {
  if (why) std::fprintf(stderr, "stride-echo: %s\n", why);
  std::fprintf(stderr,
               "usage: stride-echo TOPIC [--count N] [--max-rate HZ] [--best-effort] "
               "[--timeout S]\n"
               "       stride-echo --list\n%s",
               tools::kDdsUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  tools::DdsOptions dds_options;
  std::string topic_name;
  long count = 0;
  double max_rate_hz = 0.0, timeout_s = 0.0;
  bool best_effort = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string error;
    if (tools::parse_dds_option(argc, argv, i, dds_options, error)) {
      if (!error.empty()) return usage(error.c_str());
    } else if (a == "--list") {
      for (const TopicInfo& t : all_topics()) {
        std::printf("%-22s %-30s %s\n", t.name, t.dds_name, t.type_name);
      }
      return 0;
    } else if (a == "--count" && i + 1 < argc) {
      count = std::strtol(argv[++i], nullptr, 10);
    } else if (a == "--max-rate" && i + 1 < argc) {
      max_rate_hz = std::strtod(argv[++i], nullptr);
    } else if (a == "--timeout" && i + 1 < argc) {
      timeout_s = std::strtod(argv[++i], nullptr);
    } else if (a == "--best-effort") {
      best_effort = true;
    } else if (a == "-h" || a == "--help") {
      usage(nullptr);
      return 0;
    } else if (topic_name.empty() && !a.empty() && a[0] != '-') {
      topic_name = a;
    } else {
      return usage(("unknown argument '" + a + "'").c_str());
    }
  }
  if (topic_name.empty()) return usage("no topic given (--list shows them)");
  const std::optional<TopicInfo> topic = find_topic(topic_name);
  if (!topic) return usage(("no topic '" + topic_name + "' (--list shows them)").c_str());

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    Participant participant(tools::dds_config(dds_options), "stride-echo");
    std::unique_ptr<TopicTap> tap = make_tap(participant, *topic, best_effort, 100);
    Printer printer;
    long printed = 0;
    const auto start = std::chrono::steady_clock::now();
    auto next_print = start;
    while (!g_stop && (count <= 0 || printed < count)) {
      tap->drain([&](const SampleMeta& meta, const EmitRows& emit) {
        if (count > 0 && printed >= count) return;
        const auto now = std::chrono::steady_clock::now();
        if (max_rate_hz > 0.0 && now < next_print) return;
        if (max_rate_hz > 0.0) next_print = now + std::chrono::microseconds(
                                                      static_cast<long>(1e6 / max_rate_hz));
        std::printf("--- %s seq %" PRIu64 " stamp %.9f s\n", topic->dds_name, meta.sequence,
                    1e-9 * static_cast<double>(meta.stamp_ns));
        printer.reset();
        emit(printer);
        ++printed;
      });
      if (timeout_s > 0.0 && printed == 0 &&
          std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout_s)) {
        std::fprintf(stderr, "stride-echo: nothing on %s within %.1f s (domain %u)\n",
                     topic->dds_name, timeout_s, participant.domain_id());
        return 3;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return 0;
  } catch (const stride::firmware::ConfigError& e) {
    std::fprintf(stderr, "stride-echo: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-echo: %s\n", e.what());
    return 1;
  }
}
