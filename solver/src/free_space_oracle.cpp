#include "free_space_oracle.h"

#include <algorithm>
#include <chrono>
#include <map>

namespace weave {

std::optional<MotionAnswer> decideByFreeSpace(placement_graph::PlacementGraph& g, const MotionQuery& q,
                                              const std::vector<int>& used_configs) {
  if (!g.free_space || q.from == q.to) return std::nullopt;
  const Clock::time_point t0 = Clock::now();
  geometry::FreeSpace& fs = *g.free_space;
  std::vector<int> present;
  std::map<int, encoder::Placed> placed_of;
  for (const encoder::Placed& p : q.present) {
    const int m = g.objects[p.object].free_space_body[p.placement];
    present.push_back(m);
    placed_of[m] = p;
  }
  const geometry::PlanarConfig& a = g.configs[q.from].q;
  const geometry::PlanarConfig& b = g.configs[q.to].q;
  if (fs.connectivity(a, b, present) != geometry::Connectivity::Disconnected) return std::nullopt;
  const std::vector<int> blockers = fs.explainDisconnection(a, b, present);
  MotionAnswer answer;
  answer.status = MotionAnswer::Status::Blocked;
  for (int m : blockers) answer.blockers.push_back(placed_of.at(m));
  std::sort(answer.blockers.begin(), answer.blockers.end());
  const int ca = fs.component(a, blockers), cb = fs.component(b, blockers);
  for (int c : used_configs) {
    const int k = fs.component(g.configs[c].q, blockers);
    if (k < 0) continue;
    if (k == ca) answer.from_side.push_back(c);
    if (k == cb) answer.to_side.push_back(c);
  }
  answer.planner_calls = 0;
  answer.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return answer;
}

}  // namespace weave
