// S-expressions as PDDL writes them, each element with its line and column: the one reader behind
// weave's PDDL parser (encoder/pddl.h) and the benchmark importer's PDDL dialect
// (lagriffoul_import.h). '(' and ')' delimit lists; ';' starts a comment to the end of the line;
// any other run of characters up to whitespace, a parenthesis or ';' is an atom, folded to lower
// case (PDDL is case-insensitive). Lines and columns are 1-based; a column counts bytes.
//
//   weave::sexpr::Reader reader(text);
//   if (reader.atEnd()) ...;                          // nothing but whitespace and comments
//   const weave::sexpr::SExpr top = reader.read();   // throws sexpr::SyntaxError
//   if (!reader.atEnd()) ...;                         // more text at reader.pos()
//
// The reader says what is wrong and where (SyntaxError::kind(), pos()); each format words the
// error itself and decides what its files must hold at the top level.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace weave::sexpr {

struct Pos {
  int line = 0;  // 1-based; 0 when the element has no place in a file
  int column = 0;
};

struct SExpr {
  bool is_list = false;
  std::string atom;  // lower case; empty for a list
  std::vector<SExpr> list;
  Pos loc;  // of the atom, or of the list's '('
  Pos end;  // of the list's closing ')'
};

class SyntaxError : public std::runtime_error {
 public:
  enum class Kind {
    UnclosedList,    // pos: the '(' that is never closed
    UnmatchedClose,  // pos: a ')' where an element should begin
    TooDeep,         // pos: the first element nested deeper than Reader::kMaxDepth
  };
  SyntaxError(Kind kind, Pos pos);
  Kind kind() const { return kind_; }
  Pos pos() const { return pos_; }

 private:
  Kind kind_;
  Pos pos_;
};

class Reader {
 public:
  // Bounded so that a pathological file gets an error, not a stack overflow.
  static constexpr int kMaxDepth = 500;

  explicit Reader(const std::string& text) : text_(text) {}  // keeps a reference to text

  // Skips whitespace and comments; true when nothing else is left.
  bool atEnd();
  // Where the reader stands: after atEnd(), the next element's first character (or the end).
  Pos pos() const { return {line_, column_}; }
  // The character at pos(); only when !atEnd().
  char peek() const { return text_[pos_]; }
  // Reads the element at pos(), an atom or a whole list; only when !atEnd().
  SExpr read() { return read(0); }

 private:
  SExpr read(int depth);
  void advance();

  const std::string& text_;
  std::size_t pos_ = 0;
  int line_ = 1, column_ = 1;
};

// The case folding of atoms, for text read without this reader (PDDL plans).
std::string foldCase(std::string s);

}  // namespace weave::sexpr
