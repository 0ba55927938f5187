#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "format.hpp"
#include "pshield/floorplan/floorplan.hpp"
#include "pshield/models/movingai.hpp"

namespace pshield::cli {

void register_rasterize(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::string plan;
    std::string out;
    bool json = false;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand("rasterize",
                                 "Rasterise a pshield-floorplan/1 conservatively (obstacles inflated by the robot "
                                 "radius, exact predicates) into a MovingAI .map");
  sub->add_option("floorplan", opts->plan, "Floor plan (.json)")->required();
  auto* out = sub->add_option("-o,--output", opts->out, "Map file (.map; default: stdout)");
  add_json_summary_flag(*sub, opts->json, out);
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const FloorPlan plan = load_floorplan(opts->plan);
      const Rasterized r = rasterize(plan);
      write_output(opts->out, write_movingai_map(r.grid));
      std::size_t obstacle = 0;
      std::size_t outside = 0;
      for (CellVerdict v : r.verdict) {
        obstacle += v == CellVerdict::obstacle ? 1 : 0;
        outside += v == CellVerdict::outside ? 1 : 0;
      }
      const nlohmann::ordered_json summary{{"floorplan", opts->plan},           {"map", opts->out},
                                           {"width", r.grid.width()},           {"height", r.grid.height()},
                                           {"free", r.grid.free_count()},       {"blocked_by_obstacles", obstacle},
                                           {"blocked_outside", outside},        {"cell_size", plan.cell_size},
                                           {"robot_radius", plan.robot_radius}, {"origin", {r.min_x, r.max_y}}};
      if (opts->json) {
        std::cout << summary.dump(2) << '\n';
      } else if (!common.quiet && !opts->out.empty()) {
        std::cout << escape_control(opts->out) << ": " << grouped(static_cast<std::int64_t>(r.grid.width())) << " x "
                  << grouped(static_cast<std::int64_t>(r.grid.height())) << " cells of " << number(plan.cell_size)
                  << " m, " << grouped(static_cast<std::uint64_t>(r.grid.free_count())) << " free, "
                  << grouped(static_cast<std::uint64_t>(obstacle)) << " blocked by obstacles (radius "
                  << number(plan.robot_radius) << " m), " << grouped(static_cast<std::uint64_t>(outside))
                  << " outside\n";
      }
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
