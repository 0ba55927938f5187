#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "command.hpp"
#include "experiment.hpp"
#include "experiment_commands.hpp"
#include "pshield/models/error.hpp"

namespace pshield::cli::experiment {

namespace {
[[noreturn]] void bad_argument(const std::string& option, const std::string& message) {
  throw Error(errc::experiment_args, {option, {}, 0, 0}, message);
}

// A value for a message: at most 40 characters, control characters dropped.
std::string shown(const std::string& text) {
  std::string out;
  for (const char c : text.substr(0, 40)) {
    if (static_cast<unsigned char>(c) >= 0x20 && c != 0x7F) out += c;
  }
  return '"' + out + (text.size() > 40 ? "...\"" : "\"");
}
}  // namespace

std::size_t Csv::column(const std::string& name, const std::string& file) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw Error(errc::experiment_csv, {file, {}, 1, 0}, "the header has no column " + name);
  return static_cast<std::size_t>(it - header.begin());
}

std::string csv_text(const Csv& csv) {
  std::string out;
  auto line = [&out](const std::vector<std::string>& cells) {
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (k > 0) out += ',';
      const std::string& c = cells[k];
      if (c.find_first_of(",\"") == std::string::npos) {
        out += c;
      } else {
        out += '"';
        for (const char ch : c) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        out += '"';
      }
    }
    out += '\n';
  };
  line(csv.header);
  for (const auto& r : csv.rows) {
    if (r.size() != csv.header.size()) throw std::logic_error("a CSV row of another width than its header");
    line(r);
  }
  return out;
}

namespace {
// The file, open, and its size: pshield.io.E001 when it cannot be read or is
// larger than `limit` bytes (`too_large` says so).
std::ifstream open_bounded(const std::string& file, std::uintmax_t limit, const std::string& too_large,
                           std::uintmax_t& size) {
  std::error_code ec;
  size = std::filesystem::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  if (ec || !in) throw Error(errc::io_read, {file, {}, 0, 0}, "cannot read the file");
  if (size > limit) throw Error(errc::io_read, {file, {}, 0, 0}, too_large);
  return in;
}
}  // namespace

Csv read_csv(const std::string& file) {
  std::uintmax_t size = 0;
  std::ifstream in = open_bounded(file, 256ULL << 20U, "larger than 256 MiB", size);
  Csv csv;
  std::string text;
  int line_no = 0;
  while (std::getline(in, text)) {
    ++line_no;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (std::size_t k = 0; k < text.size(); ++k) {
      const char c = text[k];
      if (quoted) {
        if (c == '"' && k + 1 < text.size() && text[k + 1] == '"') {
          cell += '"';
          ++k;
        } else if (c == '"') {
          quoted = false;
        } else {
          cell += c;
        }
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        cells.push_back(std::move(cell));
        cell.clear();
      } else {
        cell += c;
      }
    }
    if (quoted) throw Error(errc::experiment_csv, {file, {}, line_no, 0}, "an unclosed quote");
    cells.push_back(std::move(cell));
    if (line_no == 1) {
      csv.header = std::move(cells);
      continue;
    }
    if (cells.size() != csv.header.size()) {
      throw Error(
          errc::experiment_csv, {file, {}, line_no, 0},
          "a row of " + std::to_string(cells.size()) + " cells under a header of " + std::to_string(csv.header.size()));
    }
    csv.rows.push_back(std::move(cells));
  }
  if (line_no == 0) throw Error(errc::experiment_csv, {file, {}, 1, 0}, "the file is empty (no header)");
  return csv;
}

std::string read_text(const std::string& file, std::uintmax_t limit) {
  std::uintmax_t size = 0;
  std::ifstream in = open_bounded(file, limit, "larger than " + std::to_string(limit) + " bytes", size);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  return text;
}

std::string significant_text(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string fixed_text(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string value_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return significant_text(v, 10);
}

std::string time_text(double seconds) {
  return significant_text(seconds, 4);
}

long long parse_integer(const std::string& option, const std::string& text, long long lo, long long hi) {
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) bad_argument(option, shown(text) + " is not an integer");
  if (v < lo || v > hi) {
    bad_argument(option, std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  return v;
}

double parse_real(const std::string& option, const std::string& text, double lo, double hi) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) bad_argument(option, shown(text) + " is not a number");
  if (v < lo || v > hi) bad_argument(option, shown(text) + " is outside " + value_text(lo) + ".." + value_text(hi));
  return v;
}

std::vector<std::string> split_list(const std::string& option, const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string x; std::getline(in, x, ',');) {
    if (x.empty()) bad_argument(option, "an empty entry in the list " + shown(text));
    out.push_back(x);
  }
  if (out.empty()) bad_argument(option, "an empty list");
  return out;
}

void check_member(const std::string& option, const std::string& value, const std::vector<std::string>& allowed) {
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  bad_argument(option, shown(value) + " is not one of " + list);
}

void check_run_options(const RunOptions& o) {
  if (!o.rule.empty()) check_member("--rule", o.rule, kRuleValues);
  if (!o.parked.empty()) check_member("--parked", o.parked, kParkedValues);
  check_member("--protocol", o.protocol, kProtocolValues);
  if (!o.actions.empty()) check_member("--actions", o.actions, kActionValues);
}

int run_jobs(const RunOptions& o) {
  return o.jobs.empty() ? local_cores() : static_cast<int>(parse_integer("--jobs", o.jobs, 1, kMaxThreads));
}

void make_folder(const std::string& option, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) bad_argument(option, "cannot make the folder " + shown(dir));
}

void run_pool(std::size_t n, int jobs, const std::function<void(std::size_t)>& task,
              const std::function<void(std::size_t)>& progress) {
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable finished;
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= n || failed.load()) break;
      try {
        task(k);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
      done.fetch_add(1);
      finished.notify_all();
    }
  };
  const auto threads = static_cast<std::size_t>(std::clamp<long long>(jobs, 1, std::max<long long>(1, n)));
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (done.load() < n && !failed.load()) {
      finished.wait_for(lock, std::chrono::milliseconds(100));
      if (progress) progress(done.load());
    }
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (progress) progress(n);
}

int local_cores() {
  return static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
}

Interval wilson(double p, std::size_t n) {
  if (n == 0) return {0, 1};
  constexpr double z = 1.96;
  const double nn = static_cast<double>(n);
  const double denom = 1 + z * z / nn;
  const double centre = (p + z * z / (2 * nn)) / denom;
  const double half = z / denom * std::sqrt(std::max(0.0, p * (1 - p) / nn + z * z / (4 * nn * nn)));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::vector<RegretRow> cumulative_regret(const Csv& sweep, const std::string& file) {
  const std::size_t c_sweep = sweep.column("sweep", file);
  const std::size_t c_family = sweep.column("family", file);
  const std::size_t c_config = sweep.column("config", file);
  const std::size_t c_method = sweep.column("method", file);
  const std::size_t c_k = sweep.column("k_dyna", file);
  const std::size_t c_success = sweep.column("success", file);
  using Variant = std::pair<std::string, std::string>;  // method, k_dyna
  struct Group {
    std::vector<std::string> configs;                       // in order of appearance
    std::vector<Variant> variants;                          // in order of appearance
    std::map<std::pair<std::string, Variant>, double> sum;  // (config, variant) -> sum of success
    std::map<std::pair<std::string, Variant>, std::size_t> count;
  };
  std::vector<std::pair<std::string, std::string>> order;  // (sweep, family), in order of appearance
  std::map<std::pair<std::string, std::string>, Group> groups;
  int line = 1;
  for (const auto& r : sweep.rows) {
    ++line;
    std::size_t used = 0;
    double s = -1;
    try {
      s = std::stod(r[c_success], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != r[c_success].size() || !(s >= 0 && s <= 1)) {
      throw Error(errc::experiment_csv, {file, {}, line, static_cast<int>(c_success) + 1},
                  "success is not a number in [0, 1]");
    }
    const auto key = std::make_pair(r[c_sweep], r[c_family]);
    if (!groups.contains(key)) order.push_back(key);
    Group& g = groups[key];
    if (std::find(g.configs.begin(), g.configs.end(), r[c_config]) == g.configs.end()) g.configs.push_back(r[c_config]);
    const Variant v{r[c_method], r[c_k]};
    if (std::find(g.variants.begin(), g.variants.end(), v) == g.variants.end()) g.variants.push_back(v);
    g.sum[{r[c_config], v}] += s;
    ++g.count[{r[c_config], v}];
  }
  std::vector<RegretRow> out;
  std::string current_sweep;
  std::vector<RegretRow> sweep_rows;  // this sweep's rows, for "all"
  std::size_t families = 0;
  auto flush_all = [&] {
    if (families > 1) {
      std::vector<RegretRow> all;
      for (const RegretRow& r : sweep_rows) {
        auto it = std::find_if(all.begin(), all.end(),
                               [&](const RegretRow& a) { return a.method == r.method && a.k_dyna == r.k_dyna; });
        if (it == all.end()) {
          RegretRow a = r;
          a.family = "all";
          all.push_back(a);
        } else {
          it->regret += r.regret;
          it->configurations += r.configurations;
          it->best += r.best;
        }
      }
      out.insert(out.end(), all.begin(), all.end());
    }
    sweep_rows.clear();
    families = 0;
  };
  for (const auto& key : order) {
    if (key.first != current_sweep) {
      flush_all();
      current_sweep = key.first;
    }
    const Group& g = groups.at(key);
    std::map<std::string, double> best;
    for (const auto& c : g.configs) {
      double m = -1;
      for (const auto& v : g.variants) {
        const auto it = g.count.find({c, v});
        if (it == g.count.end()) {
          throw Error(errc::experiment_csv, {file, {}, 0, 0},
                      "sweep " + key.first + ", family " + key.second + ": " + v.first +
                          (v.second.empty() ? "" : " k_dyna " + v.second) + " has no row for configuration " + c);
        }
        m = std::max(m, g.sum.at({c, v}) / static_cast<double>(it->second));
      }
      best[c] = m;
    }
    for (const auto& v : g.variants) {
      RegretRow row{key.first, key.second, v.first, v.second, 0, g.configs.size(), 0};
      for (const auto& c : g.configs) {
        const double s = g.sum.at({c, v}) / static_cast<double>(g.count.at({c, v}));
        row.regret += best[c] - s;
        if (best[c] - s < 1e-12) ++row.best;
      }
      out.push_back(row);
      sweep_rows.push_back(row);
    }
    ++families;
  }
  flush_all();
  return out;
}

Csv regret_csv(const std::vector<RegretRow>& rows) {
  Csv csv;
  csv.header = {"sweep", "family", "method", "k_dyna", "regret", "configurations", "best_in"};
  for (const auto& r : rows) {
    csv.rows.push_back({r.sweep, r.family, r.method, r.k_dyna, fixed_text(r.regret, 6),
                        std::to_string(r.configurations), std::to_string(r.best)});
  }
  return csv;
}

}  // namespace pshield::cli::experiment
