// placekb::Error is the one exception type that crosses module boundaries.
//
// Its Kind tells the outer layers how to report it: the CLI maps kinds to exit codes
// (InvalidInput -> 1, Usage -> 2), and the Prolog foreign layer maps them to ISO error
// terms (NotFound -> existence_error, InvalidArgument -> domain_error, TypeMismatch ->
// type_error, Permission -> permission_error, everything else -> placekb_error(Msg)).
// Interrupted (SIGINT, SIGTERM) leaves the CLI with 128 + the signal (cli/interrupt.cpp).
#pragma once

#include <stdexcept>
#include <string>

namespace placekb {

class Error : public std::runtime_error {
 public:
  enum class Kind {
    InvalidInput,     // a malformed file or CSV row; message names file and offset/line
    InvalidArgument,  // a value outside its domain (e.g. role(foo))
    TypeMismatch,     // a value of the wrong type
    NotFound,         // unknown episode, entity, type or model
    Conflict,         // different content under an existing episode, ambiguous key
    Permission,       // write to a read-only store, use of a closed handle
    Database,         // SQLite failure (disk full, corrupt, locked past busy_timeout)
    Usage,            // bad command line
    Interrupted,      // SIGINT/SIGTERM asked the process to stop (base/interrupt.h)
    Internal,
  };

  Error(Kind kind, std::string message) : std::runtime_error(std::move(message)), kind_(kind) {}

  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

}  // namespace placekb
