#ifndef HSLAM_APPS_CONFIG_H_
#define HSLAM_APPS_CONFIG_H_

#include <string>
#include <vector>

#include "backend/hybrid_slam.h"
#include "core/carmen_reader.h"
#include "core/status.h"
#include "frontend/fastslam.h"
#include "frontend/laser_odometry.h"
#include "frontend/monte_carlo_localization_options.h"
#include "mapping/occupancy_grid.h"

namespace hslam::apps {

// Every parameter of every component, as one YAML document (`hslam config --dump` writes
// it with the defaults; data/config/default.yaml is that output). The sections:
//   psm:             laser_odometry.psm (Polar Scan Matching)
//   laser_odometry:  laser_odometry (the psm method and the filter's motion track)
//   frontend:        frontend (the FastSLAM particle filter), with nested particles,
//                    proposal, velocity, fusion, likelihood, matcher, distance_map
//   backend:         hybrid (the back end of --method hybrid and hslam refine: keyframes,
//                    feedback, loop, graph; hybrid.filter and hybrid.laser_odometry are
//                    not keys, they come from the sections above)
//   grid:            grid (the occupancy grid of every method; it replaces frontend.grid)
//   localization:    localization (Monte Carlo localization), with motion, likelihood,
//                    global_likelihood
//   reader:          reader (the CARMEN log reader)
// laser_odometry.use_odometry is not a key: --motion (frontend.motion) decides it.
struct HslamConfig {
  CarmenReaderOptions reader;
  frontend::LaserOdometryOptions laser_odometry;
  frontend::FastSlamOptions frontend;
  mapping::OccupancyGridOptions grid;
  frontend::MonteCarloLocalizationOptions localization;
  backend::HybridSlamOptions hybrid;

  // The filter's options with the shared grid section filled in.
  frontend::FastSlamOptions FilterOptions() const;
  // The hybrid pipeline's options: the back-end section with the filter, laser odometry
  // and PSM sections filled in.
  backend::HybridSlamOptions HybridOptions() const;
};

// Reads the YAML file at `path` onto *config: the keys present replace those values, the
// others keep theirs (start from HslamConfig{} for "defaults, then the file"), then
// validates the result. Fails (InvalidInput, *config partly updated) with the reason
// and "path:line:column" on an unreadable file, a YAML syntax error, an unknown or
// duplicate key, a value of the wrong type or an unknown enum name; with "path:" on
// options that fail their IsValid.
Status LoadConfigFile(const std::string& path, HslamConfig* config);

// Applies one `section.key=value` assignment (the --set syntax, e.g.
// "frontend.particles.count=7"). Fails (InvalidInput, *config unchanged) on a missing
// '=', an unknown key, a section name, or a value of the wrong type. Does not validate:
// several assignments may be needed together; call ValidateConfig after the last.
Status ApplyOverride(const std::string& assignment, HslamConfig* config);

// Each option struct's IsValid; the reason is prefixed with `source` (a file name, or
// "--set") and the section.
Status ValidateConfig(const HslamConfig& config, const std::string& source);

// Defaults, then the file (if `path` is not empty), then each assignment in order, then
// validation: the layering of `hslam map --config FILE --set KEY=VALUE ...`.
Status BuildConfig(const std::string& path, const std::vector<std::string>& assignments,
                   HslamConfig* config);

// The whole configuration as YAML, every key with a one-line comment above it. Numbers
// are written so that loading the text gives back exactly the same values.
std::string DumpConfig(const HslamConfig& config);

// Every key, dotted ("frontend.particles.count"), in dump order.
std::vector<std::string> ConfigKeys();

}  // namespace hslam::apps

#endif  // HSLAM_APPS_CONFIG_H_
