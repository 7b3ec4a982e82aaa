// stride-hostmon: measures whether the host itself kept real time while a HIL rig ran on it.
//
// The HIL tests run the firmware and the simulated robot inside user-mode Linux, one host process
// at SCHED_FIFO. When the host (or the hypervisor under it) takes the CPU away, for tens or
// hundreds of milliseconds, the firmware and the simulator stop together, and the run shows
// deadline misses and stale sensors that say nothing about the firmware. This runs one thread per
// host CPU, pinned, at a SCHED_FIFO priority above the rig's, waking every period on an absolute
// deadline: its wake latency is what any real-time thread on that CPU could have had at best. It
// also reads each CPU's steal time (time the hypervisor ran something else) from /proc/stat.
//
//   stride-hostmon [--prio N] [--period-us N] [--stall-ms MS] --out FILE   (SIGINT/SIGTERM end it)
//
// --prio 0 runs the threads as ordinary ones (SCHED_OTHER): their latency is how long a process
// outside real time waited for the CPU.
//
// At exit it writes one JSON object to FILE: per CPU the wake-latency p50/p99/max, how many wakes
// came 5/10/20 ms late, the worst stalls with their time, the steal time over the run, and every
// wake at least --stall-ms late (default 1 ms; the first 4096) stamped on CLOCK_MONOTONIC. Run
// inside the rig's user-mode Linux at the top priority, those are the moments the guest could run
// nothing at all: the HIL verdict lays the firmware's missed deadlines beside them.
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

timespec to_timespec(std::int64_t ns) {
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

// Latency histogram in 10 us bins up to 100 ms; later wakes go to the last bin, their exact value
// is kept in max_ns and the stall list.
constexpr int kBinNs = 10'000;
constexpr int kBins = 10'000;

struct Stall {
  double t_s;  // seconds after the monitor started
  double late_ms;
};

struct Wake {
  std::int64_t woke_ns;  // CLOCK_MONOTONIC
  std::int64_t late_ns;
};

struct CpuMonitor {
  int cpu = 0;
  bool pinned = false;
  bool realtime = false;
  std::uint64_t wakes = 0;
  std::int64_t max_ns = 0;
  std::uint64_t over_5ms = 0, over_10ms = 0, over_20ms = 0;  // wakes at least that late
  std::vector<std::uint32_t> bins = std::vector<std::uint32_t>(kBins + 1, 0);
  std::vector<Stall> worst;  // the largest stalls >= 5 ms, at most kWorst, largest first
  std::vector<Wake> late;    // every wake >= late_threshold_ns, at most kLate, in order
  std::int64_t late_threshold_ns = 1'000'000;
  std::uint64_t late_unlisted = 0;

  static constexpr std::size_t kWorst = 8;
  static constexpr std::size_t kLate = 4096;

  double percentile_us(double q) const {
    if (wakes == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(wakes - 1));
    std::uint64_t seen = 0;
    for (int i = 0; i <= kBins; ++i) {
      seen += bins[i];
      if (seen > rank) return (i + 1) * kBinNs / 1000.0;  // the bin's upper edge: never flattering
    }
    return static_cast<double>(max_ns) / 1000.0;
  }

  void record(std::int64_t late_ns, double t_s, std::int64_t woke_ns) {
    ++wakes;
    if (late_ns >= late_threshold_ns) {
      if (late.size() < kLate) {
        late.push_back({woke_ns, late_ns});
      } else {
        ++late_unlisted;
      }
    }
    max_ns = std::max(max_ns, late_ns);
    bins[std::min<std::int64_t>(late_ns / kBinNs, kBins)]++;
    if (late_ns >= 5'000'000) {
      ++over_5ms;
      worst.push_back({t_s, static_cast<double>(late_ns) / 1e6});
      std::sort(worst.begin(), worst.end(),
                [](const Stall& a, const Stall& b) { return a.late_ms > b.late_ms; });
      if (worst.size() > kWorst) worst.pop_back();
    }
    if (late_ns >= 10'000'000) ++over_10ms;
    if (late_ns >= 20'000'000) ++over_20ms;
  }
};

void run_monitor(CpuMonitor& m, int prio, std::int64_t period_ns, std::int64_t t0_ns) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(m.cpu, &set);
  m.pinned = pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0;
  // Priority 0: an ordinary (SCHED_OTHER, nice 0) thread, late whenever anything at all held the
  // CPU, which is what the rig's tools outside real time (Fast DDS's, the capture) got to run.
  if (prio > 0) {
    sched_param sp{};
    sp.sched_priority = prio;
    m.realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  m.worst.reserve(CpuMonitor::kWorst + 1);  // no allocation in the loop, where it would add latency
  m.late.reserve(CpuMonitor::kLate);
  std::int64_t next = now_ns() + period_ns;
  while (!g_stop.load(std::memory_order_relaxed)) {
    const timespec ts = to_timespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      if (g_stop.load()) return;
    }
    const std::int64_t now = now_ns();
    m.record(now - next, static_cast<double>(now - t0_ns) / 1e9, now);
    next += period_ns;
    if (next < now) next = now + period_ns;  // one record per stall, not one per period it ate
  }
}

// Per-CPU steal time in seconds, from /proc/stat ("cpuN user nice system idle iowait irq softirq
// steal ..."), in USER_HZ ticks.
std::vector<double> steal_s(int ncpu) {
  std::vector<double> out(static_cast<std::size_t>(ncpu), -1.0);
  std::ifstream f("/proc/stat");
  const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
  std::string line;
  while (std::getline(f, line)) {
    int cpu = -1;
    if (std::sscanf(line.c_str(), "cpu%d", &cpu) != 1 || cpu < 0 || cpu >= ncpu) continue;
    std::istringstream is(line);
    std::string name;
    std::array<unsigned long long, 8> v{};
    is >> name;
    for (auto& x : v) is >> x;
    if (is) out[static_cast<std::size_t>(cpu)] = static_cast<double>(v[7]) / hz;
  }
  return out;
}

int usage() {
  std::fprintf(stderr,
               "usage: stride-hostmon [--prio N] [--period-us N] [--stall-ms MS] --out FILE\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int prio = 30;
  long period_us = 1000;
  double stall_ms = 1.0;
  std::string out_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--prio" && i + 1 < argc) {
      prio = std::atoi(argv[++i]);
    } else if (a == "--period-us" && i + 1 < argc) {
      period_us = std::atol(argv[++i]);
    } else if (a == "--stall-ms" && i + 1 < argc) {
      char* end = nullptr;
      stall_ms = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0') return usage();
    } else if (a == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else {
      return usage();
    }
  }
  if (out_path.empty() || prio < 0 || prio > 99 || period_us < 100 || period_us > 100'000 ||
      !(stall_ms >= 0.01 && stall_ms <= 10'000.0)) {
    return usage();
  }
  // Fail now, not after the run, if the report cannot be written.
  FILE* out = std::fopen(out_path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "stride-hostmon: cannot write %s: %s\n", out_path.c_str(),
                 std::strerror(errno));
    return 1;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "stride-hostmon: mlockall failed (%s); page faults may add latency\n",
                 std::strerror(errno));
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const int ncpu = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  std::vector<CpuMonitor> monitors(static_cast<std::size_t>(ncpu));
  const std::vector<double> steal0 = steal_s(ncpu);
  const std::int64_t t0 = now_ns();
  std::vector<std::thread> threads;
  for (int c = 0; c < ncpu; ++c) {
    monitors[static_cast<std::size_t>(c)].cpu = c;
    monitors[static_cast<std::size_t>(c)].late_threshold_ns =
        static_cast<std::int64_t>(stall_ms * 1e6);
    threads.emplace_back(run_monitor, std::ref(monitors[static_cast<std::size_t>(c)]), prio,
                         period_us * 1000, t0);
  }
  for (auto& t : threads) t.join();
  const double duration_s = static_cast<double>(now_ns() - t0) / 1e9;
  const std::vector<double> steal1 = steal_s(ncpu);

  std::fprintf(out,
               "{\"duration_s\": %.3f, \"period_us\": %ld, \"prio\": %d, \"stall_ms\": %.3f, "
               "\"cpus\": [",
               duration_s, period_us, prio, stall_ms);
  for (int c = 0; c < ncpu; ++c) {
    const CpuMonitor& m = monitors[static_cast<std::size_t>(c)];
    const auto ci = static_cast<std::size_t>(c);
    const double steal = (steal0[ci] >= 0 && steal1[ci] >= 0) ? steal1[ci] - steal0[ci] : -1.0;
    std::fprintf(
        out,
        "%s\n  {\"cpu\": %d, \"pinned\": %s, \"realtime\": %s, \"wakes\": %" PRIu64
        ", \"p50_us\": %.0f, \"p99_us\": %.0f, \"max_us\": %.0f, \"over_5ms\": %" PRIu64
        ", \"over_10ms\": %" PRIu64 ", \"over_20ms\": %" PRIu64 ", \"steal_s\": %.2f, \"worst\": [",
        c == 0 ? "" : ",", c, m.pinned ? "true" : "false", m.realtime ? "true" : "false", m.wakes,
        m.percentile_us(0.50), m.percentile_us(0.99), static_cast<double>(m.max_ns) / 1000.0,
        m.over_5ms, m.over_10ms, m.over_20ms, steal);
    for (std::size_t k = 0; k < m.worst.size(); ++k) {
      std::fprintf(out, "%s{\"t_s\": %.3f, \"late_ms\": %.1f}", k == 0 ? "" : ", ", m.worst[k].t_s,
                   m.worst[k].late_ms);
    }
    // A wake `late_ms` late at `woke_monotonic_s`: nothing at this priority ran in between.
    std::fprintf(out, "], \"late_unlisted\": %" PRIu64 ", \"late\": [", m.late_unlisted);
    for (std::size_t k = 0; k < m.late.size(); ++k) {
      std::fprintf(out, "%s{\"woke_monotonic_s\": %.6f, \"late_ms\": %.3f}", k == 0 ? "" : ", ",
                   static_cast<double>(m.late[k].woke_ns) / 1e9,
                   static_cast<double>(m.late[k].late_ns) / 1e6);
    }
    std::fprintf(out, "]}");
  }
  std::fprintf(out, "\n]}\n");
  const bool ok = std::fclose(out) == 0;
  return ok ? 0 : 1;
}
