#include <iostream>

#include "apps/commands.h"

namespace hslam::apps {

int ExitCodeFor(const Status& status) {
  if (status.ok()) return 0;
  std::cerr << status.message() << "\n";
  return status.code() == Status::Code::kInvalidInput ? 2 : 1;
}

int ParseOrExit(ArgumentParser& parser, int argc, char** argv) {
  const Status status = parser.Parse(argc, argv, 2);
  if (!status.ok()) return ExitCodeFor(status);
  if (parser.help_requested()) {
    std::cout << parser.Help();
    return 0;
  }
  return -1;
}

}  // namespace hslam::apps
