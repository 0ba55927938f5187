#include "pshield/models/movingai.hpp"

#include <algorithm>
#include <charconv>
#include <numeric>
#include <sstream>
#include "pshield/models/rng.hpp"

#include "pshield/models/error.hpp"
#include "pshield/models/input_file.hpp"
#include "pshield/models/motion.hpp"

namespace pshield {

namespace {

// Splits text into lines without copying, dropping a trailing '\r'.
std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = end + 1;
  }
  return lines;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

template <typename T>
bool parse_number(std::string_view s, T& out) {
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool blank(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c == ' ' || c == '\t'; });
}

}  // namespace

Grid parse_movingai_map(std::string_view text, const std::string& file) {
  const auto lines = split_lines(text);
  auto at = [&](int line, int column = 0) { return SourceLocation{file, {}, line, column}; };
  std::int64_t height = -1;
  std::int64_t width = -1;
  std::size_t row0 = lines.size();
  bool found_map = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto fields = split_fields(lines[i]);
    const int line_no = static_cast<int>(i + 1);
    if (fields.empty()) continue;
    if (fields[0] == "map" && fields.size() == 1) {
      row0 = i + 1;
      found_map = true;
      break;
    }
    if (fields[0] == "type") continue;  // "octile" in practice; nothing depends on it
    if (fields[0] == "height" || fields[0] == "width") {
      std::int64_t v = 0;
      if (fields.size() != 2 || !parse_number(fields[1], v) || v < 0) {
        throw Error(errc::map_header, at(line_no), "expected \"" + std::string(fields[0]) + " N\" with N >= 0");
      }
      (fields[0] == "height" ? height : width) = v;
      continue;
    }
    // The line itself is not quoted: the file may be anything the scenario
    // named, and its content is not ours to print.
    throw Error(errc::map_header, at(line_no),
                "not a MovingAI map header line (expected \"type T\", \"height N\", \"width N\", then \"map\")");
  }
  if (!found_map) {
    throw Error(errc::map_header, at(static_cast<int>(lines.size())), "no \"map\" line ends the header");
  }
  if (height < 0 || width < 0) {
    throw Error(errc::map_header, at(1),
                std::string("the header lacks a \"") + (height < 0 ? "height" : "width") + "\" line");
  }
  if (height == 0 || width == 0) {
    throw Error(errc::map_empty, at(1),
                "the header declares " + std::to_string(height) + " x " + std::to_string(width) +
                    " cells; a map needs at least one");
  }
  if (width > Grid::kMaxSide || height > Grid::kMaxSide || width * height > Grid::kMaxCells) {
    throw Error(errc::map_too_large, at(1),
                "the header declares " + std::to_string(width) + " x " + std::to_string(height) +
                    " cells, beyond the limit of " + std::to_string(Grid::kMaxSide) + " per side and " +
                    std::to_string(Grid::kMaxCells) + " cells");
  }
  // Count the real rows (ignoring trailing blank lines) before allocating.
  std::size_t end = lines.size();
  while (end > row0 && blank(lines[end - 1])) --end;
  const std::size_t rows = end - row0;
  if (static_cast<std::int64_t>(rows) != height) {
    throw Error(errc::map_height, at(static_cast<int>(row0)),
                "the header declares height " + std::to_string(height) + " but the file has " + std::to_string(rows) +
                    " map rows");
  }
  std::vector<std::uint8_t> blocked(static_cast<std::size_t>(width * height));
  for (std::size_t r = 0; r < rows; ++r) {
    const std::string_view row = lines[row0 + r];
    if (static_cast<std::int64_t>(row.size()) != width) {
      throw Error(errc::map_ragged, at(static_cast<int>(row0 + r + 1), static_cast<int>(row.size()) + 1),
                  "row " + std::to_string(r) + " has " + std::to_string(row.size()) + " cells, the header says " +
                      std::to_string(width));
    }
    for (std::size_t x = 0; x < row.size(); ++x) {
      // docs/semantics.md: '.', 'G', 'S' are free; every other letter is blocked.
      blocked[r * static_cast<std::size_t>(width) + x] = is_free_glyph(row[x]) ? 0 : 1;
    }
  }
  try {
    return Grid(width, height, std::move(blocked));
  } catch (const Error& e) {
    throw e.relocated(at(1));
  }
}

Grid read_movingai_map(const std::filesystem::path& path) {
  return parse_movingai_map(read_input_file(path), path.string());
}

std::string write_movingai_map(const Grid& grid) {
  std::string out =
      "type octile\nheight " + std::to_string(grid.height()) + "\nwidth " + std::to_string(grid.width()) + "\nmap\n";
  for (const auto& row : grid.to_rows()) out += row + '\n';
  return out;
}

std::vector<ScenEntry> parse_movingai_scen(std::string_view text, const std::string& file) {
  std::vector<ScenEntry> out;
  const auto lines = split_lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int line_no = static_cast<int>(i + 1);
    if (blank(lines[i])) continue;
    const auto f = split_fields(lines[i]);
    if (out.empty() && f[0] == "version") continue;  // "version 1" (often absent)
    ScenEntry e;
    e.line = line_no;
    bool ok = f.size() == 9 && parse_number(f[0], e.bucket) && parse_number(f[2], e.width) &&
              parse_number(f[3], e.height) && parse_number(f[4], e.start.x) && parse_number(f[5], e.start.y) &&
              parse_number(f[6], e.goal.x) && parse_number(f[7], e.goal.y);
    if (ok) {
      const std::string opt(f[8]);
      char* endp = nullptr;
      e.optimal_length = std::strtod(opt.c_str(), &endp);
      ok = endp == opt.c_str() + opt.size();
    }
    if (!ok) {
      throw Error(errc::scen_syntax, {file, {}, line_no, 1},
                  "expected 9 fields: bucket map width height start_x start_y goal_x goal_y optimal_length");
    }
    e.map = std::string(f[1]);
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<ScenEntry> read_movingai_scen(const std::filesystem::path& path) {
  return parse_movingai_scen(read_input_file(path), path.string());
}

std::string write_movingai_scen(const std::vector<ScenEntry>& entries) {
  std::ostringstream out;
  out << "version 1\n";
  for (const auto& e : entries) {
    out << e.bucket << '\t' << e.map << '\t' << e.width << '\t' << e.height << '\t' << e.start.x << '\t' << e.start.y
        << '\t' << e.goal.x << '\t' << e.goal.y << '\t' << e.optimal_length << '\n';
  }
  return std::move(out).str();
}

void check_scen_against(const std::vector<ScenEntry>& entries, std::size_t count, const Grid& grid,
                        const std::string& file) {
  for (std::size_t i = 0; i < std::min(count, entries.size()); ++i) {
    const ScenEntry& e = entries[i];
    const SourceLocation at{file, {}, e.line, 0};
    if (e.width != grid.width() || e.height != grid.height()) {
      throw Error(errc::scen_map_mismatch, at,
                  "the line is for a " + std::to_string(e.width) + " x " + std::to_string(e.height) +
                      " map; the scenario's map is " + std::to_string(grid.width()) + " x " +
                      std::to_string(grid.height()));
    }
    for (const auto& [what, c] : {std::pair{"start", e.start}, std::pair{"goal", e.goal}}) {
      if (!grid.on_map(c))
        throw Error(errc::scen_off_map, at, std::string("the ") + what + " " + to_string(c) + " is off the map");
      if (!grid.is_free(c))
        throw Error(errc::scen_blocked, at, std::string("the ") + what + " " + to_string(c) + " is a blocked cell");
    }
  }
}

namespace {

// The 4-connected free neighbours of c.
template <typename F>
void for_neighbours(const Grid& grid, Cell c, F&& f) {
  const MotionModel motion;
  for (const Action a : motion.moves()) {
    if (const auto t = motion.step(grid, c, a)) f(*t);
  }
}

// Whether some 4-connected free neighbour of c satisfies `pred`.
template <typename P>
bool any_neighbour(const Grid& grid, Cell c, P&& pred) {
  bool any = false;
  for_neighbours(grid, c, [&](Cell t) { any = any || pred(t); });
  return any;
}

// Goals drawn one by one such that the region R (the component's cells that
// are no goal; in_region_) stays connected and every goal keeps a neighbour
// in R. A neighbour of a component cell is in the component, so one that is
// not in R is a goal. Taking g out of R keeps R connected iff g's
// neighbours in R stay connected without g (R was connected), and every goal
// beside g must keep another neighbour in R.
class WellFormedGoals {
 public:
  WellFormedGoals(const Grid& grid, const std::vector<Cell>& cells)
      : grid_(grid), in_region_(grid.cell_count(), 0), seen_(grid.cell_count(), 0) {
    for (const Cell c : cells) in_region_[c] = 1;
  }

  // Takes g as a goal when that keeps the instance well formed.
  bool try_add(Cell g) {
    if (in_region_[g] == 0) return false;
    std::vector<Cell> around;
    for_neighbours(grid_, g, [&](Cell t) {
      if (in_region_[t] != 0) around.push_back(t);
    });
    if (around.empty()) return false;  // g would have no neighbour in R
    in_region_[g] = 0;
    bool ok = connected(around);
    auto in_region = [&](Cell u) { return in_region_[u] != 0; };
    for_neighbours(grid_, g, [&](Cell t) {
      if (in_region_[t] == 0) ok = ok && any_neighbour(grid_, t, in_region);  // t is an earlier goal
    });
    if (!ok) {
      in_region_[g] = 1;
      return false;
    }
    goals_.push_back(g);
    return true;
  }
  [[nodiscard]] const std::vector<Cell>& goals() const { return goals_; }

 private:
  // Whether `cells` (at most four, all in R) are connected in R: a search
  // from the first that stops once it has met the others.
  bool connected(const std::vector<Cell>& cells) {
    ++visit_;
    std::size_t missing = cells.size() - 1;
    std::vector<Cell> stack{cells.front()};
    seen_[cells.front()] = visit_;
    while (!stack.empty() && missing > 0) {
      const Cell c = stack.back();
      stack.pop_back();
      for_neighbours(grid_, c, [&](Cell t) {
        if (in_region_[t] == 0 || seen_[t] == visit_) return;
        seen_[t] = visit_;
        if (std::find(cells.begin(), cells.end(), t) != cells.end()) --missing;
        stack.push_back(t);
      });
    }
    return missing == 0;
  }

  const Grid& grid_;
  std::vector<std::uint8_t> in_region_;
  std::vector<std::uint32_t> seen_;  // == visit_: visited by the current search
  std::uint32_t visit_ = 0;
  std::vector<Cell> goals_;
};

}  // namespace

bool is_well_formed(const Grid& grid, const std::vector<ScenEntry>& entries) {
  if (entries.empty()) return true;
  const MotionModel motion;
  std::vector<std::uint8_t> goal(grid.cell_count(), 0);
  for (const ScenEntry& e : entries) {
    if (!grid.is_free(e.goal) || !grid.is_free(e.start)) return false;
    goal[grid.index(e.goal)] = 1;
  }
  const Components map = connected_components(grid, motion);
  const Components region = connected_components(grid, motion, goal);  // R and the rest, without the goals
  const std::uint32_t component = map.label[grid.index(entries.front().goal)];
  // R: the cells of the goals' component that are no goal, one connected region.
  std::uint32_t r = Components::kNoComponent;
  for (Cell c = 0; c < grid.cell_count(); ++c) {
    if (map.label[c] != component || goal[c] != 0) continue;
    if (r == Components::kNoComponent) r = region.label[c];
    if (region.label[c] != r) return false;
  }
  if (r == Components::kNoComponent) return false;  // every cell is a goal
  auto in_r = [&](Cell c) { return region.label[c] == r; };
  for (const ScenEntry& e : entries) {
    const Cell g = grid.index(e.goal);
    const Cell s = grid.index(e.start);
    if (map.label[g] != component || map.label[s] != component) return false;
    if (!any_neighbour(grid, g, in_r)) return false;
    if (!in_r(s) && goal[s] == 0) return false;
  }
  return true;
}

std::vector<ScenEntry> generate_scen(const Grid& grid, const std::string& map_name, std::size_t count,
                                     std::uint64_t seed, bool well_formed) {
  const MotionModel motion;
  const Components comp = connected_components(grid, motion);
  std::vector<std::size_t> sizes(comp.count, 0);
  for (auto l : comp.label) {
    if (l != Components::kNoComponent) ++sizes[l];
  }
  if (sizes.empty()) throw Error(errc::out_of_range, {map_name, {}, 0, 0}, "the map has no free cell");
  const auto largest = static_cast<std::uint32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  std::vector<Cell> cells;
  for (Cell c = 0; c < grid.cell_count(); ++c) {
    if (comp.label[c] == largest) cells.push_back(c);
  }
  if (cells.size() < count) {
    throw Error(errc::out_of_range, {map_name, {}, 0, 0},
                std::to_string(count) + " agents do not fit in the largest component (" + std::to_string(cells.size()) +
                    " cells)");
  }
  Rng rng(seed);
  std::vector<Cell> starts = cells;
  std::vector<Cell> goals = cells;
  // Partial Fisher-Yates: the first `count` entries are a uniform sample.
  auto sample = [&](std::vector<Cell>& v) {
    for (std::size_t i = 0; i < count; ++i) {
      std::swap(v[i], v[i + rng.below(v.size() - i)]);
    }
  };
  sample(starts);
  if (well_formed) {
    // Candidates in a uniform random order, each taken when it keeps the
    // goals well formed.
    WellFormedGoals accepted(grid, cells);
    for (std::size_t i = 0; i < goals.size() && accepted.goals().size() < count; ++i) {
      std::swap(goals[i], goals[i + rng.below(goals.size() - i)]);
      (void)accepted.try_add(goals[i]);
    }
    if (accepted.goals().size() < count) {
      throw Error(errc::out_of_range, {map_name, {}, 0, 0},
                  std::to_string(count) + " well-formed goals do not fit in the largest component (" +
                      std::to_string(accepted.goals().size()) + " do)");
    }
    goals = accepted.goals();
  } else {
    sample(goals);
  }
  // No agent is handed its own start as goal: trade goals with another agent.
  for (std::size_t i = 0; i < count; ++i) {
    for (std::size_t j = 0; j < count && starts[i] == goals[i]; ++j) {
      if (j != i && goals[j] != starts[i] && goals[i] != starts[j]) std::swap(goals[i], goals[j]);
    }
  }
  std::vector<ScenEntry> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    ScenEntry e;
    e.line = static_cast<int>(i + 2);
    e.bucket = 0;
    e.map = map_name;
    e.width = grid.width();
    e.height = grid.height();
    e.start = grid.coord(starts[i]);
    e.goal = grid.coord(goals[i]);
    e.optimal_length = bfs_distances(grid, motion, starts[i])[goals[i]];
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace pshield
