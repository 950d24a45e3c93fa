#include "hil/lockstep/sequencer.hpp"

#include <algorithm>
#include <cstdio>

namespace hil::lockstep {

namespace {

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

double to_s(Duration d) { return std::chrono::duration<double>(d).count(); }

Order classify(std::uint64_t step, std::uint64_t due, Discarded& d) {
  if (step == due) return Order::kDue;
  if (step < due) {
    ++d.duplicate;
    return Order::kDuplicate;
  }
  ++d.ahead;
  return Order::kAhead;
}

}  // namespace

const char* order_name(Order o) {
  switch (o) {
    case Order::kDue: return "due";
    case Order::kDuplicate: return "duplicate";
    case Order::kAhead: return "ahead";
  }
  return "?";
}

Order Clock::offer(std::uint64_t answer_step) { return classify(answer_step, k_, discarded_); }

Order Responder::offer(std::uint64_t step) { return classify(step, due_, discarded_); }

Result run_clock(ClockPorts& p, const ClockSettings& s) {
  Clock clock(s.final_step);
  Result r;
  auto end = [&](Result::End e, std::string reason) {
    r.end = e;
    r.step = clock.step();
    r.reason = std::move(reason);
    r.discarded = clock.discarded();
    return r;
  };
  for (;;) {
    const std::uint64_t k = clock.step();
    if (std::string why; !p.publish(k, clock.is_final(), &why)) return end(Result::End::kWriteFailed, why);
    if (clock.is_final()) return end(Result::End::kFinished, "");
    // Nothing skipped, nothing reused: wait for the answer to k itself.
    const TimePoint deadline = p.now() + s.step_timeout;
    for (;;) {
      if (p.interrupted()) return end(Result::End::kInterrupted, "");
      std::uint64_t step = 0;
      if (p.receive(std::min(deadline, p.now() + s.poll), &step)) {
        const Order o = clock.offer(step);
        if (o != Order::kDue) {
          p.set_aside(step, o);
          continue;
        }
        std::string why;
        if (!p.apply(k, &why)) return end(Result::End::kRefused, why);
        clock.advance();
        break;
      }
      if (p.now() >= deadline)
        return end(Result::End::kTimeout, p.silent_peer(k) + " did not answer step " + std::to_string(k) + " (t = " +
                                              seconds(static_cast<double>(k) * s.dt_s) + ") within " +
                                              seconds(to_s(s.step_timeout)));
    }
  }
}

Result run_responder(ResponderPorts& p, Duration poll) {
  Responder resp;
  Result r;
  auto end = [&](Result::End e, std::string reason) {
    r.end = e;
    r.step = resp.due();
    r.reason = std::move(reason);
    r.discarded = resp.discarded();
    return r;
  };
  for (;;) {
    if (p.interrupted()) return end(Result::End::kInterrupted, "");
    std::uint64_t step = 0;
    bool final = false;
    // Every input waiting is handled before the clock's health is looked at again.
    while (p.receive(p.now() + poll, &step, &final)) {
      const Order o = resp.offer(step);
      if (o != Order::kDue) {
        p.set_aside(step, o);
        continue;
      }
      if (std::string why; !p.answer(&why)) return end(Result::End::kWriteFailed, why);
      resp.answered(final);
      if (resp.done()) return end(Result::End::kFinished, "");
      if (p.interrupted()) return end(Result::End::kInterrupted, "");
    }
    const std::string ended = p.clock_ended();
    if (!ended.empty()) return end(p.clock_finished() ? Result::End::kFinished : Result::End::kClockEnded, ended);
  }
}

}  // namespace hil::lockstep
