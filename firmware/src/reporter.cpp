#include "stride/firmware/reporter.hpp"

#include <cstdio>
#include <filesystem>

#include "stride/firmware/cycle_core.hpp"

namespace stride::firmware {

Reporter::Reporter(Supervisor& supervisor, const RobotConfig& config, const BlackBox* black_box,
                   ReporterOptions options)
    : supervisor_(supervisor),
      config_(config),
      black_box_(black_box),
      options_(std::move(options)) {}

Reporter::~Reporter() { stop(); }

void Reporter::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { loop(); });
}

void Reporter::stop() {
  if (running_.exchange(false)) thread_.join();
  drain();
}

double Reporter::run_time_s(std::int64_t t_ns) const {
  const std::int64_t origin = options_.origin_ns ? options_.origin_ns() : 0;
  return origin > 0 ? 1e-9 * static_cast<double>(t_ns - origin) : 0.0;
}

void Reporter::log(const std::string& line) {
  const double t = run_time_s(monotonic_now_ns());
  const std::lock_guard<std::mutex> lock(mutex_);
  std::printf("[%9.3f] %s\n", t, line.c_str());
  std::fflush(stdout);
}

void Reporter::note_command(double t_s, const std::string& command, bool accepted,
                            const std::string& note) {
  const std::lock_guard<std::mutex> lock(mutex_);
  commands_.push_back({t_s, command, accepted, note});
}

std::vector<std::string> Reporter::dump_files() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return dumps_;
}

std::vector<CommandLogEntry> Reporter::command_log() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return commands_;
}

std::string Reporter::dump(const std::string& tag) {
  if (!black_box_ || options_.black_box_dir.empty()) return "";
  std::error_code ec;
  std::filesystem::create_directories(options_.black_box_dir, ec);
  char name[64];
  std::snprintf(name, sizeof name, "blackbox_%02d_%s.csv", dump_counter_++, tag.c_str());
  std::string path = (std::filesystem::path(options_.black_box_dir) / name).string();
  std::string error;
  const std::vector<BlackBoxRecord> records = black_box_->snapshot();
  if (!BlackBox::write_csv(path, records, config_, &error)) {
    log("black box: " + error);
    return "";
  }
  log("black box: " + std::to_string(records.size()) + " cycles -> " + path);
  const std::lock_guard<std::mutex> lock(mutex_);
  dumps_.push_back(path);
  return path;
}

void Reporter::handle(const SupervisorEvent& e) {
  const double t = run_time_s(e.t_ns);
  char head[32];
  std::snprintf(head, sizeof head, "[%9.3f] ", t);
  std::string line = head;
  switch (e.type) {
    case EventType::kState:
      line += std::string("state ") + to_string(e.from) + " -> " + to_string(e.to);
      break;
    case EventType::kFault:
      line += std::string("FAULT ") + to_string(e.finding.issue) + ": " +
              describe(e.finding, config_) + " -> damping";
      pending_dumps_.push_back(e.t_ns + static_cast<std::int64_t>(options_.post_fault_s * 1e9));
      pending_issues_.push_back(e.finding.issue);
      break;
    case EventType::kArmRefused:
      line += std::string("ARM REFUSED ") + to_string(e.finding.issue) + ": " +
              describe(e.finding, config_);
      note_command(t, "arm", false, describe(e.finding, config_));
      break;
    case EventType::kCommand:
      line += std::string("command ") + to_string(e.command) + " accepted";
      if (e.reason) line += std::string(" (") + e.reason + ")";
      note_command(t, to_string(e.command), true, e.reason ? e.reason : "");
      break;
    case EventType::kCommandRejected:
      line += std::string("command ") + to_string(e.command) +
              " rejected: " + (e.reason ? e.reason : "?");
      note_command(t, to_string(e.command), false, e.reason ? e.reason : "");
      break;
    case EventType::kWatchdogStop: {
      char buf[96];
      std::snprintf(buf, sizeof buf, "watchdog: walk_velocity not renewed for %.2f s: stand",
                    config_.supervisor.command_timeout_s);
      line += buf;
      break;
    }
    case EventType::kBusState: {
      const auto b = static_cast<std::size_t>(e.finding.device);
      const std::string name = b < config_.buses.size()
                                   ? config_.buses[b].name + " (" + config_.buses[b].interface + ")"
                                   : "?";
      line += "bus " + name + ": " +
              hal::to_string(static_cast<hal::CanBusState>(static_cast<int>(e.finding.limit))) +
              " -> " +
              hal::to_string(static_cast<hal::CanBusState>(static_cast<int>(e.finding.value)));
      break;
    }
    case EventType::kTippedOver:
    case EventType::kDropped: {
      char buf[160];
      const double into_s = 1e-9 * static_cast<double>(e.t_ns - e.finding.t_ns);
      if (e.type == EventType::kTippedOver) {
        std::snprintf(buf, sizeof buf, "TIPPED OVER: tilt %.2f rad past %.2f rad, %.2f s into %s",
                      e.finding.value, e.finding.limit, into_s, to_string(e.from));
      } else {
        std::snprintf(buf, sizeof buf,
                      "DROPPED, not lowered: the pelvis descending at %.2f m/s (IMU) past %.2f "
                      "m/s, %.2f s into %s",
                      e.finding.value, e.finding.limit, into_s, to_string(e.from));
      }
      line += buf;
      if (e.finding.issue != Issue::kNone)
        line += std::string(" (") + to_string(e.finding.issue) + ")";
      break;
    }
    case EventType::kDriveGap: {
      const auto j = static_cast<std::size_t>(e.finding.joint);
      line += "controller sent no setpoint to " +
              (j < config_.joints.size() ? config_.joints[j].name : std::string("?")) +
              ": damped instead (counted)";
      break;
    }
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

void Reporter::drain() {
  SupervisorEvent e;
  while (supervisor_.events().pop(e)) handle(e);
}

void Reporter::loop() {
  std::int64_t next_status = monotonic_now_ns();
  while (running_.load()) {
    drain();
    const std::int64_t now = monotonic_now_ns();
    for (std::size_t i = 0; i < pending_dumps_.size();) {
      if (now >= pending_dumps_[i]) {
        dump(std::string("fault_") + to_string(pending_issues_[i]));
        pending_dumps_.erase(pending_dumps_.begin() + static_cast<std::ptrdiff_t>(i));
        pending_issues_.erase(pending_issues_.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
    if (options_.status_period_s > 0.0 && options_.status && now >= next_status) {
      next_status = now + static_cast<std::int64_t>(options_.status_period_s * 1e9);
      log(options_.status());
    }
    // 20 Hz is plenty for a log and a post-fault dump, and cheap where every wake-up costs
    // (inside user-mode Linux each system call is tens of microseconds).
    sleep_until_ns(now + 50'000'000);
  }
  // Faults whose post-fault delay had not passed yet when the run ended: the exit dump covers them.
  pending_dumps_.clear();
  pending_issues_.clear();
}

}  // namespace stride::firmware
