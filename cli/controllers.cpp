#include "controllers.hpp"

#include <stdexcept>

#include "pshield/runtime/baselines.hpp"
#include "pshield/runtime/ours.hpp"

namespace pshield::cli {

bool method_is_learned(const std::string& method) {
  return method != "greedy" && method != "random";
}

std::unique_ptr<Controller> make_controller(const std::string& method, const Shield& shield,
                                            const TrainedPolicy* policy, const MethodSettings& settings) {
  if (method_is_learned(method) && policy == nullptr) throw std::logic_error("method " + method + " needs a policy");
  if (method == "iql") return std::make_unique<IqlController>(shield, *policy->iql);
  if (method == "mis") return std::make_unique<MisController>(*policy->fleet);
  if (method == "ours") {
    OursSettings os;
    os.stat.horizon = settings.k_stat;
    os.dyna.horizon = settings.k_dyna;
    os.exact = settings.exact;
    os.protocol = settings.protocol;
    os.protocol_kind = settings.protocol_kind;
    os.dyna.penalty = settings.penalty;
    os.passage_first = settings.passage_first;
    return std::make_unique<OursController>(shield, *policy->fleet, os);
  }
  if (method == "dmps") return std::make_unique<DmpsController>(shield, *policy->fleet, settings.k_stat);
  if (method == "dynaq") {
    StaticShieldSettings st;
    st.horizon = settings.k_stat;
    return std::make_unique<DynaQController>(shield, *policy->fleet, st);
  }
  if (method == "greedy") return std::make_unique<GreedyController>();
  if (method == "random") return std::make_unique<RandomController>();
  throw std::logic_error("unknown method " + method);
}

}  // namespace pshield::cli
