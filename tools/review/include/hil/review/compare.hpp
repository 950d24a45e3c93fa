// Two runs aligned by sim time, signal by signal: RMS and largest difference, the first
// time a signal leaves its tolerance. How a lab checks a bench against its model (the
// simulated gateway against the Modbus bench), or one steering law against another.
#pragma once

#include "hil/review/run_table.hpp"

#include <map>
#include <string>
#include <vector>

namespace hil::review {

struct Tolerances {
  /// Absolute tolerances by signal name, in the signal's unit (--tol SIGNAL=VALUE).
  std::map<std::string, double> abs;
  /// Otherwise: this fraction of the signal's largest magnitude in A ...
  double rel = 0.01;
  /// ... but at least the floor of its unit (default_floor); flags and counters must be equal.
  /// The tolerance of `name` given the largest magnitude `peak` of the signal in A.
  double of(const std::string& name, double peak) const;
};

/// The floor of a signal's default tolerance, from its unit: 0.01 deg, 0.01 deg/s, 1e-4
/// for quaternions, manipulability and directions, 1e-4 N m s, 1e-5 N m; 0 for flags and
/// counters (step, safe, fault bits, accepted and rejected commands, saturation flags).
double default_floor(const std::string& name);

struct SignalDiff {
  std::string name;
  std::size_t n = 0;        ///< aligned samples where both have a number
  double rms = 0, max_abs = 0, max_at_s = 0;
  double tol = 0;
  double first_out_s = -1;  ///< first sim time |a - b| > tol; -1: never
  std::size_t nan_mismatch = 0;  ///< samples where one has a number and the other none
  bool ok() const { return first_out_s < 0 && nan_mismatch == 0; }
};

struct Comparison {
  std::size_t rows_a = 0, rows_b = 0, aligned = 0;
  double from_s = 0, to_s = 0;  ///< the sim time both cover
  bool interpolated = false;    ///< B's samples fell between A's: B linearly interpolated at A's times
  std::vector<SignalDiff> signals;            ///< compared, in A's column order
  std::vector<std::string> only_a, only_b;    ///< not compared: in one run only
  std::string problem;  ///< why the runs cannot be compared at all ("" when they can)
  bool agree() const;
};

/// A part of the run in sim time, s (the whole run by default).
struct Window {
  double from_s = -1e300, to_s = 1e300;
};

/// Compares every signal both tables have (but step and t_s), or those whose names match
/// one of `only` (globs, "omega_*"; empty: all), over the sim time both cover within `w`.
Comparison compare(const RunTable& a, const RunTable& b, const Tolerances& tol, const std::vector<std::string>& only = {},
                   const Window& w = {});

/// The report of `hil compare`: a table, disagreeing signals first.
std::string format_comparison(const Comparison& c, const RunTable& a, const RunTable& b);

}  // namespace hil::review
