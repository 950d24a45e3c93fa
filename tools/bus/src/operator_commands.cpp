// `hil target` and `hil estop`: the operator's actions, published as role operator on the
// existing topics with the table's QoS (reliable, transient-local keep-last 1). Each waits
// for the process that acts on it (a controller, a gateway) to be matched, publishes, and
// waits until every matched reader has the sample.
#include "bus.hpp"
#include "commands.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/controller/params.hpp"
#include "hil/convert/convert.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

namespace hil::tools::bus {

namespace {

using namespace std::chrono;

struct OperatorOptions {
  BusOptions bus;
  std::string name;
  double timeout_s = 5.0;
};

/// A process name of role operator: --name, or operator-<pid>.
bool operator_name(const std::string& cmd, const OperatorOptions& o, std::string* name) {
  *name = o.name.empty() ? own_name("operator") : o.name;
  if (dds::role_of(*name) != dds::Role::kOperator) {
    std::fprintf(stderr, "hil %s: --name: expected a process name of role operator (operator or operator-SUFFIX), found '%s'\n",
                 cmd.c_str(), name->c_str());
    return false;
  }
  return true;
}

/// Until a reader of role `role` is matched with `w` (true), or the timeout. Then, until at
/// most 3 s after the start, until every recorder on the bus that reads `topic` is matched too, so
/// an operator action is in the recording of a bench run: the command ends soon after its
/// sample is acknowledged, and a recorder can be discovered later than the gateway.
template <class W>
bool wait_for_reader(const dds::Participant& p, const W& w, const char* topic, dds::Role role, double timeout_s) {
  const auto started = steady_clock::now();
  const auto deadline = steady_clock::now() + duration_cast<nanoseconds>(duration<double>(timeout_s));
  auto acting = [&] {
    for (const auto& peer : p.directory().participants())
      if (dds::role_of(peer.name) == role && w.matches().has_participant(peer.prefix)) return true;
    return false;
  };
  while (!acting()) {
    if (steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(10));
  }
  auto recorders_matched = [&] {
    const auto endpoints = p.directory().endpoints();
    for (const auto& peer : p.directory().participants()) {
      if (dds::role_of(peer.name) != dds::Role::kRecorder || w.matches().has_participant(peer.prefix)) continue;
      bool reads = false, known = false;
      for (const auto& e : endpoints)
        if (dds::prefix_of(e.guid) == peer.prefix) {
          known = true;
          reads = reads || (!e.writer && e.topic == topic);
        }
      // Its endpoints not yet discovered, or a reader of this topic not yet matched.
      if (!known || reads) return false;
    }
    return true;
  };
  // The other participants answer discovery at their own pace: every one announces itself
  // at least once a second (dds: leaseDuration_announcementperiod), so after 1.2 s every
  // live recorder has been heard; then until none is new for 0.5 s and every recorder
  // among them is matched, at most 3 s in all. (A loaded host answered later than the
  // first 0.5 s of quiet, and a recorder missed the operator's sample.)
  const auto earliest = started + milliseconds(1200);
  const auto settle = std::min(deadline, started + nanoseconds(milliseconds(3000)));
  std::size_t known = p.directory().participants().size();
  auto changed = steady_clock::now();
  for (;;) {
    const auto now = steady_clock::now();
    const std::size_t n = p.directory().participants().size();
    if (n != known) {
      known = n;
      changed = now;
    }
    if ((now >= earliest && now - changed >= milliseconds(500) && recorders_matched()) || now >= settle) break;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return true;
}

std::string readers_of(const dds::Participant& p, const dds::MatchSet& m, dds::Role role) {
  std::vector<std::string> out;
  for (const auto& peer : p.directory().participants())
    if (dds::role_of(peer.name) == role && m.has_participant(peer.prefix)) out.push_back(label(peer));
  return join(out);
}

/// "; recorded by recorder-op (host ...)" when recorders have the sample too.
std::string recorded_by(const dds::Participant& p, const dds::MatchSet& m) {
  const std::string r = readers_of(p, m, dds::Role::kRecorder);
  return r.empty() ? "" : "; recorded by " + r;
}

// ---- hil target

struct TargetOptions : OperatorOptions {
  std::vector<double> euler321_deg;
  std::vector<double> quat;
  double at_s = 0.0;
};

int target(const TargetOptions& o) {
  std::string name;
  if (!operator_name("target", o, &name)) return cli::kUsage;
  Eigen::Vector4d q;
  std::string given;
  if (!o.euler321_deg.empty()) {
    const Eigen::Vector3d rpy(o.euler321_deg[0], o.euler321_deg[1], o.euler321_deg[2]);
    q = controller::quat_from_euler321(rpy * M_PI / 180.0);
    char b[96];
    std::snprintf(b, sizeof b, " (euler321 %g, %g, %g deg)", rpy[0], rpy[1], rpy[2]);
    given = b;
  } else {
    q = Eigen::Vector4d(o.quat[0], o.quat[1], o.quat[2], o.quat[3]);
    if (std::abs(q.norm() - 1.0) > 1e-6) {
      std::fprintf(stderr, "hil target: --quat: expected a unit quaternion (|q| = 1 within 1e-6), found |q| = %.9g\n",
                   q.norm());
      return cli::kUsage;
    }
  }
  const Settings s = load_settings(o.bus, "operator");
  Presence me(s.dds, name, dds::Role::kOperator);
  auto w = me.participant().writer<hil::AttitudeTarget>();
  me.start_heartbeat();
  if (!wait_for_reader(me.participant(), *w, "hil/attitude_target", dds::Role::kController, o.timeout_s)) {
    std::fprintf(stderr, "hil target: no controller reads hil/attitude_target on %s within %g s: nothing sent\n",
                 where(s.dds).c_str(), o.timeout_s);
    return cli::kProcessFailed;
  }
  AttitudeTargetData t;
  t.t_from_s = o.at_s;
  t.q_des = q;
  std::string why;
  if (!w->write(convert::to_idl(t, name), &why)) {
    std::fprintf(stderr, "hil target: nothing sent: %s\n", why.c_str());
    return cli::kProcessFailed;
  }
  if (!w->wait_acked(duration_cast<nanoseconds>(duration<double>(o.timeout_s)))) {
    std::fprintf(stderr, "hil target: sent, but not acknowledged by every reader within %g s\n", o.timeout_s);
    return cli::kProcessFailed;
  }
  std::printf("target q_des [%.9g, %.9g, %.9g, %.9g]%s from t = %g s, acknowledged by %s%s\n", q[0], q[1], q[2], q[3],
              given.c_str(), o.at_s, readers_of(me.participant(), w->matches(), dds::Role::kController).c_str(),
              recorded_by(me.participant(), w->matches()).c_str());
  return cli::kDone;
}

// ---- hil estop

struct EstopOptions : OperatorOptions {
  bool release = false;
  std::string reason;
};

int estop(const EstopOptions& o) {
  std::string name;
  if (!operator_name("estop", o, &name)) return cli::kUsage;
  if (o.reason.empty() || o.reason.size() > 96) {
    std::fprintf(stderr, "hil estop: --reason: expected 1..96 characters, found %zu\n", o.reason.size());
    return cli::kUsage;
  }
  const Settings s = load_settings(o.bus, "operator");
  Presence me(s.dds, name, dds::Role::kOperator);
  auto w = me.participant().writer<hil::EmergencyStop>();
  dds::PeerTable heartbeats(me.participant());
  me.start_heartbeat();
  if (!wait_for_reader(me.participant(), *w, "hil/emergency_stop", dds::Role::kGateway, o.timeout_s)) {
    std::fprintf(stderr, "hil estop: no gateway reads hil/emergency_stop on %s within %g s: nothing sent\n",
                 where(s.dds).c_str(), o.timeout_s);
    return cli::kProcessFailed;
  }
  hil::EmergencyStop e;
  e.header(convert::header(0, 0.0, name));
  e.engaged(!o.release);
  e.reason(o.reason);
  std::string why;
  if (!w->write(e, &why)) {
    std::fprintf(stderr, "hil estop: nothing sent: %s\n", why.c_str());
    return cli::kProcessFailed;
  }
  if (!w->wait_acked(duration_cast<nanoseconds>(duration<double>(o.timeout_s)))) {
    std::fprintf(stderr, "hil estop: sent, but not acknowledged by every reader within %g s\n", o.timeout_s);
    return cli::kProcessFailed;
  }
  const std::string gateways = readers_of(me.participant(), w->matches(), dds::Role::kGateway);
  std::printf("e-stop %s ('%s'), acknowledged by %s%s\n", o.release ? "released" : "engaged", o.reason.c_str(),
              gateways.c_str(), recorded_by(me.participant(), w->matches()).c_str());
  // What the gateways say about it: SAFE and its reason on their heartbeat (realtime at
  // their next period; lockstep at their next command, so maybe not yet).
  const auto deadline = steady_clock::now() + milliseconds(1500);
  bool seen = false;
  while (!seen && steady_clock::now() < deadline) {
    heartbeats.poll();
    for (const auto& peer : me.participant().directory().participants()) {
      hil::Heartbeat hb;
      if (dds::role_of(peer.name) != dds::Role::kGateway || !heartbeats.get(peer.name, hb)) continue;
      if (hb.safe() == !o.release && hb.header().source_time_ns() > e.header().source_time_ns()) {
        std::printf("%s: %s\n", peer.name.c_str(), hb.safe() ? ("SAFE: " + hb.safe_reason().to_string()).c_str() : "not SAFE");
        seen = true;
      }
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  if (!seen)
    std::printf("(no gateway heartbeat shows it yet: a lockstep gateway acts on it at its next command%s)\n",
                o.release ? "; a release may need the gateway's re-arm rule" : "");
  return cli::kDone;
}

void add_common(CLI::App& cmd, OperatorOptions& o) {
  cmd.add_option("--name", o.name, "operator process name, shown in the gateway's SAFE reason (default operator-PID)")
      ->type_name("NAME");
  cmd.add_option("--timeout", o.timeout_s, "wait this long for the reader and its acknowledgement, s (default 5)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.1, 600.0))
      ->type_name("S");
  add_bus_options(cmd, o.bus);
}

}  // namespace

void add_operator_commands(cli::Program& hil) {
  {
    auto o = std::make_shared<TargetOptions>();
    auto& cmd = hil.command("target", "send the controller a desired attitude (hil/attitude_target) as operator",
                            [o] { return target(*o); });
    auto* e = cmd.add_option("--euler321", o->euler321_deg, "3-2-1 Euler angles roll,pitch,yaw, deg (as euler321_deg in a scenario)")
                  ->delimiter(',')
                  ->expected(3)
                  ->check(cli::finite_number())
                  ->type_name("R,P,Y");
    auto* q = cmd.add_option("--quat", o->quat, "unit quaternion q0,q1,q2,q3 (scalar first)")
                  ->delimiter(',')
                  ->expected(4)
                  ->check(cli::finite_number())
                  ->type_name("Q0,Q1,Q2,Q3");
    e->excludes(q);
    cmd.add_option("--at", o->at_s, "effective from this sim time, s (default 0: now)")
        ->check(cli::finite_number())
        ->type_name("T");
    add_common(cmd, *o);
    cmd.callback([e, q] {
      if (e->count() == 0 && q->count() == 0) throw CLI::RequiredError("--euler321 or --quat");
    });
  }
  {
    auto o = std::make_shared<EstopOptions>();
    auto& cmd = hil.command("estop", "engage (or --release) the emergency stop of every gateway (hil/emergency_stop) as operator",
                            [o] { return estop(*o); });
    cmd.add_flag("--release", o->release, "release it instead (the gateway's re-arm rule still applies)");
    cmd.add_option("--reason", o->reason, "why, at most 96 characters: goes into the gateway's SAFE reason")
        ->required()
        ->type_name("TEXT");
    add_common(cmd, *o);
  }
}

}  // namespace hil::tools::bus
