// The tidy-up scaling world of the benchmark (scenario 1 of Kaiser et al. extended to N objects):
// a 4 m x 4 m room, a cube container (top right) and a wide bucket container (top left, closed
// by a shelf on its right so that it is reachable from below only), and up to 20 objects. Among
// them two cubes stand in front of the bucket container (together they block every pose it is
// reached from), and two cubes stand against the top wall with a bucket where they must be
// picked up from (Cube 3 and Bucket 5 of the paper, twice). Both containers hold all ten objects
// of their class within the robot's reach.
#pragma once

#include <sstream>
#include <string>

namespace weave::bench {

inline std::string tidyupWorld(int n) {
  struct Item {
    const char* cls;
    double x, y;
  };
  // Objects in the order they join as n grows.
  static const Item items[] = {
      {"bucket", 2.4, 0.8},  {"cube", 0.35, 3.18},  {"cube", 2.0, 3.9},  {"bucket", 3.0, 1.5},
      {"bucket", 2.0, 3.62}, {"cube", 1.0, 1.4},    {"cube", 0.75, 3.18}, {"bucket", 1.8, 0.6},
      {"cube", 2.6, 3.9},    {"bucket", 2.6, 3.62}, {"cube", 3.2, 0.6},  {"bucket", 1.6, 2.2},
      {"cube", 2.4, 2.6},    {"bucket", 0.7, 0.9},  {"cube", 3.4, 2.4},  {"bucket", 1.2, 2.8},
      {"cube", 2.2, 1.6},    {"bucket", 3.5, 1.0},  {"cube", 0.6, 1.9},  {"bucket", 1.5, 0.5},
  };
  std::ostringstream y;
  y << "weave: 1\nname: tidyup-bench-n" << n << "\n"
    << "world:\n  floor: {min: [0, 0], max: [4, 4]}\n  obstacles:\n"
    << "    - {name: shelf, shape: {box: [0.3, 0.6, 0.6]}, pose: [1.25, 3.7, 0.3, 0, 0, 0]}\n"
    << "    - {name: table, shape: {box: [0.6, 0.4, 0.4]}, pose: [2.0, 2.0, 0.2, 0, 0, 0]}\n"
    << "containers:\n"
    << "  - {name: red_container, pose: [3.6, 3.6, 0], size: [0.7, 0.7, 0.15], accepts: [cube]}\n"
    << "  - {name: blue_container, pose: [0.54, 3.7, 0], size: [0.98, 0.45, 0.15], accepts: [bucket]}\n"
    << "objects:\n";
  for (int i = 0; i < n; ++i) {
    const Item& it = items[i];
    const std::string name = std::string(it.cls) + std::to_string(i + 1);
    if (std::string(it.cls) == "cube")
      y << "  - {name: " << name << ", class: cube, shape: {box: [0.12, 0.12, 0.12]}, pose: [" << it.x << ", " << it.y
        << ", 0], hands: 2}\n";
    else
      y << "  - {name: " << name << ", class: bucket, shape: {cylinder: {radius: 0.06, length: 0.12}}, pose: [" << it.x
        << ", " << it.y << ", 0], hands: 1}\n";
  }
  y << "robots:\n  - {name: nao, footprint: {radius: 0.15}, height: 0.58, hands: 2, start: [0.3, 0.3, 0]}\n"
    << "goals:\n";
  for (int i = 0; i < n; ++i) {
    const Item& it = items[i];
    const std::string name = std::string(it.cls) + std::to_string(i + 1);
    y << "  - {object: " << name << ", in: " << (std::string(it.cls) == "cube" ? "red_container" : "blue_container")
      << "}\n";
  }
  return y.str();
}

}  // namespace weave::bench
