// The exit codes of every program of the stack, so that a supervisor (the
// launcher, systemd, a test, a script) can tell "fix the file" from "retry"
// from "it ran and failed". The numbers are sysexits.h's where one fits.
#pragma once

namespace chassis::exit_code {

inline constexpr int kOk = 0;
inline constexpr int kFailure = 1;         // it ran, and what it ran failed (a service, a target, a check)
inline constexpr int kUsage = 64;          // EX_USAGE: bad command line
inline constexpr int kData = 65;           // EX_DATAERR: an input file (a recording) cannot be read
inline constexpr int kNoInput = 66;        // EX_NOINPUT: an input file cannot be opened
inline constexpr int kUnavailable = 69;    // EX_UNAVAILABLE: DDS or a device could not be opened
inline constexpr int kSoftware = 70;       // EX_SOFTWARE: an unexpected error
inline constexpr int kConfig = 78;         // EX_CONFIG: bad configuration or deployment file
inline constexpr int kExecFailed = 127;    // a child process could not be started (as the shell says)
inline constexpr int kInterrupted = 130;   // stopped by SIGINT before it finished (128 + SIGINT)

}  // namespace chassis::exit_code
