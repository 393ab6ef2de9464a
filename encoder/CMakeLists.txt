# The incremental SMT encoding and the solver backend (Z3). Z3 stays PRIVATE:
# only src/z3_backend.cpp includes z3++.h; everything else talks to SmtBackend.
pkg_check_modules(Z3 REQUIRED IMPORTED_TARGET z3)

weave_add_library(weave_encoder
  SOURCES
    src/encoder.cpp
    src/z3_backend.cpp
    src/pddl_parser.cpp
    src/pddl_ground.cpp
    src/pddl_encoding.cpp
    src/pddl_validate.cpp
  PUBLIC_DEPS weave_placement_graph
  PRIVATE_DEPS PkgConfig::Z3)
