// A run's output folder, written as the run goes, so a failed, interrupted or killed run
// keeps what ran: the folder is checked (and created) before the run; summary.json says
// "running" from the start; timeseries.csv gets each row as it completes and is flushed at
// least every `flush_every` rows; at the end summary.json holds the figures, the bench's
// health and the verdict (status, complete, reason, exit code, rows kept). A write that
// fails (disk full, read-only) stops the writing, and says what was kept.
#pragma once

#include "hil/runner/health.hpp"
#include "hil/runner/record.hpp"

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

namespace hil::runner {

/// How a run ended, as summary.json and the last line of `hil run` say it.
struct Verdict {
  std::string status = "running";  ///< ok | failed | unhealthy | paper_missed | interrupted | output_incomplete | running
  bool complete = false;           ///< every step ran and was recorded
  std::string reason;              ///< one line; empty when ok
  int exit_code = -1;              ///< the code hil run exits with
};

class RunOutput {
 public:
  /// Checks `dir` (creating it and its parents): a directory this process can write a
  /// file in. nullptr with *why ("--out /x/file: exists and is not a directory").
  static std::unique_ptr<RunOutput> open(const std::string& dir, std::string* why);
  ~RunOutput();
  RunOutput(const RunOutput&) = delete;
  RunOutput& operator=(const RunOutput&) = delete;

  const std::string& dir() const { return dir_; }
  /// summary.json with status "running": a run killed from outside is never taken for a result.
  void begin(const std::string& scenario, const std::string& mode, const std::string& scenario_file);
  /// Appends one row (the header before the first), flushing every `flush_every` rows.
  void row(const Row& r);
  /// Forces the rows written so far to the file.
  void flush();
  /// The final summary.json (the figures when there are rows, the health, the verdict) and
  /// the last flush.
  void finish(const Summary* s, const BenchHealth& h, const Verdict& v);

  std::uint64_t rows() const { return rows_; }
  /// False once a write failed; error() says which file, why and how much was kept.
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  std::uint64_t flush_every = 20;

 private:
  explicit RunOutput(std::string dir) : dir_(std::move(dir)) {}
  void write_summary(const Summary* s, const BenchHealth* h, const Verdict& v);
  bool put(std::FILE* f, const std::string& text, const std::string& name);

  std::string dir_;
  std::string scenario_, mode_, scenario_file_;
  std::FILE* csv_ = nullptr;
  long n_cmg_ = -1;
  std::uint64_t rows_ = 0, unflushed_ = 0;
  std::string error_;
};

/// The summary.json of a run: the figures (when `s`), the health (when `h`) and the verdict.
void write_summary_json(std::ostream& os, const Summary* s, const BenchHealth* h, const Verdict& v,
                        const std::string& scenario, const std::string& mode);

}  // namespace hil::runner
