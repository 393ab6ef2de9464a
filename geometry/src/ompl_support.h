// Internal to geometry/src (OMPL types never leave the planners' .cpp files): the pieces that make
// OMPL 1.5 planning deterministic, and adapters from a planner's engine to OMPL's validity
// interfaces. Used by planar_motion.cpp and joint_motion.cpp.
//
// Determinism: nothing that influences a result may draw from OMPL's process-wide seeded RNGs.
// Samplers are seeded per planner call (seedFor), RRTConnect's rng_ (unused by solve() in 1.5.2)
// is seeded anyway, and GNAT's pivot selection gets a fixed seed.
#pragma once

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <utility>

namespace weave::geometry::ompl_support {

namespace ob = ompl::base;
namespace og = ompl::geometric;

inline std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// The sampler seed of one planner call: from the user's seed, the query and the call number.
inline std::uint32_t seedFor(std::uint32_t seed, std::uint64_t query, std::uint64_t call) {
  return static_cast<std::uint32_t>(splitmix(splitmix(splitmix(seed) ^ query) ^ call));
}

// GNAT with a fixed pivot seed: its answers are exact nearest neighbours, but which of two
// equidistant states it returns could depend on the (otherwise globally seeded) pivot choice.
template <class T>
class SeededGnat : public ompl::NearestNeighborsGNATNoThreadSafety<T> {
 public:
  SeededGnat() { RngOf::of(this->pivotSelector_).setLocalSeed(0x9e3779b9u); }

 private:
  // GreedyKCenters::rng_ is protected; a pointer to member formed in a derived class reaches it.
  struct RngOf : ompl::GreedyKCenters<T> {
    static ompl::RNG& of(ompl::GreedyKCenters<T>& centers) { return centers.*(&RngOf::rng_); }
  };
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};

// Stops a planner after `budget` evaluations of the condition (deterministic, unlike a time
// budget) or at the deadline, which sets *timed_out.
inline ob::PlannerTerminationCondition iterationBudget(long budget, std::chrono::steady_clock::time_point deadline,
                                                       bool* timed_out) {
  auto evaluations = std::make_shared<long>(0);
  return ob::PlannerTerminationCondition([=]() {
    if (std::chrono::steady_clock::now() >= deadline) {
      *timed_out = true;
      return true;
    }
    return ++*evaluations > budget;
  });
}

// Engine provides: Config omplConfig(const ob::State*) const; void omplWrite(ob::State*, const
// Config&) const; Config omplBetween(const Config&, const Config&, double t) const;
// bool stateValid(const Config&); bool motionValid(const Config&, const Config&, double* t)
// (t receives the fraction of the last valid state when the motion is invalid).
template <class Engine>
class EngineChecker : public ob::StateValidityChecker {
 public:
  EngineChecker(const ob::SpaceInformationPtr& si, Engine* engine) : ob::StateValidityChecker(si), engine_(engine) {}
  bool isValid(const ob::State* state) const override { return engine_->stateValid(engine_->omplConfig(state)); }

 private:
  Engine* engine_;
};

template <class Engine>
class EngineMotionValidator : public ob::MotionValidator {
 public:
  EngineMotionValidator(const ob::SpaceInformationPtr& si, Engine* engine) : ob::MotionValidator(si), engine_(engine) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = engine_->motionValid(engine_->omplConfig(s1), engine_->omplConfig(s2), nullptr);
    ++(ok ? valid_ : invalid_);
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const auto a = engine_->omplConfig(s1), b = engine_->omplConfig(s2);
    double t = 1.0;
    const bool ok = engine_->motionValid(a, b, &t);
    if (!ok) {
      if (last_valid.first) engine_->omplWrite(last_valid.first, engine_->omplBetween(a, b, t));
      last_valid.second = t;
    }
    ++(ok ? valid_ : invalid_);
    return ok;
  }

 private:
  Engine* engine_;
};

}  // namespace weave::geometry::ompl_support
