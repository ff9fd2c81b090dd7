#include "apps/commands.h"

namespace hslam::apps {

int RunMapCommand(int, char**) { return 1; }

}  // namespace hslam::apps
