#include "apps/commands.h"

namespace hslam::apps {

int RunEvaluateCommand(int, char**) { return 1; }

}  // namespace hslam::apps
