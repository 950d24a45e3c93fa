// The exit codes of every hil executable, in one place. A script or a CI job gates on
// them, so a run that went wrong never exits like a run that went right. The README's
// table is exit_code_table(TableStyle::kMarkdown) (a test compares them).
#pragma once

#include <string>

namespace hil::cli {

inline constexpr int kDone = 0;              ///< done (hil run: and every expected figure within tolerance)
inline constexpr int kConfigRefused = 1;     ///< a configuration file refused (file, key, expected, found)
inline constexpr int kProcessFailed = 2;     ///< a process failed, or a peer failed or fell silent
inline constexpr int kPaperMissed = 3;       ///< hil run: a figure missed the paper
inline constexpr int kBenchUnhealthy = 4;    ///< the bench was unhealthy during the run (SAFE, drive fault, lost samples)
inline constexpr int kRunsDisagree = 5;      ///< hil compare: two runs disagree beyond the tolerances
inline constexpr int kOutputIncomplete = 6;  ///< the output could not be written in full (disk full, read-only)
inline constexpr int kUsage = 64;            ///< a bad command line (sysexits.h EX_USAGE)
inline constexpr int kInterrupted = 130;     ///< interrupted by SIGINT or SIGTERM (128 + SIGINT)

/// One row of the table: the code and what it means to the person who reads it.
struct ExitCode {
  int code;
  const char* meaning;
};

/// Every exit code, in increasing order.
inline constexpr ExitCode kExitCodes[] = {
    {kDone, "done (hil run: and every expected figure within tolerance)"},
    {kConfigRefused, "configuration refused (file, key, expected and found on stderr)"},
    {kProcessFailed, "a process failed, or a peer failed or fell silent"},
    {kPaperMissed, "a figure missed the paper (hil run)"},
    {kBenchUnhealthy, "the bench was unhealthy during the run (SAFE, a drive fault, lost samples)"},
    {kRunsDisagree, "two runs disagree beyond the tolerances (hil compare)"},
    {kOutputIncomplete, "output incomplete: the output could not be written (disk full, read-only)"},
    {kUsage, "usage error: a bad command line (the reason on stderr)"},
    {kInterrupted, "interrupted (SIGINT, SIGTERM)"},
};

enum class TableStyle {
  kText,      ///< for --help: "exit codes:" and one indented line per code
  kMarkdown,  ///< for the README: | code | meaning |
};

/// The table of kExitCodes.
std::string exit_code_table(TableStyle style = TableStyle::kText);

}  // namespace hil::cli
