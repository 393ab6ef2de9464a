#include "weave/problem/sexpr.h"

#include <cctype>

namespace weave::sexpr {

namespace {

bool isSpace(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

std::string kindName(SyntaxError::Kind kind) {
  switch (kind) {
    case SyntaxError::Kind::UnclosedList: return "a '(' is never closed";
    case SyntaxError::Kind::UnmatchedClose: return "a ')' without a matching '('";
    case SyntaxError::Kind::TooDeep: return "parentheses nested too deeply";
  }
  return "syntax error";
}

}  // namespace

SyntaxError::SyntaxError(Kind kind, Pos pos)
    : std::runtime_error(std::to_string(pos.line) + ":" + std::to_string(pos.column) + ": " + kindName(kind)),
      kind_(kind),
      pos_(pos) {}

std::string foldCase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void Reader::advance() {
  if (text_[pos_] == '\n') {
    ++line_;
    column_ = 1;
  } else {
    ++column_;
  }
  ++pos_;
}

bool Reader::atEnd() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == ';') {
      while (pos_ < text_.size() && text_[pos_] != '\n') advance();
    } else if (isSpace(c)) {
      advance();
    } else {
      return false;
    }
  }
  return true;
}

SExpr Reader::read(int depth) {
  if (pos_ >= text_.size()) throw std::logic_error("sexpr::Reader::read() at the end of the text");
  SExpr e;
  e.loc = pos();
  if (depth > kMaxDepth) throw SyntaxError(SyntaxError::Kind::TooDeep, e.loc);
  if (text_[pos_] == ')') throw SyntaxError(SyntaxError::Kind::UnmatchedClose, e.loc);
  if (text_[pos_] == '(') {
    e.is_list = true;
    advance();
    for (;;) {
      if (atEnd()) throw SyntaxError(SyntaxError::Kind::UnclosedList, e.loc);
      if (text_[pos_] == ')') {
        e.end = pos();
        advance();
        return e;
      }
      e.list.push_back(read(depth + 1));
    }
  }
  const std::size_t from = pos_;
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == '(' || c == ')' || c == ';' || isSpace(c)) break;
    advance();
  }
  e.atom = foldCase(text_.substr(from, pos_ - from));
  return e;
}

}  // namespace weave::sexpr
