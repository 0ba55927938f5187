// Reach sets with Boost.Graph: the map graph (free cells, one edge per move)
// and a breadth-first visit from each cell that stops expanding at the
// horizon (the visitor throws once the first vertex beyond it would be
// examined: by then every vertex within the horizon has been discovered).

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/breadth_first_search.hpp>

#include "reach_engines.hpp"

namespace pshield::detail {

namespace {

using MapGraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;
using Vertex = boost::graph_traits<MapGraph>::vertex_descriptor;

struct Done {};

class DepthVisitor : public boost::default_bfs_visitor {
 public:
  DepthVisitor(std::vector<int>& depth, int horizon, std::vector<Vertex>& seen)
      : depth_(&depth), horizon_(horizon), seen_(&seen) {}
  void tree_edge(boost::graph_traits<MapGraph>::edge_descriptor e, const MapGraph& g) const {
    const Vertex u = boost::source(e, g);
    const Vertex v = boost::target(e, g);
    (*depth_)[v] = (*depth_)[u] + 1;
    seen_->push_back(v);
  }
  void examine_vertex(Vertex u, const MapGraph&) const {
    if ((*depth_)[u] >= horizon_) throw Done{};
  }

 private:
  std::vector<int>* depth_;
  int horizon_;
  std::vector<Vertex>* seen_;
};

}  // namespace

std::vector<Ball> boost_graph_balls(const Grid& grid, MotionModel motion, int horizon) {
  std::vector<std::size_t> rank(grid.cell_count(), 0);
  std::vector<Cell> cell;
  for (Cell c = 0; c < grid.cell_count(); ++c) {
    if (grid.is_free(c)) {
      rank[c] = cell.size();
      cell.push_back(c);
    }
  }
  MapGraph g(cell.size());
  for (std::size_t r = 0; r < cell.size(); ++r) {
    for (Action a : motion.moves()) {
      if (auto t = motion.step(grid, cell[r], a)) boost::add_edge(r, rank[*t], g);
    }
  }
  std::vector<Ball> balls(grid.cell_count());
  std::vector<int> depth(cell.size(), 0);
  std::vector<boost::default_color_type> colour(cell.size(), boost::white_color);
  std::vector<Vertex> seen;
  auto colour_map = boost::make_iterator_property_map(colour.begin(), boost::get(boost::vertex_index, g));
  for (std::size_t r = 0; r < cell.size(); ++r) {
    seen.assign(1, r);
    depth[r] = 0;
    boost::queue<Vertex> queue;
    try {
      boost::breadth_first_visit(g, r, queue, DepthVisitor(depth, horizon, seen), colour_map);
    } catch (const Done&) {
    }
    for (Vertex v : seen) {
      balls[cell[r]].emplace_back(static_cast<std::uint16_t>(depth[v]), cell[v]);
      colour[v] = boost::white_color;
    }
  }
  return balls;
}

}  // namespace pshield::detail
