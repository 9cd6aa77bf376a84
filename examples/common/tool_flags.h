// Command-line parsing shared by the tools of examples/: gflags, except that
// --help, --helpshort and -h show the tool's own flags.
//
// Why: gflags' --help lists every flag of the process, the tool's few after
// a hundred lines of glog's, and its --helpshort keys on a file named after
// the binary, which no tool here has ("No modules matched"). A user asking for
// help should see what the tool takes first.

#ifndef CBPGO_EXAMPLES_COMMON_TOOL_FLAGS_H_
#define CBPGO_EXAMPLES_COMMON_TOOL_FLAGS_H_

namespace cbpgo {

// Call from main() after gflags::SetUsageMessage(), with __FILE__ of the file
// that defines the tool's flags. If an argument (before "--") is --help,
// -help, --helpshort, -helpshort or -h, prints the usage message, then each
// flag defined in `tool_source_file` with its type, default and description,
// then a line pointing to --helpfull for the libraries' flags, to stdout, and
// exits with status 0. --helpfull prints gflags' list of every flag and also
// exits with 0 (gflags' own exits with 1). Otherwise it is
// gflags::ParseCommandLineFlags(argc, argv, true).
void ParseToolFlags(const char* tool_source_file, int* argc, char*** argv);

}  // namespace cbpgo

#endif  // CBPGO_EXAMPLES_COMMON_TOOL_FLAGS_H_
