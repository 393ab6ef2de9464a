// The s-expression reader shared by the PDDL parser and the benchmark importer (problem/sexpr.h):
// positions, comments, case folding, and each syntax error with its place.
#include "weave/problem/sexpr.h"

#include <gtest/gtest.h>

#include <string>

namespace weave::sexpr {
namespace {

TEST(SExprReader, ListsAtomsPositionsAndComments) {
  const std::string text = "; a comment\n(Define (Domain d)\n  ; another\n  (:Predicates (On ?x ?y)))\n";
  Reader r(text);
  ASSERT_FALSE(r.atEnd());
  EXPECT_EQ(r.pos().line, 2);
  EXPECT_EQ(r.pos().column, 1);
  const SExpr top = r.read();
  EXPECT_TRUE(r.atEnd());
  ASSERT_TRUE(top.is_list);
  ASSERT_EQ(top.list.size(), 3u);
  EXPECT_EQ(top.list[0].atom, "define");  // folded
  EXPECT_EQ(top.list[1].list[1].atom, "d");
  const SExpr& preds = top.list[2];
  EXPECT_EQ(preds.loc.line, 4);
  EXPECT_EQ(preds.loc.column, 3);
  EXPECT_EQ(preds.list[0].atom, ":predicates");
  const SExpr& on = preds.list[1];
  EXPECT_EQ(on.list[0].atom, "on");
  EXPECT_EQ(on.list[2].atom, "?y");
  EXPECT_EQ(on.list[2].loc.line, 4);
  EXPECT_EQ(on.list[2].loc.column, 23);
  EXPECT_EQ(top.end.line, 4);
  EXPECT_EQ(top.end.column, 27);
}

TEST(SExprReader, AnAtomEndsAtAParenthesisOrAComment) {
  const std::string text = "a(b;c\n)";  // the reader keeps a reference to its text
  Reader r(text);
  EXPECT_EQ(r.read().atom, "a");
  const SExpr l = r.read();
  ASSERT_TRUE(l.is_list);
  ASSERT_EQ(l.list.size(), 1u);
  EXPECT_EQ(l.list[0].atom, "b");
  EXPECT_TRUE(r.atEnd());
}

void expectError(const std::string& text, SyntaxError::Kind kind, int line, int column) {
  Reader r(text);
  try {
    while (!r.atEnd()) r.read();
    ADD_FAILURE() << "no error for '" << text.substr(0, 40) << "'";
  } catch (const SyntaxError& e) {
    EXPECT_EQ(e.kind(), kind);
    EXPECT_EQ(e.pos().line, line);
    EXPECT_EQ(e.pos().column, column);
  }
}

TEST(SExprReader, SyntaxErrorsSayWhatAndWhere) {
  expectError("(a\n  (b c)", SyntaxError::Kind::UnclosedList, 1, 1);
  expectError("(a)\n )", SyntaxError::Kind::UnmatchedClose, 2, 2);
  // Lists nested kMaxDepth + 1 deep (depths 0 .. kMaxDepth) are read; one more is an error at
  // the first list too deep, not a crash.
  const std::string deep(Reader::kMaxDepth + 2, '(');
  expectError(deep + std::string(Reader::kMaxDepth + 2, ')'), SyntaxError::Kind::TooDeep, 1, Reader::kMaxDepth + 2);
  const std::string deepest = std::string(Reader::kMaxDepth + 1, '(') + std::string(Reader::kMaxDepth + 1, ')');
  Reader ok(deepest);
  EXPECT_NO_THROW(ok.read());
}

TEST(SExprReader, FoldCase) { EXPECT_EQ(foldCase("(Pick-Up A)"), "(pick-up a)"); }

}  // namespace
}  // namespace weave::sexpr
