// Placeholder until the owning library lands; replaced by the real command.
#include "cli/common.h"

namespace mdle::cli {
void RegisterSenseCommand(CLI::App&) {}
}  // namespace mdle::cli
