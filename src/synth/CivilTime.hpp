#pragma once
#include <cstdint>
#include <string>

namespace lcpr::synth {

/// UTC calendar conversions for timestamps in microseconds since 1970-01-01 (Howard Hinnant's
/// days_from_civil / civil_from_days, proleptic Gregorian).
struct CivilTime {
  int year = 1970, month = 1, day = 1, hour = 0, minute = 0, second = 0;

  static std::int64_t daysFromCivil(int y, int m, int d);
  static CivilTime fromMicros(std::int64_t us);
  /// "YYYY-MM-DD".
  std::string date() const;
  /// "YYYY-MM-DD-HH-MM-SS" (the nuScenes logfile stamp).
  std::string stamp() const;
};

}  // namespace lcpr::synth
