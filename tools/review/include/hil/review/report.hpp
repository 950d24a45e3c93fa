// `hil report`: one self-contained HTML page of a run (figures embedded as PNG data),
// readable without the testbed: the verdict and its reason, the result table, the
// bench's health, the SAFE, fault and reject events over sim time, timing, versions.
#pragma once

#include "hil/review/run_table.hpp"

#include <string>
#include <vector>

namespace hil::review {

/// An event of a run found in its table: SAFE entered or left, a fault bit set, a
/// command rejected (the counter rose).
struct Event {
  double t_s = 0;
  std::string what;  ///< "SAFE entered", "fault bits 0x0 -> 0x20", "rejected over_limit +3"
};
/// The events of `t`, in sim-time order (at most `limit`; the rest are counted in the last).
std::vector<Event> events(const RunTable& t, std::size_t limit = 200);

/// Writes the page to `file`, drawing the figures with gnuplot into a temporary folder.
/// False with *why (gnuplot missing, a file not writable).
bool write_report(const RunTable& t, const std::string& file, std::string* why);

/// RFC 4648 base64 of `bytes`.
std::string base64(const std::string& bytes);

}  // namespace hil::review
