#include "weave/solver/symbolic_binding.h"

#include <algorithm>
#include <cctype>
#include <functional>
#include <map>
#include <set>

#include "weave/encoder/pddl.h"

namespace weave {
namespace {

namespace pddl = encoder::pddl;
using placement_graph::BoundSymbolicAction;
using placement_graph::ConditionalObstacle;
using placement_graph::FluentValue;

const char* const kRobotIn = "robot-in";
const char* const kObjectIn = "object-in";
const char* const kHolding = "holding";

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

enum class Kind { Robot, Object, Region, Symbol };

// A PDDL object: a domain constant, or one of the problem's robots, objects and regions.
struct Entity {
  std::string name;  // lower case
  int type = 0;      // in the domain's types
  Kind kind = Kind::Symbol;
  int index = -1;    // problem robot, object or region
};

// A literal of a fact in the problem file.
struct FactLiteral {
  bool negated = false;
  int predicate = -1;
  std::vector<int> args;  // entities
};

class Binder {
 public:
  explicit Binder(const Problem& p) : p_(p) {}

  SymbolicBinding bind() {
    SymbolicBinding out;
    if (p_.pddl_domain.empty()) {
      if (!p_.init_facts.empty()) fail(p_.init_where.front(), "init facts need a PDDL domain ('pddl:')");
      for (const Obstacle& o : p_.obstacles)
        if (!o.present_unless.empty())
          fail(o.present_unless_where, "obstacle '" + o.name + "' is bound to a fact, which needs a PDDL domain ('pddl:')");
      for (const Goal& g : p_.goals)
        if (g.kind == GoalKind::Fact) fail(g.where, "fact goal " + g.fact + " needs a PDDL domain ('pddl:')");
      return out;
    }
    try {
      d_ = pddl::parseDomainFile(p_.pddl_domain);
    } catch (const pddl::PddlError& e) {
      throw ProblemError({e.file(), e.loc().line, e.loc().column}, e.message());
    }
    checkGeometricPredicates();
    makeEntities();
    findDynamicPredicates();
    for (std::size_t i = 0; i < p_.init_facts.size(); ++i) {
      const FactLiteral f = parseFact(p_.init_facts[i], p_.init_where[i], "init fact");
      if (f.negated) fail(p_.init_where[i], "init fact " + p_.init_facts[i] + " is negated: list only the facts that are true");
      init_.insert(atomName(f));
    }
    for (std::size_t g = 0; g < p_.goals.size(); ++g) {
      const Goal& goal = p_.goals[g];
      if (goal.kind != GoalKind::Fact) continue;
      const FactLiteral f = parseFact(goal.fact, goal.where, "fact goal");
      FactGoal fg;
      fg.goal = static_cast<int>(g);
      fg.value = !f.negated;
      if (dynamic_[f.predicate]) {
        fg.fluent = fluent(atomName(f));
        out.fact_goals.push_back(fg);
        continue;
      }
      fg.static_holds = init_.count(atomName(f)) > 0 ? fg.value : !fg.value;
      out.fact_goals.push_back(fg);
      if (!fg.static_holds && out.infeasible_reason.empty())
        out.infeasible_reason = "fact goal " + goal.fact + " can never hold: no action of " + d_.file + " adds or deletes " +
                                atomName(f);
    }
    for (std::size_t o = 0; o < p_.obstacles.size(); ++o) {
      const Obstacle& ob = p_.obstacles[o];
      if (ob.present_unless.empty()) continue;
      const FactLiteral f = parseFact(ob.present_unless, ob.present_unless_where, "obstacle '" + ob.name + "' present_unless");
      ConditionalObstacle c;
      c.obstacle = static_cast<int>(o);
      c.absent_when = {fluent(atomName(f)), !f.negated};
      conditional_.push_back(c);
    }
    groundActions();
    for (std::size_t f = 0; f < fluents_.size(); ++f) {
      placement_graph::Fluent fl;
      fl.name = fluents_[f];
      fl.initial = init_.count(fluents_[f]) > 0;
      out.layer.fluents.push_back(fl);
    }
    for (const FactGoal& g : out.fact_goals)
      if (g.fluent >= 0) out.layer.fluents[g.fluent].goal = g.value ? 1 : 0;
    out.layer.actions = actions_;
    out.layer.obstacles = conditional_;
    return out;
  }

 private:
  [[noreturn]] static void fail(const SourceLocation& where, const std::string& message) { throw ProblemError(where, message); }
  [[noreturn]] void failDomain(pddl::Loc loc, const std::string& message) const {
    throw ProblemError({d_.file, loc.line, loc.column}, message);
  }

  // robot-in (robot, region), object-in (object, region), holding (robot, object): if declared,
  // with two parameters.
  void checkGeometricPredicates() {
    for (const char* name : {kRobotIn, kObjectIn, kHolding}) {
      const int pr = d_.findPredicate(name);
      if (pr >= 0 && d_.predicates[pr].params.size() != 2)
        failDomain(d_.predicates[pr].loc, std::string("the geometric predicate ") + name + " takes two arguments, not " +
                                              std::to_string(d_.predicates[pr].params.size()));
    }
    robot_in_ = d_.findPredicate(kRobotIn);
    object_in_ = d_.findPredicate(kObjectIn);
    holding_ = d_.findPredicate(kHolding);
  }
  bool geometric(int predicate) const {
    return predicate >= 0 && (predicate == robot_in_ || predicate == object_in_ || predicate == holding_);
  }

  // Constants first (their indices are those of the domain's terms), then the problem's robots,
  // objects and regions that are not constants. Types: `robot`, `region` if the domain declares
  // them; an object's class if declared, else the root type `object`.
  void makeEntities() {
    for (std::size_t c = 0; c < d_.constants.size(); ++c) entities_.push_back({d_.constants[c], d_.constant_types[c], Kind::Symbol, -1});
    auto add = [&](const std::string& raw, int type, Kind kind, int index, const SourceLocation& where) {
      const std::string name = lower(raw);
      for (std::size_t e = 0; e < entities_.size(); ++e)
        if (entities_[e].name == name) {
          if (entities_[e].kind != Kind::Symbol)
            fail(where, "'" + raw + "' names two things of the problem; PDDL names are case-insensitive");
          // A constant of the domain that names a robot, object or region of the problem is it.
          if (!d_.isSubtype(type, entities_[e].type))
            failDomain(d_.constant_locs[e], "constant " + name + " names a " + kindName(kind) + " of the problem, not a " +
                                                d_.types[entities_[e].type].name);
          entities_[e].kind = kind;
          entities_[e].index = index;
          return;
        }
      entities_.push_back({name, type, kind, index});
    };
    const int robot_t = std::max(0, d_.findType("robot")), region_t = std::max(0, d_.findType("region"));
    for (std::size_t r = 0; r < p_.robots.size(); ++r) add(p_.robots[r].name, robot_t, Kind::Robot, static_cast<int>(r), p_.robots[r].where);
    for (std::size_t o = 0; o < p_.objects.size(); ++o) {
      const int cls = p_.objects[o].object_class.empty() ? -1 : d_.findType(lower(p_.objects[o].object_class));
      add(p_.objects[o].name, std::max(0, cls), Kind::Object, static_cast<int>(o), p_.objects[o].where);
    }
    for (std::size_t g = 0; g < p_.regions.size(); ++g) add(p_.regions[g].name, region_t, Kind::Region, static_cast<int>(g), p_.regions[g].where);
    auto is = [&](int type, int of) { return of > 0 && d_.isSubtype(type, of); };
    for (std::size_t e = 0; e < d_.constants.size(); ++e)
      if (entities_[e].kind == Kind::Symbol && (is(entities_[e].type, robot_t) || is(entities_[e].type, region_t)))
        failDomain(d_.constant_locs[e], "constant " + entities_[e].name + " is a " + d_.types[entities_[e].type].name +
                                            " but the problem has no " + d_.types[entities_[e].type].name + " of that name");
  }
  static std::string kindName(Kind k) {
    switch (k) {
      case Kind::Robot: return "robot";
      case Kind::Object: return "object";
      case Kind::Region: return "region";
      case Kind::Symbol: return "constant";
    }
    return "";
  }

  // Predicates in some effect are fluents; the others are static (their init value is final).
  // Geometric predicates may not be effects: they hold by where things are.
  void findDynamicPredicates() {
    dynamic_.assign(d_.predicates.size(), false);
    for (const pddl::Action& a : d_.actions)
      for (const pddl::Effect& e : a.effects) {
        for (const auto* list : {&e.adds, &e.dels})
          for (const pddl::Atom& atom : *list) {
            if (geometric(atom.predicate))
              failDomain(atom.loc, "action " + a.name + ": " + d_.predicates[atom.predicate].name +
                                       " is a geometric predicate (it holds by where things are) and cannot be an effect");
            dynamic_[atom.predicate] = true;
          }
      }
  }

  // "(name arg ...)" or "(not (name arg ...))"; the loader checked the shape.
  FactLiteral parseFact(const std::string& text, const SourceLocation& where, const std::string& what) {
    std::vector<std::string> tokens;
    for (std::size_t i = 0; i < text.size();) {
      if (std::isspace(static_cast<unsigned char>(text[i]))) {
        ++i;
      } else if (text[i] == '(' || text[i] == ')') {
        tokens.emplace_back(1, text[i++]);
      } else {
        std::size_t j = i;
        while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j])) && text[j] != '(' && text[j] != ')') ++j;
        tokens.push_back(lower(text.substr(i, j - i)));
        i = j;
      }
    }
    FactLiteral f;
    std::size_t k = 0;
    if (tokens.size() > 2 && tokens[1] == "not") {
      f.negated = true;
      k = 2;
    }
    if (k + 1 >= tokens.size() || tokens[k] != "(") fail(where, what + " '" + text + "' must be one atom such as (door-open)");
    const std::string& pred = tokens[k + 1];
    f.predicate = d_.findPredicate(pred);
    if (f.predicate < 0) fail(where, what + " " + text + ": unknown predicate '" + pred + "' (not declared in " + d_.file + ")");
    if (geometric(f.predicate))
      fail(where, what + " " + text + ": " + pred +
                      " is a geometric predicate, it holds by where things are (use a robot or object goal instead)");
    for (std::size_t j = k + 2; j < tokens.size() && tokens[j] != ")"; ++j) {
      int e = -1;
      for (std::size_t i = 0; i < entities_.size(); ++i)
        if (entities_[i].name == tokens[j]) e = static_cast<int>(i);
      if (e < 0) fail(where, what + " " + text + ": unknown object '" + tokens[j] + "' (not a robot, object or region of the problem, nor a constant of the domain)");
      f.args.push_back(e);
    }
    const pddl::Predicate& P = d_.predicates[f.predicate];
    if (f.args.size() != P.params.size())
      fail(where, what + " " + text + ": " + pred + " takes " + std::to_string(P.params.size()) + " arguments, not " +
                      std::to_string(f.args.size()));
    for (std::size_t i = 0; i < f.args.size(); ++i)
      if (!d_.isSubtype(entities_[f.args[i]].type, P.params[i].type))
        fail(where, what + " " + text + ": '" + entities_[f.args[i]].name + "' is not a " + d_.types[P.params[i].type].name);
    return f;
  }

  std::string atomName(int predicate, const std::vector<int>& args) const {
    std::string s = "(" + d_.predicates[predicate].name;
    for (int a : args) s += " " + entities_[a].name;
    return s + ")";
  }
  std::string atomName(const FactLiteral& f) const { return atomName(f.predicate, f.args); }

  int fluent(const std::string& name) {
    auto it = fluent_index_.find(name);
    if (it != fluent_index_.end()) return it->second;
    fluents_.push_back(name);
    return fluent_index_[name] = static_cast<int>(fluents_.size()) - 1;
  }

  // The literals of a conjunctive precondition; anything else is outside the bound subset.
  void literals(const pddl::Action& a, const pddl::Formula& f, bool negated, std::vector<std::pair<const pddl::Formula*, bool>>& out) {
    switch (f.kind) {
      case pddl::Formula::Kind::True:
        if (negated) failDomain(f.loc, "action " + a.name + ": a negated conjunction is not bound to geometry");
        return;
      case pddl::Formula::Kind::And:
        if (negated) failDomain(f.loc, "action " + a.name + ": a negated conjunction is not bound to geometry");
        for (const pddl::Formula& c : f.children) literals(a, c, false, out);
        return;
      case pddl::Formula::Kind::Not:
        if (negated) {
          literals(a, f.children.front(), false, out);
          return;
        }
        literals(a, f.children.front(), true, out);
        return;
      case pddl::Formula::Kind::Atom:
      case pddl::Formula::Kind::Equal:
        if (negated && f.kind == pddl::Formula::Kind::Atom && f.predicate == holding_)
          failDomain(f.loc, "action " + a.name +
                                ": a negated holding is not bound to geometry (an action that needs a free hand is planned "
                                "between steps, where no robot holds anything)");
        if (negated && f.kind == pddl::Formula::Kind::Atom && geometric(f.predicate))
          failDomain(f.loc, "action " + a.name + ": a negated " + d_.predicates[f.predicate].name +
                                " (a robot or object anywhere but a region) is not bound to geometry");
        out.push_back({&f, !negated});
        return;
      default:
        failDomain(f.loc, "action " + a.name +
                              ": bound actions take a conjunction of literals as precondition (or, imply, exists and forall are "
                              "not bound to geometry)");
    }
  }

  std::string termName(const pddl::Action& a, const pddl::Term& t) const {
    return t.is_var ? a.params[t.index].name : d_.constants[t.index];
  }
  static bool sameTerm(const pddl::Term& x, const pddl::Term& y) { return x.is_var == y.is_var && x.index == y.index; }

  // (holding ?r ?o), checked on the lifted action: at most one, its robot is the action's robot
  // (the robot term of every robot-in), and ?o can be a movable object of the problem.
  void checkHolding(const pddl::Action& a, const std::vector<std::pair<const pddl::Formula*, bool>>& lits) const {
    if (holding_ < 0) return;
    const pddl::Formula* held = nullptr;
    for (const auto& [f, positive] : lits) {
      if (f->kind != pddl::Formula::Kind::Atom || f->predicate != holding_) continue;
      if (held)
        failDomain(f->loc, "action " + a.name + ": two holding literals; a bound action holds at most one object (it " +
                               "happens while its robot carries that object)");
      held = f;
    }
    if (!held) return;
    const pddl::Term &r = held->args[0], &o = held->args[1];
    for (const auto& [f, positive] : lits)
      if (f->kind == pddl::Formula::Kind::Atom && f->predicate == robot_in_ && !sameTerm(f->args[0], r))
        failDomain(held->loc, "action " + a.name + ": holding names " + termName(a, r) + " but the action's robot (of robot-in) is " +
                                  termName(a, f->args[0]) + "; only the action's own robot can hold the object");
    if (!r.is_var && entities_[r.index].kind != Kind::Robot)
      failDomain(held->loc, "action " + a.name + ": holding " + termName(a, r) + ": " + termName(a, r) + " is not a robot of the problem");
    if (!o.is_var) {
      if (entities_[o.index].kind != Kind::Object)
        failDomain(held->loc, "action " + a.name + ": holding " + termName(a, o) + ": " + termName(a, o) +
                                  " is not a movable object of the problem");
      return;
    }
    const int type = a.params[o.index].type;
    for (const Entity& e : entities_)
      if (e.kind == Kind::Object && d_.isSubtype(e.type, type)) return;
    failDomain(held->loc, "action " + a.name + ": holding " + termName(a, o) + " - " + d_.types[type].name + ": no movable object of " +
                              "the problem is a " + d_.types[type].name);
  }

  // Every action over every typed tuple of entities; a tuple is kept when its static literals hold
  // and its geometric ones name a robot (object) and a region.
  void groundActions() {
    for (const pddl::Action& a : d_.actions) {
      std::vector<std::pair<const pddl::Formula*, bool>> lits;
      literals(a, a.precondition, false, lits);
      checkHolding(a, lits);
      for (const pddl::Effect& e : a.effects)
        if (!e.vars.empty() || e.condition.kind != pddl::Formula::Kind::True)
          failDomain(e.loc, "action " + a.name + ": bound actions take unconditional effects (no when, no forall)");
      if (a.cost.present && a.cost.function >= 0)
        failDomain(a.cost.loc, "action " + a.name + ": bound actions take constant costs only");
      std::vector<std::vector<int>> choices;
      for (const pddl::Param& prm : a.params) {
        std::vector<int> c;
        for (std::size_t e = 0; e < entities_.size(); ++e)
          if (d_.isSubtype(entities_[e].type, prm.type)) c.push_back(static_cast<int>(e));
        choices.push_back(c);
      }
      std::vector<int> args(a.params.size());
      std::function<void(std::size_t)> rec = [&](std::size_t i) {
        if (i == args.size()) {
          groundOne(a, lits, args);
          return;
        }
        for (int e : choices[i]) {
          args[i] = e;
          rec(i + 1);
        }
      };
      rec(0);
    }
  }

  void groundOne(const pddl::Action& a, const std::vector<std::pair<const pddl::Formula*, bool>>& lits, const std::vector<int>& args) {
    auto value = [&](const pddl::Term& t) { return t.is_var ? args[t.index] : t.index; };
    BoundSymbolicAction b;
    std::vector<FluentValue> pre;
    for (const auto& [f, positive] : lits) {
      std::vector<int> vals;
      for (const pddl::Term& t : f->args) vals.push_back(value(t));
      if (f->kind == pddl::Formula::Kind::Equal) {
        if ((vals[0] == vals[1]) != positive) return;
        continue;
      }
      if (f->predicate == robot_in_) {
        const Entity &r = entities_[vals[0]], &g = entities_[vals[1]];
        if (r.kind != Kind::Robot || g.kind != Kind::Region) return;  // never holds
        if (b.robot >= 0 && b.robot != r.index) return;                 // one robot per action
        b.robot = r.index;
        if (std::find(b.robot_regions.begin(), b.robot_regions.end(), g.index) == b.robot_regions.end()) b.robot_regions.push_back(g.index);
        continue;
      }
      if (f->predicate == object_in_) {
        const Entity &o = entities_[vals[0]], &g = entities_[vals[1]];
        if (o.kind != Kind::Object || g.kind != Kind::Region) return;
        b.object_in.push_back({o.index, g.index});
        continue;
      }
      if (f->predicate == holding_) {
        const Entity &r = entities_[vals[0]], &o = entities_[vals[1]];
        if (r.kind != Kind::Robot || o.kind != Kind::Object) return;  // never holds
        b.held_robot = r.index;
        b.held_object = o.index;
        continue;
      }
      const std::string name = atomName(f->predicate, vals);
      if (!dynamic_[f->predicate]) {
        if ((init_.count(name) > 0) != positive) return;
        continue;
      }
      pre.push_back({fluent(name), positive});
    }
    if (b.held_object >= 0) {
      if (b.robot >= 0 && b.robot != b.held_robot) return;  // checkHolding makes them one term
      b.robot = b.held_robot;
      // The held object is in the hand, never resting in a region.
      for (const auto& [o, g] : b.object_in)
        if (o == b.held_object) return;
    }
    // Contradictory fluent preconditions: never applicable.
    for (const FluentValue& x : pre)
      for (const FluentValue& y : pre)
        if (x.fluent == y.fluent && x.value != y.value) return;
    std::sort(pre.begin(), pre.end(), [](const FluentValue& x, const FluentValue& y) { return x.fluent < y.fluent; });
    pre.erase(std::unique(pre.begin(), pre.end()), pre.end());
    b.action.preconditions = pre;
    std::set<int> add, del;
    for (const pddl::Effect& e : a.effects) {
      for (const pddl::Atom& atom : e.adds) {
        std::vector<int> vals;
        for (const pddl::Term& t : atom.args) vals.push_back(value(t));
        add.insert(fluent(atomName(atom.predicate, vals)));
      }
      for (const pddl::Atom& atom : e.dels) {
        std::vector<int> vals;
        for (const pddl::Term& t : atom.args) vals.push_back(value(t));
        del.insert(fluent(atomName(atom.predicate, vals)));
      }
    }
    b.action.add.assign(add.begin(), add.end());
    b.action.del.assign(del.begin(), del.end());
    std::string name = "(" + a.name;
    for (int e : args) name += " " + entities_[e].name;
    b.action.name = name + ")";
    b.action.cost = a.cost.present ? static_cast<double>(a.cost.constant) : 1.0;
    actions_.push_back(std::move(b));
  }

  const Problem& p_;
  pddl::Domain d_;
  int robot_in_ = -1, object_in_ = -1, holding_ = -1;
  std::vector<Entity> entities_;
  std::vector<bool> dynamic_;
  std::set<std::string> init_;
  std::vector<std::string> fluents_;
  std::map<std::string, int> fluent_index_;
  std::vector<BoundSymbolicAction> actions_;
  std::vector<ConditionalObstacle> conditional_;
};

}  // namespace

int SymbolicBinding::findFluent(const std::string& name) const {
  for (std::size_t f = 0; f < layer.fluents.size(); ++f)
    if (layer.fluents[f].name == name) return static_cast<int>(f);
  return -1;
}

const placement_graph::BoundSymbolicAction* SymbolicBinding::findAction(const std::string& name) const {
  for (const auto& a : layer.actions)
    if (a.action.name == name) return &a;
  return nullptr;
}

SymbolicBinding bindSymbolic(const Problem& problem) { return Binder(problem).bind(); }

bool usesSymbolicLayer(const Problem& problem) {
  bool uses = !problem.pddl_domain.empty() || !problem.init_facts.empty();
  for (const Obstacle& o : problem.obstacles) uses = uses || !o.present_unless.empty();
  for (const Goal& g : problem.goals) uses = uses || g.kind == GoalKind::Fact;
  return uses;
}

}  // namespace weave
