// A run as a table of named signals over sim time, for `hil compare`, `hil plot` and
// `hil report`. Read from a run folder (its timeseries.csv and summary.json), a
// timeseries.csv, or a recording (hil/recording): a recording's decoded columns are
// mapped to the same names and units as timeseries.csv (one row per plant step; the
// controller's status and the gateway's answer of that step beside it), so a run folder
// and the recording of the same run give the same table. No DDS.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hil::review {

struct RunTable {
  std::string source;  ///< the path given
  std::string kind;    ///< "run folder", "timeseries.csv" or "recording"
  std::vector<std::string> names;          ///< column names, timeseries.csv's ("t_s", "roll_deg", ...)
  std::vector<std::vector<double>> cols;   ///< one per name; NaN for an empty cell
  std::string summary_json;                ///< the run folder's summary.json ("" without)
  std::string paper_check;                 ///< the run folder's paper_check.txt, hil run's table ("" without)
  std::map<std::string, std::string> meta; ///< a recording's metadata
  std::string note;                        ///< where reading stopped early (damage, a short row); "" when whole

  std::size_t rows() const { return cols.empty() ? 0 : cols.front().size(); }
  /// The column of `name`; nullptr when absent.
  const std::vector<double>* col(const std::string& name) const;
  /// True when the column exists and has a number (not NaN) somewhere.
  bool has(const std::string& name) const;
  /// Gimbals in the table (columns gimbal_1_deg, gimbal_2_deg, ...).
  int gimbals() const;
  /// Adds a column (or replaces it).
  std::vector<double>& add(const std::string& name);
};

/// Reads `path`: a directory holding timeseries.csv, a .csv file, or a recording. nullopt
/// with *why, one line naming the file ("runs/x: no timeseries.csv", "a.db: not a
/// recording (...)"). A recording damaged part way is read up to the damage (RunTable::note).
std::optional<RunTable> load_run(const std::string& path, std::string* why);

}  // namespace hil::review
