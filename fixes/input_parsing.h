// Reading a fix's arguments with a cursor: every read is bounds-checked, and every failure is
// one message that names the fix, the keyword and what is allowed.
#ifndef DRYCONV_INPUT_PARSING_H
#define DRYCONV_INPUT_PARSING_H

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "error.h"
#include "fix.h"

namespace dryconv {

// Strict number parsing: the whole word must be a finite number.
inline bool to_real(const char *word, double &value)
{
  char *end = nullptr;
  errno = 0;
  value = std::strtod(word, &end);
  return end != word && *end == '\0' && errno == 0 && std::isfinite(value);
}

inline bool to_int(const char *word, long &value)
{
  char *end = nullptr;
  errno = 0;
  value = std::strtol(word, &end, 10);
  return end != word && *end == '\0' && errno == 0;
}

// One error for a fix: "fix STYLE (id ID): message". Error::all rather than LIGGGHTS's
// Error::fix_error, which in 3.8.0 prints a second, garbled copy of the message (seen here).
[[noreturn]] inline void fix_fail(LAMMPS_NS::Error *error, LAMMPS_NS::Fix *fix,
                                  const std::string &message)
{
  const std::string text = std::string("fix ") + fix->style + " (id " + fix->id + "): " + message;
  error->all(FLERR, text.c_str());
  std::abort(); // Error::all does not return; this tells the compiler so
}

class ArgCursor {
 public:
  ArgCursor(LAMMPS_NS::Fix *fix, LAMMPS_NS::Error *error, int narg, char **arg, int first)
      : fix_(fix), error_(error), narg_(narg), arg_(arg), pos_(first)
  {
  }

  bool more() const { return pos_ < narg_; }

  const char *keyword() { return arg_[pos_++]; }

  bool next_is_number() const
  {
    double unused;
    return pos_ < narg_ && to_real(arg_[pos_], unused);
  }

  // The value that follows `key`; an error if the line ends first.
  const char *value(const char *key)
  {
    if (pos_ >= narg_) fail(std::string("expecting a value after '") + key + "'");
    return arg_[pos_++];
  }

  [[noreturn]] void fail(const std::string &message) { fix_fail(error_, fix_, message); }

  void fail_unknown(const char *allowed)
  {
    fail(std::string("unknown keyword '") + arg_[pos_ - 1] + "', expecting " + allowed);
  }

 private:
  LAMMPS_NS::Fix *fix_;
  LAMMPS_NS::Error *error_;
  int narg_;
  char **arg_;
  int pos_;
};

// A real after `key`, > lower (or >= lower when inclusive).
inline double parse_real(ArgCursor &cur, const char *key, double lower, bool inclusive)
{
  const char *word = cur.value(key);
  double value;
  if (!to_real(word, value))
    cur.fail(std::string("'") + key + "' must be a number, got '" + word + "'");
  if (inclusive ? value < lower : value <= lower) {
    char bound[64];
    std::snprintf(bound, sizeof(bound), "%g", lower);
    cur.fail(std::string("'") + key + "' must be " + (inclusive ? ">= " : "> ") + bound +
             ", got '" + word + "'");
  }
  return value;
}

// An integer after `key`, >= lower.
inline int parse_int(ArgCursor &cur, const char *key, int lower)
{
  const char *word = cur.value(key);
  long value;
  if (!to_int(word, value) || value > INT_MAX)
    cur.fail(std::string("'") + key + "' must be an integer, got '" + word + "'");
  if (value < lower)
    cur.fail(std::string("'") + key + "' must be >= " + std::to_string(lower) + ", got '" + word +
             "'");
  return static_cast<int>(value);
}

} // namespace dryconv

#endif
