// `hil play run.db`: republishes a recording. Free-running: every recorded topic (but the
// heartbeats: the player publishes its own) at the recorded pace, scaled (--rate) or as
// fast as possible (--fast), from one participant per writing role. In lockstep (--as):
// the player takes the place of one process of the run, publishes that role's recorded
// samples one plant step at a time and waits for the answer of the process under test,
// comparing it with the recorded one:
//   --as plant       plays the plant states to a controller (the player is `plant`);
//   --as controller  plays the commands to a gateway (the player is `controller`, and the
//                    run's clock `plant`, which takes the gateway's answers).
#include "bus.hpp"
#include "commands.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/dds/service.hpp"
#include "hil/recording/recording.hpp"
#include "hil/run/shutdown.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <thread>

namespace hil::tools::bus {

namespace {

using namespace std::chrono;
using recording::Reader;
using recording::Row;

struct PlayOptions {
  BusOptions bus;
  std::string file;
  double rate = 1.0;
  bool fast = false;
  std::string topics;
  double from_s = -std::numeric_limits<double>::infinity();
  double to_s = std::numeric_limits<double>::infinity();
  std::string as;
  std::string peers;
  std::string wait_for;
  std::string name;
  std::string writer;
  bool no_check = false;
  double timeout_s = 10.0;
};

/// A recorded topic that can be played.
struct Played {
  const Reader::Topic* recorded;
  const dds::TopicInfo* info;
  int sim_time_column;
};

/// True when a row of `p` lies within --from/--to (the operator topics always do: they
/// have no step of their own).
bool in_window(const Played& p, const Row& r, const PlayOptions& o) {
  if (!is_stream(*p.info) || p.sim_time_column < 0) return true;
  const auto* t = std::get_if<double>(&r.values[static_cast<std::size_t>(p.sim_time_column)]);
  return !t || (*t >= o.from_s && *t <= o.to_s);
}

int column(const Reader::Topic& t, const std::string& name) {
  for (std::size_t i = 0; i < t.columns.size(); ++i)
    if (t.columns[i].name == name) return static_cast<int>(i);
  return -1;
}

std::uint64_t step_of(const Reader::Topic& t, const std::vector<fields::Value>& v) {
  const int c = column(t, "step");
  if (c < 0) return 0;
  const auto* k = std::get_if<std::uint64_t>(&v[static_cast<std::size_t>(c)]);
  return k ? *k : 0;
}

nanoseconds seconds_to_ns(double s) { return duration_cast<nanoseconds>(duration<double>(s)); }

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f s", s);
  return b;
}

// ---- free-running

int play_free(const PlayOptions& o, const Reader& r, const std::vector<Played>& played, const Settings& s) {
  // One participant per writing role, each with its writers.
  std::map<dds::Role, std::unique_ptr<Presence>> parts;
  std::vector<std::unique_ptr<AnyWriter>> writers;
  for (const auto& p : played) {
    dds::Role role = dds::Role::kPlant;
    for (int i = 0; i < dds::kRoleCount; ++i)
      if (p.info->writers.has(static_cast<dds::Role>(i))) {
        role = static_cast<dds::Role>(i);
        break;
      }
    auto& part = parts[role];
    if (!part) part = std::make_unique<Presence>(s.dds, std::string(dds::role_name(role)) + "-play-" + std::to_string(::getpid()), role);
    writers.push_back(make_writer(part->participant(), *p.info, is_stream(*p.info) ? dds::Qos::kStream : dds::Qos::kCommand));
  }
  for (auto& [role, part] : parts) part->start_heartbeat();

  // Before the first sample: the readers asked for (--wait-for) matched, or any reader
  // matched and discovery settled.
  const std::vector<std::string> wait_for = split(o.wait_for);
  const auto deadline = steady_clock::now() + duration<double>(o.timeout_s);
  steady_clock::time_point first_match{};
  for (;;) {
    if (shutdown_requested()) return cli::kInterrupted;
    std::string missing;
    bool all = true, any = false;
    if (!wait_for.empty()) {
      for (auto& [role, part] : parts)
        for (const auto& m : part->participant().unmatched(wait_for)) missing += (missing.empty() ? "" : "; ") + m;
      if (missing.empty()) break;
    } else {
      for (const auto& w : writers) {
        const bool m = w->matches().count() > 0;
        all = all && m;
        any = any || m;
      }
      if (any && first_match == steady_clock::time_point{}) first_match = steady_clock::now();
      if (all || (any && steady_clock::now() - first_match > milliseconds(500))) break;
    }
    if (steady_clock::now() > deadline) {
      if (!wait_for.empty())
        std::fprintf(stderr, "hil play: not matched after %g s on %s: %s\n", o.timeout_s, where(s.dds).c_str(), missing.c_str());
      else
        std::fprintf(stderr, "hil play: nothing reads the recorded topics on %s within %g s\n", where(s.dds).c_str(),
                     o.timeout_s);
      return cli::kProcessFailed;
    }
    std::this_thread::sleep_for(milliseconds(10));
  }
  for (auto& [role, part] : parts) part->health().set_state(dds::ProcessState::kRunning);

  std::vector<const Reader::Topic*> ts;
  for (const auto& p : played) ts.push_back(p.recorded);
  std::map<std::string, std::uint64_t> counts;
  std::int64_t first_ns = -1, last_ns = 0;
  steady_clock::time_point wall0{};
  std::string failure;
  bool interrupted = false;
  const auto end = r.scan(ts, [&](std::size_t i, const Row& row) {
    if (shutdown_requested()) {
      interrupted = true;
      return false;
    }
    if (!in_window(played[i], row, o)) return true;
    if (first_ns < 0) {
      first_ns = row.receive_time_ns;
      wall0 = steady_clock::now();
    }
    if (!o.fast) {
      const double at = static_cast<double>(row.receive_time_ns - first_ns) * 1e-9 / o.rate;
      if (at > 0) std::this_thread::sleep_until(wall0 + duration_cast<steady_clock::duration>(duration<double>(at)));
    }
    if (!writers[i]->write(row.sample, &failure)) {
      failure = played[i].info->name + std::string(" seq ") + std::to_string(row.seq) + ": " + failure;
      return false;
    }
    last_ns = row.receive_time_ns;
    ++counts[played[i].info->name];
    return true;
  });
  for (const auto& w : writers) w->wait_acked(seconds_to_ns(5.0));
  for (auto& [role, part] : parts) part->health().set_state(interrupted || !failure.empty() ? dds::ProcessState::kFailed
                                                                                               : dds::ProcessState::kFinished);
  std::uint64_t total = 0;
  std::string list;
  for (const auto& [t, n] : counts) {
    total += n;
    list += (list.empty() ? "" : ", ") + t + " " + std::to_string(n);
  }
  const double wall = wall0 == steady_clock::time_point{} ? 0.0 : duration<double>(steady_clock::now() - wall0).count();
  std::fprintf(stderr, "hil play: played %llu samples (%s) in %s (recorded over %s)\n",
               static_cast<unsigned long long>(total), list.empty() ? "none" : list.c_str(), seconds(wall).c_str(),
               seconds(first_ns < 0 ? 0.0 : static_cast<double>(last_ns - first_ns) * 1e-9).c_str());
  if (!failure.empty()) {
    std::fprintf(stderr, "hil play: stopped: %s\n", failure.c_str());
    return cli::kProcessFailed;
  }
  if (!end) {
    std::fprintf(stderr, "hil play: %s: %s; played up to there\n", r.file().c_str(), end.where.c_str());
    return cli::kOutputIncomplete;
  }
  return interrupted ? cli::kInterrupted : cli::kDone;
}

// ---- lockstep

/// What a played role publishes per step and which answer it waits for.
struct LockstepRole {
  dds::Role played;
  const char* stream;    ///< one sample per step, played in step order
  const char* also;      ///< the role's other per-step topic, played beside it (or nullptr)
  const char* answer;    ///< the answer of the process under test to each step
  dds::Role answerer;
};
constexpr LockstepRole kLockstepRoles[] = {
    {dds::Role::kPlant, "hil/plant_state", nullptr, "hil/actuator_command", dds::Role::kController},
    {dds::Role::kController, "hil/actuator_command", "hil/controller_status", "hil/actuator_state", dds::Role::kGateway},
};

/// The distinct writers of a recorded topic.
std::set<std::string> writers_of(const Reader& r, const Reader::Topic& t) {
  std::set<std::string> w;
  r.scan(t, [&](const Row& row) {
    w.insert(row.writer);
    return true;
  }, false);
  return w;
}

/// "step 412: gimbal_rate_cmd_rad_s_2 recorded 0.0123 replayed 0.0124" ("" when equal),
/// every column but the wall-clock time of publication.
std::string difference(const Reader::Topic& t, std::uint64_t step, const std::vector<fields::Value>& recorded,
                       const std::vector<fields::Value>& replayed) {
  for (std::size_t i = 0; i < t.columns.size() && i < recorded.size() && i < replayed.size(); ++i) {
    if (t.columns[i].name == "source_time_ns") continue;
    const auto& a = recorded[i];
    const auto& b = replayed[i];
    const auto* x = std::get_if<double>(&a);
    const auto* y = std::get_if<double>(&b);
    const bool same = x && y ? (*x == *y || (std::isnan(*x) && std::isnan(*y))) : a == b;
    if (!same)
      return "step " + std::to_string(step) + ": " + t.columns[i].name + " recorded " + fields::csv_cell(a) +
             ", replayed " + fields::csv_cell(b);
  }
  return "";
}

int play_lockstep(const PlayOptions& o, const Reader& r, const std::vector<Played>& played, const Settings& s) {
  const LockstepRole* role = nullptr;
  for (const auto& l : kLockstepRoles)
    if (o.as == dds::role_name(l.played)) role = &l;
  const Played* stream = nullptr;
  const Played* also = nullptr;
  std::vector<const Played*> operators;
  for (const auto& p : played) {
    if (p.info->name == std::string(role->stream)) stream = &p;
    else if (role->also && p.info->name == std::string(role->also)) also = &p;
    else if (p.info->writers.has(dds::Role::kOperator)) operators.push_back(&p);
  }
  if (!stream) {
    std::fprintf(stderr, "hil play: --as %s plays %s, which %s\n", o.as.c_str(), role->stream,
                 r.topic(role->stream) ? "--topics leaves out" : ("is not in " + r.file()).c_str());
    return cli::kUsage;
  }
  // Whose samples: the one recorded writer, or --writer.
  const auto writers = writers_of(r, *stream->recorded);
  std::string writer = o.writer;
  if (writer.empty()) {
    if (writers.size() != 1) {
      std::fprintf(stderr, "hil play: %s has %zu writers in %s (%s): choose one with --writer\n", role->stream,
                   writers.size(), r.file().c_str(), join({writers.begin(), writers.end()}).c_str());
      return cli::kUsage;
    }
    writer = *writers.begin();
  } else if (!writers.count(writer)) {
    std::fprintf(stderr, "hil play: --writer %s: %s has no samples of it (writers: %s)\n", writer.c_str(), role->stream,
                 join({writers.begin(), writers.end()}).c_str());
    return cli::kUsage;
  }
  // The recorded answers, by step, from the recorded process of the answering role.
  const Reader::Topic* answer_rec = r.topic(role->answer);
  std::map<std::uint64_t, std::vector<fields::Value>> recorded;
  std::string answer_writer;
  if (answer_rec && !o.no_check) {
    const auto ws = writers_of(r, *answer_rec);
    for (const auto& w : ws)
      if (dds::role_of(w) == role->answerer && (answer_writer.empty() || w == dds::role_name(role->answerer))) answer_writer = w;
    r.scan(*answer_rec, [&](const Row& row) {
      if (row.writer == answer_writer) recorded.emplace(step_of(*answer_rec, row.values), row.values);
      return true;
    }, false);
  }

  // The processes: the played one, the run's clock (the played one when it is the plant),
  // and an operator for the recorded targets and e-stops.
  std::vector<std::string> peers = split(o.peers);
  if (peers.empty())
    peers = role->played == dds::Role::kPlant ? std::vector<std::string>{"plant", "controller"}
                                              : std::vector<std::string>{"plant", "controller", "gateway"};
  const std::string name = o.name.empty() ? dds::role_name(role->played) : o.name;
  std::string clock_name = name;
  if (role->played != dds::Role::kPlant) {
    clock_name.clear();
    for (const auto& p : peers)
      if (dds::role_of(p) == dds::Role::kPlant) clock_name = p;
    if (clock_name.empty()) {
      std::fprintf(stderr, "hil play: --as %s: --peers %s has no plant (the player is the run's clock too)\n", o.as.c_str(),
                   join(peers, ",").c_str());
      return cli::kUsage;
    }
  }
  if (dds::role_of(name) != role->played || std::find(peers.begin(), peers.end(), name) == peers.end()) {
    std::fprintf(stderr, "hil play: --as %s: the player's name '%s' must be of role %s and one of --peers %s\n",
                 o.as.c_str(), name.c_str(), o.as.c_str(), join(peers, ",").c_str());
    return cli::kUsage;
  }
  for (const auto& p : peers)
    if (!dds::role_of(p)) {
      std::fprintf(stderr, "hil play: --peers: '%s' is no process name (roles: %s)\n", p.c_str(), dds::role_names().c_str());
      return cli::kUsage;
    }

  dds::Participant part(s.dds, {name, role->played}, ClockMode::kLockstep);
  auto out = make_writer(part, *stream->info, dds::Qos::kStream);
  std::unique_ptr<AnyWriter> out_also;
  if (also) out_also = make_writer(part, *also->info, dds::Qos::kStream);
  std::unique_ptr<dds::Participant> clock_part;
  if (role->played != dds::Role::kPlant)
    clock_part = std::make_unique<dds::Participant>(s.dds, dds::Identity{clock_name, dds::Role::kPlant}, ClockMode::kLockstep);
  dds::Participant& clock = clock_part ? *clock_part : part;
  auto answers = make_reader(clock, *dds::find_topic(role->answer), dds::Qos::kStream);
  // The plant reads both streams of the drives' side; the one that is not the answer is
  // read so the others' start handshake finds it, and drained.
  auto other = make_reader(clock, *dds::find_topic(role->answer == std::string("hil/actuator_command") ? "hil/actuator_state"
                                                                                                   : "hil/actuator_command"),
                           dds::Qos::kStream);
  std::unique_ptr<Presence> op;
  std::map<const Played*, std::unique_ptr<AnyWriter>> op_writers;
  if (!operators.empty()) {
    op = std::make_unique<Presence>(s.dds, "operator-play-" + std::to_string(::getpid()), dds::Role::kOperator);
    for (const auto* p : operators) op_writers[p] = make_writer(op->participant(), *p->info, dds::Qos::kCommand);
    op->start_heartbeat();
  }

  const RunConfig run = s.run;
  dds::Service svc(part, run, peers);
  std::unique_ptr<dds::Service> clock_svc;
  if (clock_part) clock_svc = std::make_unique<dds::Service>(*clock_part, run, peers);
  dds::Service& csvc = clock_svc ? *clock_svc : svc;
  int rc = svc.handshake(!clock_svc);
  if (rc == 0 && clock_svc) rc = clock_svc->handshake(true);
  if (rc != 0) return rc;
  csvc.health().set_state(dds::ProcessState::kRunning);
  if (clock_svc) svc.health().set_state(dds::ProcessState::kRunning);
  svc.say("ready: playing " + std::string(role->stream) + " of " + writer + " from " + r.file() + " one step at a time");

  std::vector<const Reader::Topic*> ts = {stream->recorded};
  std::vector<const Played*> order = {stream};
  if (also) {
    ts.push_back(also->recorded);
    order.push_back(also);
  }
  for (const auto* p : operators) {
    ts.push_back(p->recorded);
    order.push_back(p);
  }
  std::uint64_t steps = 0, answered = 0, differ = 0, aside = 0, foreign = 0;
  std::string first_difference, failure;
  bool interrupted = false;
  Taken t;
  const auto end = r.scan(ts, [&](std::size_t i, const Row& row) {
    const Played* p = order[i];
    if (shutdown_requested()) {
      interrupted = true;
      return false;
    }
    if (p != stream && op_writers.count(p)) {
      if (!op_writers[p]->write(row.sample, &failure)) return false;
      return true;
    }
    if (row.writer != writer || !in_window(*p, row, o)) return true;
    if (p == also) return out_also->write(row.sample, &failure);
    // One step: publish it, wait for its answer.
    const std::uint64_t k = step_of(*p->recorded, row.values);
    if (!out->write(row.sample, &failure)) return false;
    csvc.health().set_step(k);
    ++steps;
    const auto deadline = steady_clock::now() + duration<double>(run.step_timeout_s);
    for (;;) {
      if (shutdown_requested()) {
        interrupted = true;
        return false;
      }
      Taken drained;
      while (other->take(drained, nanoseconds(0), false)) {
      }
      if (!answers->take(t, milliseconds(20), false)) {
        if (steady_clock::now() > deadline) {
          const auto who = svc.peers_with(role->answerer);
          failure = (who.empty() ? std::string(dds::role_name(role->answerer)) : who.front()) + " did not answer step " +
                    std::to_string(k) + " within " + seconds(run.step_timeout_s);
          return false;
        }
        continue;
      }
      if (!svc.is_peer(t.from.process, role->answerer)) {
        ++foreign;
        continue;
      }
      const int step_col = answers->schema().column("step");
      const auto* got_p = std::get_if<std::uint64_t>(&t.values[static_cast<std::size_t>(step_col)]);
      const std::uint64_t got = got_p ? *got_p : 0;
      if (got != k) {
        ++aside;  // an earlier step again, or one ahead: never the answer to this one
        continue;
      }
      ++answered;
      const auto rec = recorded.find(k);
      if (rec != recorded.end() && answer_rec) {
        const std::string d = difference(*answer_rec, k, rec->second, t.values);
        if (!d.empty() && differ++ == 0) first_difference = d;
      }
      return true;
    }
  }, true, true);

  if (!failure.empty() || interrupted) {
    if (interrupted) return cli::kInterrupted;
    return csvc.fail(failure);
  }
  out->wait_acked(seconds_to_ns(5.0));
  csvc.health().set_state(dds::ProcessState::kFinished);
  if (clock_svc) svc.health().set_state(dds::ProcessState::kFinished);
  std::this_thread::sleep_for(milliseconds(300));  // peers see the finish, as the plant's does
  std::string verdict;
  if (o.no_check || !answer_rec) verdict = "not compared";
  else if (recorded.empty()) verdict = "no recorded answers of role " + std::string(dds::role_name(role->answerer)) + " to compare with";
  else if (differ == 0) verdict = "identical to the recording in every field but source_time_ns";
  else verdict = std::to_string(differ) + " differ from the recording (first: " + first_difference + ")";
  char line[512];
  std::snprintf(line, sizeof line, "done: %llu %s played, %llu answers on %s: %s",
                static_cast<unsigned long long>(steps), role->stream, static_cast<unsigned long long>(answered), role->answer,
                verdict.c_str());
  svc.say(line);
  if (aside || foreign)
    svc.say(std::to_string(aside) + " answers set aside (not the step due), " + std::to_string(foreign) +
            " from processes not under test");
  if (!end) {
    std::fprintf(stderr, "hil play: %s: %s; played up to there\n", r.file().c_str(), end.where.c_str());
    return cli::kOutputIncomplete;
  }
  return differ ? cli::kRunsDisagree : cli::kDone;
}

int play(const PlayOptions& o) {
  std::unique_ptr<Reader> r;
  try {
    r = std::make_unique<Reader>(o.file);
  } catch (const recording::Error& e) {
    std::fprintf(stderr, "hil play: %s\n", e.what());
    return e.kind() == recording::Error::Kind::kDamaged ? cli::kOutputIncomplete : cli::kUsage;
  }
  if (!o.as.empty() && o.fast) {
    std::fprintf(stderr, "hil play: --as plays one step at a time, at the pace of the answers: --fast and --rate do not apply\n");
    return cli::kUsage;
  }
  // The topics: every recorded testbed topic but the heartbeats, or --topics.
  std::vector<Played> played;
  std::vector<std::string> recorded_names;
  for (const auto& t : r->topics()) recorded_names.push_back(t.topic);
  auto add = [&](const Reader::Topic& t) {
    const auto* info = dds::find_topic(t.topic);
    if (!info || info->type != t.type) {
      std::fprintf(stderr, "hil play: %s (%s) is not a topic of this build's table: not played\n", t.topic.c_str(), t.type.c_str());
      return;
    }
    played.push_back({&t, info, column(t, "sim_time_s")});
  };
  if (o.topics.empty()) {
    for (const auto& t : r->topics())
      if (t.topic != "hil/heartbeat") add(t);
  } else {
    for (const auto& name : split(o.topics)) {
      const auto* t = r->topic(name);
      if (!t) t = r->topic("hil/" + name);
      if (!t) {
        std::fprintf(stderr, "hil play: %s has no topic '%s' (recorded: %s)\n", o.file.c_str(), name.c_str(),
                     join(recorded_names).c_str());
        return cli::kUsage;
      }
      if (t->topic == "hil/heartbeat") {
        std::fprintf(stderr, "hil play: hil/heartbeat is not played: the player publishes its own\n");
        return cli::kUsage;
      }
      add(*t);
    }
  }
  if (played.empty()) {
    std::fprintf(stderr, "hil play: nothing to play in %s\n", o.file.c_str());
    return cli::kUsage;
  }
  const Settings s = load_settings(o.bus, "");
  install_shutdown_handlers();
  if (!r->damage().empty()) std::fprintf(stderr, "hil play: %s: %s\n", o.file.c_str(), r->damage().c_str());
  return o.as.empty() ? play_free(o, *r, played, s) : play_lockstep(o, *r, played, s);
}

}  // namespace

void add_play_command(cli::Program& hil) {
  auto o = std::make_shared<PlayOptions>();
  auto& cmd = hil.command("play", "republish a recording: at its pace, scaled, as fast as possible, or in lockstep as one role",
                          [o] { return play(*o); });
  cmd.add_option("recording", o->file, "a recording made by hil record")->required()->type_name("FILE");
  auto* rate = cmd.add_option("--rate", o->rate, "play this many times faster than recorded (default 1)")
                   ->check(cli::finite_number())
                   ->check(CLI::Range(1e-3, 1e6))
                   ->type_name("X");
  cmd.add_flag("--fast", o->fast, "as fast as possible")->excludes(rate);
  cmd.add_option("--topics", o->topics, "only these topics (default: every recorded one but hil/heartbeat)")->type_name("LIST");
  cmd.add_option("--from", o->from_s, "play the steps from this sim time, s")->check(cli::finite_number())->type_name("T");
  cmd.add_option("--to", o->to_s, "play the steps up to this sim time, s")->check(cli::finite_number())->type_name("T");
  cmd.add_option("--as", o->as,
                 "lockstep: be the plant (drive a controller under test) or the controller (drive a gateway under test), "
                 "one recorded step at a time, comparing each answer with the recorded one")
      ->check(cli::one_of({"plant", "controller"}))
      ->type_name("plant|controller");
  cmd.add_option("--peers", o->peers,
                 "--as: the run's processes (default plant,controller for --as plant; plant,controller,gateway for --as "
                 "controller)")
      ->type_name("LIST");
  cmd.add_option("--name", o->name, "--as: the player's process name (default: the role)")->type_name("NAME");
  cmd.add_option("--writer", o->writer, "--as: whose recorded samples to play when several processes wrote them")
      ->type_name("NAME");
  cmd.add_flag("--no-check", o->no_check, "--as: do not compare the answers with the recorded ones");
  cmd.add_option("--wait-for", o->wait_for,
                 "before the first sample, wait until these processes' readers are matched (e.g. recorder-2)")
      ->type_name("LIST");
  cmd.add_option("--timeout", o->timeout_s, "wait at most this long for readers, s (default 10)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.1, 3600.0))
      ->type_name("S");
  add_bus_options(cmd, o->bus);
  cmd.footer("--as exits 5 when an answer differs from the recorded one (--no-check: never).\n\n" + cli::exit_code_table());
}

}  // namespace hil::tools::bus
