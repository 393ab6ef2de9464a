#include "pddl_command.h"

#include <chrono>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "exit_codes.h"
#include "weave/encoder/pddl.h"
#include "weave/encoder/pddl_planner.h"
#include "weave/encoder/pddl_validate.h"
#include "weave/solver/plan.h"

namespace weave::cli {

namespace pddl = weave::encoder::pddl;

namespace {

std::string statisticsText(const pddl::PddlResult& r) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  o << "statistics: horizon " << r.horizon << "\n"
    << "  grounding: " << r.grounding.fluent_facts << " fluent facts, " << r.grounding.static_facts
    << " static facts, " << r.grounding.actions << " actions, " << r.grounding.relaxed_iterations
    << " relaxed layers, " << r.grounding.time_s << " s\n"
    << "  SMT: " << r.solver_calls << " calls, " << r.variables << " variables, " << r.solve_time_s << " s\n"
    << "  total: " << r.total_time_s << " s\n";
  return o.str();
}

}  // namespace

int runPddlSolve(const SolveCommandOptions& solve, const PddlCommandOptions& options, std::ostream& out,
                 std::ostream& err) {
  if (!solve.svg_out.empty()) {
    err << "weave: --svg is not available with --pddl (there is no geometry)\n";
    return kBadInput;
  }
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(solve.time_limit_s));
  pddl::Domain domain;
  pddl::Problem problem;
  try {
    domain = pddl::parseDomainFile(options.domain_file);
    problem = pddl::parseProblemFile(solve.problem_file, domain);
  } catch (const pddl::PddlError& e) {
    err << e.what() << "\n";
    return kBadInput;
  }
  pddl::PddlPlannerOptions po;
  po.max_horizon = solve.max_horizon;
  po.deadline = deadline;
  po.keep_smt2 = !options.dump_smt2.empty();
  po.semantics = options.parallel ? pddl::StepSemantics::ForallStep : pddl::StepSemantics::Sequential;
  if (solve.verbosity >= 2) po.log = [&err](const std::string& line) { err << "weave: " << line << "\n"; };
  const pddl::PddlResult r = pddl::planPddl(domain, problem, po);

  if (r.status == pddl::PddlStatus::PlanFound) {
    const pddl::PlanCheck check = pddl::validatePlan(domain, problem, r.steps);
    if (!check.ok || check.cost != r.cost) {
      err << "weave: internal error: the plan found does not validate: " << check.message << "\n";
      return kInternalError;
    }
  }
  try {
    if (!options.dump_smt2.empty() && !r.smt2.empty()) writeFileAtomically(options.dump_smt2, r.smt2);
    if (r.status == pddl::PddlStatus::PlanFound && !solve.plan_out.empty())
      writeFileAtomically(solve.plan_out, pddl::planToIpc(r.steps, r.cost, r.unit_cost));
  } catch (const PlanFormatError& e) {
    err << "weave: " << e.what() << "\n";
    return kBadInput;
  }
  if (solve.json) {
    nlohmann::ordered_json j;
    j["status"] = pddl::toString(r.status);
    j["reason"] = r.reason;
    nlohmann::ordered_json steps = nlohmann::ordered_json::array();
    for (const pddl::PlanStep& s : r.steps) {
      std::string line = "(" + s.action;
      for (const std::string& a : s.args) line += " " + a;
      steps.push_back(line + ")");
    }
    j["plan"] = steps;
    j["length"] = r.steps.size();
    j["cost"] = r.cost;
    j["encoding"] = options.parallel ? "forall-step" : "sequential";
    j["step_sizes"] = r.step_sizes;
    j["horizon"] = r.horizon;
    j["statistics"] = {{"fluent_facts", r.grounding.fluent_facts},
                       {"static_facts", r.grounding.static_facts},
                       {"ground_actions", r.grounding.actions},
                       {"grounding_time_s", r.grounding.time_s},
                       {"smt_calls", r.solver_calls},
                       {"smt_variables", r.variables},
                       {"smt_time_s", r.solve_time_s},
                       {"total_time_s", r.total_time_s}};
    out << j.dump(2) << "\n";
  } else if (solve.verbosity >= 1) {
    if (r.status == pddl::PddlStatus::PlanFound) {
      if (options.parallel) {
        out << "plan found: " << r.steps.size() << (r.steps.size() == 1 ? " action" : " actions") << " in "
            << r.horizon << " parallel steps, cost " << r.cost
            << " (validated; no plan has fewer forall-steps; neither actions nor cost are minimized)\n";
      } else {
        out << "plan found: " << r.steps.size() << (r.steps.size() == 1 ? " step" : " steps") << ", cost " << r.cost
            << " (validated; step-optimal: no plan has fewer steps; the cost is not minimized)\n";
      }
      out << pddl::planToIpc(r.steps, r.cost, r.unit_cost);
    } else {
      out << "no plan: " << pddl::toString(r.status) << ": " << r.reason << "\n";
    }
    out << statisticsText(r);
  }
  switch (r.status) {
    case pddl::PddlStatus::PlanFound: return kOk;
    case pddl::PddlStatus::Infeasible:
    case pddl::PddlStatus::NoPlanInHorizon: return kNoPlan;
    case pddl::PddlStatus::TimeLimit: return kTimeLimit;
  }
  return kInternalError;
}

int runPddlValidate(const ValidateCommandOptions& validate, const PddlCommandOptions& options, std::ostream& out,
                    std::ostream& err) {
  pddl::Domain domain;
  pddl::Problem problem;
  std::vector<pddl::PlanStep> plan;
  try {
    domain = pddl::parseDomainFile(options.domain_file);
    problem = pddl::parseProblemFile(validate.problem_file, domain);
    std::ifstream in(validate.plan_file, std::ios::binary);
    if (!in) throw pddl::PddlError(validate.plan_file, {}, "cannot open the plan file");
    std::ostringstream text;
    text << in.rdbuf();
    plan = pddl::parsePlan(text.str(), validate.plan_file);
  } catch (const pddl::PddlError& e) {
    err << e.what() << "\n";
    return kBadInput;
  }
  const pddl::PlanCheck c = pddl::validatePlan(domain, problem, plan);
  if (!c.ok) {
    err << validate.plan_file << ": invalid plan: " << c.message << "\n";
    return kNoPlan;
  }
  if (validate.verbosity >= 1) out << c.message << "\n";
  return kOk;
}

}  // namespace weave::cli
