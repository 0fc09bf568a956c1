#pragma once
// The exception types of shoal's API boundary. Each message names the offending value and what
// was expected; kernels never throw (they carry debug assertions only).

#include <stdexcept>
#include <string>

namespace shoal {

// Base of every error shoal throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A call with bad arguments: an action out of range, a wrong batch length, a misuse of the
// autoreset contract. Nothing was changed when this is thrown.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

// A bad configuration value: unknown key, wrong type, out-of-range number.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// A malformed or missing input file; the message names the file and, where known, the place.
class FileError : public Error {
 public:
  using Error::Error;
};

// A batch too large for the memory at hand; the message says how many bytes it needs.
class AllocationError : public Error {
 public:
  using Error::Error;
};

}  // namespace shoal
