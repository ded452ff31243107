// Errors that reach the user. BadInput (exit 2) means the input or the
// command line is wrong and names the file, the problem and where;
// Internal (exit 1) means VolumeFlies itself failed; Interrupted (exit 130,
// the shell's code for SIGINT) means the user stopped the run with Ctrl-C.
#pragma once
#include <stdexcept>
#include <string>

namespace vf {

enum class ErrorKind { BadInput, Internal, Interrupted };

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// "FILE: PROBLEM" — the one-line form every loader and parser uses.
[[noreturn]] inline void badInput(const std::string& file, const std::string& problem) {
  throw Error(ErrorKind::BadInput, file.empty() ? problem : file + ": " + problem);
}
[[noreturn]] inline void badInput(const std::string& message) {
  throw Error(ErrorKind::BadInput, message);
}
[[noreturn]] inline void internalError(const std::string& message) {
  throw Error(ErrorKind::Internal, message);
}

}  // namespace vf
