#include "hil/dds/sim_clock.hpp"

#include "hil/convert/convert.hpp"

#include <algorithm>
#include <cmath>

namespace hil::dds {

using std::chrono::steady_clock;

namespace {
double wall_s(steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }
}  // namespace

ClockFollower::ClockFollower(Participant& p, double period_s, std::function<bool(const Origin&)> accept,
                             std::chrono::milliseconds silent_wait)
    : reader_(p.reader<hil::SimClock>()), period_s_(period_s), accept_(std::move(accept)), silent_wait_(silent_wait) {}

bool ClockFollower::take(std::chrono::nanoseconds timeout) {
  hil::SimClock tick;
  Origin from;
  bool got = false;
  while (reader_->take(tick, got ? std::chrono::nanoseconds(0) : timeout, &from)) {
    SimClockData c;
    if (!accept_(from) || !convert::from_idl(tick, c)) {
      ++refused_;
      continue;
    }
    const double t = c.t_s;
    const auto now = steady_clock::now();
    if (!heard_) {
      first_t_ = t;
      first_rx_ = now;
    }
    // Back after a silence (the plant died and a new one rejoined): the follower's time
    // went on meanwhile and the new clock continues where the bench stopped, behind it.
    // The offset keeps this follower's time running on from where it is (a watchdog's and
    // a hold-off's intervals stay right) instead of standing still until the clock
    // catches up.
    // (A second, not a period: a plant late by a few periods is not a new clock.)
    const bool after_silence = heard_ && now - rx_ > std::chrono::seconds(1);
    if (after_silence && t + offset_ < last_now_) offset_ = last_now_ - t;
    if (after_silence && t < next_) next_ = t;  // periods start again from the new clock
    heard_ = got = true;
    ++ticks_;
    if (t >= sim_t_ || ticks_ == 1 || after_silence) {
      sim_t_ = t;
      rx_ = now;
      scale_ = c.time_scale;
    }
  }
  return got;
}

double ClockFollower::rate() const {
  if (scale_ > 0) return scale_;
  const double wall = wall_s(rx_ - first_rx_);
  return wall > 0 ? (sim_t_ - first_t_) / wall : 0.0;
}

std::uint64_t ClockFollower::wait() {
  const auto give_up = steady_clock::now() + silent_wait_;
  const double eps = 1e-9 * period_s_;
  if (!started_) {
    take(std::chrono::nanoseconds(0));
    while (!heard_ && steady_clock::now() < give_up) take(give_up - steady_clock::now());
    if (!heard_) return 0;
    started_ = true;
    next_ = sim_t_;
    woke(steady_clock::now());
    return 0;
  }
  const double start = next_ + period_s_;
  take(std::chrono::nanoseconds(0));
  while (sim_t_ + eps < start) {
    const auto now = steady_clock::now();
    // A silent clock: back to the loop (it looks at its peers), the period not begun.
    if (now >= give_up) return 0;
    take(give_up - now);
  }
  next_ = start;
  const auto missed = static_cast<std::uint64_t>(std::floor((sim_t_ - next_ + eps) / period_s_));
  if (missed > 0) {
    overruns_ += missed;
    next_ += static_cast<double>(missed) * period_s_;
  }
  woke(steady_clock::now());
  return missed;
}

Schedule::time_point ClockFollower::period_end() const {
  const auto now = steady_clock::now();
  const double r = rate();
  if (!heard_ || r <= 0) return now + std::chrono::milliseconds(1);
  const double left = (next_ + period_s_ - sim_t_) / r;
  return std::max(now, rx_ + std::chrono::duration_cast<steady_clock::duration>(std::chrono::duration<double>(left)));
}

double ClockFollower::now_s() const {
  if (!heard_) return 0.0;
  const double t = sim_t_ + offset_ + wall_s(steady_clock::now() - rx_) * rate();
  last_now_ = std::max(last_now_, t);  // never backwards when a tick lands behind the estimate
  return last_now_;
}

std::unique_ptr<Schedule> loop_schedule(Participant& p, const RunConfig& run, double period_s, double input_period_s,
                                        std::function<bool(const Origin&)> is_plant) {
  if (run.follows_clock()) {
    // A silent clock hands the loop back after two wall periods (1 ms at least): the
    // loop then publishes as often as its readers' deadlines expect.
    const double wall = std::clamp(2.0 * run.wall_period(period_s), 1e-3, 0.2);
    return std::make_unique<ClockFollower>(p, period_s, std::move(is_plant),
                                           std::chrono::milliseconds(static_cast<long>(std::lround(wall * 1e3))));
  }
  auto pacer = std::make_unique<Pacer>(period_s);
  pacer->set_input_period(input_period_s);
  return pacer;
}

}  // namespace hil::dds
