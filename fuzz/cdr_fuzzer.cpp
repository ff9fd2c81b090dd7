// libFuzzer target for the CDR decoder (bag/cdr_reader.h) through the ROS 2 message
// decoders (bag/ros_messages.h) and the LaserScan conversion (bag/ros_conversions.h): the
// input is one message's bytes, decoded as each type. Every decode must either succeed
// or fail with a one-line reason; a conversion that succeeds must keep its promises.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "bag/ros_conversions.h"
#include "bag/ros_messages.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hslam;
  using hslam::fuzz::Check;
  using hslam::fuzz::OneLine;
  std::string why;
  const auto check_failure = [&](bool ok) {
    if (!ok) Check(!why.empty() && OneLine(why), "a decode error is empty or not one line");
    why.clear();
    return ok;
  };
  bag::RosLaserScan ros_scan;
  if (check_failure(bag::DecodeLaserScan(data, size, &ros_scan, &why))) {
    LaserScan scan;
    if (check_failure(bag::ToLaserScan(ros_scan, 1.0, Pose2(), &scan, &why))) {
      Check(scan.size() > 0, "a converted scan has no beams");
      Check(std::isfinite(scan.angle_min_rad) && std::isfinite(scan.angle_increment_rad),
            "converted angles are not finite");
      for (const float r : scan.ranges_m)
        Check(std::isnan(r) || (std::isfinite(r) && r > 0.0f), "an invalid beam is not NaN");
    }
  }
  bag::RosOdometry odometry;
  check_failure(bag::DecodeOdometry(data, size, &odometry, &why));
  bag::RosImu imu;
  check_failure(bag::DecodeImu(data, size, &imu, &why));
  bag::RosTfMessage tf;
  if (check_failure(bag::DecodeTfMessage(data, size, &tf, &why)))
    Check(tf.transforms.size() <= size / 16, "more transforms than the bytes can hold");
  bag::RosHeader header;
  check_failure(bag::DecodeHeader(data, size, &header, &why));
  return 0;
}
