#pragma once
// pshield experiment: the paper's experiments (Section 7) as subcommands.
// The pieces the experiment files share: tidy CSV tables, a thread pool whose
// results do not depend on the number of threads, argument checks with
// stable error ids, the paper's cumulative regret and Wilson intervals.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pshield::cli::experiment {

// A CSV table: a header and rows of the same width. Cells never hold a
// newline; a cell with a comma or a quote is quoted on writing.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  // The index of a column; throws pshield.experiment.E002 naming `file`.
  [[nodiscard]] std::size_t column(const std::string& name, const std::string& file) const;
};

[[nodiscard]] std::string csv_text(const Csv& csv);
// Reads a CSV written by csv_text; throws pshield.io.E001 when the file
// cannot be read and pshield.experiment.E002 (file, line) when a row has
// another width than the header. At most 256 MiB.
[[nodiscard]] Csv read_csv(const std::string& file);

// The text of a small file (a part's manifest); pshield.io.E001 when it
// cannot be read or is larger than `limit` bytes.
[[nodiscard]] std::string read_text(const std::string& file, std::uintmax_t limit = 1U << 20U);

// Numbers for CSV cells: values with up to 10 significant digits, times
// with 4; "inf" and "-inf" as the paper writes them.
[[nodiscard]] std::string value_text(double v);
[[nodiscard]] std::string time_text(double seconds);
// printf's %.*g and %.*f.
[[nodiscard]] std::string significant_text(double v, int digits);
[[nodiscard]] std::string fixed_text(double v, int decimals);

// Argument checks: each throws pshield.experiment.E001 naming the option.
[[nodiscard]] long long parse_integer(const std::string& option, const std::string& text, long long lo, long long hi);
[[nodiscard]] double parse_real(const std::string& option, const std::string& text, double lo, double hi);
[[nodiscard]] std::vector<std::string> split_list(const std::string& option, const std::string& text);
void check_member(const std::string& option, const std::string& value, const std::vector<std::string>& allowed);
// Creates the folder (and its parents); E001 when it cannot.
void make_folder(const std::string& option, const std::string& dir);

// Runs task(k) for every k in [0, n) on `jobs` threads (a task's results
// must go to slot k, so the order of the output never depends on the
// threads); calls progress(done) on the calling thread about ten times a
// second. The first exception a task throws is rethrown after all threads
// stopped.
void run_pool(std::size_t n, int jobs, const std::function<void(std::size_t)>& task,
              const std::function<void(std::size_t)>& progress);

// The number of local cores (at least 1).
[[nodiscard]] int local_cores();

// The Wilson score interval (95 %, z = 1.96) of a proportion p over n trials.
struct Interval {
  double low = 0;
  double high = 0;
};
[[nodiscard]] Interval wilson(double p, std::size_t n);

// The paper's cumulative regret (Section 7),
//   R(v) = sum over configurations c of (max_v' S(v', c) - S(v, c)),
// with S(v, c) the mean success of variant v (a method, and for Ours its
// k_dyna) over the instances of configuration c. Configurations are the rows'
// (sweep, family, config); regret is summed per (sweep, family), and over a
// sweep's families as family "all" when it has more than one.
struct RegretRow {
  std::string sweep;
  std::string family;
  std::string method;
  std::string k_dyna;  // empty for the baselines
  double regret = 0;
  std::size_t configurations = 0;
  std::size_t best = 0;  // configurations in which the variant has the largest S
};
// Reads the columns sweep, family, config, method, k_dyna, success of a sweep
// CSV; throws pshield.experiment.E002 when one is missing or a variant lacks
// a configuration the others have.
[[nodiscard]] std::vector<RegretRow> cumulative_regret(const Csv& sweep, const std::string& file);
[[nodiscard]] Csv regret_csv(const std::vector<RegretRow>& rows);

}  // namespace pshield::cli::experiment
