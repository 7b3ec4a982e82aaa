// stride-record: records stride topics, one CSV per topic.
//
//   stride-record --out DIR [--topics a,b,...] [--duration S] [--idle-exit S] [--fail-on-gap]
//                 [--config robot.yaml | --domain N] [--interfaces A,B]
//
// Every topic by default (telemetry, commands, command results). DIR/<topic>.csv (cmd/arm ->
// cmd_arm.csv) starts with the columns seq (the writer's sequence number), stamp_ns (the
// message's stamp: the robot's cycle time), source_timestamp_ns, then the message's fields
// (names as in stride-echo). Readers are RELIABLE and KEEP_ALL: whatever the robot's writer still
// holds is delivered, so nothing that reached the publisher is lost while the recorder keeps up.
// Sequence numbers are checked per writer: a gap (the writer's keep-last history overwrote
// samples the recorder had not acknowledged yet: a recorder too slow, a link too lossy) is
// reported as it happens and in DIR/summary.csv (topic, samples, writers, first_seq, last_seq,
// gaps, lost). Samples written before the recorder joined are not counted as lost (first_seq
// says where it joined).
//
// Stops on SIGINT/SIGTERM, after --duration S, or --idle-exit S seconds after the last sample
// (once one arrived). Exit status: 0, 2 bad usage, 3 gaps were seen and --fail-on-gap was given.
#include <sys/stat.h>

#include <cerrno>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "stride/comms/participant.hpp"
#include "stride/comms/topic_tap.hpp"
#include "stride/comms/topics.hpp"
#include "tool_options.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;

using namespace stride::comms;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// One topic's CSV: the header is the first row's column names; every later row must have the
// same columns (a message with a different shape is counted, and still written).
class CsvFile final : public RowWriter {
 public:
  explicit CsvFile(const std::string& path) : path_(path) {
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
    std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
  }
  ~CsvFile() override {
    if (f_) std::fclose(f_);
  }
  void set_meta(const SampleMeta& m) { meta_ = m; }
  std::uint64_t shape_mismatches() const { return mismatches_; }

  void begin_row() override {
    values_.clear();
    names_now_.clear();
    meta_cols();
  }
  void end_row() override {
    if (!header_written_) {
      std::string h;
      for (const std::string& n : names_now_) h += (h.empty() ? "" : ",") + n;
      std::fprintf(f_, "%s\n", h.c_str());
      header_ = names_now_;
      header_written_ = true;
    } else if (names_now_ != header_) {
      ++mismatches_;
    }
    std::fputs(values_.c_str(), f_);
    std::fputc('\n', f_);
  }
  void col(std::string_view n, double v) override { put(n, fmt("%.9g", v)); }
  void col(std::string_view n, std::int64_t v) override { put(n, fmt("%" PRId64, v)); }
  void col(std::string_view n, std::uint64_t v) override { put(n, fmt("%" PRIu64, v)); }
  void col(std::string_view n, bool v) override { put(n, v ? "1" : "0"); }
  void col(std::string_view n, std::string_view v) override {
    std::string q = "\"";
    for (char c : v) {
      if (c == '"') q += '"';
      q += c == '\n' ? ' ' : c;
    }
    put(n, q + "\"");
  }
  void flush() { std::fflush(f_); }

 private:
  template <class T>
  std::string fmt(const char* f, T v) {
    char b[40];
    std::snprintf(b, sizeof b, f, v);
    return b;
  }
  void meta_cols() {
    put("seq", fmt("%" PRIu64, meta_.sequence));
    put("stamp_ns", fmt("%" PRId64, meta_.stamp_ns));
    put("source_timestamp_ns", fmt("%" PRId64, meta_.source_timestamp_ns));
  }
  void put(std::string_view name, const std::string& v) {
    names_now_.emplace_back(name);
    if (!values_.empty()) values_ += ',';
    values_ += v;
  }

  std::string path_;
  std::FILE* f_ = nullptr;
  SampleMeta meta_{};
  bool header_written_ = false;
  std::vector<std::string> header_, names_now_;
  std::string values_;
  std::uint64_t mismatches_ = 0;
};

struct WriterTrack {
  std::uint64_t first = 0, last = 0;
};

struct Recording {
  std::unique_ptr<TopicTap> tap;
  std::unique_ptr<CsvFile> csv;
  std::map<std::array<std::uint8_t, 16>, WriterTrack> writers;
  std::uint64_t samples = 0, gaps = 0, lost = 0;
};

int usage(const char* why) {
  if (why) std::fprintf(stderr, "stride-record: %s\n", why);
  std::fprintf(stderr,
               "usage: stride-record --out DIR [--topics a,b,...] [--duration S] [--idle-exit S]\n"
               "                     [--fail-on-gap]\n%s",
               tools::kDdsUsage);
  return 2;
}

std::string file_name(const TopicInfo& t) {
  std::string n = t.name;
  for (char& c : n) {
    if (c == '/') c = '_';
  }
  return n + ".csv";
}

}  // namespace

int main(int argc, char** argv) {
  tools::DdsOptions dds_options;
  std::string out, topics_arg;
  double duration_s = 0.0, idle_exit_s = 0.0;
  bool fail_on_gap = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string error;
    if (tools::parse_dds_option(argc, argv, i, dds_options, error)) {
      if (!error.empty()) return usage(error.c_str());
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--topics" && i + 1 < argc) {
      topics_arg = argv[++i];
    } else if (a == "--duration" && i + 1 < argc) {
      duration_s = std::strtod(argv[++i], nullptr);
    } else if (a == "--idle-exit" && i + 1 < argc) {
      idle_exit_s = std::strtod(argv[++i], nullptr);
    } else if (a == "--fail-on-gap") {
      fail_on_gap = true;
    } else if (a == "-h" || a == "--help") {
      usage(nullptr);
      return 0;
    } else {
      return usage(("unknown argument '" + a + "'").c_str());
    }
  }
  if (out.empty()) return usage("--out DIR is required");
  std::vector<TopicInfo> topics;
  if (topics_arg.empty()) {
    for (const TopicInfo& t : all_topics()) topics.push_back(t);
  } else {
    std::string_view s = topics_arg;
    while (!s.empty()) {
      const std::size_t comma = s.find(',');
      const std::string name(s.substr(0, comma));
      const std::optional<TopicInfo> t = find_topic(name);
      if (!t) return usage(("no topic '" + name + "'").c_str());
      topics.push_back(*t);
      if (comma == std::string_view::npos) break;
      s.remove_prefix(comma + 1);
    }
  }
  if (mkdir(out.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "stride-record: cannot create %s: %s\n", out.c_str(),
                 std::strerror(errno));
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  try {
    Participant participant(tools::dds_config(dds_options), "stride-record");
    std::vector<Recording> recs;
    for (const TopicInfo& t : topics) {
      Recording r;
      r.tap = make_tap(participant, t, /*best_effort=*/false, /*depth=*/0);
      r.csv = std::make_unique<CsvFile>(out + "/" + file_name(t));
      recs.push_back(std::move(r));
    }
    std::fprintf(stderr, "stride-record: recording %zu topics on domain %u into %s\n", recs.size(),
                 participant.domain_id(), out.c_str());
    // Sleeps until a reader has data (or 100 ms pass, for the flush, the idle exit and a stop
    // request): a poll every 2 ms cost a starved computer (user-mode Linux) 500 wake-ups a second.
    fdds::WaitSet waitset;
    for (Recording& r : recs) {
      fdds::StatusCondition& c = r.tap->reader().get_statuscondition();
      c.set_enabled_statuses(fdds::StatusMask::data_available());
      waitset.attach_condition(c);
    }
    fdds::ConditionSeq active;
    const auto start = std::chrono::steady_clock::now();
    auto last_sample = start;
    bool any = false;
    auto last_flush = start;
    for (bool last_pass = false;;) {
      // After a stop request, one more pass: what the readers already hold (and have
      // acknowledged to the writers) goes into the files too.
      if (g_stop) last_pass = true;
      std::size_t n = 0;
      for (Recording& r : recs) {
        n += r.tap->drain([&](const SampleMeta& meta, const EmitRows& emit) {
          ++r.samples;
          WriterTrack& w = r.writers[meta.writer];
          if (w.last == 0) {
            w.first = meta.sequence;
          } else if (meta.sequence != w.last + 1) {
            ++r.gaps;
            const std::uint64_t missing = meta.sequence > w.last ? meta.sequence - w.last - 1 : 0;
            r.lost += missing;
            std::fprintf(stderr,
                         "stride-record: %s: gap: %" PRIu64 " samples missing after seq %" PRIu64
                         "\n",
                         r.tap->info().dds_name, missing, w.last);
          }
          w.last = meta.sequence;
          r.csv->set_meta(meta);
          emit(*r.csv);
        });
      }
      if (last_pass) break;
      const auto now = std::chrono::steady_clock::now();
      if (n > 0) {
        any = true;
        last_sample = now;
      }
      if (duration_s > 0.0 && now - start >= std::chrono::duration<double>(duration_s)) {
        g_stop = 1;
      }
      if (idle_exit_s > 0.0 && any &&
          now - last_sample >= std::chrono::duration<double>(idle_exit_s)) {
        g_stop = 1;
      }
      if (now - last_flush > std::chrono::seconds(1)) {
        for (Recording& r : recs) r.csv->flush();
        last_flush = now;
      }
      if (n == 0 && !g_stop) waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
    }
    for (Recording& r : recs) waitset.detach_condition(r.tap->reader().get_statuscondition());

    std::FILE* sum = std::fopen((out + "/summary.csv").c_str(), "w");
    if (sum)
      std::fprintf(sum, "topic,samples,writers,first_seq,last_seq,gaps,lost,shape_mismatches\n");
    std::uint64_t total_gaps = 0;
    for (Recording& r : recs) {
      r.csv->flush();
      std::uint64_t first = 0, last = 0;
      for (const auto& [guid, w] : r.writers) {
        if (first == 0 || w.first < first) first = w.first;
        last = std::max(last, w.last);
      }
      total_gaps += r.gaps;
      if (sum) {
        std::fprintf(
            sum, "%s,%" PRIu64 ",%zu,%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 "\n",
            r.tap->info().name, r.samples, r.writers.size(), first, last, r.gaps, r.lost,
            r.csv->shape_mismatches());
      }
      if (r.samples > 0) {
        std::fprintf(stderr,
                     "stride-record: %-22s %8" PRIu64 " samples, %" PRIu64 " gaps (%" PRIu64
                     " lost)\n",
                     r.tap->info().name, r.samples, r.gaps, r.lost);
      }
    }
    if (sum) std::fclose(sum);
    return fail_on_gap && total_gaps > 0 ? 3 : 0;
  } catch (const stride::firmware::ConfigError& e) {
    std::fprintf(stderr, "stride-record: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-record: %s\n", e.what());
    return 1;
  }
}
