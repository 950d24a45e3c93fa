// The three cores wired directly, without DDS, in the same lockstep order as the
// distributed run: state k -> controller -> gateway -> plant integrates to k+1.
#pragma once

#include "hil/runner/record.hpp"
#include "hil/runner/scenario.hpp"

#include <functional>
#include <stdexcept>
#include <string>

namespace hil::runner {

/// Called with each row as soon as it is complete (a run's output streams them).
using RowSink = std::function<void(const Row&)>;

/// The rows that ran before an in-process run stopped, and why it stopped.
class InProcessFailure : public std::runtime_error {
 public:
  InProcessFailure(const std::string& why, Record rec) : std::runtime_error(why), rec_(std::move(rec)) {}
  const Record& record() const { return rec_; }

 private:
  Record rec_;
};

/// Runs the scenario to its end; each row also goes to `sink` as it completes. Throws
/// InProcessFailure naming the step and the reason when the plant refuses an actuator
/// state (it would otherwise stand still while the run goes on).
Record run_in_process(const Scenario& s, const RowSink& sink = {});

}  // namespace hil::runner
