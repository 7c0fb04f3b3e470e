// procsdf bench's scaling measurement: how the cost of a scene grows with its primitives, in one
// shape (the molecule scenes of samples/bench/molecule/, N spheres smooth-unioned into one object
// with the same look at every N) and as separate objects (grid_ten against grid_thousand),
// measured side by side in one process.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "procsdf/diagnostics.h"
#include "procsdf/load_options.h"
#include "procsdf/vk/context.h"

namespace procsdf::cli {

struct ScalingRow {
  std::string group;  // "molecule" or "grid": ratios are against the group's first row
  std::string scene;
  std::size_t primitives = 0;
  double generator_ms = 0;      // compile_scene: the graph to GLSL, the folds' grids included
  double glslang_ms = 0, pipeline_ms = 0, first_dispatch_ms = 0;
  double first_sample_ms = 0;   // from the loaded scene to the end of its first sample
  double ms_per_sample = 0;     // device time, the fastest of alternating rounds
  double reprune_ms = 0;        // one primitive moved: the block packed again and written
  double evaluations_per_sample = 0, steps_per_ray = 0;
  std::size_t block_bytes = 0;  // the parameter block
};

// Each group's files in order (the first is the group's baseline), at width x height, every
// pixel taking every sample. `samples` per round, `rounds` alternating rounds.
Result<std::vector<ScalingRow>> measure_scaling(vk::VulkanContext& context,
                                                const std::vector<std::pair<std::string, std::filesystem::path>>& files,
                                                int width, int height, std::uint32_t samples, int rounds,
                                                const LoadOptions& load_options, bool disk_cache);

// The table, and the CSV's text (a header, a row per scene).
void print_scaling(const std::vector<ScalingRow>& rows, int width, int height, std::uint32_t samples, int rounds);
std::string scaling_csv(const std::vector<ScalingRow>& rows, const std::string& device);

}  // namespace procsdf::cli
