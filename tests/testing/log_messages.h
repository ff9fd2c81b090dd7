#ifndef HSLAM_TESTS_TESTING_LOG_MESSAGES_H_
#define HSLAM_TESTS_TESTING_LOG_MESSAGES_H_

#include <string>
#include <vector>

#include "core/log_source.h"

namespace hslam::testing {

// Every message a replay of `source` gives, one line each with its values exactly (hex
// floats; a scan's ranges, geometry and odometry pose): two sources that give equal
// lists give the same run. Stops after `max_messages` (0: all).
std::vector<std::string> ReplayedMessages(const LogSource& source, std::size_t max_messages = 0);

}  // namespace hslam::testing

#endif  // HSLAM_TESTS_TESTING_LOG_MESSAGES_H_
