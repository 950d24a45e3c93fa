// `hil record -o run.db [TOPICS|--all]`: a recorder as its own process (role recorder),
// so a bench run started by hand or spread over machines is recorded too. Into the
// SQLite recording (hil/recording/recording.hpp, docs/recording.md): every sample's
// decoded columns, its serialized bytes, its writer's identity, source and receive
// times; metadata; the processes seen.
//
// Threads: one per topic takes samples (blocking on its reader, so none is left waiting
// in a DDS history) and decodes them; one writes them to SQLite, committing at least every
// 0.5 s; the main thread runs the start handshake (with --peers) and watches for the end.
#include "bus.hpp"
#include "commands.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/dds/service.hpp"
#include "hil/recording/recording.hpp"
#include "hil/run/shutdown.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace hil::tools::bus {

namespace {

using namespace std::chrono;

struct RecordOptions {
  BusOptions bus;
  std::string out;
  std::vector<std::string> topics;
  bool all = false;
  std::string peers;
  std::string name;
  double duration_s = 0.0;
  bool force = false;
  std::string clock;  ///< overrides the file's run.clock ("" = the file's)
};

std::int64_t wall_ns() { return duration_cast<nanoseconds>(system_clock::now().time_since_epoch()).count(); }

/// The git commit in hil::cli::version() ("0.1.0 (git 39d224f)").
std::string git_commit() {
  const std::string v = cli::version();
  const auto a = v.find("(git ");
  const auto b = v.rfind(')');
  return a == std::string::npos || b == std::string::npos || b < a + 5 ? "unknown" : v.substr(a + 5, b - a - 5);
}

class Recorder {
 public:
  static constexpr std::chrono::milliseconds kDrainPeriod{2};  ///< a taker's sleep once its reader is empty
  static constexpr std::chrono::milliseconds kWritePeriod{20};  ///< the writer's batches
  struct Source {
    std::unique_ptr<AnyReader> reader;
    int table;  ///< index in the recording, -1: read for the handshake only
  };

  Recorder(recording::Writer& w, dds::Participant& p) : w_(w), p_(p) {
    // This process too (discovery lists the others only).
    char host[256] = {0};
    ::gethostname(host, sizeof host - 1);
    w_.add_process({p.name(), dds::role_name(p.role()), host, static_cast<std::uint32_t>(::getpid()), p.config().partition,
                    "self", wall_ns()});
  }
  ~Recorder() { stop(); }

  void add(std::unique_ptr<AnyReader> r, int table) { sources_.push_back({std::move(r), table}); }

  void start() {
    for (auto& s : sources_) takers_.emplace_back([this, &s] { take(s); });
    writer_ = std::thread([this] { write(); });
  }
  /// Stops taking (after what is in the readers now), writes the rest, returns.
  void stop() {
    if (stopped_.exchange(true)) return;
    taking_ = false;
    for (auto& t : takers_) t.join();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      writing_ = false;
    }
    cv_.notify_all();
    if (writer_.joinable()) writer_.join();
  }
  /// Why writing failed ("" while it works).
  std::string failure() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }
  std::uint64_t samples() const { return samples_; }
  std::uint64_t max_step() const { return max_step_; }
  std::int64_t decode_ns() const { return decode_ns_; }
  std::int64_t insert_ns() const { return insert_ns_; }
  std::uint64_t commits() const { return commits_; }

 private:
  struct Pending {
    int table;
    recording::Row row;
  };

  void take(Source& s) {
    const bool stream = is_stream(s.reader->info());
    const int step_col = s.reader->schema().column("step");
    Taken t;
    // Drain the reader, then sleep kDrainPeriod: a taker woken for each sample (and the
    // writer with it) cost a lockstep run's chain a CPU wake-up per sample on 2 vCPUs
    // (docs/fastdds.md#recorder-drain). After stop: everything the reader holds now, then out.
    while (s.reader->take(t, milliseconds(0), true) || taking_) {
      if (t.bytes.empty()) {  // drained
        std::this_thread::sleep_for(kDrainPeriod);
        continue;
      }
      if (s.table < 0) {
        t.bytes.clear();
        continue;
      }
      Pending p{s.table, {}};
      p.row.receive_time_ns = t.from.received_ns;
      p.row.writer = t.from.process;
      if (p.row.writer.empty()) {
        // Not a discovered participant: this process's own heartbeat (a local writer), or
        // a participant that announced no name.
        const int src = s.reader->schema().column("source");
        const auto* h = src >= 0 ? std::get_if<std::string>(&t.values[static_cast<std::size_t>(src)]) : nullptr;
        p.row.writer = h && *h == p_.name() ? p_.name() : dds::to_string(dds::prefix_of(t.from.writer));
      }
      p.row.values = std::move(t.values);
      p.row.sample = std::move(t.bytes);
      if (stream && step_col >= 0)
        if (const auto* k = std::get_if<std::uint64_t>(&p.row.values[static_cast<std::size_t>(step_col)]))
          if (*k > max_step_) max_step_ = *k;
      decode_ns_ += t.decode_ns;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        p.row.seq = ++seq_;  // the order samples were taken in, over every topic
        queue_.push_back(std::move(p));
      }
      t.bytes.clear();
    }
  }

  void write() {
    auto last_commit = steady_clock::now();
    auto last_scan = last_commit - seconds(1);
    std::set<dds::GuidPrefix> known;
    std::deque<Pending> batch;
    for (;;) {
      bool more;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        // Woken at stop; otherwise every kWritePeriod, taking what the takers queued.
        cv_.wait_for(lock, kWritePeriod, [this] { return !writing_; });
        batch.swap(queue_);
        more = writing_ || !batch.empty();
      }
      try {
        const auto t0 = steady_clock::now();
        for (auto& p : batch) w_.add(p.table, p.row);
        samples_ += batch.size();
        insert_ns_ += duration_cast<nanoseconds>(steady_clock::now() - t0).count();
        batch.clear();
        const auto now = steady_clock::now();
        if (now - last_scan > milliseconds(200)) {
          last_scan = now;
          for (const auto& peer : p_.directory().participants())
            if (known.insert(peer.prefix).second)
              w_.add_process({peer.name, peer.role, peer.host, peer.pid, peer.partition, dds::to_string(peer.prefix), wall_ns()});
        }
        // At least every second (here every 0.5 s): a recorder killed now loses at most that.
        if (now - last_commit >= milliseconds(500) || !more) {
          w_.commit();
          ++commits_;
          last_commit = now;
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        failure_ = e.what();
        queue_.clear();
        return;
      }
      if (!more) return;
    }
  }

  recording::Writer& w_;
  dds::Participant& p_;
  std::vector<Source> sources_;
  std::vector<std::thread> takers_;
  std::thread writer_;
  std::atomic<bool> taking_{true}, stopped_{false};
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Pending> queue_;
  bool writing_ = true;
  std::int64_t seq_ = 0;
  std::string failure_;
  std::atomic<std::uint64_t> samples_{0}, max_step_{0}, commits_{0};
  std::atomic<std::int64_t> decode_ns_{0}, insert_ns_{0};
};

int record(const RecordOptions& o) {
  // What to record.
  std::vector<const dds::TopicInfo*> chosen;
  if (o.all && !o.topics.empty()) {
    std::fprintf(stderr, "hil record: give TOPICS or --all, not both\n");
    return cli::kUsage;
  }
  if (!o.all && o.topics.empty()) {
    std::fprintf(stderr, "hil record: nothing to record: give TOPICS (e.g. hil/plant_state) or --all\n");
    return cli::kUsage;
  }
  if (o.all)
    for (const auto& t : dds::topics()) chosen.push_back(&t);
  for (const auto& name : o.topics) {
    std::string why;
    const auto* t = find_topic(name, &why);
    if (!t) {
      std::fprintf(stderr, "hil record: %s\n", why.c_str());
      return cli::kUsage;
    }
    if (std::find(chosen.begin(), chosen.end(), t) == chosen.end()) chosen.push_back(t);
  }
  const std::vector<std::string> peers = split(o.peers);
  const std::string name = !o.name.empty() ? o.name : !peers.empty() ? "recorder" : own_name("recorder");
  if (dds::role_of(name) != dds::Role::kRecorder) {
    std::fprintf(stderr, "hil record: --name: expected a process name of role recorder (recorder or recorder-SUFFIX), found '%s'\n",
                 name.c_str());
    return cli::kUsage;
  }
  if (!peers.empty() && std::find(peers.begin(), peers.end(), name) == peers.end()) {
    std::fprintf(stderr, "hil record: --peers %s does not name this recorder ('%s'; --name)\n", o.peers.c_str(), name.c_str());
    return cli::kUsage;
  }
  for (const auto& peer : peers)
    if (!dds::role_of(peer)) {
      std::fprintf(stderr, "hil record: --peers: '%s' is no process name (its role, the name up to '-', must be one of %s)\n",
                   peer.c_str(), dds::role_names().c_str());
      return cli::kUsage;
    }

  Settings s = load_settings(o.bus, "recorder");
  if (!o.clock.empty()) {
    s.run.clock = o.clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
    s.has_run = true;
  }
  install_shutdown_handlers();

  std::map<std::string, std::string> meta = {
      {"created_by", "hil record"},
      {"hil_version", cli::version()},
      {"git_commit", git_commit()},
      {"start_time_ns", std::to_string(wall_ns())},
      {"start_time_utc", recording::utc_text(wall_ns())},
      {"recorder", name},
      {"domain", std::to_string(s.dds.domain_id)},
      {"partition", s.dds.partition},
      {"transport", s.dds.transport},
      {"peers", o.peers},
  };
  if (!s.file.empty()) {
    meta["scenario_file"] = s.file;
    meta["scenario_text"] = s.text;
    meta["scenario_sha256"] = recording::sha256_hex(s.text);
    if (s.has_run) {
      meta["scenario_name"] = s.run.name;
      meta["clock"] = clock_name(s.run.clock);
      meta["dt_s"] = std::to_string(s.run.dt_s);
    }
  }
  std::vector<recording::TopicTable> tables;
  std::string topic_list;
  for (const auto* t : chosen) {
    tables.push_back({t->name, t->type, fields::schema(t->type)->columns});
    topic_list += (topic_list.empty() ? "" : ",") + std::string(t->name);
  }
  meta["topics"] = topic_list;

  std::unique_ptr<recording::Writer> db;
  try {
    db = std::make_unique<recording::Writer>(o.out, tables, meta, o.force);
  } catch (const recording::Error& e) {
    std::fprintf(stderr, "hil record: %s\n", e.what());
    return std::string(e.what()).find("exists (give --force") != std::string::npos ? cli::kUsage : cli::kOutputIncomplete;
  }

  dds::Participant part(s.dds, {name, dds::Role::kRecorder}, s.run.clock);
  Recorder rec(*db, part);
  // Keep-all for the streams and heartbeats in either clock mode: nothing the recorder
  // is sent is dropped; the operator topics' own profile (transient-local: the last
  // target and e-stop of each writer still alive reach a recorder that starts late).
  // With --peers every stream the role reads is read, so every writer waits for it.
  std::set<const dds::TopicInfo*> reading;
  for (const auto* t : chosen) reading.insert(t);
  if (!peers.empty())
    for (const auto& t : dds::topics())
      if (is_stream(t) && t.readers.has(dds::Role::kRecorder)) reading.insert(&t);
  for (const auto& t : dds::topics()) {
    if (!reading.count(&t)) continue;
    const dds::Qos q = t.lockstep == dds::Qos::kCommand ? dds::Qos::kCommand : dds::Qos::kStream;
    rec.add(make_reader(part, t, q), db->topic_index(t.name));
  }
  rec.start();

  std::unique_ptr<dds::Service> svc;
  std::unique_ptr<dds::Health> health;
  dds::Health* hb = nullptr;
  const auto start = steady_clock::now();
  auto say = [&name](const std::string& m) { std::fprintf(stderr, "hil-%s: %s\n", name.c_str(), m.c_str()); };
  int rc = cli::kDone;
  std::string end_reason;
  if (!peers.empty()) {
    svc = std::make_unique<dds::Service>(part, s.run, peers);
    hb = &svc->health();
    rc = svc->handshake(false);
    if (rc != 0) end_reason = rc == cli::kInterrupted ? "interrupted before the run started" : "the start handshake failed";
  } else {
    health = std::make_unique<dds::Health>(part);
    hb = health.get();
    hb->set_matched(true);
    hb->set_state(dds::ProcessState::kReady);
  }
  if (rc == 0) {
    say("ready: recording " + std::to_string(chosen.size()) + " topics on " + where(s.dds) + " into " + o.out +
        (peers.empty() ? "" : " (peers " + o.peers + ")"));
    // Until a signal, --duration, the run's plant finishing (--peers), or a write error.
    steady_clock::time_point finishing{};
    for (;;) {
      std::this_thread::sleep_for(milliseconds(20));
      hb->set_step(rec.max_step());
      if (!rec.failure().empty()) {
        rc = cli::kOutputIncomplete;
        end_reason = rec.failure();
        break;
      }
      if (shutdown_requested()) {
        // Ctrl-C is how a recording without another end stops.
        rc = peers.empty() && o.duration_s <= 0 ? cli::kDone : cli::kInterrupted;
        end_reason = "interrupted";
        break;
      }
      if (o.duration_s > 0 && steady_clock::now() - start >= duration<double>(o.duration_s)) {
        end_reason = "duration " + std::to_string(o.duration_s) + " s";
        break;
      }
      if (!svc) continue;
      if (finishing == steady_clock::time_point{}) {
        bool finished = false;
        const std::string ended = svc->clock_ended(&finished);
        if (ended.empty()) continue;
        if (!finished) {
          rc = cli::kProcessFailed;
          end_reason = ended;
          break;
        }
        end_reason = ended;
        finishing = steady_clock::now();
      }
      // The plant has finished: the others still send their last answers. Until each
      // peer says finished or failed, or falls silent, for at most 5 s.
      bool all_done = true;
      auto& table = svc->peer_table();
      table.poll();
      for (const auto& peer : peers) {
        // Recorders (this one, hil run's own) answer no step: nothing of theirs to wait for.
        if (dds::role_of(peer) == dds::Role::kRecorder) continue;
        hil::Heartbeat h;
        const bool ended = table.get(peer, h) && (h.state() == static_cast<std::uint32_t>(dds::ProcessState::kFinished) ||
                                                  h.state() == static_cast<std::uint32_t>(dds::ProcessState::kFailed));
        if (!ended && table.silence_s(peer) < 1.5) all_done = false;
      }
      if (all_done || steady_clock::now() - finishing > seconds(5)) break;
    }
  }
  rec.stop();
  const double took = duration<double>(steady_clock::now() - start).count();
  std::string counts;
  for (std::size_t i = 0; i < tables.size(); ++i)
    counts += (counts.empty() ? "" : ", ") + tables[i].topic + " " + std::to_string(db->rows(static_cast<int>(i)));
  std::string failure = rec.failure();
  try {
    const std::uint64_t n = rec.samples();
    db->set_meta("end_time_ns", std::to_string(wall_ns()));
    db->set_meta("end_time_utc", recording::utc_text(wall_ns()));
    db->set_meta("end_reason", end_reason.empty() ? "stopped" : end_reason);
    db->set_meta("samples", std::to_string(n));
    for (std::size_t i = 0; i < tables.size(); ++i)
      db->set_meta("samples " + tables[i].topic, std::to_string(db->rows(static_cast<int>(i))));
    db->set_meta("decode_ns_per_sample", std::to_string(n ? rec.decode_ns() / static_cast<std::int64_t>(n) : 0));
    db->set_meta("insert_ns_per_sample", std::to_string(n ? rec.insert_ns() / static_cast<std::int64_t>(n) : 0));
    db->set_meta("commits", std::to_string(rec.commits()));
    db->close();
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (!failure.empty()) {
    say("failed: " + failure + "; " + o.out + " holds what was committed before");
    if (hb) hb->set_state(dds::ProcessState::kFailed);
    return cli::kOutputIncomplete;
  }
  hb->set_state(rc == cli::kDone ? dds::ProcessState::kFinished : dds::ProcessState::kFailed);
  char took_s[32];
  std::snprintf(took_s, sizeof took_s, "%.1f s", took);
  say(std::string(rc == cli::kDone ? "done" : "stopped") + " (" + (end_reason.empty() ? "stopped" : end_reason) +
      "): " + std::to_string(rec.samples()) + " samples in " + took_s + " into " + o.out + " (" + counts + ")");
  return rc;
}

}  // namespace

void add_record_command(cli::Program& hil) {
  auto o = std::make_shared<RecordOptions>();
  auto& cmd = hil.command("record", "record topics into an SQLite file, as its own process (role recorder)",
                          [o] { return record(*o); });
  cmd.add_option("-o,--out", o->out, "the recording to create, e.g. run.db")->required()->type_name("FILE");
  cmd.add_option("topics", o->topics, "topics to record (hil/plant_state ...)")->type_name("TOPICS");
  cmd.add_flag("--all", o->all, "record every topic of the testbed");
  cmd.add_option("--peers", o->peers,
                 "the run's processes, this recorder included (plant,controller,gateway,recorder): take part in the "
                 "start handshake and stop when the plant finishes")
      ->type_name("LIST");
  cmd.add_option("--name", o->name, "process name (default: recorder with --peers, else recorder-PID)")->type_name("NAME");
  cmd.add_option("--duration", o->duration_s, "stop after this long, s")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.0, 86400.0 * 30))
      ->type_name("S");
  cmd.add_flag("--force", o->force, "overwrite an existing file");
  cmd.add_option("--clock", o->clock, "the run's clock, as hil run --clock gives it (default: run.clock of --config)")
      ->check(cli::one_of({"lockstep", "realtime"}))
      ->type_name("lockstep|realtime");
  add_bus_options(cmd, o->bus);
  cmd.footer("The recording: one table per topic (decoded columns, units in the names, the serialized sample, "
             "writer, source and receive times) and meta (scenario and its hash with --config, versions, hosts, "
             "start time); WAL, committed every 0.5 s (docs/recording.md).\n\n" +
             cli::exit_code_table());
}

}  // namespace hil::tools::bus
