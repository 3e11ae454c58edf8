#include "automata/execution_io.h"

#include <utility>

namespace mdle::automata {

nlohmann::ordered_json StateToJson(const Program& program, const std::vector<double>& x) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  const auto& names = program.model->state_names();
  for (std::size_t i = 0; i < names.size() && i < x.size(); ++i) j[names[i]] = x[i];
  return j;
}

nlohmann::ordered_json ExecutedAtomsToJson(const ExecutionResult& result) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& a : result.atoms) {
    if (a.ended_by == EndedBy::kSkipped || !(a.duration > 0)) continue;
    nlohmann::ordered_json e;
    e["behaviour"] = a.behaviour;
    e["atom"] = a.name;
    e["alpha"] = a.alpha;
    e["beta"] = a.beta;
    e["duration"] = a.duration;
    e["ended_by"] = to_string(a.ended_by);
    list.push_back(std::move(e));
  }
  return list;
}

nlohmann::ordered_json ExecutionToJson(const Program& program, const ExecutionResult& result) {
  nlohmann::ordered_json j;
  j["final"] = StateToJson(program, result.final_state);
  j["executed"] = ExecutedAtomsToJson(result);
  j["skipped"] = result.skipped;
  j["length"] = result.length;
  j["duration"] = result.duration;
  j["performance"] = result.performance;
  if (result.time_limit_hit) j["time_limit_hit"] = true;
  return j;
}

}  // namespace mdle::automata
