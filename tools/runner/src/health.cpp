#include "hil/runner/health.hpp"

#include "hil/config/config.hpp"

#include <cstdio>
#include <sstream>

namespace hil::runner {

namespace {

std::string fixed(double x, int prec) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", prec, x);
  return buf;
}

std::string when(const SafeEpisode& e) {
  return "from " + fixed(e.from_s, 2) + " s " + (e.to_s ? "to " + fixed(*e.to_s, 2) + " s" : std::string("to the end"));
}

std::string rejected_text(const std::uint64_t (&r)[static_cast<int>(RejectReason::kCount)]) {
  std::string s;
  for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i)
    if (r[i]) s += (s.empty() ? "" : ", ") + std::string(reject_reason_name(static_cast<RejectReason>(i))) + " " + std::to_string(r[i]);
  return s.empty() ? "none" : s;
}

}  // namespace

std::uint64_t BenchHealth::rejected_total() const {
  std::uint64_t n = 0;
  for (auto v : rejected) n += v;
  return n;
}

std::uint32_t drive_fault_bits() {
  return kFaultWatchdog | kFaultStepperLimit | kFaultBackend | kFaultEstop | kFaultDriveError | kFaultStepperSlip |
         kFaultEncoderFrozen | kFaultPositionJump;
}

BenchHealth summarize_health(const Record& r) {
  BenchHealth h;
  bool in_safe = false;
  for (const Row& row : r.rows) {
    if (!row.has_act) continue;
    const ActuatorStateData& a = row.act;
    const double t = row.state.t_s;
    ++h.actuator_states;
    // Arming before the first command is a state of the gateway, not a fault of the bench.
    const std::uint32_t faults = a.fault_bits & ~kFaultArming;
    for (int i = 0; i < kFaultBitCount; ++i) {
      const std::uint32_t bit = 1u << i;
      if ((faults & bit) && !(h.fault_bits & bit)) h.first_fault_s[bit] = t;
    }
    h.fault_bits |= faults;
    if (a.safe && !in_safe) h.safe.push_back({t, std::nullopt, a.safe_reason});
    if (!a.safe && in_safe) h.safe.back().to_s = t;
    in_safe = a.safe;
    h.accepted = a.commands_accepted;
    for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i) h.rejected[i] = a.rejected[i];
  }
  return h;
}

HealthExpectation loadHealthExpectation(const config::Node& root) {
  HealthExpectation e;
  const auto ex = root.optional_child("expect");
  if (!ex.has("health")) return e;
  const auto n = ex.child("health");
  e.declared = true;
  if (n.has("safe")) {
    for (const auto& ep : n.list("safe", 0, 100)) {
      HealthExpectation::Episode x;
      const auto from = ep.numbers("from_s", 2, 2, {0.0, 1e9}, "s");
      if (from.size() == 2) {
        x.from_min_s = from[0];
        x.from_max_s = from[1];
        if (from[0] > from[1]) ep.fail("from_s", "[earliest, latest] with earliest <= latest", fixed(from[0], 3) + " > " + fixed(from[1], 3));
      }
      if (ep.has("to_s")) {
        const auto to = ep.numbers("to_s", 2, 2, {0.0, 1e9}, "s");
        if (to.size() == 2) {
          x.to_min_s = to[0];
          x.to_max_s = to[1];
        }
      } else {
        x.to_end = true;  // SAFE to the end unless the file gives the window it ends in
      }
      x.reason = ep.text("reason", "");
      e.safe.push_back(x);
    }
  }
  std::vector<std::string> names;
  for (int i = 0; i < kFaultBitCount; ++i) names.push_back(fault_bit_name(1u << i));
  for (const auto& f : n.texts("faults", {})) {
    bool known = false;
    for (int i = 0; i < kFaultBitCount; ++i)
      if (f == names[static_cast<std::size_t>(i)]) {
        e.faults |= 1u << i;
        known = true;
      }
    if (!known) {
      std::string all;
      for (const auto& nm : names) all += (all.empty() ? "" : " | ") + nm;
      n.fail("faults", "fault names among " + all, "'" + f + "'");
    }
  }
  if (n.has("rejected")) {
    const auto rej = n.child("rejected");
    for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i) {
      const char* name = reject_reason_name(static_cast<RejectReason>(i));
      if (rej.has(name)) e.rejected[i] = static_cast<std::uint64_t>(rej.integer(name, {0, 1e12}));
    }
  }
  e.lost = static_cast<std::uint64_t>(n.integer("lost_samples", 0, {0, 1e12}));
  return e;
}

namespace {
std::string stall_text(const Stall& s) {
  return s.process + " stalled: no heartbeat for " + fixed(s.silent_s, 1) + " s from t = " + fixed(s.from_s, 2) + " s" +
         (s.to_end ? " to the end" : "");
}
}  // namespace

std::vector<std::string> health_problems(const BenchHealth& h, const HealthExpectation& e) {
  std::vector<std::string> p;
  // A stalled realtime process is never expected: the run went on without it.
  for (const auto& s : h.stalls) p.push_back(stall_text(s));
  // What happened that nobody expected.
  if (!e.declared) {
    for (const auto& s : h.safe) p.push_back("the gateway was SAFE " + when(s) + ": " + s.reason);
    const std::uint32_t faults = h.fault_bits & drive_fault_bits() & ~kFaultWatchdog & ~kFaultEstop;
    if (faults && h.safe.empty()) p.push_back("drive faults: " + fault_bit_names(faults));
    if (h.lost) p.push_back("lost samples: " + h.lost_detail);
    return p;
  }
  std::size_t i = 0;
  for (; i < h.safe.size() && i < e.safe.size(); ++i) {
    const auto& got = h.safe[i];
    const auto& want = e.safe[i];
    const std::string tag = "SAFE episode " + std::to_string(i + 1) + " (" + when(got) + ": " + got.reason + ")";
    if (got.from_s < want.from_min_s - 1e-9 || got.from_s > want.from_max_s + 1e-9)
      p.push_back(tag + " was expected to start within [" + fixed(want.from_min_s, 2) + ", " + fixed(want.from_max_s, 2) + "] s");
    if (want.to_end && got.to_s) p.push_back(tag + " was expected to last to the end");
    if (!want.to_end && !got.to_s) p.push_back(tag + " was expected to end within [" + fixed(*want.to_min_s, 2) + ", " + fixed(*want.to_max_s, 2) + "] s");
    if (!want.to_end && got.to_s && (*got.to_s < *want.to_min_s - 1e-9 || *got.to_s > *want.to_max_s + 1e-9))
      p.push_back(tag + " was expected to end within [" + fixed(*want.to_min_s, 2) + ", " + fixed(*want.to_max_s, 2) + "] s");
    if (!want.reason.empty() && got.reason.find(want.reason) == std::string::npos)
      p.push_back(tag + " was expected with a reason containing '" + want.reason + "'");
  }
  for (; i < h.safe.size(); ++i)
    p.push_back("unexpected SAFE episode " + std::to_string(i + 1) + " " + when(h.safe[i]) + ": " + h.safe[i].reason);
  for (std::size_t j = h.safe.size(); j < e.safe.size(); ++j)
    p.push_back("expected SAFE episode " + std::to_string(j + 1) + " (starting within [" + fixed(e.safe[j].from_min_s, 2) +
                ", " + fixed(e.safe[j].from_max_s, 2) + "] s) did not happen");
  // The bookkeeping of a SAFE episode (await_rearm), a rejected command's flag and arming
  // (before the first command; not a fault) follow from the rest.
  const std::uint32_t bookkeeping = kFaultAwaitRearm | kFaultCommandRejected | kFaultArming;
  const std::uint32_t unexpected = h.fault_bits & ~e.faults & ~bookkeeping;
  const std::uint32_t missing = e.faults & ~h.fault_bits;
  if (unexpected) p.push_back("unexpected faults: " + fault_bit_names(unexpected));
  if (missing) p.push_back("expected faults did not appear: " + fault_bit_names(missing));
  for (int r = 0; r < static_cast<int>(RejectReason::kCount); ++r) {
    const auto it = e.rejected.find(r);
    const std::uint64_t want = it == e.rejected.end() ? 0 : it->second;
    if (h.rejected[r] != want)
      p.push_back(std::string("rejected ") + reject_reason_name(static_cast<RejectReason>(r)) + ": " +
                  std::to_string(h.rejected[r]) + ", expected " + std::to_string(want));
  }
  if (h.lost > e.lost) p.push_back("lost samples: " + h.lost_detail + " (expected at most " + std::to_string(e.lost) + ")");
  return p;
}

std::string format_health(const BenchHealth& h) {
  std::ostringstream o;
  auto line = [&](const std::string& k, const std::string& v) {
    o << "  " << k << std::string(k.size() < 34 ? 34 - k.size() : 1, ' ') << v << "\n";
  };
  o << "Bench health\n";
  if (h.safe.empty()) line("SAFE", "never");
  for (const auto& s : h.safe) line("SAFE", when(s) + ": " + s.reason);
  std::string faults = fault_bit_names(h.fault_bits);
  if (h.fault_bits) {
    faults += " (first at";
    bool first = true;
    for (const auto& [bit, t] : h.first_fault_s) {
      faults += std::string(first ? " " : ", ") + fault_bit_name(bit) + " " + fixed(t, 2) + " s";
      first = false;
    }
    faults += ")";
  }
  line("faults", faults);
  line("commands", std::to_string(h.accepted) + " accepted, rejected: " + rejected_text(h.rejected));
  line("samples lost", h.lost ? h.lost_detail : "none");
  for (const auto& s : h.stalls) line("stall", stall_text(s));
  if (h.stepping_s > 0)
    line("stepping", fixed(h.stepping_s, 3) + " s for " + std::to_string(h.steps) + " steps (" +
                         fixed(static_cast<double>(h.steps) / h.stepping_s, 0) + " steps/s), after a start of " +
                         fixed(h.start_s, 2) + " s");
  auto ms = [](const TimeDistribution& d) {
    return "p50 " + fixed(d.p50_s * 1e3, 3) + " ms, p99 " + fixed(d.p99_s * 1e3, 3) + " ms, max " + fixed(d.max_s * 1e3, 3) +
           " ms";
  };
  for (const auto& t : h.timing) {
    std::string v = "overruns " + std::to_string(t.overruns) + ", missed deadlines " + std::to_string(t.missed_deadlines);
    if (t.set_aside || t.refused)
      v += ", set aside " + std::to_string(t.set_aside) + ", refused " + std::to_string(t.refused);
    line(t.process, v);
    if (t.period.count) line("  period", ms(t.period) + " (" + std::to_string(t.period.count) + " periods)");
    if (t.latency.count) line("  closed loop", ms(t.latency) + " (state to the actuator state answering it)");
    if (!t.scheduling.empty()) line("  scheduling", t.scheduling);
  }
  return o.str();
}

}  // namespace hil::runner
