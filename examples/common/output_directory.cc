#include "examples/common/output_directory.h"

#include <filesystem>
#include <system_error>

namespace cbpgo {

bool PrepareOutputDirectory(const std::string& flag, std::string* directory,
                            std::string* error) {
  *directory = flag.empty() ? "." : flag;
  std::error_code code;
  if (std::filesystem::is_directory(*directory, code)) return true;
  if (std::filesystem::exists(*directory, code)) {
    *error = "--output_dir=" + *directory + ": exists and is not a directory";
    return false;
  }
  std::filesystem::create_directories(*directory, code);
  if (code) {
    *error = "--output_dir=" + *directory +
             ": cannot create the directory: " + code.message();
    return false;
  }
  return true;
}

}  // namespace cbpgo
