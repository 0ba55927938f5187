// The one translation unit that includes the generated commit header, so a
// new commit rebuilds this file alone.
#include <string>

#include "command.hpp"
#include "pshield_git.hpp"
#include "pshield_version.hpp"

namespace pshield::cli {

std::string version_text() {
  std::string commit = PSHIELD_GIT_COMMIT;
  std::string text = std::string("pshield ") + PSHIELD_VERSION + "\n";
  if (commit == "unknown") return text + "commit unknown (not built from a git checkout)";
  return text + "commit " + commit + (PSHIELD_GIT_MODIFIED ? " with local changes" : "");
}

}  // namespace pshield::cli
