#include "apps/commands.h"

namespace hslam::apps {

int RunSimulateCommand(int, char**) { return 1; }

}  // namespace hslam::apps
