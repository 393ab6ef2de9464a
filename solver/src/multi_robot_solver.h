// solve() for problems with several planar footprint robots (docs/multi-robot.md): the
// multi-robot placement graph, a refinement loop that replays every robot's motions with the
// other robots standing where the discrete plan has them (their bodies are blockers, learned as
// MotionBlock::blocking_configs), and the plan's actions with handovers. With a PDDL domain
// (docs/symbolic-actions.md; one robot too) also the symbolic actions bound to geometry: every
// motion is planned with the obstacles bound to facts present as the facts are before its step,
// and a motion they block is learned as blocked while the fact keeps that value.
#pragma once

#include "weave/solver/solver.h"

namespace weave {

SolveResult solveMultiRobot(const Problem& problem, const SolverOptions& options);

}  // namespace weave
