// Placeholder until the owning library lands; replaced by the real command.
#include "cli/common.h"

namespace mdle::cli {
void RegisterOptimiseCommand(CLI::App&) {}
}  // namespace mdle::cli
