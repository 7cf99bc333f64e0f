#pragma once

#include <chrono>

namespace ironkit {

// Wall-clock stopwatch in seconds.
class Timer {
 public:
  Timer() : start_(Clock::now()) {}
  double Seconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  void Reset() { start_ = Clock::now(); }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace ironkit
