// The PDDL reader: S-expressions with source locations (weave/problem/sexpr.h, shared with the
// benchmark importer), then domain and problem structure with every name resolved (types,
// predicates, constants, objects, variables) and checked (arity, duplicates, object types), each
// error at the token it is about.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "weave/encoder/pddl.h"
#include "weave/problem/sexpr.h"

namespace weave::encoder::pddl {

namespace {

std::string where(const std::string& file, Loc loc) {
  if (loc.line <= 0) return file + ": ";
  return file + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column) + ": ";
}

// The index of the element named n, or -1.
template <class T>
int indexNamed(const std::vector<T>& elements, const std::string& n) {
  for (std::size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == n) return static_cast<int>(i);
  return -1;
}

}  // namespace

PddlError::PddlError(const std::string& file, Loc loc, const std::string& message)
    : std::runtime_error(where(file, loc) + message), file_(file), loc_(loc), message_(message) {}

int Domain::findType(const std::string& n) const { return indexNamed(types, n); }
int Domain::findPredicate(const std::string& n) const { return indexNamed(predicates, n); }
int Domain::findFunction(const std::string& n) const { return indexNamed(functions, n); }
int Domain::findAction(const std::string& n) const { return indexNamed(actions, n); }
bool Domain::isSubtype(int type, int of) const {
  for (int t = type, guard = 0; t >= 0 && guard <= static_cast<int>(types.size()); t = types[t].parent, ++guard)
    if (t == of) return true;
  return false;
}
int Problem::findObject(const std::string& n) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i] == n) return static_cast<int>(i);
  return -1;
}

std::string toString(const Domain& d, const Problem& p, const GroundAtom& a) {
  std::string s = "(" + d.predicates[a.predicate].name;
  for (int o : a.args) s += " " + p.objects[o];
  return s + ")";
}

namespace {

using sexpr::SExpr;

// Exactly one top-level list, the reader's errors worded for PDDL.
SExpr readTop(const std::string& text, const std::string& file) {
  sexpr::Reader reader(text);
  try {
    if (reader.atEnd()) throw PddlError(file, {}, "the file is empty");
    if (reader.peek() != '(') throw PddlError(file, reader.pos(), "expected '(' at the start of the file");
    SExpr top = reader.read();
    if (!reader.atEnd()) {
      if (reader.peek() == ')') reader.read();  // throws: unmatched
      throw PddlError(file, reader.pos(), "unexpected text after the end of the definition");
    }
    return top;
  } catch (const sexpr::SyntaxError& e) {
    switch (e.kind()) {
      case sexpr::SyntaxError::Kind::UnclosedList:
        throw PddlError(file, e.pos(), "unbalanced parentheses: this '(' is never closed");
      case sexpr::SyntaxError::Kind::UnmatchedClose:
        throw PddlError(file, e.pos(), "unbalanced parentheses: ')' without a matching '('");
      case sexpr::SyntaxError::Kind::TooDeep:
        throw PddlError(file, e.pos(), "parentheses nested deeper than " + std::to_string(sexpr::Reader::kMaxDepth));
    }
    throw;
  }
}

bool isAtom(const SExpr& e, const char* s) { return !e.is_list && e.atom == s; }

bool isName(const std::string& s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
  });
}

bool isVariable(const std::string& s) { return s.size() >= 2 && s[0] == '?' && isName(s.substr(1)); }

// Shared by the domain and the problem parser, formulas included: a domain's conditions (in
// actions) and a problem's goal differ only in the constants they may name (`Constants`) and in
// that an action's condition may be mistaken for one of its effects (`in_actions`).
class Parser {
 public:
  // The constants a formula names, by index: the domain's, or the problem's objects (which begin
  // with the domain's constants); and how errors speak of them.
  struct Constants {
    const std::vector<std::string>& names;
    const std::vector<int>& types;
    const char* noun;        // "undeclared NOUN 'c'"
    const char* list_error;  // for a list where a constant belongs
  };

  Parser(const std::string& file, const Domain& domain, Constants constants, bool in_actions)
      : file_(file), domain_(domain), constants_(constants), in_actions_(in_actions) {}

  [[noreturn]] void fail(Loc l, const std::string& msg) const { throw PddlError(file_, l, msg); }

  const SExpr& expectList(const SExpr& e, const std::string& what) const {
    if (!e.is_list) fail(e.loc, "expected '(' to start " + what + ", got '" + e.atom + "'");
    return e;
  }
  std::string expectName(const SExpr& e, const std::string& what) const {
    if (e.is_list) fail(e.loc, "expected " + what + ", got a list");
    if (!isName(e.atom)) fail(e.loc, "'" + e.atom + "' is not a valid " + what);
    return e.atom;
  }

  // (define (KIND NAME) ...): returns NAME, checks KIND.
  std::string header(const SExpr& top, const char* kind) const {
    if (top.list.empty() || !isAtom(top.list[0], "define"))
      fail(top.loc, "expected '(define (" + std::string(kind) + " NAME) ...)'");
    if (top.list.size() < 2 || !top.list[1].is_list || top.list[1].list.size() != 2 ||
        !isAtom(top.list[1].list[0], kind)) {
      const Loc l = top.list.size() < 2 ? top.loc : top.list[1].loc;
      fail(l, "expected '(" + std::string(kind) + " NAME)' after 'define'");
    }
    return expectName(top.list[1].list[1], std::string(kind) + " name");
  }

  // The sections "(:keyword ...)" after the header, each to handle(section, keyword); a keyword
  // in `unique` may appear once. `example` and `keyword_example` go into the errors.
  void sections(const SExpr& top, const char* example, const char* keyword_example,
                const std::set<std::string>& unique,
                const std::function<void(const SExpr&, const std::string&)>& handle) const {
    std::set<std::string> seen;
    for (std::size_t i = 2; i < top.list.size(); ++i) {
      const SExpr& s = expectList(top.list[i], "a section such as '(" + std::string(example) + " ...)'");
      if (s.list.empty() || s.list[0].is_list)
        fail(s.loc, "expected a section keyword such as '" + std::string(keyword_example) + "'");
      const std::string& key = s.list[0].atom;
      if (unique.count(key) && !seen.insert(key).second) fail(s.loc, "section '" + key + "' appears twice");
      handle(s, key);
    }
  }

  int typeOf(const SExpr& t) const {
    const int i = domain_.findType(t.atom);
    if (i < 0) fail(t.loc, "undeclared type '" + t.atom + "'");
    return i;
  }

  // A typed list "a b - t c" of names (or variables) starting at list[from]. Untyped entries get
  // type 0 (object).
  struct TypedName {
    std::string name;
    int type = 0;
    Loc loc, type_loc;
  };
  std::vector<TypedName> typedList(const SExpr& list, std::size_t from, bool variables) const {
    std::vector<TypedName> out;
    std::size_t pending = 0;  // entries without a type yet
    for (std::size_t i = from; i < list.list.size(); ++i) {
      const SExpr& e = list.list[i];
      if (isAtom(e, "-")) {
        if (i + 1 >= list.list.size()) fail(e.loc, "expected a type after '-'");
        if (pending == 0) fail(e.loc, "'-' without names before it");
        const SExpr& t = list.list[++i];
        if (t.is_list) {
          if (!t.list.empty() && isAtom(t.list[0], "either"))
            fail(t.loc, "unsupported: '(either ...)' types");
          fail(t.loc, "expected a type name after '-'");
        }
        const int type = typeOf(t);
        for (std::size_t k = out.size() - pending; k < out.size(); ++k) {
          out[k].type = type;
          out[k].type_loc = t.loc;
        }
        pending = 0;
        continue;
      }
      if (e.is_list) fail(e.loc, variables ? "expected a variable, got a list" : "expected a name, got a list");
      if (variables ? !isVariable(e.atom) : !isName(e.atom))
        fail(e.loc, "'" + e.atom + "' is not a valid " + (variables ? "variable (it must start with '?')" : "name"));
      for (const TypedName& o : out)
        if (o.name == e.atom)
          fail(e.loc, "duplicate name '" + e.atom + "' (first used at line " + std::to_string(o.loc.line) + ")");
      out.push_back({e.atom, 0, e.loc, {}});
      ++pending;
    }
    return out;
  }

  std::vector<Param> params(const SExpr& list, std::size_t from) const {
    std::vector<Param> out;
    for (const TypedName& n : typedList(list, from, true)) out.push_back({n.name, n.type, n.loc});
    return out;
  }

  void checkArgCount(const SExpr& head, const std::string& name, std::size_t given, std::size_t expected) const {
    if (given != expected)
      fail(head.loc, "wrong number of arguments for '" + name + "': " + std::to_string(given) + " given, " +
                         std::to_string(expected) + " expected");
  }

  // A constant (its index in Constants), never a variable.
  int constant(const SExpr& e) const {
    if (e.is_list) fail(e.loc, constants_.list_error);
    if (!e.atom.empty() && e.atom[0] == '?') fail(e.loc, "unbound variable '" + e.atom + "'");
    for (std::size_t i = 0; i < constants_.names.size(); ++i)
      if (constants_.names[i] == e.atom) return static_cast<int>(i);
    fail(e.loc, "undeclared " + std::string(constants_.noun) + " '" + e.atom + "'");
  }

  // A constant of the wrong type can never satisfy the predicate: a mistake in the file.
  // (A variable of a wider type is fine: PDDL reads such atoms as false for other objects.)
  void checkType(int c, int type, Loc l, const std::string& what, std::size_t i) const {
    const int has = constants_.types[c];
    if (!domain_.isSubtype(has, type))
      fail(l, "'" + constants_.names[c] + "' is of type '" + domain_.types[has].name + "', but argument " +
                  std::to_string(i) + " of '" + what + "' is of type '" + domain_.types[type].name + "'");
  }

  // Terms, atoms and formulas over a scope of variables.
  Term term(const SExpr& e, const std::vector<Param>& scope) const {
    if (!e.is_list && !e.atom.empty() && e.atom[0] == '?') {
      for (int i = static_cast<int>(scope.size()) - 1; i >= 0; --i)
        if (scope[i].name == e.atom) return {true, i, e.loc};
      fail(e.loc, "unbound variable '" + e.atom + "'");
    }
    return {false, constant(e), e.loc};
  }

  Atom atom(const SExpr& e, const std::vector<Param>& scope) const {
    if (e.list.empty()) fail(e.loc, "expected a predicate");
    const SExpr& head = e.list[0];
    if (head.is_list) fail(head.loc, "expected a predicate name, got a list");
    const int p = domain_.findPredicate(head.atom);
    if (p < 0) fail(head.loc, "undeclared predicate '" + head.atom + "'");
    const Predicate& pred = domain_.predicates[p];
    checkArgCount(head, pred.name, e.list.size() - 1, pred.params.size());
    Atom a{p, {}, e.loc};
    for (std::size_t i = 1; i < e.list.size(); ++i) {
      a.args.push_back(term(e.list[i], scope));
      const Term& t = a.args.back();
      if (!t.is_var) checkType(t.index, pred.params[i - 1].type, t.loc, pred.name, i);
    }
    return a;
  }

  // Quantified variables get indices after the scope they extend.
  std::vector<Param> quantified(const SExpr& e, const std::vector<Param>& scope, std::vector<Param>& extended) const {
    if (e.list.size() != 3) fail(e.loc, "expected '(" + e.list[0].atom + " (?vars) body)'");
    const SExpr& vars = expectList(e.list[1], "the quantified variables");
    std::vector<Param> v = params(vars, 0);
    extended = scope;
    extended.insert(extended.end(), v.begin(), v.end());
    return v;
  }

  Formula formula(const SExpr& e, const std::vector<Param>& scope) const {
    Formula f;
    f.loc = e.loc;
    if (!e.is_list) fail(e.loc, "expected a formula in parentheses, got '" + e.atom + "'");
    if (e.list.empty()) return f;  // () is true
    const SExpr& head = e.list[0];
    if (head.is_list) fail(head.loc, "expected a predicate or a connective, got a list");
    const std::string& h = head.atom;
    auto arity = [&](std::size_t n) {
      if (e.list.size() != n + 1)
        fail(head.loc, "'" + h + "' takes " + std::to_string(n) + " argument" + (n == 1 ? "" : "s") + ", got " +
                           std::to_string(e.list.size() - 1));
    };
    if (h == "and" || h == "or") {
      f.kind = h == "and" ? Formula::Kind::And : Formula::Kind::Or;
      for (std::size_t i = 1; i < e.list.size(); ++i) f.children.push_back(formula(e.list[i], scope));
    } else if (h == "not") {
      arity(1);
      f.kind = Formula::Kind::Not;
      f.children.push_back(formula(e.list[1], scope));
    } else if (h == "imply") {
      arity(2);
      f.kind = Formula::Kind::Imply;
      f.children.push_back(formula(e.list[1], scope));
      f.children.push_back(formula(e.list[2], scope));
    } else if (h == "exists" || h == "forall") {
      f.kind = h == "exists" ? Formula::Kind::Exists : Formula::Kind::Forall;
      std::vector<Param> extended;
      f.vars = quantified(e, scope, extended);
      f.first_var = static_cast<int>(scope.size());
      f.children.push_back(formula(e.list[2], extended));
    } else if (h == "=") {
      arity(2);
      f.kind = Formula::Kind::Equal;
      f.args = {term(e.list[1], scope), term(e.list[2], scope)};
    } else if (in_actions_ && (h == "when" || h == "increase" || h == "decrease" || h == "assign")) {
      fail(head.loc, "'" + h + "' is an effect, not a condition");
    } else {
      Atom a = atom(e, scope);
      f.kind = Formula::Kind::Atom;
      f.predicate = a.predicate;
      f.args = std::move(a.args);
    }
    return f;
  }

 protected:
  const std::string& file_;
  const Domain& domain_;
  const Constants constants_;
  const bool in_actions_;
};

class DomainParser : public Parser {
 public:
  DomainParser(const std::string& file, Domain& d)
      : Parser(file, d, {d.constants, d.constant_types, "constant", "expected a variable or a constant, got a list"},
               true),
        d_(d) {}

  void parse(const SExpr& top) {
    d_.file = file_;
    d_.name = header(top, "domain");
    d_.types.push_back({"object", -1, {}});
    const std::set<std::string> unique = {":requirements", ":types", ":constants", ":predicates", ":functions"};
    sections(top, ":predicates", ":action", unique, [&](const SExpr& s, const std::string& key) {
      if (key == ":requirements") {
        requirements(s);
      } else if (key == ":types") {
        types(s);
      } else if (key == ":constants") {
        constants(s);
      } else if (key == ":predicates") {
        predicates(s);
      } else if (key == ":functions") {
        functions(s);
      } else if (key == ":action") {
        action(s);
      } else if (key == ":derived" || key == ":durative-action" || key == ":constraints") {
        fail(s.list[0].loc, "unsupported: '" + key + "'");
      } else {
        fail(s.list[0].loc, "unknown keyword '" + key + "'");
      }
    });
  }

 private:
  void requirements(const SExpr& s) {
    Requirements& r = d_.requirements;
    for (std::size_t i = 1; i < s.list.size(); ++i) {
      const SExpr& e = s.list[i];
      if (e.is_list) fail(e.loc, "expected a requirement such as ':strips'");
      const std::string& q = e.atom;
      if (q == ":strips") r.strips = true;
      else if (q == ":typing") r.typing = true;
      else if (q == ":negative-preconditions") r.negative_preconditions = true;
      else if (q == ":disjunctive-preconditions") r.disjunctive_preconditions = true;
      else if (q == ":equality") r.equality = true;
      else if (q == ":existential-preconditions") r.existential_preconditions = true;
      else if (q == ":universal-preconditions") r.universal_preconditions = true;
      else if (q == ":quantified-preconditions") r.existential_preconditions = r.universal_preconditions = true;
      else if (q == ":conditional-effects") r.conditional_effects = true;
      else if (q == ":action-costs") r.action_costs = true;
      else if (q == ":adl") {
        r.strips = r.typing = r.negative_preconditions = r.disjunctive_preconditions = r.equality = true;
        r.existential_preconditions = r.universal_preconditions = r.conditional_effects = true;
      } else if (q == ":numeric-fluents" || q == ":fluents" || q == ":durative-actions" ||
                 q == ":derived-predicates" || q == ":timed-initial-literals" || q == ":preferences" ||
                 q == ":constraints" || q == ":object-fluents" || q == ":duration-inequalities" ||
                 q == ":continuous-effects") {
        fail(e.loc, "unsupported requirement '" + q + "'");
      } else {
        fail(e.loc, "unknown requirement '" + q + "'");
      }
    }
  }

  void types(const SExpr& s) {
    // Parents may be used before (or without) their own declaration; they are types then.
    std::vector<TypedName> names;
    std::map<std::string, Loc> parents;
    for (std::size_t i = 1; i < s.list.size(); ++i)
      if (isAtom(s.list[i], "-") && i + 1 < s.list.size() && !s.list[i + 1].is_list)
        parents.emplace(s.list[i + 1].atom, s.list[i + 1].loc);
    auto declare = [&](const std::string& n, Loc l) {
      if (d_.findType(n) < 0) d_.types.push_back({n, 0, l});
    };
    for (std::size_t i = 1; i < s.list.size(); ++i) {
      const SExpr& e = s.list[i];
      if (isAtom(e, "-")) {
        ++i;
        continue;
      }
      if (!e.is_list && e.atom != "object" && isName(e.atom)) declare(e.atom, e.loc);
    }
    for (const auto& [n, l] : parents) {
      if (!isName(n)) fail(l, "'" + n + "' is not a valid type name");
      declare(n, l);
    }
    names = typedList(s, 1, false);
    for (const TypedName& n : names) {
      if (n.name == "object") {
        if (n.type != 0) fail(n.loc, "the type 'object' cannot have a parent");
        continue;
      }
      d_.types[d_.findType(n.name)].parent = n.type;
    }
    for (std::size_t t = 1; t < d_.types.size(); ++t) {
      int cur = static_cast<int>(t);
      for (std::size_t steps = 0; cur > 0; ++steps, cur = d_.types[cur].parent)
        if (steps > d_.types.size()) fail(d_.types[t].loc, "type '" + d_.types[t].name + "' is its own ancestor");
    }
  }

  void constants(const SExpr& s) {
    for (const TypedName& n : typedList(s, 1, false)) {
      d_.constants.push_back(n.name);
      d_.constant_types.push_back(n.type);
      d_.constant_locs.push_back(n.loc);
    }
  }

  void predicates(const SExpr& s) {
    for (std::size_t i = 1; i < s.list.size(); ++i) {
      const SExpr& p = expectList(s.list[i], "a predicate such as '(on ?x ?y)'");
      if (p.list.empty()) fail(p.loc, "expected a predicate name");
      const std::string n = expectName(p.list[0], "predicate name");
      if (d_.findPredicate(n) >= 0) fail(p.list[0].loc, "duplicate predicate '" + n + "'");
      d_.predicates.push_back({n, params(p, 1), p.list[0].loc});
    }
  }

  void functions(const SExpr& s) {
    for (std::size_t i = 1; i < s.list.size(); ++i) {
      const SExpr& e = s.list[i];
      if (isAtom(e, "-")) {
        if (i + 1 >= s.list.size() || !isAtom(s.list[i + 1], "number"))
          fail(e.loc, "functions must be of type 'number'");
        ++i;
        continue;
      }
      expectList(e, "a function such as '(total-cost)'");
      if (e.list.empty()) fail(e.loc, "expected a function name");
      const std::string n = expectName(e.list[0], "function name");
      if (d_.findFunction(n) >= 0) fail(e.list[0].loc, "duplicate function '" + n + "'");
      d_.functions.push_back({n, params(e, 1), e.list[0].loc});
      if (n == "total-cost") {
        if (!d_.functions.back().params.empty()) fail(e.loc, "total-cost takes no arguments");
        d_.total_cost = static_cast<int>(d_.functions.size()) - 1;
      }
    }
  }

  void literal(const SExpr& e, const std::vector<Param>& scope, Effect& out) const {
    if (!e.is_list || e.list.empty()) fail(e.loc, "expected an effect literal such as '(on ?x ?y)'");
    if (isAtom(e.list[0], "not")) {
      if (e.list.size() != 2) fail(e.list[0].loc, "'not' takes 1 argument, got " + std::to_string(e.list.size() - 1));
      const SExpr& inner = e.list[1];
      if (!inner.is_list) fail(inner.loc, "expected an atom after 'not'");
      out.dels.push_back(atom(inner, scope));
    } else {
      out.adds.push_back(atom(e, scope));
    }
  }

  // Flattens an effect into `out` (the unconditional literals go to `plain`).
  void effect(const SExpr& e, const std::vector<Param>& scope, std::size_t forall_from, Effect& plain,
              std::vector<Effect>& out, Action& a) const {
    if (!e.is_list) fail(e.loc, "expected an effect in parentheses, got '" + e.atom + "'");
    if (e.list.empty()) return;
    const SExpr& head = e.list[0];
    const std::string h = head.is_list ? "" : head.atom;
    if (h == "and") {
      for (std::size_t i = 1; i < e.list.size(); ++i) effect(e.list[i], scope, forall_from, plain, out, a);
    } else if (h == "forall") {
      std::vector<Param> extended;
      quantified(e, scope, extended);
      // The literals of a forall body form an effect with the forall's variables (and those of
      // the foralls around it); a 'when' inside gets them where it is parsed.
      Effect body;
      effect(e.list[2], extended, forall_from, body, out, a);
      if (!body.adds.empty() || !body.dels.empty()) {
        body.first_var = static_cast<int>(forall_from);
        body.vars.assign(extended.begin() + static_cast<long>(forall_from), extended.end());
        body.loc = e.loc;
        out.push_back(std::move(body));
      }
    } else if (h == "when") {
      if (e.list.size() != 3) fail(head.loc, "expected '(when condition effect)'");
      Effect c;
      c.condition = formula(e.list[1], scope);
      c.loc = e.loc;
      c.first_var = static_cast<int>(forall_from);
      c.vars.assign(scope.begin() + static_cast<long>(forall_from), scope.end());
      std::function<void(const SExpr&)> body = [&](const SExpr& x) {
        if (x.is_list && !x.list.empty() && isAtom(x.list[0], "and")) {
          for (std::size_t i = 1; i < x.list.size(); ++i) body(x.list[i]);
        } else if (x.is_list && !x.list.empty() && !x.list[0].is_list &&
                   (x.list[0].atom == "when" || x.list[0].atom == "forall" || x.list[0].atom == "increase")) {
          fail(x.list[0].loc, "unsupported: '" + x.list[0].atom + "' inside 'when'");
        } else if (x.is_list && x.list.empty()) {
        } else {
          literal(x, scope, c);
        }
      };
      body(e.list[2]);
      out.push_back(std::move(c));
    } else if (h == "increase") {
      if (e.list.size() != 3) fail(head.loc, "expected '(increase (total-cost) amount)'");
      const SExpr& target = e.list[1];
      if (!target.is_list || target.list.size() != 1 || !isAtom(target.list[0], "total-cost"))
        fail(target.loc, "unsupported: only '(increase (total-cost) ...)' is supported");
      if (d_.total_cost < 0) fail(target.loc, "undeclared function 'total-cost' (declare it in ':functions')");
      if (scope.size() != a.params.size()) fail(head.loc, "unsupported: 'increase' inside 'forall'");
      if (a.cost.present) fail(head.loc, "a second '(increase (total-cost) ...)' in one action");
      a.cost.present = true;
      a.cost.loc = head.loc;
      const SExpr& amount = e.list[2];
      if (!amount.is_list) {
        char* end = nullptr;
        const long v = std::strtol(amount.atom.c_str(), &end, 10);
        if (amount.atom.empty() || *end != '\0') fail(amount.loc, "expected a non-negative integer cost, got '" + amount.atom + "'");
        if (v < 0) fail(amount.loc, "action costs must not be negative");
        if (v > 1000000000L) fail(amount.loc, "action cost '" + amount.atom + "' is too large (at most 10^9)");
        a.cost.constant = static_cast<int>(v);
      } else {
        if (amount.list.empty() || amount.list[0].is_list) fail(amount.loc, "expected a function term");
        const int fn = d_.findFunction(amount.list[0].atom);
        if (fn < 0) fail(amount.list[0].loc, "undeclared function '" + amount.list[0].atom + "'");
        if (fn == d_.total_cost) fail(amount.list[0].loc, "total-cost cannot be an action's cost");
        checkArgCount(amount.list[0], d_.functions[fn].name, amount.list.size() - 1, d_.functions[fn].params.size());
        a.cost.function = fn;
        for (std::size_t i = 1; i < amount.list.size(); ++i) a.cost.args.push_back(term(amount.list[i], scope));
      }
    } else if (h == "decrease" || h == "assign" || h == "scale-up" || h == "scale-down") {
      fail(head.loc, "unsupported: numeric effect '" + h + "'");
    } else {
      literal(e, scope, plain);
    }
  }

  void action(const SExpr& s) {
    if (s.list.size() < 2) fail(s.loc, "expected an action name after ':action'");
    Action a;
    a.name = expectName(s.list[1], "action name");
    a.loc = s.list[1].loc;
    if (d_.findAction(a.name) >= 0) fail(s.list[1].loc, "duplicate action '" + a.name + "'");
    const SExpr* pre = nullptr;
    const SExpr* eff = nullptr;
    bool seen_params = false;
    for (std::size_t i = 2; i < s.list.size(); i += 2) {
      const SExpr& key = s.list[i];
      if (key.is_list) fail(key.loc, "expected ':parameters', ':precondition' or ':effect', got a list");
      if (key.atom != ":parameters" && key.atom != ":precondition" && key.atom != ":effect")
        fail(key.loc, "unknown keyword '" + key.atom + "'");
      if (i + 1 >= s.list.size()) fail(key.loc, "'" + key.atom + "' without a value");
      const SExpr& value = s.list[i + 1];
      if (key.atom == ":parameters") {
        if (seen_params) fail(key.loc, "':parameters' appears twice");
        seen_params = true;
        a.params = params(expectList(value, "the parameter list"), 0);
      } else if (key.atom == ":precondition") {
        if (pre) fail(key.loc, "':precondition' appears twice");
        pre = &value;
      } else {
        if (eff) fail(key.loc, "':effect' appears twice");
        eff = &value;
      }
    }
    if (pre) a.precondition = formula(*pre, a.params);
    if (eff) {
      Effect plain;
      std::vector<Effect> conditional;
      effect(*eff, a.params, a.params.size(), plain, conditional, a);
      if (!plain.adds.empty() || !plain.dels.empty()) {
        plain.loc = eff->loc;
        plain.first_var = static_cast<int>(a.params.size());
        a.effects.push_back(std::move(plain));
      }
      for (Effect& c : conditional) a.effects.push_back(std::move(c));
    }
    d_.actions.push_back(std::move(a));
  }

  Domain& d_;
};

class ProblemParser : public Parser {
 public:
  ProblemParser(const std::string& file, const Domain& d, Problem& p)
      : Parser(file, d, {p.objects, p.object_types, "object", "expected an object name, got a list"}, false),
        p_(p) {}

  void parse(const SExpr& top) {
    p_.file = file_;
    p_.name = header(top, "problem");
    for (std::size_t i = 0; i < domain_.constants.size(); ++i) {
      p_.objects.push_back(domain_.constants[i]);
      p_.object_types.push_back(domain_.constant_types[i]);
      p_.object_locs.push_back({});
    }
    bool seen_domain = false;
    const SExpr* init = nullptr;
    const SExpr* goal = nullptr;
    // Not :requirements: the domain's govern, and a problem may repeat them.
    const std::set<std::string> unique = {":domain", ":objects", ":init", ":goal", ":metric"};
    sections(top, ":init", ":init", unique, [&](const SExpr& s, const std::string& key) {
      if (key == ":domain") {
        seen_domain = true;
        if (s.list.size() != 2) fail(s.loc, "expected '(:domain NAME)'");
        const std::string n = expectName(s.list[1], "domain name");
        p_.domain_name = n;
        if (n != domain_.name)
          fail(s.list[1].loc, "the problem is for domain '" + n + "', but " + domain_.file + " defines domain '" +
                                  domain_.name + "'");
      } else if (key == ":requirements") {
      } else if (key == ":objects") {
        objects(s);
      } else if (key == ":init") {
        init = &s;
      } else if (key == ":goal") {
        goal = &s;
      } else if (key == ":metric") {
        metric(s);
      } else {
        fail(s.list[0].loc, "unknown keyword '" + key + "'");
      }
    });
    if (!seen_domain) fail(top.loc, "missing '(:domain NAME)'");
    if (init) initial(*init);
    if (!goal) fail(top.loc, "missing '(:goal ...)'");
    if (goal->list.size() != 2) fail(goal->loc, "expected '(:goal formula)'");
    p_.goal = formula(goal->list[1], {});
  }

 private:
  void objects(const SExpr& s) {
    for (const TypedName& n : typedList(s, 1, false)) {
      const int prev = p_.findObject(n.name);
      if (prev >= 0) {
        if (prev < static_cast<int>(domain_.constants.size()))
          fail(n.loc, "duplicate name '" + n.name + "' (a constant of the domain)");
        fail(n.loc, "duplicate name '" + n.name + "' (first used at line " + std::to_string(p_.object_locs[prev].line) + ")");
      }
      p_.objects.push_back(n.name);
      p_.object_types.push_back(n.type);
      p_.object_locs.push_back(n.loc);
    }
  }

  GroundAtom groundAtom(const SExpr& e) const {
    if (!e.is_list || e.list.empty()) fail(e.loc, "expected a fact such as '(on a b)'");
    const Atom a = atom(e, {});
    GroundAtom g{a.predicate, {}};
    for (const Term& t : a.args) g.args.push_back(t.index);
    return g;
  }

  void initial(const SExpr& s) {
    for (std::size_t i = 1; i < s.list.size(); ++i) {
      const SExpr& e = s.list[i];
      if (e.is_list && !e.list.empty() && isAtom(e.list[0], "=")) {
        if (e.list.size() != 3 || !e.list[1].is_list || e.list[1].list.empty() || e.list[2].is_list)
          fail(e.loc, "expected '(= (function args) number)'");
        const SExpr& ft = e.list[1];
        const int fn = domain_.findFunction(ft.list[0].atom);
        if (fn < 0) fail(ft.list[0].loc, "undeclared function '" + ft.list[0].atom + "'");
        const Function& f = domain_.functions[fn];
        checkArgCount(ft.list[0], f.name, ft.list.size() - 1, f.params.size());
        FunctionValue v{fn, {}, 0};
        for (std::size_t k = 1; k < ft.list.size(); ++k) {
          v.args.push_back(constant(ft.list[k]));
          checkType(v.args.back(), f.params[k - 1].type, ft.list[k].loc, f.name, k);
        }
        char* end = nullptr;
        const std::string& num = e.list[2].atom;
        v.value = std::strtoll(num.c_str(), &end, 10);
        if (num.empty() || *end != '\0') fail(e.list[2].loc, "expected an integer, got '" + num + "'");
        if (v.value < 0 && fn != domain_.total_cost) fail(e.list[2].loc, "action costs must not be negative");
        if (v.value > 1000000000LL) fail(e.list[2].loc, "the value '" + num + "' is too large (at most 10^9)");
        for (const FunctionValue& o : p_.init_functions)
          if (o.function == v.function && o.args == v.args) fail(e.loc, "the value of this function is given twice");
        if (fn != domain_.total_cost) p_.init_functions.push_back(std::move(v));
        continue;
      }
      if (e.is_list && !e.list.empty() && isAtom(e.list[0], "not")) continue;  // closed world: nothing to do
      GroundAtom a = groundAtom(e);
      if (std::find(p_.init.begin(), p_.init.end(), a) == p_.init.end()) p_.init.push_back(std::move(a));
    }
  }

  void metric(const SExpr& s) {
    if (s.list.size() != 3 || !isAtom(s.list[1], "minimize") || !s.list[2].is_list || s.list[2].list.size() != 1 ||
        !isAtom(s.list[2].list[0], "total-cost"))
      fail(s.loc, "unsupported metric: only '(:metric minimize (total-cost))' is supported");
    if (domain_.total_cost < 0) fail(s.list[2].loc, "undeclared function 'total-cost'");
    p_.minimize_total_cost = true;
  }

  Problem& p_;
};

std::string readFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw PddlError(path, {}, "cannot read the file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PddlError(path, {}, "cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Domain parseDomain(const std::string& text, const std::string& file) {
  Domain d;
  const SExpr top = readTop(text, file);
  DomainParser(file, d).parse(top);
  return d;
}

Problem parseProblem(const std::string& text, const std::string& file, const Domain& domain) {
  Problem p;
  const SExpr top = readTop(text, file);
  ProblemParser(file, domain, p).parse(top);
  return p;
}

Domain parseDomainFile(const std::string& path) { return parseDomain(readFile(path), path); }

Problem parseProblemFile(const std::string& path, const Domain& domain) {
  return parseProblem(readFile(path), path, domain);
}

std::vector<PlanStep> parsePlan(const std::string& text, const std::string& file) {
  std::vector<PlanStep> plan;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::size_t semi = line.find(';');
    const std::string body = semi == std::string::npos ? line : line.substr(0, semi);
    std::size_t i = body.find_first_not_of(" \t\r");
    if (i == std::string::npos) continue;
    auto col = [&](std::size_t k) { return Loc{n, static_cast<int>(k) + 1}; };
    // IPC plans may number their steps ("0: (move a b)"); accept that.
    if (std::isdigit(static_cast<unsigned char>(body[i]))) {
      const std::size_t colon = body.find(':', i);
      if (colon == std::string::npos) throw PddlError(file, col(i), "expected '(action args)'");
      i = body.find_first_not_of(" \t\r", colon + 1);
      if (i == std::string::npos) throw PddlError(file, col(colon), "expected '(action args)' after the step number");
    }
    if (body[i] != '(') throw PddlError(file, col(i), "expected '(action args)'");
    const std::size_t close = body.find(')', i);
    if (close == std::string::npos) throw PddlError(file, col(i), "unbalanced parentheses: this '(' is never closed");
    if (body.find_first_not_of(" \t\r", close + 1) != std::string::npos)
      throw PddlError(file, col(body.find_first_not_of(" \t\r", close + 1)), "one action a line");
    std::istringstream words(body.substr(i + 1, close - i - 1));
    PlanStep s;
    s.line = n;
    std::string w;
    while (words >> w) {
      if (w.find('(') != std::string::npos) throw PddlError(file, col(i), "nested parentheses in a plan step");
      (s.action.empty() ? s.action : s.args.emplace_back()) = sexpr::foldCase(w);
    }
    if (s.action.empty()) throw PddlError(file, col(i), "empty plan step '()'");
    plan.push_back(std::move(s));
  }
  return plan;
}

std::string planToIpc(const std::vector<PlanStep>& plan, long long cost, bool unit_cost) {
  std::string out;
  for (const PlanStep& s : plan) {
    out += "(" + s.action;
    for (const std::string& a : s.args) out += " " + a;
    out += ")\n";
  }
  out += "; cost = " + std::to_string(cost) + (unit_cost ? " (unit cost)" : " (general cost)") + "\n";
  return out;
}

}  // namespace weave::encoder::pddl
