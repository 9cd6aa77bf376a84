#ifndef CBPGO_IO_ATOMIC_FILE_H_
#define CBPGO_IO_ATOMIC_FILE_H_

#include <string>

namespace cbpgo {

// Writes `contents` to `path` so that readers see either the previous file or
// the complete new one, never a partial write, also when the process is killed
// midway: the bytes go to a temporary file in the same directory, which is
// renamed over `path` (rename(2) is atomic within a file system). Not synced
// to disk (see the .cc). On failure the temporary
// is removed, `path` is left untouched, and `error` names the file and reason.
bool WriteFileAtomically(const std::string& path, const std::string& contents,
                         std::string* error);

}  // namespace cbpgo

#endif  // CBPGO_IO_ATOMIC_FILE_H_
