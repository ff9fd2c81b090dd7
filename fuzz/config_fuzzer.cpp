// libFuzzer target for the configuration loader (apps/config.h): each input is a YAML file
// for LoadConfigFile, loaded onto the defaults as `hslam map --config FILE` does. Any input
// must give either a configuration that validates and survives its own dump (writing it
// with DumpConfig and loading that gives back the same values) or a one-line InvalidInput
// naming the file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "apps/config.h"
#include "fuzz/fuzz_support.h"

namespace hslam::fuzz {
namespace {

void CheckConfig(const apps::HslamConfig& config, const std::string& dump_path) {
  Check(apps::ValidateConfig(config, dump_path).ok(), "a loaded configuration is not valid");
  const std::string dump = apps::DumpConfig(config);
  WriteBytes(dump_path, reinterpret_cast<const std::uint8_t*>(dump.data()), dump.size());
  apps::HslamConfig reloaded;
  Check(apps::LoadConfigFile(dump_path, &reloaded).ok(), "the dump of a loaded file fails to load");
  Check(apps::DumpConfig(reloaded) == dump, "the dump does not load back to the same values");
}

}  // namespace
}  // namespace hslam::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hslam;
  static const fuzz::ScratchDirectory scratch("config");
  static const std::string path = scratch.File("input.yaml");
  static const std::string dump_path = scratch.File("dump.yaml");
  fuzz::ReadScratchInput<apps::HslamConfig>(
      path, data, size, apps::LoadConfigFile,
      [](const apps::HslamConfig& config) { fuzz::CheckConfig(config, dump_path); });
  return 0;
}
