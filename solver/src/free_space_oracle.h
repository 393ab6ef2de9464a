// Motions decided by exact free space before any motion planning (solver-internal).
//
// A motion whose two ends lie in different components of the placement graph's free space (inner
// bound, with every other object where the candidate has it) is impossible: no motion-planning
// call is made. The blockers are a deletion-minimal subset of the present objects that still
// disconnects the ends (empty: the static world alone), so the learned clause names exactly the
// blocking objects; the two sides are the used configurations in the ends' components with only
// the blockers present. Anything else (connected, or an end not free) is left to OMPL.
//
//   if (std::optional<MotionAnswer> a = decideByFreeSpace(graph, query, used_configs)) return *a;
#pragma once

#include <optional>
#include <vector>

#include "weave/placement_graph/placement_graph.h"
#include "weave/solver/refinement_loop.h"

namespace weave {

std::optional<MotionAnswer> decideByFreeSpace(placement_graph::PlacementGraph& graph, const MotionQuery& query,
                                              const std::vector<int>& used_configs);

}  // namespace weave
