// The reporter: the non-real-time thread that turns what the cycle leaves behind into text and
// files. It drains the supervisor's event ring (state changes, faults, refused arms, commands) into
// the log, writes a black-box CSV after every fault (half a second later, so the file shows the
// lead-up and the reaction), prints an optional status line, and keeps the command log for the
// run report. The cycle never waits for it: a slow disk or terminal only delays the log.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "stride/firmware/black_box.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/supervisor.hpp"

namespace stride::firmware {

struct CommandLogEntry {
  double t_s = 0.0;
  std::string command;
  bool accepted = false;
  std::string note;  // the reason of a rejection, or a remark
};

struct ReporterOptions {
  std::string black_box_dir;                // "" = no black-box files
  double post_fault_s = 0.5;                // dump this long after a fault
  double status_period_s = 0.0;             // 0 = no periodic status line
  std::function<std::int64_t()> origin_ns;  // the run's t = 0 on CLOCK_MONOTONIC (0 = unknown)
  std::function<std::string()> status;      // the periodic line's text
};

class Reporter {
 public:
  Reporter(Supervisor& supervisor, const RobotConfig& config, const BlackBox* black_box,
           ReporterOptions options);
  ~Reporter();

  void start();
  // Drains what is left, then joins. Idempotent.
  void stop();

  // Writes the black box now (e.g. "exit"); returns the file or "" (and logs why).
  std::string dump(const std::string& tag);

  // A line in the run's log with the run-relative time (any thread).
  void log(const std::string& line);
  double run_time_s(std::int64_t t_ns) const;

  // Thread-safe copies.
  std::vector<std::string> dump_files() const;
  std::vector<CommandLogEntry> command_log() const;
  void note_command(double t_s, const std::string& command, bool accepted, const std::string& note);

 private:
  void loop();
  void drain();
  void handle(const SupervisorEvent& e);

  Supervisor& supervisor_;
  const RobotConfig& config_;
  const BlackBox* black_box_;
  ReporterOptions options_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  mutable std::mutex mutex_;  // dumps_, commands_, stdout lines
  std::vector<std::string> dumps_;
  std::vector<CommandLogEntry> commands_;
  std::vector<std::int64_t> pending_dumps_;  // monotonic time at which to dump (reporter thread)
  std::vector<Issue> pending_issues_;
  int dump_counter_ = 0;
};

}  // namespace stride::firmware
