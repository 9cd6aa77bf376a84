// The --output_dir of the tools: where poses_original.txt and
// poses_optimized.txt go, created (with its parents) if missing.
//
// Why: a user who names a new directory expects the tool to make it, as
// `mkdir -p` would, not to run the whole solve and then fail on the first
// write ("cannot create a temporary file beside it"). It is resolved before
// the solve, so that a path that cannot be a directory fails at once.

#ifndef CBPGO_EXAMPLES_COMMON_OUTPUT_DIRECTORY_H_
#define CBPGO_EXAMPLES_COMMON_OUTPUT_DIRECTORY_H_

#include <string>

namespace cbpgo {

// *directory = `flag`, or "." if it is empty, after creating it if it does
// not exist. False, with *error naming the path and the reason, if it exists
// and is not a directory or cannot be created.
bool PrepareOutputDirectory(const std::string& flag, std::string* directory,
                            std::string* error);

}  // namespace cbpgo

#endif  // CBPGO_EXAMPLES_COMMON_OUTPUT_DIRECTORY_H_
