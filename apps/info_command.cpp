#include "apps/commands.h"

namespace hslam::apps {

int RunInfoCommand(int, char**) { return 1; }

}  // namespace hslam::apps
