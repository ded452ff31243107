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
      : std::runtime_error(oneLine(message)), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  // Messages quote what they found (a library's parse error, a header
  // value), and such text can hold line breaks or control bytes; the user
  // and scripts get one printable line whatever any caller passed in.
  static std::string oneLine(std::string s) {
    for (char& c : s) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (u == '\n' || u == '\r' || u == '\t') c = ' ';
      else if (u < 0x20 || u == 0x7f) c = '?';
    }
    return s;
  }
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
