#include "lagriffoul_pddl.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "weave/problem/sexpr.h"

namespace weave::lagriffoul {
namespace {

namespace fs = std::filesystem;

using sexpr::SExpr;

// Exactly one top-level list, the reader's errors worded for the dialect.
SExpr readTop(const std::string& text, const std::string& file) {
  const auto error = [&](sexpr::Pos p, const std::string& message) {
    return ProblemError({file, p.line, p.column}, message);
  };
  sexpr::Reader reader(text);
  try {
    if (reader.atEnd()) throw error(reader.pos(), "the file is empty");
    SExpr e = reader.read();
    if (!reader.atEnd()) throw error(reader.pos(), "unexpected text after the closing parenthesis");
    if (!e.is_list) throw error(e.loc, "expected '(define ...)'");
    return e;
  } catch (const sexpr::SyntaxError& e) {
    switch (e.kind()) {
      case sexpr::SyntaxError::Kind::UnclosedList: throw error(e.pos(), "this '(' is never closed");
      case sexpr::SyntaxError::Kind::UnmatchedClose: throw error(e.pos(), "unexpected ')'");
      case sexpr::SyntaxError::Kind::TooDeep:
        throw error(e.pos(), "parentheses nested deeper than " + std::to_string(sexpr::Reader::kMaxDepth));
    }
    throw;
  }
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  SExpr read() const {
    std::error_code ec;
    if (fs::is_directory(file_, ec)) throw ProblemError({file_, 0, 0}, "is a directory, not a PDDL file");
    std::ifstream in(file_, std::ios::binary);
    if (!in) throw ProblemError({file_, 0, 0}, "cannot open the PDDL file");
    std::stringstream ss;
    ss << in.rdbuf();
    return readTop(ss.str(), file_);
  }
  SourceLocation at(const SExpr& e) const { return {file_, e.loc.line, e.loc.column}; }
  [[noreturn]] void fail(const SExpr& e, const std::string& message) const { throw ProblemError(at(e), message); }
  const std::string& atom(const SExpr& e, const std::string& what) const {
    if (e.is_list || e.atom.empty()) fail(e, what + " must be a name");
    return e.atom;
  }
  // (define (KIND name) ...): the name; sections follow from index 2.
  std::string header(const SExpr& root, const std::string& kind) const {
    if (root.list.size() < 2 || root.list[0].is_list || root.list[0].atom != "define")
      fail(root, "expected '(define (" + kind + " NAME) ...)'");
    const SExpr& h = root.list[1];
    if (!h.is_list || h.list.size() != 2 || h.list[0].is_list || h.list[0].atom != kind)
      fail(h, "expected '(" + kind + " NAME)'");
    return atom(h.list[1], kind + " name");
  }
  // A typed list "a b -t c - u": (name, type) pairs; untyped entries get "object". The suite
  // writes "-type" without a space.
  std::vector<std::pair<const SExpr*, std::string>> typedList(const std::vector<SExpr>& items, std::size_t from,
                                                              std::size_t to, const std::string& what) const {
    std::vector<std::pair<const SExpr*, std::string>> out;
    std::size_t untyped_from = 0;
    for (std::size_t i = from; i < to; ++i) {
      const SExpr& e = items[i];
      const std::string& a = atom(e, what);
      if (a[0] != '-') {
        out.emplace_back(&e, "object");
        continue;
      }
      std::string type = a.substr(1);
      if (type.empty()) {
        if (i + 1 >= to) fail(e, what + ": '-' must be followed by a type");
        type = atom(items[++i], what + " type");
      }
      if (untyped_from == out.size()) fail(e, what + ": a type with nothing before it");
      for (std::size_t k = untyped_from; k < out.size(); ++k) out[k].second = type;
      untyped_from = out.size();
    }
    return out;
  }

 private:
  std::string file_;
};

struct Signature {
  std::vector<std::string> param_types;
};

// The suite's pick/putdown domain (clutter.pddl), with each variable written as its type.
const std::map<std::string, std::vector<std::string>> kPredicates = {
    {"on-surface", {"objs", "surface"}}, {"arm-empty", {"manipulator"}}, {"holding", {"manipulator", "objs"}},
    {"on", {"objs", "objs"}},            {"at", {"manipulator", "objs"}}, {"above", {"manipulator", "surface"}}};

struct ActionShape {
  std::set<std::string> pre, add, del;
};
const std::map<std::string, ActionShape> kActions = {
    {"pickup",
     {{"(on-surface objs surface)", "(arm-empty manipulator)", "(at manipulator objs)"},
      {"(holding manipulator objs)"},
      {"(on-surface objs surface)", "(arm-empty manipulator)"}}},
    {"putdown",
     {{"(above manipulator surface)", "(holding manipulator objs)"},
      {"(arm-empty manipulator)", "(on-surface objs surface)"},
      {"(holding manipulator objs)"}}}};

std::string joined(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& x : s) out += (out.empty() ? "" : " ") + x;
  return out.empty() ? "nothing" : out;
}

class DomainChecker {
 public:
  explicit DomainChecker(const Reader& r) : r_(r) {}

  // The domain's name and predicate signatures; throws unless it is the pick/putdown domain.
  std::string check(const SExpr& root, std::map<std::string, Signature>& predicates) {
    const std::string name = r_.header(root, "domain");
    std::set<std::string> actions_seen;
    bool have_predicates = false;
    for (std::size_t i = 2; i < root.list.size(); ++i) {
      const SExpr& s = root.list[i];
      if (!s.is_list || s.list.empty() || s.list[0].is_list) r_.fail(s, "expected a section such as (:predicates ...)");
      const std::string& key = s.list[0].atom;
      if (key == ":requirements") {
        for (std::size_t k = 1; k < s.list.size(); ++k) {
          const std::string& req = r_.atom(s.list[k], "requirement");
          if (req != ":strips" && req != ":equality" && req != ":typing")
            r_.fail(s.list[k], "requirement '" + req + "' is not part of the suite's pick/putdown domain");
        }
      } else if (key == ":types") {
        // Declared or not, the types are checked through the predicates below.
      } else if (key == ":predicates") {
        have_predicates = true;
        for (std::size_t k = 1; k < s.list.size(); ++k) readPredicate(s.list[k], predicates);
      } else if (key == ":action") {
        checkAction(s, predicates, actions_seen);
      } else {
        r_.fail(s.list[0], "section '" + key + "' is not part of the suite's pick/putdown domain");
      }
    }
    if (!have_predicates) r_.fail(root, "the domain has no (:predicates ...)");
    for (const auto& [pred, types] : kPredicates) {
      auto it = predicates.find(pred);
      if (it == predicates.end())
        r_.fail(root, "domain '" + name + "' is not the suite's pick/putdown domain: predicate '" + pred + "' is missing");
      if (it->second.param_types != types)
        r_.fail(root, "domain '" + name + "': predicate '" + pred + "' does not have the pick/putdown domain's types");
    }
    for (const auto& [a, shape] : kActions) {
      (void)shape;
      if (!actions_seen.count(a))
        r_.fail(root, "domain '" + name + "' is not the suite's pick/putdown domain: action '" + a + "' is missing");
    }
    return name;
  }

 private:
  // (name ?x -type ... [:discrete] [:kinematic (...)])
  void readPredicate(const SExpr& p, std::map<std::string, Signature>& predicates) {
    if (!p.is_list || p.list.empty()) r_.fail(p, "a predicate must be (name ?param -type ...)");
    const std::string& name = r_.atom(p.list[0], "predicate name");
    std::size_t end = 1;
    while (end < p.list.size() && !p.list[end].is_list && p.list[end].atom[0] != ':') ++end;
    for (std::size_t k = end; k < p.list.size(); ++k) {
      const SExpr& a = p.list[k];
      if (a.is_list) r_.fail(a, "predicate '" + name + "': a list must follow an annotation such as :kinematic");
      if (a.atom == ":discrete") continue;
      if (a.atom == ":kinematic") {
        if (k + 1 < p.list.size() && p.list[k + 1].is_list) ++k;
        continue;
      }
      r_.fail(a, "predicate '" + name + "': unknown annotation '" + a.atom + "' (the dialect has :discrete and :kinematic)");
    }
    Signature sig;
    for (const auto& [e, type] : r_.typedList(p.list, 1, end, "predicate '" + name + "' parameters")) {
      if (e->atom[0] != '?') r_.fail(*e, "predicate '" + name + "': parameter '" + e->atom + "' must start with '?'");
      sig.param_types.push_back(type);
    }
    if (!predicates.emplace(name, sig).second) r_.fail(p, "predicate '" + name + "' is declared twice");
  }

  void checkAction(const SExpr& s, const std::map<std::string, Signature>& predicates, std::set<std::string>& seen) {
    if (s.list.size() < 2) r_.fail(s, "an action needs a name");
    const std::string& name = r_.atom(s.list[1], "action name");
    auto expected = kActions.find(name);
    if (expected == kActions.end())
      r_.fail(s.list[1], "action '" + name + "' is not part of the suite's pick/putdown domain (pickup, putdown)");
    if (!seen.insert(name).second) r_.fail(s.list[1], "action '" + name + "' is declared twice");
    std::map<std::string, std::string> var_type;
    ActionShape got;
    bool have_pre = false, have_eff = false;
    for (std::size_t k = 2; k + 1 < s.list.size(); k += 2) {
      const std::string& key = r_.atom(s.list[k], "action '" + name + "' key");
      const SExpr& v = s.list[k + 1];
      if (key == ":parameters") {
        if (!v.is_list) r_.fail(v, "action '" + name + "': parameters must be a list");
        std::set<std::string> types;
        for (const auto& [e, type] : r_.typedList(v.list, 0, v.list.size(), "action '" + name + "' parameters")) {
          var_type[e->atom] = type;
          if (!types.insert(type).second)
            r_.fail(*e, "action '" + name + "' is not the pick/putdown domain's: two parameters of type '" + type + "'");
        }
      } else if (key == ":precondition") {
        have_pre = true;
        literals(v, var_type, predicates, name, got.pre, nullptr);
      } else if (key == ":effect") {
        have_eff = true;
        literals(v, var_type, predicates, name, got.add, &got.del);
      } else {
        r_.fail(s.list[k], "action '" + name + "': unknown key '" + key + "'");
      }
    }
    if ((s.list.size() - 2) % 2 != 0) r_.fail(s.list.back(), "action '" + name + "': a key without a value");
    if (!have_pre || !have_eff) r_.fail(s, "action '" + name + "' needs a precondition and an effect");
    const ActionShape& want = expected->second;
    auto compare = [&](const std::set<std::string>& g, const std::set<std::string>& w, const char* part) {
      if (g != w)
        r_.fail(s.list[1], "action '" + name + "' is not the suite's pick/putdown domain's: its " + part + " is " +
                               joined(g) + ", expected " + joined(w) + " (variables written as their types)");
    };
    compare(got.pre, want.pre, "precondition");
    compare(got.add, want.add, "add effect");
    compare(got.del, want.del, "delete effect");
  }

  // A conjunction of atoms (and negated atoms when `negative` is given) with variables written
  // as their types.
  void literals(const SExpr& f, const std::map<std::string, std::string>& var_type,
                const std::map<std::string, Signature>& predicates, const std::string& action,
                std::set<std::string>& positive, std::set<std::string>* negative) {
    if (!f.is_list || f.list.empty() || f.list[0].is_list) r_.fail(f, "action '" + action + "': expected an atom or (and ...)");
    const std::string& head = f.list[0].atom;
    if (head == "and") {
      for (std::size_t k = 1; k < f.list.size(); ++k) literals(f.list[k], var_type, predicates, action, positive, negative);
      return;
    }
    if (head == "not") {
      if (!negative || f.list.size() != 2)
        r_.fail(f, "action '" + action + "': negation is only allowed on an effect atom in the pick/putdown domain");
      literals(f.list[1], var_type, predicates, action, *negative, nullptr);
      return;
    }
    auto p = predicates.find(head);
    if (p == predicates.end()) r_.fail(f.list[0], "action '" + action + "': undeclared predicate '" + head + "'");
    if (p->second.param_types.size() + 1 != f.list.size())
      r_.fail(f, "action '" + action + "': '" + head + "' takes " + std::to_string(p->second.param_types.size()) + " arguments");
    std::string s = "(" + head;
    for (std::size_t k = 1; k < f.list.size(); ++k) {
      const std::string& v = r_.atom(f.list[k], "argument");
      auto t = var_type.find(v);
      if (t == var_type.end()) r_.fail(f.list[k], "action '" + action + "': '" + v + "' is not one of its parameters");
      s += " " + t->second;
    }
    positive.insert(s + ")");
  }

  const Reader& r_;
};

}  // namespace

const PddlObject* PddlTask::findObject(const std::string& name) const {
  for (const PddlObject& o : objects)
    if (o.name == name) return &o;
  return nullptr;
}

PddlTask readPddlTask(const std::string& problem_file, const std::string& domain_file) {
  PddlTask task;
  task.problem_file = problem_file;
  const Reader pr(problem_file);
  const SExpr root = pr.read();
  task.name = pr.header(root, "problem");
  const SExpr *init = nullptr, *goal = nullptr, *objects = nullptr, *domain = nullptr;
  for (std::size_t i = 2; i < root.list.size(); ++i) {
    const SExpr& s = root.list[i];
    if (!s.is_list || s.list.empty() || s.list[0].is_list) pr.fail(s, "expected a section such as (:objects ...)");
    const std::string& key = s.list[0].atom;
    const SExpr** slot = key == ":domain" ? &domain : key == ":objects" ? &objects : key == ":init" ? &init
                         : key == ":goal" ? &goal : nullptr;
    if (!slot) pr.fail(s.list[0], "unknown section '" + key + "' (expected :domain, :objects, :init, :goal)");
    if (*slot) pr.fail(s.list[0], "section '" + key + "' appears twice");
    *slot = &s;
  }
  if (!domain) pr.fail(root, "the problem has no (:domain NAME)");
  if (domain->list.size() != 2) pr.fail(*domain, "expected (:domain NAME)");
  task.domain_name = pr.atom(domain->list[1], "domain name");
  if (!goal) pr.fail(root, "the problem has no (:goal ...)");

  // The domain.
  if (domain_file.empty()) {
    const fs::path guess = fs::path(problem_file).parent_path() / (task.domain_name + ".pddl");
    std::error_code ec;
    if (!fs::is_regular_file(guess, ec))
      pr.fail(domain->list[1], "cannot find the domain '" + task.domain_name + "': no file '" + guess.string() +
                                   "' (give the domain file with --domain)");
    task.domain_file = guess.string();
  } else {
    task.domain_file = domain_file;
  }
  const Reader dr(task.domain_file);
  const SExpr droot = dr.read();
  std::map<std::string, Signature> predicates;
  const std::string dname = DomainChecker(dr).check(droot, predicates);
  if (dname != task.domain_name)
    pr.fail(domain->list[1], "the problem is for domain '" + task.domain_name + "' but '" + task.domain_file +
                                 "' defines domain '" + dname + "'");

  if (objects) {
    for (const auto& [e, type] : pr.typedList(objects->list, 1, objects->list.size(), "objects")) {
      if (task.findObject(e->atom)) pr.fail(*e, "object '" + e->atom + "' is declared twice");
      task.objects.push_back({e->atom, type, pr.at(*e)});
    }
  }
  auto fact = [&](const SExpr& a, const char* where) {
    if (!a.is_list || a.list.empty() || a.list[0].is_list) pr.fail(a, std::string("expected an atom (predicate args...) in ") + where);
    PddlFact f;
    f.predicate = a.list[0].atom;
    f.where = pr.at(a);
    if (f.predicate == "not" || f.predicate == "or" || f.predicate == "and")
      pr.fail(a, std::string("only atoms are supported in ") + where + ", not '" + f.predicate + "'");
    auto p = predicates.find(f.predicate);
    if (p == predicates.end()) pr.fail(a.list[0], "unknown predicate '" + f.predicate + "' (not in domain '" + dname + "')");
    if (p->second.param_types.size() + 1 != a.list.size())
      pr.fail(a, "'" + f.predicate + "' takes " + std::to_string(p->second.param_types.size()) + " arguments, got " +
                     std::to_string(a.list.size() - 1));
    for (std::size_t k = 1; k < a.list.size(); ++k) {
      const std::string& arg = pr.atom(a.list[k], "argument");
      const PddlObject* o = task.findObject(arg);
      if (!o) pr.fail(a.list[k], "unknown object '" + arg + "' (not declared in :objects)");
      const std::string& want = p->second.param_types[k - 1];
      if (o->type != want)
        pr.fail(a.list[k], "'" + arg + "' is of type '" + o->type + "', but '" + f.predicate + "' takes a '" + want + "' here");
      f.args.push_back(arg);
      f.arg_where.push_back(pr.at(a.list[k]));
    }
    return f;
  };
  if (init)
    for (std::size_t k = 1; k < init->list.size(); ++k) task.init.push_back(fact(init->list[k], ":init"));
  if (goal->list.size() != 2) pr.fail(*goal, "expected (:goal FORMULA)");
  const SExpr& g = goal->list[1];
  if (g.is_list && !g.list.empty() && !g.list[0].is_list && g.list[0].atom == "and") {
    for (std::size_t k = 1; k < g.list.size(); ++k) task.goal.push_back(fact(g.list[k], ":goal"));
  } else {
    task.goal.push_back(fact(g, ":goal"));
  }
  return task;
}

}  // namespace weave::lagriffoul
