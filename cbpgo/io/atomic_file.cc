#include "cbpgo/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace cbpgo {
namespace {

std::string Reason(const std::string& path, const char* what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

}  // namespace

bool WriteFileAtomically(const std::string& path, const std::string& contents,
                         std::string* error) {
  // mkstemp gives a unique name, so concurrent writers of the same path never
  // share a temporary.
  std::string temporary = path + ".tmp.XXXXXX";
  const int fd = mkstemp(temporary.data());
  if (fd < 0) {
    *error = Reason(path, "cannot create a temporary file beside it");
    return false;
  }
  const char* data = contents.data();
  size_t remaining = contents.size();
  while (remaining > 0) {
    const ssize_t written = write(fd, data, remaining);
    if (written < 0) {
      if (errno == EINTR) continue;
      *error = Reason(path, "write failed");
      close(fd);
      unlink(temporary.c_str());
      return false;
    }
    data += written;
    remaining -= static_cast<size_t>(written);
  }
  // mkstemp creates the file 0600; give it the usual 0644 (less umask).
  const mode_t umask_value = umask(0);
  umask(umask_value);
  fchmod(fd, 0666 & ~umask_value);
  // No fsync: the rename is what makes an interrupted run (a signal, a kill)
  // leave the old file or the whole new one. fsync would add durability
  // across a power loss, at ~0.2-0.5 ms per file here (seconds on a busy
  // disk), more than a whole solve of a small graph; like the Ceres examples,
  // g2o and GTSAM, that is left to the file system.
  if (close(fd) != 0) {
    *error = Reason(path, "write failed");
    unlink(temporary.c_str());
    return false;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    *error = Reason(path, "cannot rename the temporary file into place");
    unlink(temporary.c_str());
    return false;
  }
  return true;
}

}  // namespace cbpgo
