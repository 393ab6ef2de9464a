// Small helpers for tests that solve a problem and look at its plan: an object's index by name,
// the object poses after the plan, and the order in which objects were placed.
//
//   const SolveResult r = solve(p, options);
//   EXPECT_EQ(weave::testing::movedObjects(r.plan), (std::vector<std::string>{"C", "B", "A"}));
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "weave/problem/problem.h"
#include "weave/solver/plan.h"

namespace weave::testing {

// The index of the object named `name` (a test failure and -1 when there is none).
inline int objectIndex(const Problem& p, const std::string& name) {
  for (std::size_t i = 0; i < p.objects.size(); ++i)
    if (p.objects[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no object " << name;
  return -1;
}

// The object poses after the plan's places (initial poses otherwise).
inline std::vector<Isometry3d> finalPoses(const Problem& p, const Plan& plan) {
  std::vector<Isometry3d> X;
  for (const Object& o : p.objects) X.push_back(o.X_WO_initial);
  for (const PlanAction& a : plan.actions)
    if (a.type == ActionType::Place) X[objectIndex(p, a.object)] = a.X_WO;
  return X;
}

// The objects in the order the plan places them.
inline std::vector<std::string> movedObjects(const Plan& plan) {
  std::vector<std::string> moved;
  for (const PlanAction& a : plan.actions)
    if (a.type == ActionType::Place) moved.push_back(a.object);
  return moved;
}

}  // namespace weave::testing
