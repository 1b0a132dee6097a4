#pragma once
// Typed errors thrown by library code; the command line maps them to messages and exit
// codes. Library code never calls exit().
#include <stdexcept>
#include <string>

namespace ssv {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// A mesh or scene that cannot be read: missing, unknown format, corrupt, empty, non-finite.
struct InputError : Error {
  using Error::Error;
};
// A structure file that fails validation (truncated, bad checksum, offsets out of range).
struct FormatError : Error {
  using Error::Error;
};
// A request the format or the machine cannot satisfy (offset over 2^30 words, too many levels).
struct LimitError : Error {
  using Error::Error;
};
// Bad options from the caller.
struct UsageError : Error {
  using Error::Error;
};
// A decoded structure that does not match the voxels it was built from.
struct VerifyError : Error {
  using Error::Error;
};

}  // namespace ssv
